#!/usr/bin/env bash
# Issue 21: the vector environment (cfsim_vec.h: every service in this process, no DDS) flies
# the same episodes as the distributed lockstep run, bit for bit: cfsim-client-replay flies one
# script of resets (same seed, another seed and a model setting, a new start) and actions both
# ways, for the paper-2022 white-box object at the paper's 48 Hz and at 100 Hz, the cf2firmware
# profile and the ODE object; every observation must be equal. The rates and motors action
# levels (run.action) too, for both profiles: body rates + thrust, and the four motor commands.
# Then bad input is refused, named.
. "$(dirname "$0")/lib.sh"
export CFSIM_CLIENT_LIB="$BIN/../lib/libcfsim-client.so"

actions() { # 25 deterministic, varied actions
  awk 'BEGIN { for (i = 1; i <= 25; i++)
    printf "step %.6f %.6f %.3f %.1f\n", 3 * sin(i / 4), -2 * cos(i / 6), i / 10, 41000 + 4000 * sin(i / 3) }'
}
rate_actions() { # roll, pitch, yaw rates (deg/s) and thrust
  awk 'BEGIN { for (i = 1; i <= 25; i++)
    printf "step %.6f %.6f %.3f %.1f\n", 40 * sin(i / 4), -30 * cos(i / 6), 5 * sin(i / 5), 41000 + 4000 * sin(i / 3) }'
}
motor_actions() { # M1..M4 (PWM counts)
  awk 'BEGIN { for (i = 1; i <= 25; i++)
    printf "step %.3f %.3f %.3f %.3f\n", 42000 + 3000 * sin(i / 3), 42000 + 3000 * sin(i / 3 + 1),
      42000 + 3000 * sin(i / 3 + 2), 42000 + 3000 * sin(i / 3 + 3) }'
}
script() { # script ACTIONS FILE: four episodes (same seed, another seed and mass, a new start)
  { echo reset; $1; echo reset; $1; echo "reset seed=9 physics.mass=0.03 run.start_x=0.2"
    $1; echo "reset seed=4 run.start_z=0.7"; $1; } >"$2"
}
script actions "$WORK/script"
script rate_actions "$WORK/rates"
script motor_actions "$WORK/motors"

n=0
check() { # check LABEL [replay options]... (SCRIPT=file: another script)
  local label="$1" script="${SCRIPT:-$WORK/script}"
  shift
  n=$((n + 1))
  track_pid_file "$WORK/d$n/pids"
  "$BIN/cfsim-client-replay" --run-dir "$WORK/d$n" --set run.lease_s=1 "$@" <"$script" \
    >"$WORK/d$n.out" 2>"$WORK/d$n.err" || { cat "$WORK/d$n.err" >&2; fail "$label: distributed run failed"; }
  "$BIN/cfsim-client-replay" --vec "$@" <"$script" >"$WORK/v$n.out" 2>"$WORK/v$n.err" ||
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
SCRIPT="$WORK/rates" check "rates level, paper-2022, 100 Hz" --rate 100 --set run.action=rates
SCRIPT="$WORK/rates" check "rates level, cf2firmware, 100 Hz" --rate 100 --set run.action=rates \
  --set profile=cf2firmware
SCRIPT="$WORK/motors" check "motors level, paper-2022, 100 Hz" --rate 100 --set run.action=motors
SCRIPT="$WORK/motors" check "motors level, cf2firmware, 100 Hz" --rate 100 --set run.action=motors \
  --set profile=cf2firmware
# the level reaches the controller: the attitude script's numbers fly differently as rates
"$BIN/cfsim-client-replay" --vec --rate 100 --set profile=cf2firmware --set run.action=rates \
  <"$WORK/script" >"$WORK/level.out" 2>"$WORK/level.err" || fail "attitude script as rates failed"
cmp -s "$WORK/v3.out" "$WORK/level.out" &&
  fail "cf2firmware: the rates level flies the attitude script as the attitude level does"
for log in d5 d7; do # the distributed runs logged the client's topic of the level
  "$BIN/cfsim-logdump" "$WORK/$log/run.cbor" >"$WORK/$log.dump" 2>&1 || fail "$log: logdump failed"
done
grep -q "motor_command" "$WORK/d7.dump" || fail "the motors run's log has no motor_command samples"
grep -q "motor_command" "$WORK/d5.dump" && fail "the rates run's log has motor_command samples"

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
printf 'reset\nstep 0 500 0 40000\n' | "$BIN/cfsim-client-replay" --vec --set run.action=rates \
  >/dev/null 2>"$WORK/rate.err" && fail "a 500 deg/s rate was accepted"
grep -q "action for environment 0: rate_dps\[1\] = 500 outside \[-180, 180\] (nothing stepped)" \
  "$WORK/rate.err" || fail "unclear rate error: $(cat "$WORK/rate.err")"
printf 'reset\nstep 0 -5 0 40000\n' | "$BIN/cfsim-client-replay" --vec --set run.action=motors \
  >/dev/null 2>"$WORK/motor.err" && fail "a negative motor command was accepted"
grep -q "action for environment 0: motor_pwm\[1\] = -5 outside \[0, 65535\] (nothing stepped)" \
  "$WORK/motor.err" || fail "unclear motor error: $(cat "$WORK/motor.err")"
"$BIN/cfsim-client-replay" --vec --set run.action=motors --set object=ode </dev/null \
  >/dev/null 2>"$WORK/ode.err" && fail "motors on the ODE object were accepted"
grep -q "run.action = motors needs object: whitebox" "$WORK/ode.err" ||
  fail "unclear error for motors on the ODE object: $(cat "$WORK/ode.err")"
"$BIN/cfsim-client-replay" --vec --scenario paper/line --set run.action=rates </dev/null \
  >/dev/null 2>"$WORK/traj.err" && fail "rates with the trajectory client were accepted"
grep -q "run.action = rates: the trajectory client writes attitude set points" "$WORK/traj.err" ||
  fail "unclear error for rates with the trajectory client: $(cat "$WORK/traj.err")"
"$BIN/cfsim-fakecf" --listen udp://127.0.0.1:9 --set run.action=motors </dev/null >/dev/null \
  2>"$WORK/fake.err" && fail "cfsim-fakecf accepted run.action=motors"
grep -q "run.action = motors: cfsim-fakecf flies the set points it gets over CRTP" "$WORK/fake.err" ||
  fail "unclear error from cfsim-fakecf for motors: $(cat "$WORK/fake.err")"
printf 'reset run.action=motors\n' | "$BIN/cfsim-client-replay" --vec >/dev/null 2>"$WORK/ep.err" &&
  fail "an episode changed run.action"
grep -q "run.action" "$WORK/ep.err" || fail "the episode's run.action is not named: $(cat "$WORK/ep.err")"
echo "bad actions, settings and scenarios refused, named"
