#!/usr/bin/env python3
"""hover_policy.py: train a hover policy on the vector environment, then fly the same policy
file distributed in lockstep, on the ODE object and on a Crazyflie (cfsim-fakecf over CRTP).

The policy is linear state feedback (six numbers) on the hover task's observation (position
relative to the target, velocity):
    thrust = base - kz * ez - kvz * vz + kiz * integral(-ez)  PWM counts (ez = z - target_z)
    pitch  = -kx * ex - kvx * vx                              deg (ex = x - target_x)
Training is the cross-entropy method with numpy only: each iteration samples `population`
policies around a mean, flies each from the same `starts` start positions -- all
population x starts episodes at once, one cfsim.make_vec environment each, stepped together in
C -- keeps the best `elites`, refits the mean and spread, and repeats. The policy is written to
a JSON file; then the file alone is flown, unchanged:
  0. fused, as trained (cfsim.make("hover", backend="fused")),
  1. distributed lockstep, white-box object (cfsim.make("hover", backend="lockstep")): the
     same flight as 0, bit for bit,
  2. distributed lockstep, ODE object (--set object=ode),
  3. object: crazyflie against cfsim-fakecf (paper-2022 profile, stated explicitly) over CRTP,
     on the wall clock,
and the hover error of each (distance to the target over the last second: RMS and worst) is
printed side by side. Everything before the Crazyflie flight is seeded and bit-reproducible.

    python3 hover_policy.py [--iterations 12] [--population 32] [--starts 4] [--out policy.json]
Needs Debian's python3 with python3-numpy and a built (or installed) cfsim.
"""
import argparse
import json
import os
import re
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))  # the source tree's clients/python
import cfsim  # noqa: E402
from cfsim import client  # noqa: E402
from cfsim.fakecf import FakeCrazyflie  # noqa: E402

NAMES = ("base", "kz", "kvz", "kiz", "kx", "kvx")
MEAN0 = np.array([38000.0, 6000.0, 3000.0, 0.0, 0.0, 0.0])
STD0 = np.array([5000.0, 6000.0, 3000.0, 3000.0, 15.0, 8.0])
TARGET = (0.0, 0.0, 1.0)
EPISODE_S = 3.5
RATE_HZ = 100


class LinearPolicy:
    """theta: (k, 6) for k policies at once; act on observations (k, 16)."""

    def __init__(self, theta, dt):
        self.theta = np.atleast_2d(np.asarray(theta, dtype=np.float64))
        self.dt = dt
        self.integral = np.zeros(len(self.theta))

    def act(self, obs):
        base, kz, kvz, kiz, kx, kvx = self.theta.T
        ex, ez, vx, vz = obs[:, 0], obs[:, 2], obs[:, 10], obs[:, 12]
        self.integral += -ez * self.dt
        a = np.zeros((len(obs), 4))
        a[:, 1] = np.clip(-kx * ex - kvx * vx, -30.0, 30.0)
        a[:, 3] = np.clip(base - kz * ez - kvz * vz + kiz * self.integral, 0.0, 65535.0)
        return a


def evaluate(envs, thetas, starts, seed):
    """Mean return of each policy over the same `starts` episodes (a terminated episode keeps
    no reward after its end)."""
    k = len(thetas)
    steps = int(round(EPISODE_S * RATE_HZ))
    obs, _ = envs.reset(seed=[seed + s for _ in range(k) for s in range(starts)])
    policy = LinearPolicy(np.repeat(thetas, starts, axis=0), envs.dt)
    ret = np.zeros(k * starts)
    alive = np.ones(k * starts, dtype=bool)
    for _ in range(steps):
        obs, reward, term, trunc, _ = envs.step(policy.act(obs))
        ret += np.where(alive, reward, 0.0)
        alive &= ~(term | trunc)
        if not alive.any():
            break
    return ret.reshape(k, starts).mean(axis=1)


def train(iterations, population, starts, elites, seed, threads):
    rng = np.random.default_rng(seed)
    envs = cfsim.make_vec("hover", num_envs=population * starts, threads=threads,
                          rate_hz=RATE_HZ, target=TARGET, max_steps=int(EPISODE_S * RATE_HZ))
    mean, std = MEAN0.copy(), STD0.copy()
    best = (-np.inf, mean)
    try:
        for it in range(iterations):
            thetas = rng.normal(mean, std, size=(population, len(mean)))
            scores = evaluate(envs, thetas, starts, seed=1000 + it)
            order = np.argsort(-scores)
            top = thetas[order[:elites]]
            mean = top.mean(axis=0)
            std = np.maximum(top.std(axis=0), 0.02 * STD0)
            if scores[order[0]] > best[0]:
                best = (scores[order[0]], thetas[order[0]])
            print("iteration %2d: best return %7.2f, mean policy %s" % (
                it + 1, scores[order[0]], " ".join("%s=%.1f" % nt for nt in zip(NAMES, mean))),
                flush=True)
    finally:
        envs.close()
    return best[1]


def hover_error(path):
    """RMS and worst distance to the target over the last second of a flight."""
    t = np.array([p[0] for p in path])
    d = np.array([np.linalg.norm(np.array(p[1:4]) - TARGET) for p in path])
    tail = d[t >= t[-1] - 1.0]
    return float(np.sqrt((tail ** 2).mean())), float(tail.max()), float(t[-1])


