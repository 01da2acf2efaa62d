#!/usr/bin/env bash
# Issue 6, failures: the device killed in the middle of a run (the gateway names the device and
# the step it waited for, the time-master aborts the run naming the controller, nothing is left
# behind); a device that refuses the session (other parameters, another role), no device at
# all, and run.gateway_* settings the launcher refuses.
. "$(dirname "$0")/lib.sh"


killed() {
  local port run="$WORK/run"
  port=$(free_port)
  start device "$BIN/cfsim-device" --role controller --listen "udp://127.0.0.1:$port"
  track_pid_file "$run/pids"
  # 100000 rows: minutes of simulated time, so the run is surely going at the kill
  start launcher "$BIN/cfsim-launch" paper/lemniscate --out "$run" --set trajectory.rows=100000 \
    --set run.lease_s=1 --set run.gateway_for=controller \
    --set "run.gateway_device=udp://127.0.0.1:$port"
  wait_growing "$run/run.cbor" 15000 || fail_show "the run is not progressing"
  local t0
  t0=$(now_ms)
  kill -9 "$PID_device"
  # the gateway gives up after run.stall_timeout_s / 2 = 2.5 s, before the time-master would
  wait_gone "$PID_launcher" 15000 || fail_show "launcher still running 15 s after the kill"
  local rc
  rc=$(exit_of "$PID_launcher")
  echo "launcher exited $rc, $(($(now_ms) - t0)) ms after kill -9 of the device"
  [ "$rc" -eq 3 ] || fail_show "launcher exit $rc, expected 3 (run aborted)"
  none_alive "$run/pids"
  local log="$WORK/launcher.log"
  expect_in "$run/summary.json" '"exit": "aborted"'
  expect_in "$run/summary.json" "participant 'controller'"
  expect_in "$log" "cfsim-controller (controller): gateway: device udp://127.0.0.1:$port did not answer task '"
  expect_in "$log" "its port is closed (connection refused): is the device running?"
  expect_in "$log" "cfsim-gateway (controller -> udp://127.0.0.1:$port, lockstep): "
  grep -F "did not answer" "$log"
  grep -F '"reason"' "$run/summary.json"
}

# refused CASE-LOG TEXT ARGS...: the run fails, and the launcher's output says TEXT
refused() {
  local out="$1" text="$2"
  shift 2
  local rc=0
  "$BIN/cfsim-launch" paper/lemniscate --out "$WORK/$out" --set run.start_timeout_s=4 "$@" \
    >"$WORK/$out.log" 2>&1 || rc=$?
  [ "$rc" -ne 0 ] || fail_show "$out: the run did not fail"
  expect_in "$WORK/$out.log" "$text"
  echo "$out (exit $rc): $(grep -F -- "$text" "$WORK/$out.log" | head -n 1)"
}

refusals() {
  local port dev
  port=$(free_port)
  dev="udp://127.0.0.1:$port"
  # a device with other settings: the first difference is named
  start device "$BIN/cfsim-device" --role controller --listen "$dev" --scenario paper/lemniscate \
    --set controller.attitude_source=truth
  refused other_params "device $dev refused the session (hello for the controller): parameter controller.attitude_source: the run has estimator, this device truth" \
    --set run.gateway_for=controller --set "run.gateway_device=$dev"
  kill -0 "$PID_device" 2>/dev/null || fail_show "a refused session stopped the device"
  kill -9 "$PID_device"
  # a device of another role
  port=$(free_port)
  dev="udp://127.0.0.1:$port"
  start device2 "$BIN/cfsim-device" --role physics --listen "$dev"
  refused other_role "this device runs the physics, not the controller" \
    --set run.gateway_for=controller --set "run.gateway_device=$dev"
  # nothing listening
  port=$(free_port)
  refused no_device "device udp://127.0.0.1:$port did not answer the session (hello for the controller) within 2.0 s" \
    --set run.gateway_for=controller --set "run.gateway_device=udp://127.0.0.1:$port"
  expect_in "$WORK/no_device.log" "its port is closed (connection refused)"
  # settings refused before anything starts
  refused no_address "run.gateway_for = 'controller' needs run.gateway_device" \
    --set run.gateway_for=controller
  refused no_such_role "run.gateway_for = 'recorder': no service of that role in this run" \
    --set run.gateway_for=recorder --set "run.gateway_device=$dev"
  refused bad_address "'localhost' is not a numeric IPv4 address" \
    --set run.gateway_for=estimator --set run.gateway_device=udp://localhost:9310
  refused fused "has no in-process implementation" --fused \
    --set run.gateway_for=controller --set "run.gateway_device=$dev"
}

run_case killed killed
run_case refusals refusals
finish_cases
