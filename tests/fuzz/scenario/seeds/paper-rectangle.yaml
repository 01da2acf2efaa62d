# Paper Table VI: the rectangle trajectory, white-box object, paper-2022 profile
# (thrust F(1.03 PWM), attitude fed back from the Mahony estimate). --set object=ode flies the
# same trajectory with the Kooi ODE object.
name: paper/rectangle
object: whitebox
clients: [trajectory]
run:
  start_x: -1
  start_y: 0
  start_z: 1
trajectory:
  shape: rectangle
  rows: 3751
physics:
  thrust_map: factor
  pwm_factor: 1.03
controller:
  attitude_source: estimator