def fly_env(theta, sets, backend="lockstep"):
    """The policy through the Gymnasium env, in distributed lockstep or fused (same start and
    seed every time)."""
    env = cfsim.make("hover", backend=backend, sets=sets, rate_hz=RATE_HZ, target=TARGET,
                     start_noise_m=0.0, max_steps=int(EPISODE_S * RATE_HZ))
    try:
        obs, info = env.reset(seed=5)
        policy = LinearPolicy(theta, env.dt)
        path = [(0.0,) + tuple(obs[0:3] + TARGET)]
        done = False
        while not done:
            obs, reward, term, trunc, info = env.step(policy.act(obs[None, :])[0])
            path.append((info["time"],) + tuple(obs[0:3] + TARGET))
            done = term or trunc
        return path
    finally:
        env.close()


def fly_crazyflie(theta, work):
    """The policy against cfsim-fakecf over CRTP, paced to the wall clock: episode 0 of the run
    as started (a real Crazyflie flies once), through the low-level client. Prints how far the
    run fell behind the wall clock (cfsim-crtp's figure): the Crazyflie flies on meanwhile, so a
    stalled machine shows in the flight's error."""
    run_dir = os.path.join(work, "crazyflie-run")
    with FakeCrazyflie(["--scenario", "policy/hover", "--set", "profile=paper2022",
                        "--max-seconds", "60"], output=os.path.join(work, "fakecf.log")) as fake:
        with client.Env("policy/hover", rate_hz=RATE_HZ, run_dir=run_dir,
                        sets=["object=crazyflie", "run.realtime=1", "run.lease_s=1",
                              "run.crazyflie_uri=" + fake.uri]) as env:
            raw, info = env.reset()
            policy = LinearPolicy(theta, env.dt)
            path = [(0.0,) + tuple(raw[0:3])]
            for _ in range(int(EPISODE_S * RATE_HZ)):
                obs = np.array(raw)
                obs[0:3] -= TARGET
                raw, done, info = env.step(list(policy.act(obs[None, :])[0]))
                path.append((info["time"],) + tuple(raw[0:3]))
                if done:
                    break
    behind = re.findall(r"behind the wall clock at most ([0-9.]+) ms",
                        open(os.path.join(run_dir, "launcher.log")).read())
    print("crazyflie flight: behind the wall clock at most %s ms" % (
        behind[-1] if behind else "? (cfsim-crtp printed no figure)"))
    return path


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--iterations", type=int, default=12)
    ap.add_argument("--population", type=int, default=32)
    ap.add_argument("--starts", type=int, default=4, help="start positions per candidate")
    ap.add_argument("--elites", type=int, default=6)
    ap.add_argument("--seed", type=int, default=7, help="seed of the training")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default=None, help="the policy file (default: WORK/policy.json)")
    ap.add_argument("--policy", default=None, help="skip training: fly this policy file")
    ap.add_argument("--work", default=None, help="directory for outputs (default: temporary)")
    ap.add_argument("--skip-crazyflie", action="store_true")
    ap.add_argument("--max-error", type=float, default=0.25,
                    help="exit 1 if a flight's worst distance over its last second exceeds this (m)")
    args = ap.parse_args()
    work = args.work or tempfile.mkdtemp(prefix="cfsim-policy-")
    os.makedirs(work, exist_ok=True)
    out = args.out or os.path.join(work, "policy.json")
    try:
        if args.policy:
            out = args.policy
        else:
            t0 = time.time()
            theta = train(args.iterations, args.population, args.starts, args.elites, args.seed,
                          args.threads)
            wall = time.time() - t0
            episodes = args.iterations * args.population * args.starts
            with open(out, "w") as f:
                json.dump({"kind": "linear-hover", "names": NAMES, "theta": list(theta),
                           "target_m": TARGET, "rate_hz": RATE_HZ, "trained_s": wall,
                           "episodes": episodes}, f, indent=1)
            print("trained in %.1f s (%d episodes of %.1f s on the vector environment): %s" % (
                wall, episodes, EPISODE_S, out))
        with open(out) as f:
            theta = np.array(json.load(f)["theta"])
        flights = [("fused (training env)", fly_env(theta, [], "fused")),
                   ("lockstep, white-box", fly_env(theta, [])),
                   ("lockstep, ODE object", fly_env(theta, ["object=ode"]))]
        if not args.skip_crazyflie:
            flights.append(("crazyflie (cfsim-fakecf)", fly_crazyflie(theta, work)))
    except cfsim.CfsimError as e:
        print("hover_policy: %s" % e, file=sys.stderr)
        return 1
    print("%-28s %10s %12s %12s" % ("flight of " + os.path.basename(out), "flown s",
                                    "RMS err m", "worst err m"))
    worst = 0.0
    for label, path in flights:
        rms, peak, t = hover_error(path)
        worst = max(worst, peak)
        print("%-28s %10.2f %12.3f %12.3f" % (label, t, rms, peak))
    if flights[0][1] != flights[1][1]:
        print("hover_policy: the fused and the lockstep flights differ", file=sys.stderr)
        return 1
    print("(distance to the target (%g, %g, %g) m over each flight's last second)" % TARGET)
    return 0 if worst <= args.max_error else 1


if __name__ == "__main__":
    sys.exit(main())
