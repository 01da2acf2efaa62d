#!/usr/bin/env bash
# Contention soak (README "Reliability"): busy loops on every core beside a set of distributed
# runs, which must all complete (zero false aborts: no participant declared gone, frozen or
# stalled because the machine is busy) with byte-identical logs. The busy loops are this
# test's processes, killed by PID by its cleanup (also on failure). CFSIM_SOAK_RUNS and
# CFSIM_SOAK_LOOPS change how many runs and busy loops (default 10 and 4).
. "$(dirname "$0")/lib.sh"

RUNS="${CFSIM_SOAK_RUNS:-10}"
LOOPS="${CFSIM_SOAK_LOOPS:-4}"
for ((i = 1; i <= LOOPS; i++)); do
  start "busy$i" bash -c 'while :; do :; done'
done
echo "contention soak: $LOOPS busy loops on $(nproc) cores, $RUNS runs of paper/line"
aborts=0 ref=""
t0=$(now_ms)
for ((k = 1; k <= RUNS; k++)); do
  run="$WORK/r$k"
  track_pid_file "$run/pids"
  rc=0
  "$BIN/cfsim-launch" paper/line --out "$run" >"$WORK/r$k.log" 2>&1 || rc=$?
  echo "run $k: exit $rc, $(python3 -c "import json; s = json.load(open('$run/summary.json')); print('%.2f s simulated in %.2f s, %s' % (s['sim_time_s'], s['wall_time_s'], s['reason']))" 2>/dev/null || echo "no summary")"
  if [ "$rc" -ne 0 ]; then
    aborts=$((aborts + 1))
    tail -n 3 "$WORK/r$k.log"
  fi
  none_alive "$run/pids"
  if [ "$rc" -eq 0 ] && [ -n "$ref" ]; then
    cmp -s "$ref" "$run/run.cbor" || fail "run $k's log differs from $ref under contention"
  fi
  [ "$rc" -ne 0 ] || [ -n "$ref" ] || ref="$run/run.cbor"
done
echo "contention soak: $RUNS runs in $(($(now_ms) - t0)) ms, $aborts failed"
[ "$aborts" -eq 0 ] || fail "$aborts of $RUNS runs failed under contention (false aborts)"
