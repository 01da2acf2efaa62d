# cf2-firmware profile: hover at (0, 0, 0.5) m with a 90 deg yaw step at 2 s. 5 s in rows of
# 240 Hz.
name: firmware/yaw_step
profile: cf2firmware
object: whitebox
clients: [trajectory]
run:
  rows: 1201
  start_x: 0
  start_y: 0
  start_z: 0.5
fw_trajectory:
  shape: yaw_step
  center_z: 0.5
  step_time: 2
  step_yaw: 90
