#!/usr/bin/env python3
"""hover_search.py: learn a hover controller in simulation, then fly it unchanged elsewhere.

The policy is a small linear state feedback (six numbers):
    thrust = base + kz * ez - kvz * vz + kiz * integral(ez)  PWM counts, ez = z_target - z
    pitch  = kx * (x_target - x) - kvx * vx                   deg (sign learnt)
It is found by the cross-entropy method: sample policies around a mean, fly each from the same
two start positions (episodes of one run: the processes stay, each reset sets run.start_x, so
every candidate is judged on the same flights), keep the best, refit, repeat. Everything is
seeded, so the search is reproducible bit for bit. Then the learnt policy flies, unchanged:
  1. the white-box object (where it was learnt),
  2. the ODE object (object=ode),
  3. a Crazyflie over CRTP (object=crazyflie), here cfsim-fakecf, in real time.

    python3 hover_search.py [--iterations 8] [--population 12] [--skip-crazyflie]
Needs only Debian's python3 and a built cfsim (./cfsim test or ./cfsim validate builds it).
"""
import argparse
import math
import os
import random
import sys
import tempfile
import time

# the cfsim package of the source tree (clients/python)
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
from cfsim.client import CfsimError, Env  # noqa: E402
from cfsim.fakecf import FakeCrazyflie  # noqa: E402

TARGET = (0.0, 0.0, 1.0)  # m
EPISODE_S = 3.5           # seconds flown per episode
NAMES = ("base", "kz", "kvz", "kiz", "kx", "kvx")
MEAN0 = [38000.0, 6000.0, 3000.0, 0.0, 0.0, 0.0]
STD0 = [5000.0, 6000.0, 3000.0, 3000.0, 15.0, 8.0]


def act(theta, obs, integral):
    x, z, vx, vz = obs[0], obs[2], obs[10], obs[12]
    base, kz, kvz, kiz, kx, kvx = theta
    thrust = min(max(base + kz * (TARGET[2] - z) - kvz * vz + kiz * integral, 0.0), 65535.0)
    pitch = min(max(kx * (TARGET[0] - x) - kvx * vx, -30.0), 30.0)
    return [0.0, pitch, 0.0, thrust]


def fly(env, theta, seed=None, settings=(), record=None):
    """One episode; returns its cost (mean squared distance to the target, plus a crash
    penalty). record: a list the observations are appended to."""
    obs, info = env.reset(seed=seed, settings=settings)
    steps = int(round(EPISODE_S / env.dt))
    cost = integral = 0.0
    for k in range(steps):
        integral += (TARGET[2] - obs[2]) * env.dt
        obs, done, info = env.step(act(theta, obs, integral))
        if record is not None:
            record.append((info["time"], obs[0], obs[2], obs[8]))
        cost += (obs[0] - TARGET[0]) ** 2 + (obs[2] - TARGET[2]) ** 2
        if obs[2] < 0.05 or abs(obs[8]) > 60 or done:  # crashed, flipped or out of time
            cost += 10.0 * (steps - k - 1)
            break
    return cost / steps


START_X = (-0.3, 0.3)  # m: every candidate flies from both


def judge(env, theta):
    return sum(fly(env, theta, settings=["run.start_x=%.4f" % x]) for x in START_X) / len(START_X)


def search(env, iterations, population, elites, rng):
    mean, std = list(MEAN0), list(STD0)
    best = (float("inf"), mean)
    for it in range(iterations):
        scored = []
        for _ in range(population):
            theta = [rng.gauss(m, s) for m, s in zip(mean, std)]
            scored.append((judge(env, theta), theta))
        scored.sort(key=lambda c: c[0])
        top = [t for _, t in scored[:elites]]
        mean = [sum(t[i] for t in top) / elites for i in range(len(mean))]
        std = [max(math.sqrt(sum((t[i] - mean[i]) ** 2 for t in top) / elites), 0.02 * s0)
               for i, s0 in enumerate(STD0)]
        if scored[0][0] < best[0]:
            best = scored[0]
        print("iteration %d: best cost %.4f, mean policy %s" % (
            it + 1, scored[0][0], " ".join("%s=%.1f" % nt for nt in zip(NAMES, mean))),
            flush=True)
    return best[1]


def report(label, rec):
    t, x, z, pitch = rec[-1]
    tail = [r for r in rec if r[0] >= rec[-1][0] - 1.0]
    err = max(math.hypot(r[1] - TARGET[0], r[2] - TARGET[2]) for r in tail)
    print("%-26s after %.2f s: x = %+.3f m, z = %.3f m; worst distance to the target over the "
          "last second %.3f m" % (label, t, x, z, err), flush=True)
    return err


def fly_crazyflie(theta, work, bin_dir):
    """The policy against cfsim-fakecf over CRTP, paced to the wall clock."""
    with FakeCrazyflie(["--scenario", "policy/hover", "--max-seconds", "60"],
                       program=os.path.join(bin_dir, "cfsim-fakecf"),
                       output=os.path.join(work, "fakecf.log")) as fake:
        with Env("policy/hover", run_dir=os.path.join(work, "crazyflie"),
                 sets=["object=crazyflie", "run.realtime=1", "run.lease_s=1",
                       "run.crazyflie_uri=" + fake.uri]) as env:
            rec = []
            fly(env, theta, record=rec)  # episode 0 as started: a real Crazyflie flies once
        return report("crazyflie (cfsim-fakecf)", rec)


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--iterations", type=int, default=10)
    ap.add_argument("--population", type=int, default=10)
    ap.add_argument("--elites", type=int, default=3)
    ap.add_argument("--seed", type=int, default=7, help="seed of the search")
    ap.add_argument("--work", default=None, help="directory for the runs (default: temporary)")
    ap.add_argument("--skip-crazyflie", action="store_true")
    ap.add_argument("--max-error", type=float, default=0.25,
                    help="exit 1 if the learnt policy ends farther than this from the target (m)")
    args = ap.parse_args()
    work = args.work or tempfile.mkdtemp(prefix="cfsim-hover-")
    os.makedirs(work, exist_ok=True)
    bin_dir = os.environ.get("CFSIM_BIN") or os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "build", "bin")
    rng = random.Random(args.seed)
    t0 = time.time()
    try:
        with Env("policy/hover", run_dir=os.path.join(work, "search"),
                 sets=["run.record=0"]) as env:
            theta = search(env, args.iterations, args.population, args.elites, rng)
        print("learnt in %.1f s: %s" % (time.time() - t0,
                                        " ".join("%s=%.2f" % nt for nt in zip(NAMES, theta))))
        errors = []
        for label, sets in (("white-box (learnt here)", []), ("ode (object=ode)", ["object=ode"])):
            with Env("policy/hover", run_dir=os.path.join(work, label.split()[0]),
                     sets=sets) as env:
                rec = []
                fly(env, theta, record=rec)
                errors.append(report(label, rec))
        if not args.skip_crazyflie:
            errors.append(fly_crazyflie(theta, work, bin_dir))
    except CfsimError as e:
        print("hover_search: %s" % e, file=sys.stderr)
        return 1
    print("runs and logs in %s" % work)
    return 0 if max(errors) <= args.max_error else 1


if __name__ == "__main__":
    sys.exit(main())
