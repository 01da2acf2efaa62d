#!/usr/bin/env bash
# Fault injection (README "Reliability"): kill -9 or SIGSTOP of a random process of a running
# paper scenario (the time-master and the recorder included) at a random moment, start-up
# included. Seeded: the seed is printed, CFSIM_FAULT_SEED=N repeats a set of trials
# (CFSIM_FAULT_TRIALS=N changes how many). Every trial asserts:
#  - the launcher exits 3 (aborted), within 2 s of the signal (a generous bound: measured
#    0.04-0.9 s; the reason is the launcher's SIGCHLD/waitpid, not a lease);
#  - its one-line reason names the victim and its PID, with the signal, or "unresponsive
#    (frozen, not gone)" for SIGSTOP;
#  - no process of the run is left (by PID);
#  - the log exports (./cfsim export, exit 0; a log cut by the crash with a warning naming the
#    cut; ended before its first 240 Hz row, even before the recorder wrote its header: the
#    CSV header line alone, with a warning saying so), unless the recorder had not created it.
# First, a participant that exits before it registers (a replacement program that fails):
# exit 3 within 5 s of the launcher's start, naming it, its status and its last stderr line.
# Prints per trial the time from the signal to the abort (when summary.json was written with
# it: its modification time, so the test's own polling does not count) and to the launcher's
# end (processes.json, the last thing it writes), and their median and maximum.
. "$(dirname "$0")/lib.sh"

SEED="${CFSIM_FAULT_SEED:-$(($(date +%s) % 100000))}"
TRIALS="${CFSIM_FAULT_TRIALS:-12}"
echo "fault injection: seed $SEED, $TRIALS trials (CFSIM_FAULT_SEED=$SEED repeats them)"
RANDOM=$SEED
SCENARIOS=(paper/lemniscate paper/line paper/triangle paper/rectangle)
PROCS=(timemaster trajectory physics controller sensors estimator recorder)
EXIT_LIMIT_MS=2000
detect_all=() exit_all=()

# median_max VALUES...: "median M ms, max X ms"
median_max() {
  printf '%s\n' "$@" | sort -n | awk '{ v[NR] = $1 } END {
    m = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2
    printf "median %d ms, max %d ms", m, v[NR] }'
}

