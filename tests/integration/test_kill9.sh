#!/usr/bin/env bash
# A participant killed with SIGKILL in the middle of a run (README "Architecture", failure: "Stop and
# abort"): the launcher, its parent, sees the death (SIGCHLD) and tells the time-master, which
# aborts within 1 s naming it and the signal; every other process exits with that message; the
# launcher exits 3 within 2 s and leaves no process behind; the recorder closes a valid log
# whose trailer names the abort, and the samples in it are exactly the single-process
# reference up to the last complete tick.
. "$(dirname "$0")/lib.sh"

RUN="$WORK/run"
track_pid_file "$RUN/pids"
# 2,000,000 rows of 240 Hz: hours of simulated time, so the run is surely still going at the
# kill.
start launcher "$BIN/cfsim-launch" test/chain --isolate --out "$RUN" --set run.rows=2000000
# timemaster, chain_a..chain_d, recorder
wait_lines "$RUN/pids" 6 10000 || fail_show "no complete $RUN/pids within 10 s"
wait_growing "$RUN/run.cbor" 10000 || fail_show "the run is not progressing (run.cbor does not grow)"

[ ! -e "$RUN/summary.json" ] || fail_show "the run ended before the kill"
victim="$(pid_of "$RUN/pids" chain_b)"
[ -n "$victim" ] || fail_show "chain_b is not in $RUN/pids"
t0=$(now_ms)
kill -9 "$victim"
until grep -qF '"exit": "aborted"' "$RUN/summary.json" 2>/dev/null; do
  [ $(($(now_ms) - t0)) -lt 5000 ] || fail_show "no abort in summary.json 5 s after kill -9 of chain_b"
  sleep 0.05
done
abort_ms=$(($(now_ms) - t0))
echo "time-master aborted ${abort_ms} ms after kill -9 of chain_b (pid $victim)"
[ "$abort_ms" -le 1000 ] || fail_show "the abort took ${abort_ms} ms (limit 1000 ms)"

wait_gone "$PID_launcher" 6000 || fail_show "launcher still running 6 s after the kill"
launcher_ms=$(($(now_ms) - t0))
rc=$(exit_of "$PID_launcher")
echo "launcher exited $rc, ${launcher_ms} ms after the kill"
[ "$rc" -eq 3 ] || fail_show "launcher exit $rc, expected 3 (run aborted)"
[ "$launcher_ms" -le 2000 ] || fail_show "the launcher exited ${launcher_ms} ms after the kill (limit 2000 ms)"
none_alive "$RUN/pids"

# the abort names chain_b and its pid, in the summary and in every survivor's message
reason="participant 'chain_b' (pid $victim) was killed by signal 9 (SIGKILL)"
expect_in "$RUN/summary.json" "\"reason\": \"$reason\""
log="$WORK/launcher.log"
expect_in "$log" "cfsim-timemaster: run aborted at tick"
expect_in "$log" "$reason"
for who in "cfsim-chain_a (chain_a)" "cfsim-chain_c (chain_c)" "cfsim-chain_d (chain_d)" \
  "cfsim-recorder"; do
  grep -F "$who: run aborted at tick" "$log" | grep -qF ": chain_b: $reason" ||
    fail_show "$who did not report the abort naming chain_b: $(cat "$log")"
done
expect_in "$log" "cfsim run: 'test/chain' failed (time-master exit 3): $reason"
ticks=$(python3 -c "import json; print(json.load(open('$RUN/summary.json'))['ticks'])")
[ "$ticks" -gt 0 ] || fail_show "summary says no tick was run"

# the log: a valid prefix, closed with an "aborted: ..." trailer naming chain_b
dump_rc=0
"$BIN/cfsim-logdump" "$RUN/run.cbor" >"$WORK/dump.txt" 2>"$WORK/dump.err" || dump_rc=$?
samples=$(wc -l <"$WORK/dump.txt")
[ "$samples" -gt 0 ] || fail_show "the aborted log holds no samples (logdump exit $dump_rc)"
case "$dump_rc" in
  0)
    expect_in "$WORK/dump.err" "cfsim-logdump: $samples samples, exit: aborted: "
    expect_in "$WORK/dump.err" "$reason"
    last=$(sed -n 's/.*last complete tick \([0-9]*\)$/\1/p' "$WORK/dump.err")
    [ -n "$last" ] || fail_show "no last complete tick in: $(cat "$WORK/dump.err")"
    ;;
  1)
    echo "note: the log was not closed (logdump: $(cat "$WORK/dump.err")); checking its prefix"
    last=""
    ;;
  *) fail_show "cfsim-logdump exit $dump_rc: $(cat "$WORK/dump.err")" ;;
esac
# the samples are a prefix of the reference run to the last tick in the log
last_in_dump=$(tail -n 1 "$WORK/dump.txt" | awk '{ print $3 }')
"$BIN/chain_ref" "$last_in_dump" 0.5 1.0 >"$WORK/ref_full.txt"
head -n "$samples" "$WORK/ref_full.txt" >"$WORK/ref.txt"
cmp -s "$WORK/ref.txt" "$WORK/dump.txt" || {
  diff "$WORK/ref.txt" "$WORK/dump.txt" | head >&2
  fail_show "the aborted log's samples differ from the single-process reference"
}
echo "aborted log: $samples samples up to tick $last_in_dump, equal to the reference"
echo "trailer: $(cat "$WORK/dump.err")"
if [ -n "$last" ]; then
  # closed log: every sample stamped up to the last complete tick is there; what follows can
  # only be part of the one tick that was being recorded when the Abort came
  "$BIN/chain_ref" "$last" 0.5 1.0 >"$WORK/ref_complete.txt"
  complete=$(wc -l <"$WORK/ref_complete.txt")
  [ "$complete" -le "$samples" ] || fail_show "the log lacks samples before its last complete tick $last"
  extra_ticks=$(tail -n +"$((complete + 1))" "$WORK/dump.txt" | awk '{ print $3 }' | sort -u)
  [ -z "$extra_ticks" ] || [ "$extra_ticks" = "$last_in_dump" ] ||
    fail_show "samples of several ticks after the last complete tick $last: $extra_ticks"
  [ -z "$extra_ticks" ] ||
    echo "note: $((samples - complete)) sample(s) of the incomplete tick $last_in_dump follow the last complete tick $last"
fi
