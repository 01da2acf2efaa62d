# cf2-firmware profile: a 3-D figure eight about (0, 0, 0.5) m (x 1 m, y 0.5 m, rising 0.2 m
# at the lobes), 10 s period, yaw swinging +-45 deg. 10 s in rows of 240 Hz.
name: firmware/figure_eight
profile: cf2firmware
object: whitebox
clients: [trajectory]
run:
  rows: 2401
  start_x: 0
  start_y: 0
  start_z: 0.5
fw_trajectory:
  shape: figure_eight
  center_z: 0.5
  period: 10
  eight_amplitude_x: 1.0
  eight_amplitude_y: 0.5
  eight_amplitude_z: 0.2
  eight_yaw_amplitude: 45
