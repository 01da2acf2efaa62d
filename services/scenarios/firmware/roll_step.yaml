# cf2-firmware profile: hover at (0, 0, 0.5) m, then a 10 deg roll step at 0.5 s as a host's
# attitude setpoint (x and y disabled, roll and pitch absolute): with fw_trajectory.step_thrust
# 0 the z loop holds the height (a generic z-distance setpoint), with a thrust (38000) that
# thrust (a legacy RPYT setpoint). The lockstep reference of tests/crtp/step_response.py. 1.5 s
# in rows of 240 Hz.
name: firmware/roll_step
profile: cf2firmware
object: whitebox
clients: [trajectory]
run:
  rows: 361
  start_x: 0
  start_y: 0
  start_z: 0.5
fw_trajectory:
  shape: roll_step
  center_z: 0.5
  step_time: 0.5
  step_roll: 10
