#!/usr/bin/env bash
# The derived streams a run writes beside each data topic (README, Topics): the 48 Hz trajectory
# client's state comes on cfsim_state_every5 (one in five of the 240 Hz samples, the ones it
# steps on), and the recorder's on cfsim_log_state (every sample, in batches). An anonymous
# observer reads all three for 3 s of a paced paper/lemniscate; the run's log stays that of a run
# without it.
. "$(dirname "$0")/lib.sh"
"$BIN/cfsim-launch" paper/lemniscate --out "$WORK/alone" >"$WORK/alone.log" 2>&1 ||
  fail_show "run without observer"
run="$WORK/run"
track_pid_file "$run/pids"
start launcher "$BIN/cfsim-launch" paper/lemniscate --realtime 2 --out "$run"
wait_growing "$run/run.cbor" 30000 || fail_show "paper/lemniscate did not start stepping"
CYCLONEDDS_URI="file://$run/cyclonedds.xml" "$BIN/cfsim-secprobe" --label streams \
  --read state --read state_every5 --read log_state --seconds 3 >"$WORK/probe.out" 2>&1 ||
  { cat "$WORK/probe.out" >&2; fail "the observer failed"; }
cat "$WORK/probe.out"
wait_gone "$PID_launcher" 30000 || fail_show "launcher still running after 30 s"
[ "$(exit_of "$PID_launcher")" -eq 0 ] || fail_show "paced paper/lemniscate failed"
cmp "$WORK/alone/run.cbor" "$run/run.cbor" || fail "the log differs with the observer there"
count() { sed -n "s/^secprobe streams: read $1 samples \([0-9]*\)$/\1/p" "$WORK/probe.out"; }
live=$(count state) thin=$(count state_every5) logged=$(count log_state)
[ -n "$live" ] && [ -n "$thin" ] && [ -n "$logged" ] || fail "the observer printed no counts"
# 3 s at 2x real time: about 1440 state samples; the streams start and stop within one batch
[ "$live" -gt 1000 ] || fail "only $live state samples in 3 s"
[ $((thin * 5)) -ge $((live - 60)) ] && [ $((thin * 5)) -le $((live + 60)) ] ||
  fail "state_every5 carried $thin samples for $live states (expected one in five)"
[ "$logged" -ge $((live - 200)) ] && [ "$logged" -le $((live + 200)) ] ||
  fail "log_state carried $logged samples for $live states (expected all, batched)"
echo "state $live, state_every5 $thin, log_state $logged: one in five, and all"
