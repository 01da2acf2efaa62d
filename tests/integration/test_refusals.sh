#!/usr/bin/env bash
# Runs the time-master must refuse or abort, each with a message naming the culprit
# (README "Architecture", failure): a participant built from another IDL (type hash), a duplicate name, a
# participant that never registers, an unknown --set key, and a participant that stops
# progressing while staying alive (via the launcher, and by hand with the recorder). Each case runs in its own directory and cleans up its
# processes; the test fails if any case failed.
. "$(dirname "$0")/lib.sh"

# Liveliness is not under test here: a 1 s lease keeps a starved but live process on this shared
# machine from being declared gone before the refusal under test happens.
LEASE=(--set run.lease_s=1)

# expect_aborted NAME TEXT: the participant started as NAME ends within 3 s with exit 3 (the run
# was aborted). It should also repeat the master's reason (TEXT); one that had only just found
# the master may instead report losing it, which is noted, not failed (see the report on the
# Abort's delivery).
expect_aborted() {
  local pid_var="PID_$1" rc
  wait_gone "${!pid_var}" 3000 || fail_show "$1 still running 3 s after the abort"
  rc=$(exit_of "${!pid_var}")
  [ "$rc" -eq 3 ] || fail_show "$1 exit $rc, expected 3 (run aborted)"
  grep -qF -- "$2" "$WORK/$1.log" ||
    echo "note: $1 exited 3 without the master's reason: $(cat "$WORK/$1.log")"
}

# A test/chain scenario in which chain_b claims another IDL.
type_hash_case() {
  cat >"$WORK/typehash.yaml" <<'YAML'
name: test/chain-typehash
object: none
clients: ["chain_a:cfsim-testchain", "chain_b:cfsim-testchain --type-hash 1234",
          "chain_c:cfsim-testchain", "chain_d:cfsim-testchain"]
run:
  rows: 600
  record: 1
test:
  gain: 0.5
  bias: 1.0
YAML
  local run="$WORK/run"
  track_pid_file "$run/pids"
  start launcher "$BIN/cfsim-launch" "$WORK/typehash.yaml" --isolate --out "$run" "${LEASE[@]}"
  wait_gone "$PID_launcher" 15000 || fail_show "launcher still running after 15 s"
  local rc
  rc=$(exit_of "$PID_launcher")
  [ "$rc" -eq 3 ] || fail_show "launcher exit $rc, expected 3 (run aborted)"
  none_alive "$run/pids"
  expect_in "$WORK/launcher.log" \
    "cfsim-timemaster: run aborted: participant 'chain_b': IDL type hash 0000000000001234 differs"
  expect_in "$run/summary.json" "\"reason\": \"participant 'chain_b': IDL type hash"
  # the refused participant itself is told why
  expect_in "$WORK/launcher.log" "cfsim-chain_b (chain_b): run aborted at tick -1: chain_b:"
}

# Two processes register as chain_b (started by hand, without the launcher).
duplicate_case() {
  loopback_config
  local s=(--scenario test/chain --set run.record=0 "${LEASE[@]}")
  start master "$BIN/cfsim-timemaster" "${s[@]}" --summary "$WORK/summary.json"
  start chain_a "$BIN/cfsim-testchain" "${s[@]}" --name chain_a
  sleep 0.1
  start chain_b "$BIN/cfsim-testchain" "${s[@]}" --name chain_b
  sleep 0.1
  # chain_c and chain_d are left out: with them the lineup could be complete (and the run
  # started, when a late duplicate is refused and the run goes on) before chain_b2 registers
  start chain_b2 "$BIN/cfsim-testchain" "${s[@]}" --name chain_b
  wait_gone "$PID_master" 10000 || fail_show "time-master still running after 10 s"
  local rc
  rc=$(exit_of "$PID_master")
  [ "$rc" -eq 3 ] || fail_show "time-master exit $rc, expected 3 (run aborted)"
  local a="$PID_chain_b" b="$PID_chain_b2"
  grep -qE "duplicate participant name 'chain_b' \(pids ($a and $b|$b and $a)\)" \
    "$WORK/master.log" || fail_show "the time-master did not name chain_b with pids $a and $b"
  expect_in "$WORK/summary.json" "duplicate participant name 'chain_b'"
  # a participant that was waiting for Start hears the abort and exits with it
  expect_aborted chain_a "duplicate participant name 'chain_b'"
}

