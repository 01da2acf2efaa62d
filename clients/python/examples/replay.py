#!/usr/bin/env python3
"""replay.py: the Python twin of cfsim-client-replay (clients/client/examples/replay.c): same
script on stdin, same output, through the ctypes binding; a test compares the two."""
import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))  # clients/python
from cfsim.client import CfsimError, Env  # noqa: E402


def line(episode, step, t, obs):
    return " ".join(["%u" % episode, "%d" % step] + ["%.17g" % x for x in [t] + obs[:16]])


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--scenario", default=None)
    ap.add_argument("--set", action="append", default=[], dest="sets")
    ap.add_argument("--run-dir", default=None)
    args = ap.parse_args()
    try:
        env = Env(args.scenario or "policy/hover", sets=args.sets, run_dir=args.run_dir)
    except CfsimError as e:
        print("replay.py: %s" % e, file=sys.stderr)
        return 1
    rc, step = 0, 0
    for lineno, text in enumerate(sys.stdin, 1):
        words = text.split("#")[0].split()
        if not words:
            continue
        try:
            if words[0] == "reset":
                seed = None
                settings = []
                for w in words[1:]:
                    if w.startswith("seed="):
                        seed = int(w[5:])
                    else:
                        settings.append(w)
                if words[1:] and seed is None:
                    seed = 0
                obs, info = env.reset(seed=seed, settings=settings)
                step = 0
            elif words[0] == "step":
                vals = [float(w) for w in words[1:5]] + [0.0] * (4 - len(words[1:5]))
                obs, done, info = env.step(vals)
                step += 1
            else:
                print("replay.py: line %d: unknown command '%s'" % (lineno, words[0]),
                      file=sys.stderr)
                env.close()
                return 2
        except CfsimError as e:
            print("replay.py: line %d: %s" % (lineno, e), file=sys.stderr)
            rc = 1
            break
        print(line(info["episode"], step, info["time"], obs))
    sys.stdout.flush()
    try:
        env.close()
    except CfsimError as e:
        print("replay.py: close: %s" % e, file=sys.stderr)
        rc = 1
    return rc


if __name__ == "__main__":
    sys.exit(main())
