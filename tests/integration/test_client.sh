#!/usr/bin/env bash
# Issue 10: episodes and the policy client API. libcfsim-client (through cfsim-client-replay)
# and its Python binding (replay.py) fly the same scripted actions over three episodes:
#  - a reset returns exactly the initial observation, and an episode with the same seed and
#    settings repeats the first one bit for bit (observations and log samples);
#  - new settings (physics.mass) change the episode; the log marks every episode boundary;
#  - C and Python give byte-identical observations; so do another exec mode and window;
#  - a NaN action is refused with a clear error, nothing is sent, and the run goes on.
. "$(dirname "$0")/lib.sh"
export CFSIM_CLIENT_LIB="$BIN/../lib/libcfsim-client.so"
PY="$SRC/clients/python/examples/replay.py"

actions() { # 30 deterministic, varied actions
  awk 'BEGIN { for (i = 1; i <= 30; i++)
    printf "step %.6f %.6f 0 %.1f\n", 2 * sin(i / 5), -1.5 * cos(i / 7), 42000 + 3000 * sin(i / 3) }'
}
{ echo reset; actions; echo reset; actions; echo "reset seed=9 physics.mass=0.03"; actions; } \
  >"$WORK/script"

run_c() { # run_c DIR [--set K=V]... < script
  local dir="$1"
  shift
  track_pid_file "$dir/pids"
  "$BIN/cfsim-client-replay" --run-dir "$dir" --set run.lease_s=1 "$@"
}
run_c "$WORK/c" <"$WORK/script" >"$WORK/c.out" 2>"$WORK/c.err" || {
  cat "$WORK/c.err" "$WORK/c/launcher.log" >&2
  fail "C client run failed"
}
[ "$(wc -l <"$WORK/c.out")" -eq 93 ] || fail "expected 93 observations, got $(wc -l <"$WORK/c.out")"
episode() { awk -v e="$1" '$1 == e { $1 = ""; print }' "$WORK/c.out"; }
[ "$(episode 0 | head -1)" = "$(episode 1 | head -1)" ] ||
  fail "the reset's observation differs from the initial one"
[ "$(episode 0 | head -1 | cut -d' ' -f4-6)" = "0 0 0.5" ] ||
  fail "initial observation is not the scenario's start (0, 0, 0.5): $(episode 0 | head -1)"
cmp <(episode 0) <(episode 1) || fail "episode 1 (same seed, no settings) differs from episode 0"
cmp -s <(episode 0) <(episode 2) && fail "episode 2 (physics.mass=0.03) equals episode 0"
echo "episodes: reset observation = initial observation; episode 1 == episode 0; episode 2 differs"

"$BIN/cfsim-logdump" "$WORK/c/run.cbor" >"$WORK/c.dump" 2>"$WORK/c.dump.err" ||
  fail "log unreadable: $(cat "$WORK/c.dump.err")"
grep -q "exit: completed" "$WORK/c.dump.err" || fail "log not closed as completed"
[ "$(grep -c '^# episode' "$WORK/c.dump")" -eq 2 ] || fail "the log does not mark two episode starts"
grep -q '^# episode 2 seed 9 after tick .* physics.mass=0.03$' "$WORK/c.dump" ||
  fail "episode 2's marker lacks its seed and setting: $(grep '^# episode 2' "$WORK/c.dump")"
awk '/^# episode/ { n++; next } { print > ("'"$WORK"'/log-ep" n+0) }' "$WORK/c.dump"
cmp "$WORK/log-ep0" "$WORK/log-ep1" || fail "log samples of episode 1 differ from episode 0's"
[ -s "$WORK/log-ep0" ] || fail "no samples logged for episode 0"
echo "log: $(wc -l <"$WORK/log-ep0") samples per episode, episodes 0 and 1 identical"

# the same episodes stepped another way (blocking waitset loop, strict window 1): same bytes
run_c "$WORK/w" --set run.exec=waitset --set run.window=1 <"$WORK/script" >"$WORK/w.out" \
  2>"$WORK/w.err" || { cat "$WORK/w.err" >&2; fail "waitset/window 1 run failed"; }
cmp "$WORK/c.out" "$WORK/w.out" || fail "observations depend on the exec mode or window"
cmp "$WORK/c/run.cbor" "$WORK/w/run.cbor" || fail "the episode log depends on the exec mode or window"
echo "episodes: identical with run.exec=waitset and run.window=1"

track_pid_file "$WORK/py/pids"
python3 "$PY" --run-dir "$WORK/py" --set run.lease_s=1 <"$WORK/script" >"$WORK/py.out" \
  2>"$WORK/py.err" || { cat "$WORK/py.err" >&2; fail "Python client run failed"; }
cmp "$WORK/c.out" "$WORK/py.out" || fail "Python and C clients flew different trajectories"
echo "C and Python clients: identical observations"

printf 'reset\nstep 0 0 0 40000\nstep nan 0 0 40000\nstep 0 0 0 40000\n' >"$WORK/nan"
if run_c "$WORK/n" <"$WORK/nan" >"$WORK/n.out" 2>"$WORK/n.err"; then fail "a NaN action was accepted"; fi
grep -q "line 3: action for vehicle 0: rpy_deg\[0\] = nan is not a finite number (nothing sent)" \
  "$WORK/n.err" || fail "unclear NaN error: $(cat "$WORK/n.err")"
[ "$(wc -l <"$WORK/n.out")" -eq 2 ] || fail "expected 2 observations before the NaN"
grep -q '"exit": "completed"' "$WORK/n/summary.json" ||
  fail "the run did not end cleanly after the refused action"
python3 - "$WORK/pn" <<'PY' || fail "Python NaN check failed"
import math, sys
sys.path.insert(0, sys.argv[0] and __import__("os").environ["CFSIM_SRC"] + "/clients/python")
from cfsim.client import CfsimError, Env
with Env(run_dir=sys.argv[1], sets=["run.lease_s=1"]) as env:
    obs, info = env.reset()
    try:
        env.step([0, 0, 0, math.nan])
        sys.exit("NaN thrust accepted")
    except CfsimError as e:
        assert "thrust_pwm[0] = nan is not a finite number" in str(e), str(e)
    obs2, done, info = env.step([0, 0, 0, 40000])  # the run goes on
    assert info["time"] > 0 and not done
print("Python: NaN refused, the next step flies")
PY
echo "NaN actions refused with a clear error; the run goes on"
