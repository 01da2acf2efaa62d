#!/usr/bin/env bash
# A Fast DDS program watches an all-Cyclone run: cfsim-fastdds-observe prints every
# participant's registration, the Start, and the state poses, decoded exactly (each printed
# pose equals the one in the run's log, digit for digit), then the run's Stop.
. "$(dirname "$0")/lib.sh"
OBS="$BIN/cfsim-fastdds-observe"
[ -x "$OBS" ] || fail "$OBS not built (Fast DDS missing: install libfastrtps-dev fastddsgen)"

start observe "$OBS" --timeout 90
sleep 0.5 # its readers exist before the run's writers: it must still see everything
# paced (7 s), so that on a loaded machine the run does not end before the observer's state
# reader, created once the run is granted, has matched
"$BIN/cfsim-launch" paper/line --open --realtime 1 --out "$WORK/run" >"$WORK/launch.log" 2>&1 \
  || fail_show "the run failed"
wait_gone "$PID_observe" 30000 || fail_show "the observer did not end at the run's Stop"
[ "$(exit_of "$PID_observe")" -eq 0 ] || fail_show "the observer failed"
out="$WORK/observe.log"

for who in physics controller sensors estimator trajectory recorder; do
  expect_in "$out" "registration name=$who role=$who"
done
end_tick=$(sed -n 's/.*"end_tick": \([0-9]*\).*/\1/p' "$WORK/run/summary.json")
expect_in "$out" "start run_id=$(sed -n 's/.*"run_id": "\(.*\)".*/\1/p' "$WORK/run/summary.json")"
expect_in "$out" "end_tick=$end_tick base_rate_hz=1200"
expect_in "$out" "stop tick="

# every printed pose is the logged one, exactly
"$BIN/cfsim-logdump" "$WORK/run/run.cbor" >"$WORK/dump.txt"
awk '$1 == "state" { print "vehicle=" $2, "tick=" $3, $5, $7 }' \
  "$WORK/dump.txt" >"$WORK/logged.txt"
# the log ends at the end tick; physics' last output is stamped one period later
{ grep '^state ' "$out" || true; } | cut -d' ' -f2- | awk -v end="$end_tick" '{ t = $2; sub("tick=", "", t) }
  t + 0 <= end + 0' >"$WORK/seen.txt"
seen=$(wc -l <"$WORK/seen.txt")
[ "$seen" -ge 100 ] || fail_show "only $seen state samples printed"
missing=$(grep -vxF -f "$WORK/logged.txt" "$WORK/seen.txt" | head -3 || true)
[ -z "$missing" ] || fail "poses printed that the log does not hold: $missing"
echo "fastdds observer: $seen poses, all equal to the log's; registrations, start and stop seen"