trial() {
  local k="$1" scn="$2" victim="$3" sig="$4" delay_ms="$5" run="$WORK/t$1" pid t0 rc
  track_pid_file "$run/pids"
  start "launcher_$k" "$BIN/cfsim-launch" "$scn" --out "$run" --set trajectory.rows=2000000
  local launcher_pid
  eval "launcher_pid=\$PID_launcher_$k"
  wait_lines "$run/pids" 7 10000 || fail_show "trial $k: no complete $run/pids within 10 s"
  sleep "$(printf '%d.%03d' $((delay_ms / 1000)) $((delay_ms % 1000)))"
  pid="$(pid_of "$run/pids" "$victim")"
  [ -n "$pid" ] || fail_show "trial $k: $victim is not in $run/pids"
  t0=$(now_ms)
  kill -"$sig" "$pid" 2>/dev/null || fail_show "trial $k: $victim (pid $pid) was gone before SIG$sig"
  while kill -0 "$launcher_pid" 2>/dev/null; do
    [ $(($(now_ms) - t0)) -lt 10000 ] || fail_show "trial $k: launcher still running 10 s after SIG$sig to $victim"
    sleep 0.01
  done
  local took=$(($(now_ms) - t0)) detect ended
  rc=$(exit_of "$launcher_pid")
  grep -qF '"exit": "aborted"' "$run/summary.json" 2>/dev/null ||
    fail_show "trial $k: summary.json does not say aborted"
  # file times have the kernel's tick granularity (a few ms): never before the signal
  detect=$(($(mtime_ms "$run/summary.json") - t0))
  ended=$(($(mtime_ms "$run/processes.json") - t0))
  [ "$detect" -ge 0 ] || detect=0
  [ "$ended" -ge "$detect" ] || ended=$detect
  local log="$WORK/launcher_$k.log" reason
  reason="$(tail -n 1 "$log")"
  echo "trial $k: $scn, SIG$sig to $victim (pid $pid) ${delay_ms} ms into the run: abort after ${detect} ms, launcher exit $rc after ${ended} ms (seen after ${took} ms)"
  echo "  $reason"
  [ "$rc" -eq 3 ] || fail_show "trial $k: launcher exit $rc, expected 3"
  [ "$took" -le "$EXIT_LIMIT_MS" ] || fail_show "trial $k: launcher exited ${took} ms after the signal (limit $EXIT_LIMIT_MS ms)"
  local named="participant '$victim' (pid $pid)"
  [ "$victim" = timemaster ] && named="the time-master (pid $pid)"
  grep -qF "$named" <<<"$reason" || fail_show "trial $k: the reason does not name $named: $reason"
  if [ "$sig" = STOP ]; then
    grep -qF "is unresponsive: stopped by signal 19 (SIGSTOP)" <<<"$reason" &&
      grep -qF "(frozen, not gone)" <<<"$reason" ||
      fail_show "trial $k: a frozen $victim is not reported as unresponsive: $reason"
  else
    grep -qF "killed by signal 9 (SIGKILL)" <<<"$reason" ||
      fail_show "trial $k: the reason does not say SIGKILL: $reason"
  fi
  none_alive "$run/pids"
  local erc=0
  "$BIN/cfsim-export" "$run" --csv "$run/run.csv" 2>"$run/export.err" || erc=$?
  local rows
  if [ "$erc" -ne 0 ]; then
    # no log at all: the recorder had not created it (a fault in the first milliseconds)
    [ ! -e "$run/run.cbor" ] ||
      fail_show "trial $k: the log does not export (exit $erc): $(cat "$run/export.err")"
    echo "  log: none yet (the fault came before the recorder created it)"
  else
    rows=$(($(wc -l <"$run/run.csv") - 1))
    [ "$(head -n 1 "$run/run.csv")" = "time_s,x,y,z,roll_deg,pitch_deg,yaw_deg" ] ||
      fail_show "trial $k: the CSV has no header line"
    # the recorder closes the log on the Abort (a trailer with the reason); killed itself, or
    # stopped, its log is cut, and the warning names the cut; no row at all always warns
    if grep -qE "warning: (log (truncated|.* is empty: the run was cut)|.*: the run ended at tick)" \
      "$run/export.err"; then
      echo "  log: exported $rows rows, warning: $(head -c 160 "$run/export.err")"
    else
      [ "$rows" -gt 0 ] || fail_show "trial $k: no rows and no warning naming the cut: $(cat "$run/export.err")"
      echo "  log: exported $rows rows"
    fi
  fi
  detect_all+=("$detect")
  exit_all+=("$ended")
}

# A participant that dies before it registers: the launcher names it with its exit status and
# what it said last, at once (not after the registration timeout)
startup_exit() {
  local run="$WORK/early" fake="$WORK/early-physics" t0 rc
  printf '#!/bin/sh\necho "early-physics: cannot open the model file" >&2\nexit 2\n' >"$fake"
  chmod +x "$fake"
  track_pid_file "$run/pids"
  t0=$(now_ms)
  rc=0
  "$BIN/cfsim-launch" paper/line --out "$run" --set "run.replace.physics=$fake" \
    >"$WORK/early.log" 2>&1 || rc=$?
  local took=$(($(now_ms) - t0)) reason
  reason="$(tail -n 1 "$WORK/early.log")"
  echo "start-up exit: launcher exit $rc after ${took} ms (from its start): $reason"
  [ "$rc" -eq 3 ] || fail_show "a participant that exits at start-up: launcher exit $rc, expected 3"
  [ "$took" -le 5000 ] || fail_show "a participant that exits at start-up ended the run after ${took} ms (limit 5000 ms)"
  grep -qE "participant 'physics' \(pid [0-9]+\) exited with status 2; its last line on stderr: early-physics: cannot open the model file" <<<"$reason" ||
    fail_show "the reason does not name physics, its status and its last line: $reason"
  none_alive "$run/pids"
}
startup_exit

for ((k = 1; k <= TRIALS; k++)); do
  scn=${SCENARIOS[RANDOM % ${#SCENARIOS[@]}]}
  victim=${PROCS[RANDOM % ${#PROCS[@]}]}
  sig=KILL
  [ $((RANDOM % 3)) -eq 0 ] && sig=STOP
  # a quarter at start-up (registration, Start, matching), the rest mid-run
  if [ $((RANDOM % 4)) -eq 0 ]; then delay_ms=$((RANDOM % 150)); else delay_ms=$((500 + RANDOM % 2000)); fi
  trial "$k" "$scn" "$victim" "$sig" "$delay_ms"
done
echo "fault injection: $TRIALS trials (seed $SEED) passed; abort $(median_max "${detect_all[@]}");" \
  "launcher exit $(median_max "${exit_all[@]}") after the signal"