# chain_d never starts: the master gives up after run.start_timeout_s and names it.
missing_case() {
  loopback_config
  local s=(--scenario test/chain --set run.record=0 --set run.start_timeout_s=2 "${LEASE[@]}")
  local t0
  t0=$(now_ms)
  start master "$BIN/cfsim-timemaster" "${s[@]}" --summary "$WORK/summary.json"
  for name in chain_a chain_b chain_c; do
    start "$name" "$BIN/cfsim-testchain" "${s[@]}" --name "$name"
  done
  wait_gone "$PID_master" 8000 || fail_show "time-master still running after 8 s"
  local ms=$(($(now_ms) - t0)) rc
  rc=$(exit_of "$PID_master")
  echo "time-master gave up after $ms ms"
  [ "$rc" -eq 3 ] || fail_show "time-master exit $rc, expected 3 (run aborted)"
  [ "$ms" -le 4000 ] || fail_show "time-master took $ms ms to give up (start_timeout_s 2, limit 4 s)"
  grep -qE "participant\(s\) never registered within 2\.0 s: chain_d$" "$WORK/master.log" ||
    fail_show "the time-master did not name (only) chain_d as missing"
  for name in chain_a chain_b chain_c; do
    expect_aborted "$name" "never registered within 2.0 s: chain_d"
  done
}

# An unknown --set key (and a bad value) is a usage error before anything starts.
unknown_set_case() {
  local run="$WORK/run" rc=0
  "$BIN/cfsim-launch" test/chain --isolate --out "$run" --set test.no_such_key=1 \
    >"$WORK/launcher.log" 2>&1 || rc=$?
  [ "$rc" -eq 2 ] || fail_show "launcher exit $rc, expected 2 (usage)"
  expect_in "$WORK/launcher.log" "cfsim run: --set: unknown parameter 'test.no_such_key'"
  [ ! -e "$run" ] || fail "the launcher created $run for a refused scenario"
  rc=0
  "$BIN/cfsim-launch" test/chain --isolate --out "$run" --set run.rows=many \
    >"$WORK/launcher2.log" 2>&1 || rc=$?
  [ "$rc" -eq 2 ] || fail_show "launcher exit $rc for run.rows=many, expected 2 (usage)"
  expect_in "$WORK/launcher2.log" "cfsim run: --set: parameter 'run.rows': 'many' is not an integer"
}

# chain_c stops progressing at tick 600 but stays alive: the master aborts naming it.
stall_case() {
  local run="$WORK/run"
  track_pid_file "$run/pids"
  start launcher "$BIN/cfsim-launch" test/chain --isolate --out "$run" "${LEASE[@]}" \
    --set test.hang_name=chain_c --set test.hang_at_tick=600 --set run.stall_timeout_s=1
  # abort after ~1 s of stall, then the launcher waits stall_timeout_s + 5 s for the hung
  # participant before it kills it
  wait_gone "$PID_launcher" 20000 || fail_show "launcher still running after 20 s"
  local rc
  rc=$(exit_of "$PID_launcher")
  [ "$rc" -eq 3 ] || fail_show "launcher exit $rc, expected 3 (run aborted)"
  none_alive "$run/pids"
  expect_in "$run/summary.json" "\"exit\": \"aborted\""
  local dump_rc=0
  "$BIN/cfsim-logdump" "$run/run.cbor" >/dev/null 2>"$WORK/dump.err" || dump_rc=$?
  [ "$dump_rc" -eq 0 ] || fail_show "the log of the stalled run is not closed: $(cat "$WORK/dump.err")"
  expect_in "$WORK/dump.err" "exit: aborted: "
  # the culprit: chain_c, not one of the participants waiting for its output
  grep -F '"reason":' "$run/summary.json" | grep -F "participant 'chain_c'" | grep -qF "no progress" ||
    fail_show "the abort does not name chain_c with 'no progress': $(grep -F '"reason":' "$run/summary.json")"
  grep -F "cfsim-timemaster: run aborted at tick" "$WORK/launcher.log" |
    grep -F "participant 'chain_c'" | grep -qF "no progress" ||
    fail_show "the time-master's message does not name chain_c with 'no progress'"
  expect_in "$WORK/dump.err" "participant 'chain_c'"
}

# chain_b stops progressing at tick 600 (started by hand, recorder included): the master must
# blame chain_b, not one of the participants waiting for its output (the recorder among them).
stall_by_hand_case() {
  start_chain_by_hand --set test.hang_name=chain_b --set test.hang_at_tick=600 \
    --set run.stall_timeout_s=1 "${LEASE[@]}"
  wait_gone "$PID_master" 15000 || fail_show "time-master still running after 15 s"
  local rc
  rc=$(exit_of "$PID_master")
  [ "$rc" -eq 3 ] || fail_show "time-master exit $rc, expected 3 (run aborted)"
  # everyone but the hung chain_b hears the abort and exits 3 (the cleanup stops chain_b)
  for name in chain_a chain_c chain_d recorder; do
    expect_aborted "$name" "made no progress"
  done
  grep -F '"reason":' "$WORK/summary.json" | grep -F "participant 'chain_b'" |
    grep -qF "no progress" ||
    fail_show "the abort does not name chain_b with 'no progress': $(grep -F '"reason":' "$WORK/summary.json")"
}

run_case type_hash type_hash_case
run_case duplicate_name duplicate_case
run_case missing_participant missing_case
run_case unknown_set_key unknown_set_case
run_case stalled_participant stall_case
run_case stalled_participant_by_hand stall_by_hand_case
finish_cases
