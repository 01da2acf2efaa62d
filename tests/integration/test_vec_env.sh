#!/usr/bin/env bash
# Issue 21: the vector environment (cfsim_vec.h: every service in this process, no DDS) flies
# the same episodes as the distributed lockstep run, bit for bit: cfsim-client-replay flies one
# script of resets (same seed, another seed and a model setting, a new start) and actions both
# ways, for the paper-2022 white-box object at the paper's 48 Hz and at 100 Hz, the cf2firmware
# profile and the ODE object; every observation must be equal. Then bad input is refused, named.
. "$(dirname "$0")/lib.sh"
export CFSIM_CLIENT_LIB="$BIN/../lib/libcfsim-client.so"

actions() { # 25 deterministic, varied actions
  awk 'BEGIN { for (i = 1; i <= 25; i++)
    printf "step %.6f %.6f %.3f %.1f\n", 3 * sin(i / 4), -2 * cos(i / 6), i / 10, 41000 + 4000 * sin(i / 3) }'
}
{ echo reset; actions; echo reset; actions; echo "reset seed=9 physics.mass=0.03 run.start_x=0.2"
  actions; echo "reset seed=4 run.start_z=0.7"; actions; } >"$WORK/script"

n=0
check() { # check LABEL [replay options]...
  local label="$1"
  shift
  n=$((n + 1))
  track_pid_file "$WORK/d$n/pids"
  "$BIN/cfsim-client-replay" --run-dir "$WORK/d$n" --set run.lease_s=1 "$@" <"$WORK/script" \
    >"$WORK/d$n.out" 2>"$WORK/d$n.err" || { cat "$WORK/d$n.err" >&2; fail "$label: distributed run failed"; }
  "$BIN/cfsim-client-replay" --vec "$@" <"$WORK/script" >"$WORK/v$n.out" 2>"$WORK/v$n.err" ||
    { cat "$WORK/v$n.err" >&2; fail "$label: vector environment failed"; }
  [ "$(wc -l <"$WORK/v$n.out")" -eq 104 ] || fail "$label: expected 104 observations"
  cmp "$WORK/d$n.out" "$WORK/v$n.out" || fail "$label: the vector environment differs from the distributed run"
  # the episodes differ from each other (a comparison of constants would pass anyway)
  cmp -s <(awk '$1 == 0' "$WORK/v$n.out" | cut -d' ' -f2-) <(awk '$1 == 2' "$WORK/v$n.out" | cut -d' ' -f2-) &&
    fail "$label: episode 2 (other seed and mass) equals episode 0"
  echo "$label: vector environment == distributed lockstep run (4 episodes, 104 observations)"
}
check "paper-2022 white-box, 48 Hz"
check "paper-2022 white-box, 100 Hz" --rate 100
check "cf2firmware, 100 Hz" --rate 100 --set profile=cf2firmware
check "ode object" --set object=ode

# refused, named, before anything flies
printf 'reset\nstep 0 nan 0 40000\n' | "$BIN/cfsim-client-replay" --vec >"$WORK/nan.out" 2>"$WORK/nan.err" &&
  fail "a NaN action was accepted"
grep -q "action for environment 0: rpy_deg\[1\] = nan is not a finite number (nothing stepped)" \
  "$WORK/nan.err" || fail "unclear NaN error: $(cat "$WORK/nan.err")"
printf 'reset seed=3 physics.nosuch=1\n' | "$BIN/cfsim-client-replay" --vec >/dev/null 2>"$WORK/key.err" &&
  fail "an unknown setting was accepted"
grep -q "physics.nosuch" "$WORK/key.err" || fail "the unknown key is not named: $(cat "$WORK/key.err")"
"$BIN/cfsim-client-replay" --vec --scenario paper/line </dev/null >/dev/null 2>"$WORK/ext.err" &&
  fail "a scenario without the external participant was accepted"
grep -q "has no external participant 'policy'" "$WORK/ext.err" ||
  fail "unclear error for a scenario without the policy: $(cat "$WORK/ext.err")"
echo "bad actions, settings and scenarios refused, named"
