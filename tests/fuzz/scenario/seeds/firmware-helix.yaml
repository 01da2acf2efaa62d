# cf2-firmware profile: a helix of radius 0.5 m about (0, 0) from 0.5 m, one lap in 10 s,
# climbing 0.05 m/s, yaw turning at a constant 36 deg/s. The vehicle starts on the helix at
# t = 0, (0.5, 0, 0.5). 10 s in rows of 240 Hz.
name: firmware/helix
profile: cf2firmware
object: whitebox
clients: [trajectory]
run:
  rows: 2401
  start_x: 0.5
  start_y: 0
  start_z: 0.5
fw_trajectory:
  shape: helix
  center_z: 0.5
  period: 10
  helix_radius: 0.5
  helix_climb_rate: 0.05
  helix_yaw_rate: 36
