#!/usr/bin/env bash
# Issue 6, lockstep: paper/lemniscate with the controller (or physics) replaced by
# cfsim-gateway plus cfsim-device gives a log bit-identical to the all-DDS run; also when the device drops,
# duplicates, garbles, delays and reorders its answers and strangers send it garbage.
# The device runs by hand, so the launcher runs without --isolate: lib.sh already put this
# script in a private network namespace, where the device at 127.0.0.1 is reachable.
. "$(dirname "$0")/lib.sh"

# the lease is execution-only (not in the log); 1 s keeps a starved process on a busy 2-core
# machine from being declared gone
COMMON=(paper/lemniscate --set run.lease_s=1)

# counter NAME FILE: the number after "NAME " in the gateway's or device's count line
counter() { grep -o "$1 [0-9]*" "$2" | tail -n 1 | awk '{ print $NF }'; }

DDS="$WORK/dds" # the reference: every block its own DDS process
"$BIN/cfsim-launch" "${COMMON[@]}" --out "$DDS" >"$WORK/dds.log" 2>&1 ||
  fail_show "the all-DDS run failed"

# same_as_dds ROLE REQUESTS: ROLE through the gateway and a device with its own settings (it
# checks the run's parameters against them) gives the all-DDS log, in REQUESTS requests
same_as_dds() {
  local port
  port=$(free_port)
  start device "$BIN/cfsim-device" --role "$1" --listen "udp://127.0.0.1:$port" \
    --scenario paper/lemniscate --sessions 1
  "$BIN/cfsim-launch" "${COMMON[@]}" --out "$WORK/gw" --set "run.gateway_for=$1" \
    --set "run.gateway_device=udp://127.0.0.1:$port" >"$WORK/gw.log" 2>&1 ||
    fail_show "the gateway run failed"
  wait_gone "$PID_device" 20000 || fail_show "the device did not end after its session"
  [ "$(exit_of "$PID_device")" -eq 0 ] || fail_show "the device failed"
  cmp "$DDS/run.cbor" "$WORK/gw/run.cbor" ||
    fail_show "the gateway run's log ($1) differs from the all-DDS log"
  expect_in "$WORK/gw.log" "cfsim-gateway ($1 -> udp://127.0.0.1:$port, lockstep): $2 requests, $2 answered"
  # every step ran once; the requests the device counts include a loaded machine's resends
  grep -qE "ended by the gateway: [0-9]+ requests, $2 steps," "$WORK/device.log" ||
    fail_show "the device did not run each of the $2 steps once"
}

identical() {
  same_as_dds controller 4253
  expect_in "$WORK/gw/pids" "controller "
  echo "gateway + device == all-DDS ($(stat -c %s "$WORK/gw/run.cbor") bytes)"
  grep -F "cfsim-gateway (" "$WORK/gw.log"
}

# physics: the gateway builds only the task table (no Bullet world), the device the model
physics() {
  same_as_dds physics 3003
  echo "physics: gateway + device == all-DDS"
}

faults() {
  local port
  port=$(free_port)
  # adopts the run's parameters; every 31st answer dropped, 17th doubled, 37th cut short,
  # 211th held back 60 ms (longer than the first retransmission), 23rd preceded by a stale one
  start device "$BIN/cfsim-device" --role controller --listen "udp://127.0.0.1:$port" \
    --sessions 1 --faults drop=31,dup=17,corrupt=37,delay=211,stale=23
  start launcher "$BIN/cfsim-launch" "${COMMON[@]}" --out "$WORK/gw" \
    --set run.gateway_for=controller --set "run.gateway_device=udp://127.0.0.1:$port"
  track_pid_file "$WORK/gw/pids"
  # strangers: garbage datagrams at the device while it serves the run
  local sent=0
  while kill -0 "$PID_launcher" 2>/dev/null && [ "$sent" -lt 40 ]; do
    printf 'not a message %d' "$sent" >"/dev/udp/127.0.0.1/$port" 2>/dev/null || true
    printf '\xa1\x61v\x02' >"/dev/udp/127.0.0.1/$port" 2>/dev/null || true # version 2
    sent=$((sent + 1))
    sleep 0.05
  done
  wait_gone "$PID_launcher" 50000 || fail_show "the faulty gateway run did not end"
  [ "$(exit_of "$PID_launcher")" -eq 0 ] || fail_show "the faulty gateway run failed"
  wait_gone "$PID_device" 20000 || fail_show "the device did not end after its session"
  cmp "$DDS/run.cbor" "$WORK/gw/run.cbor" ||
    fail_show "with faults, the gateway run's log differs from the all-DDS log"
  local log="$WORK/launcher.log" dev="$WORK/device.log"
  grep -F "cfsim-gateway (" "$log"
  grep -F "cfsim-device (" "$dev" | head -n 1
  expect_in "$log" "4253 requests, 4253 answered"
  for c in retransmitted "retransmission)" malformed duplicate out-of-order; do
    [ "$(counter "$c" "$log")" -gt 0 ] || fail_show "the gateway counted no '$c' datagram"
  done
  [ "$(counter "injected" "$dev")" -gt 0 ] || fail_show "no fault was injected"
  [ "$(counter "malformed" "$dev")" -gt 0 ] || fail_show "the device counted no garbage"
  [ "$(counter "version" "$dev")" -gt 0 ] || fail_show "the device counted no version mismatch"
  # every step ran once; the retransmitted requests were answered from the cache
  expect_in "$dev" "4253 steps"
  [ "$(counter "duplicate" "$dev")" -gt 0 ] || fail_show "no request was answered from the cache"
  echo "faults and $sent garbage datagrams: still == all-DDS"
}

run_case identical identical
run_case physics physics
run_case faults faults
finish_cases
