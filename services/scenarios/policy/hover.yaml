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
  # a training loop may think between steps: allow it a minute; and a long training run on a
  # busy machine should not end because a process missed one 0.25 s liveliness lease
  stall_timeout_s: 60
  lease_s: 1
controller:
  attitude_source: estimator
