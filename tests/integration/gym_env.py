"""Issue 21: the cfsim package's environments (run by test_gym_env.sh).

- make_vec of 3 environments (2 threads, autoreset after 20 steps) flies, per environment,
  exactly what a make_vec of 1 with that environment's seed flies, and environment 0 exactly
  what make(backend="lockstep") (the distributed run) flies, through two episodes;
- the Gymnasium API shape: spaces, dtypes, batched returns, NEXT_STEP autoreset, errors named;
- render() gives an RGB array showing the flight; close() leaves nothing in TMPDIR, also when
  the run failed."""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.environ["CFSIM_SRC"], "clients", "python"))
import cfsim  # noqa: E402

STEPS, MAX_STEPS, N, SEED = 45, 20, 3, 11


def actions_for(seed):
    rng = np.random.default_rng(seed)
    a = np.zeros((STEPS, 4))
    a[:, 0:2] = rng.uniform(-3, 3, size=(STEPS, 2))
    a[:, 3] = rng.uniform(38000, 50000, size=STEPS)
    return a


def vec_run(n, seeds, acts, threads=0):
    env = cfsim.make_vec("hover", num_envs=n, threads=threads, max_steps=MAX_STEPS)
    obs, info = env.reset(seed=seeds)
    rows = [obs.copy()]
    flags = []
    for k in range(STEPS):
        obs, rew, term, trunc, _ = env.step(acts[:, k])
        rows.append(obs.copy())
        flags.append((rew.copy(), term.copy(), trunc.copy()))
    env.close()
    return np.array(rows), flags


def check(cond, what):
    if not cond:
        sys.exit("FAIL: " + what)


acts = np.array([actions_for(100 + i) for i in range(N)])  # (N, STEPS, 4)
batch, flags = vec_run(N, SEED, acts, threads=2)
check(batch.shape == (STEPS + 1, N, 16), "batched observations have shape %s" % (batch.shape,))
ended = np.array([f[1] | f[2] for f in flags])
check(ended[:MAX_STEPS].any(axis=0).all(),
      "every environment's first episode ends by step %d (max_steps)" % MAX_STEPS)
check(not np.array_equal(batch[:, 0], batch[:, 1]), "environments 0 and 1 fly the same (seeds ignored?)")
for i in range(N):
    one, _ = vec_run(1, [SEED + i], acts[i:i + 1])
    check(np.array_equal(one[:, 0], batch[:, i]),
          "environment %d of the vector differs from the same episodes run alone" % i)
print("make_vec(3, threads=2) == three make_vec(1) runs, bit for bit, through the autoreset")

# the same episodes in distributed lockstep (the run's processes over DDS)
env = cfsim.make("hover", backend="lockstep", max_steps=MAX_STEPS)
check(isinstance(env.observation_space, cfsim.spaces.Box) and env.observation_space.shape == (16,),
      "observation_space")
check(env.action_space.shape == (4,) and env.action_space.contains(np.array([0, 0, 0, 40000.0])),
      "action_space")
obs, info = env.reset(seed=SEED)
rows = [obs]
episodes, pending = 1, False
for k in range(STEPS):
    if pending:  # NEXT_STEP autoreset of the vector: this step's action is ignored
        obs, info = env.reset()
        rows.append(obs)
        episodes, pending = episodes + 1, False
        continue
    obs, rew, term, tr, info = env.step(acts[0, k])
    pending = term or tr
    check(isinstance(rew, float) and isinstance(term, bool) and isinstance(tr, bool), "step types")
    check(rew == flags[k][0][0] and term == flags[k][1][0] and tr == flags[k][2][0],
          "lockstep reward/termination differ at step %d" % k)
    rows.append(obs)
env.close()
check(np.array_equal(np.array(rows), batch[:, 0]),
      "the distributed lockstep run differs from environment 0 of the vector")
check(episodes >= 2, "only one episode flown")
print("make(backend='lockstep') == environment 0 of make_vec, bit for bit, over %d episodes"
      % episodes)

env = cfsim.make("hover", backend="fused", render_mode="rgb_array")
env.reset(seed=3)
for k in range(40):
    env.step([0, 2, 0, 45000.0])
