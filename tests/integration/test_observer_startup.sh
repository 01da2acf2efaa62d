#!/usr/bin/env bash
# An observer that joins while a run is starting (here a plain DDS reader of every data topic,
# with no participant name) must not stand in for a participant's reader that has not matched
# yet: writers count only the readers of named participants. Three runs of test/chain with the
# observer there from the start each complete with the log of a run without it.
. "$(dirname "$0")/lib.sh"
"$BIN/cfsim-launch" test/chain --out "$WORK/alone" >/dev/null 2>&1 || fail "run without observer"
for k in 1 2 3; do
  run="$WORK/run$k"
  track_pid_file "$run/pids"
  start "launcher$k" "$BIN/cfsim-launch" test/chain --out "$run"
  eval "pid=\$PID_launcher$k"
  # join as soon as the run's DDS configuration exists: before or while the others match
  for _ in $(seq 1 400); do [ -s "$run/cyclonedds.xml" ] && break; sleep 0.005; done
  [ -s "$run/cyclonedds.xml" ] || fail "no DDS configuration in $run"
  CYCLONEDDS_URI="file://$run/cyclonedds.xml" start "probe$k" "$BIN/cfsim-secprobe" \
    --label observer --read chain_a --read chain_b --read chain_c --read chain_d --seconds 3
  wait_gone "$pid" 60000 || fail "run $k still going after 60 s"
  wait "$pid" || { cat "$WORK/launcher$k.log" >&2; fail "run $k with an early observer failed"; }
  cmp "$WORK/alone/run.cbor" "$run/run.cbor" || fail "run $k: the log differs"
  echo "run $k with an observer from the start: completed, same log"
done
