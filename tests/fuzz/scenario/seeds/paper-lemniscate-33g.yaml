# Paper Table VII: the lemniscate with the white-box object at the ODE model's mass (33.03 g; the
# simulated inertia scales with the mass) and an increased PWM factor, attitude fed back from
# the simulator's ground truth (the seed repo's 921895f wiring). The trajectory PID still feeds
# forward 27 g. Compare it with `paper/lemniscate --set object=ode`.
#
# The paper does not publish the factor. 1.22077 is the centre of the range of factors,
# [1.220727, 1.220809], for which all nine Table VII figures (x, z, pitch: max / mean / std)
# come out to the paper's printed digits; it was found by a scan of the single-process paper
# loop against the ODE lemniscate run. The range is bounded below by the z std (0.0195) and
# above by the pitch std (1.82). The Mahony-fed wiring matches no factor.
name: paper/lemniscate-33g
object: whitebox
clients: [trajectory]
run:
  start_x: 0
  start_y: 0
  start_z: 2
trajectory:
  shape: lemniscate
  rows: 3001
physics:
  mass: 0.03303
  thrust_map: factor
  pwm_factor: 1.22077
controller:
  attitude_source: truth