img = env.render(width=200, height=150)
env.close()
check(img.shape == (150, 200, 3) and img.dtype == np.uint8, "render() shape/dtype")
blue = (img[:, :, 2] > 200) & (img[:, :, 0] < 120)
red = (img[:, :, 0] > 200) & (img[:, :, 1] < 110)
dark = img.sum(axis=2) < 100
check(blue.sum() > 20 and red.sum() > 5 and dark.sum() > 20,
      "render() shows no path (blue), target (red) or vehicle (black)")
print("render(): %dx%d RGB, path and target drawn" % (img.shape[1], img.shape[0]))

# the position action level: the firmware's position PIDs hold a set point, the same in lockstep
pos = cfsim.make_vec("hover", num_envs=2, action_level="position", start_noise_m=0.0)
check(pos.single_action_space.shape == (4,), "position action space")
obs, _ = pos.reset(seed=SEED)
command = np.tile([0.0, 0.0, 1.0, 0.0], (2, 1))
vrows = [obs[0].copy()]
for k in range(300):
    obs, rew, term, trunc, _ = pos.step(command)
    check(not term.any(), "position level: terminated at step %d" % k)
    vrows.append(obs[0].copy())
pos.close()
final = float(np.linalg.norm(vrows[-1][0:3]))
check(final < 0.1, "position level: %.3f m from the set point after 3 s" % final)
env = cfsim.make("hover", backend="lockstep", action_level="position", start_noise_m=0.0)
obs, _ = env.reset(seed=SEED)
lrows = [obs]
for k in range(40):
    obs, *_ = env.step(command[0])
    lrows.append(obs)
env.close()
check(np.array_equal(np.array(lrows), np.array(vrows[:41])),
      "position level: the lockstep run differs from the vector environment")
print("position level: %.3f m from the set point after 3 s; lockstep == vector" % final)

# the tracking task starts on its path; the reference moves
trk = cfsim.make_vec("track", num_envs=1, shape="helix")
obs, _ = trk.reset(seed=2)
check(np.allclose(obs[0, 0:3], 0.0), "track: does not start on the path's first point")
ref0 = trk.task.reference(0)
for k in range(50):
    obs, rew, term, trunc, _ = trk.step(np.array([[0, 0, 0, 40000.0]]))
check(not np.allclose(trk.task.reference(50), ref0), "track: the helix reference does not move")
check(rew.shape == (1,) and np.isfinite(rew).all(), "track: reward")
trk.close()
print("track (helix): starts on the path, reference moves, rewards finite")

# errors, named
env = cfsim.make_vec("hover", num_envs=2)
try:
    env.step(np.zeros((2, 4)))
    sys.exit("FAIL: step before reset accepted")
except cfsim.CfsimError as e:
    check("before reset" in str(e), str(e))
env.reset(seed=1)
try:
    env.step(np.array([[0, 0, 0, 40000], [0, np.nan, 0, 40000.0]]))
    sys.exit("FAIL: NaN action accepted")
except ValueError as e:
    check("environment 1 is not finite" in str(e), str(e))
env.close()
for bad, expect in ((dict(action_level="jets"), "unknown action_level 'jets'"),
                    (dict(shape="spiral"), "unknown shape 'spiral'")):
    try:
        cfsim.make_vec("track" if "shape" in bad else "hover", num_envs=1, **bad)
        sys.exit("FAIL: %s accepted" % bad)
    except (ValueError, cfsim.CfsimError) as e:
        check(expect in str(e), str(e))
print("step before reset, NaN actions, unknown levels and shapes: refused, named")

# nothing left behind, also after a failed start
tmp = os.environ["TMPDIR"]
try:
    cfsim.make("hover", backend="lockstep", sets=["run.nosuch=1"])
    sys.exit("FAIL: an unknown run key was accepted")
except cfsim.CfsimError as e:
    check("nosuch" in str(e), str(e))
check(os.listdir(tmp) == [], "files left in TMPDIR: %s" % os.listdir(tmp))
print("close(): nothing left in TMPDIR, also after a failed start")
