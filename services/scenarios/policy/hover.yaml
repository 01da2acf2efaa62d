# A control policy flies the white-box object (paper-2022 profile): the agnostic participant is
# external, a program using libcfsim-client (clients/client) that resets episodes itself. Each
# episode lasts at most 4 s (run.rows at 240 Hz); the vehicle starts at rest at 0.5 m and the
# example task is to climb to and hold 1 m. --set object=ode flies the ODE object instead.
name: policy/hover
object: whitebox
clients: [policy:external]
run:
  rows: 960
  start_x: 0
  start_y: 0
  start_z: 0.5
  # a training loop may think between steps: allow it a minute
  stall_timeout_s: 60
controller:
  attitude_source: estimator
