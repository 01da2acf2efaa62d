# A swarm of 16 white-box vehicles, each on the paper's lemniscate, offset from the next by
# run.spacing_m in y. Every service serves all vehicles in one process (one Bullet world with
# 16 bodies, one controller for 16 vehicles, ...). Bodies have no collision shapes: no contact.
name: swarm/16
object: whitebox
clients: [trajectory]
run:
  vehicles: 16
  spacing_m: 1.0
  start_x: 0
  start_y: 0
  start_z: 2
trajectory:
  shape: lemniscate
  rows: 3001
physics:
  thrust_map: factor
  pwm_factor: 1.03
controller:
  attitude_source: estimator
