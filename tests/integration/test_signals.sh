#!/usr/bin/env bash
# SIGTERM or Ctrl-C (SIGINT) to the launcher stops every process within 2 s and leaves a closed,
# valid log whose trailer says the run was interrupted.
. "$(dirname "$0")/lib.sh"
for sig in TERM INT; do
  RUN="$WORK/run-$sig"
  track_pid_file "$RUN/pids"
  start launcher_$sig "$BIN/cfsim-launch" paper/lemniscate --isolate --out "$RUN" \
    --set trajectory.rows=2000000
  eval "launcher=\$PID_launcher_$sig"
  wait_lines "$RUN/pids" 7 10000 || fail "no complete $RUN/pids within 10 s"
  sleep 1.5 # running, not starting
  t0=$(now_ms)
  kill -"$sig" "$launcher"
  wait_gone "$launcher" 5000 || fail "the launcher did not exit within 5 s of SIG$sig"
  took=$(($(now_ms) - t0))
  none_alive "$RUN/pids"
  echo "SIG$sig: every process gone ${took} ms after the signal"
  [ "$took" -le 2000 ] || fail "SIG$sig took ${took} ms (limit 2000 ms)"
  "$BIN/cfsim-logdump" "$RUN/run.cbor" >/dev/null 2>"$WORK/dump-$sig.txt" \
    || fail "log unreadable: $(cat "$WORK/dump-$sig.txt")"
  grep -q "exit: aborted: .*interrupted" "$WORK/dump-$sig.txt" \
    || fail "trailer does not say interrupted: $(cat "$WORK/dump-$sig.txt")"
  cat "$WORK/dump-$sig.txt"
done
