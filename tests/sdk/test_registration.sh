#!/usr/bin/env bash
# Registration checks of the time-master (issue 11): a participant reading a topic nobody writes,
# and one whose rate does not divide any admissible base clock, are refused at registration with
# a message naming the participant, the topic or rate; a rate that merely raises the base clock
# (239 Hz beside 240 Hz) is accepted. Also the launcher's refusals of a bad run.replace.
. "$(dirname "$0")/../integration/lib.sh"

# scenario NAME CLIENTS...: a scenario file of probes only, 0.1 s long, no log.
scenario() {
  local name="$1" clients="" c
  shift
  for c in "$@"; do clients+="${clients:+, }\"$c:cfsim-sdk-probe\""; done
  cat >"$WORK/$name.yaml" <<YAML
name: test/sdk-$name
object: none
clients: [$clients]
run:
  rows: 24
  record: 0
  lease_s: 1
YAML
}

# launch NAME EXPECTED_EXIT: run the scenario NAME with the launcher (30 s at most).
launch() {
  local run="$WORK/run-$1" rc
  track_pid_file "$run/pids"
  start "$1" "$BIN/cfsim-launch" "$WORK/$1.yaml" --out "$run"
  wait_gone "$(eval echo "\$PID_$1")" 30000 || fail_show "launcher of $1 still running after 30 s"
  rc=$(exit_of "$(eval echo "\$PID_$1")")
  [ "$rc" -eq "$2" ] || fail_show "$1: launcher exit $rc, expected $2"
}

orphan_case() {
  scenario orphan orphan
  launch orphan 3
  expect_in "$WORK/orphan.log" "cfsim-timemaster: run aborted: participant 'orphan' (role orphan, \
task rates 100 Hz) reads topic 'wind', which no participant writes (written: orphan_out)"
  expect_in "$WORK/run-orphan/summary.json" "reads topic 'wind', which no participant writes"
  none_alive "$WORK/run-orphan/pids"
}

oddrate_case() {
  scenario oddrate steady oddrate
  launch oddrate 3
  expect_in "$WORK/oddrate.log" "cfsim-timemaster: run aborted: participant 'oddrate' declares a \
task rate of 999983 Hz that does not divide the base clock: with the other rates (base clock \
240 Hz) it would need a base clock above 1000000 Hz; use a rate that divides 240 Hz"
  expect_in "$WORK/run-oddrate/summary.json" "\"aborted\""
  none_alive "$WORK/run-oddrate/pids"
}

accepted_case() {
  scenario accepted steady rate239
  launch accepted 0
  expect_in "$WORK/run-accepted/summary.json" "\"base_rate_hz\": 57360,"
  expect_in "$WORK/run-accepted/summary.json" "\"exit\": \"completed\""
}

replace_refusals_case() {
  local rc=0
  "$BIN/cfsim-launch" paper/line --out "$WORK/r1" --set run.replace.controller=/nonexistent/ctl \
    >"$WORK/r1.log" 2>&1 || rc=$?
  [ "$rc" -eq 2 ] || fail_show "missing replacement: launcher exit $rc, expected 2"
  expect_in "$WORK/r1.log" \
    "participant 'controller': cannot execute /nonexistent/ctl: No such file or directory"
  [ ! -e "$WORK/r1/pids" ] || fail "a process was started for a run refused up front"
  rc=0
  "$BIN/cfsim-launch" paper/line --out "$WORK/r2" --set "run.replace.odemodel=$BIN/cfsim-odemodel" \
    >"$WORK/r2.log" 2>&1 || rc=$?
  [ "$rc" -eq 2 ] || fail_show "replacement of an absent role: launcher exit $rc, expected 2"
  expect_in "$WORK/r2.log" "run.replace.odemodel = '$BIN/cfsim-odemodel': no service of that role"
  rc=0
  "$BIN/cfsim-launch" paper/line --out "$WORK/r3" --set run.replace.recorder=x \
    >"$WORK/r3.log" 2>&1 || rc=$?
  [ "$rc" -eq 2 ] || fail_show "replacement of the recorder: launcher exit $rc, expected 2"
  expect_in "$WORK/r3.log" "run.replace.recorder"
  # --fused has no in-process implementation of a replaced participant: refused, not swapped
  # back to the built-in one (a short name, so no tail of "cfsim-controller" may show through)
  ln -s "$BIN/cfsim-sdk-probe" "$WORK/p"
  rc=0
  (cd "$WORK" && "$BIN/cfsim-launch" paper/line --fused --out r4 --set run.replace.controller=./p) \
    >"$WORK/r4.log" 2>&1 || rc=$?
  [ "$rc" -eq 2 ] || fail_show "--fused with a replacement: launcher exit $rc, expected 2"
  expect_in "$WORK/r4.log" "participant 'controller' (./p) has no in-process implementation"
}

run_case orphan orphan_case
run_case oddrate oddrate_case
run_case accepted accepted_case
run_case replace_refusals replace_refusals_case
finish_cases
