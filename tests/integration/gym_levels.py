"""Issue 21: the rates and motors action levels of the cfsim package (run by test_gym_env.sh).

For both profiles and both levels:
- make(backend="fused") and make(backend="lockstep") (the distributed run) fly the same
  episode bit for bit;
- the level does what it says: at motors, four equal high commands climb and zero falls; at
  rates, a positive roll-rate command turns the vehicle to positive roll, a negative one to
  negative roll;
- the spaces are the documented ones, and a level the object cannot take is refused, named."""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.environ["CFSIM_SRC"], "clients", "python"))
import cfsim  # noqa: E402

STEPS = 30
PROFILES = ("paper2022", "cf2firmware")
HOVER_PWM = {"paper2022": 44000.0, "cf2firmware": 42000.0}


def check(cond, what):
    if not cond:
        sys.exit("FAIL: " + what)


def fly(level, profile, backend, actions):
    env = cfsim.make("hover", action_level=level, backend=backend, sets=["profile=" + profile],
                     start_noise_m=0.0)
    obs, _ = env.reset(seed=5)
    rows = [obs.copy()]
    for a in actions:
        obs, reward, terminated, truncated, _ = env.step(a)
        rows.append(obs.copy())
        if terminated or truncated:
            break
    env.close()
    return np.array(rows)


def varied(level, profile):
    rng = np.random.default_rng(7)
    if level == "motors":
        return rng.uniform(38000, 48000, size=(STEPS, 4))
    a = np.zeros((STEPS, 4))
    a[:, 0:3] = rng.uniform(-20, 20, size=(STEPS, 3))
    a[:, 3] = HOVER_PWM[profile] + rng.uniform(-2000, 2000, size=STEPS)
    return a


# spaces
rates = cfsim.tasks.action_space("rates")
check(rates.shape == (4,) and list(rates.low) == [-180, -180, -180, 0] and
      list(rates.high) == [180, 180, 180, 65535], "rates space: %s..%s" % (rates.low, rates.high))
motors = cfsim.tasks.action_space("motors")
check(motors.shape == (4,) and list(motors.low) == [0] * 4 and list(motors.high) == [65535] * 4,
      "motors space: %s..%s" % (motors.low, motors.high))

for profile in PROFILES:
    for level in ("rates", "motors"):
        acts = varied(level, profile)
        fused = fly(level, profile, "fused", acts)
        lockstep = fly(level, profile, "lockstep", acts)
        check(fused.shape == lockstep.shape and np.array_equal(fused, lockstep),
              "%s, %s: fused and lockstep differ" % (profile, level))
        print("%s, %s level: fused == distributed lockstep, %d steps, bit for bit"
              % (profile, level, len(fused) - 1))

    # motors: four equal commands lift or drop the vehicle (z of the observation is relative
    # to the target at 1 m; the start is 0.5 m)
    up = fly("motors", profile, "fused", np.full((STEPS, 4), 60000.0))
    down = fly("motors", profile, "fused", np.zeros((STEPS, 4)))
    check(up[-1, 2] > up[0, 2] + 0.05, "%s motors 60000: z %.3f -> %.3f, no climb"
          % (profile, up[0, 2], up[-1, 2]))
    check(down[-1, 2] < down[0, 2] - 0.05, "%s motors 0: z %.3f -> %.3f, no fall"
          % (profile, down[0, 2], down[-1, 2]))
    check(abs(up[-1, 7]) < 1.0 and abs(up[-1, 8]) < 1.0,
          "%s motors equal: tilted (roll %.3f, pitch %.3f)" % (profile, up[-1, 7], up[-1, 8]))
    # rates: a roll-rate command turns the vehicle that way (20 steps at 100 Hz: 0.2 s; the
    # paper's rate PID gets there slowly, 2 deg, the firmware's at once, 11 deg)
    for sign in (1.0, -1.0):
        a = np.tile([sign * 60.0, 0.0, 0.0, HOVER_PWM[profile]], (20, 1))
        turned = fly("rates", profile, "fused", a)
        check(sign * turned[-1, 7] > 1.0, "%s rates: roll rate %+.0f deg/s gave roll %.3f deg"
              % (profile, sign * 60, turned[-1, 7]))
    print("%s: motors climb and fall, rates roll both ways" % profile)

# refused, named
try:
    cfsim.make("hover", action_level="motors", backend="fused", sets=["object=ode"])
    check(False, "motors on the ODE object were accepted")
except cfsim.CfsimError as e:
    check("run.action = motors needs object: whitebox" in str(e), "unclear: %s" % e)
try:
    cfsim.make("hover", action_level="rates", backend="fused", sets=["run.action=motors"])
    check(False, "action_level rates with run.action=motors was accepted")
except ValueError as e:
    check("run.action=rates" in str(e), "unclear: %s" % e)
print("levels the object cannot take are refused, named")
