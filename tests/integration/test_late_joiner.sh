#!/usr/bin/env bash
# A late joiner: an observer started in the middle of a paced run still gets what the control
# topics keep (transient-local): every registration, the Start (run configuration and the
# config digest) and the current grant, and then live state samples stamped after it joined.
. "$(dirname "$0")/lib.sh"
OBS="$BIN/cfsim-fastdds-observe"
[ -x "$OBS" ] || fail "$OBS not built (Fast DDS missing: install libfastrtps-dev fastddsgen)"

# paper/line paced to wall clock: 1701 rows at 240 Hz, about 7 s
start launch "$BIN/cfsim-launch" paper/line --open --realtime 1 --out "$WORK/run"
wait_lines "$WORK/run/pids" 7 10000 || fail_show "the run did not start"
# well into the run, whatever the load made of its start-up: the time-master's plain progress
# line for 20 % simulated (stderr is a file here), not a guess in seconds
deadline=$(($(now_ms) + 30000))
until grep -qE "cfsim-timemaster: +[2-9]0%" "$WORK/launch.log"; do
  [ "$(now_ms)" -lt "$deadline" ] || fail_show "no 20 % progress line within 30 s"
  sleep 0.05
done
start observe "$OBS" --timeout 60
wait_gone "$PID_launch" 60000 || fail_show "the run did not end"
[ "$(exit_of "$PID_launch")" -eq 0 ] || fail_show "the run failed"
wait_gone "$PID_observe" 20000 || fail_show "the observer did not end at the Stop"
[ "$(exit_of "$PID_observe")" -eq 0 ] || fail_show "the observer failed"
out="$WORK/observe.log"

for who in physics controller sensors estimator trajectory recorder; do
  expect_in "$out" "registration name=$who role=$who"
done
expect_in "$out" "start run_id="
expect_in "$out" "config_digest="
expect_in "$out" "stop tick="
first_state=$(grep -n -m1 '^state ' "$out" | cut -d: -f1)
[ -n "$first_state" ] || fail_show "the late joiner printed no state sample"
# the observer prints the lineup (every writer's registration), Start and grant first
for what in physics controller sensors estimator trajectory; do
  line=$(grep -n -m1 -F "registration name=$what " "$out" | cut -d: -f1)
  [ "$line" -lt "$first_state" ] || fail "the registration of $what came after the first state"
done
for what in "start run_id=" "grant horizon="; do
  line=$(grep -n -m1 -F "$what" "$out" | cut -d: -f1)
  [ "$line" -lt "$first_state" ] || fail "'$what' came after the first state sample"
done
# it joined mid-run: the grant it found, and every state it printed, are past tick 0
horizon=$(sed -n 's/^grant horizon=\([0-9]*\)$/\1/p' "$out" | head -1)
first_tick=$(grep -m1 '^state ' "$out" | sed 's/.* tick=\([0-9]*\) .*/\1/')
window=$(sed -n 's/.*window_ticks=\([0-9]*\) .*/\1/p' "$out" | head -1)
end_tick=$(sed -n 's/^start .* end_tick=\([0-9]*\) .*/\1/p' "$out" | head -1)
[ "$horizon" -ge $((end_tick / 5)) ] ||
  fail "grant horizon $horizon at join, below 20 % of $end_tick ticks: the observer was not late"
# its state reader exists from that grant on: samples older than the window never reach it
[ "$first_tick" -ge $((horizon - 2 * window)) ] \
  || fail "first state tick $first_tick is older than the join (horizon $horizon)"
n=$(grep -c '^state ' "$out")
echo "late joiner: joined at horizon $horizon, registrations and start first," \
  "then $n states from tick $first_tick"
