#!/usr/bin/env bash
# A second time-master started with the discovery tag of a running run refuses to run, and the
# running run is unaffected (it completes, and its log equals a run nobody disturbed).
. "$(dirname "$0")/lib.sh"
"$BIN/cfsim-launch" test/chain --isolate --out "$WORK/clean" --set run.rows=24000 >/dev/null \
  || fail "undisturbed run"
loopback_config
S="$WORK/clean/scenario.yaml"
mkdir -p "$WORK/first"
start master "$BIN/cfsim-timemaster" --scenario "$S" --summary "$WORK/first/summary.json"
for p in chain_a chain_b chain_c chain_d; do
  start "$p" "$BIN/cfsim-testchain" --scenario "$S" --name "$p"
done
start recorder "$BIN/cfsim-recorder" --scenario "$S" --log "$WORK/first/run.cbor"
sleep 1
rc=0
"$BIN/cfsim-timemaster" --scenario "$S" --set run.start_timeout_s=3 >"$WORK/second.log" 2>&1 || rc=$?
cat "$WORK/second.log"
[ "$rc" -ne 0 ] || fail "the second time-master did not refuse"
grep -q "another time-master" "$WORK/second.log" || fail "the refusal does not say why"
wait_gone "$PID_master" 30000 || fail "the first run did not end within 30 s"
rc=0; wait "$PID_master" || rc=$?
[ "$rc" -eq 0 ] || fail "the first run failed (exit $rc): $(cat "$WORK/master.log")"
wait_gone "$PID_recorder" 10000 || fail "recorder still running"
cmp "$WORK/first/run.cbor" "$WORK/clean/run.cbor" || fail "the first run's log differs"
echo "second time-master refused; the running run completed with an undisturbed log"
