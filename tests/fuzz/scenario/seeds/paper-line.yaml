# Paper Table IV: the line trajectory, white-box object, paper-2022 profile
# (thrust F(1.03 PWM), attitude fed back from the Mahony estimate). --set object=ode flies the
# same trajectory with the Kooi ODE object.
name: paper/line
object: whitebox
clients: [trajectory]
run:
  start_x: 0
  start_y: 0
  start_z: 2
trajectory:
  shape: line
  rows: 1701
physics:
  thrust_map: factor
  pwm_factor: 1.03
controller:
  attitude_source: estimator
