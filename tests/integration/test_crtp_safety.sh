#!/usr/bin/env bash
# Issue 6, the CRTP object's safety and refusals, against cfsim-fakecf on loopback UDP:
#  - kill -9 of the time-master mid-flight: the fakecf sees zero thrust within 200 ms of the
#    kill (cfsim-crtp's watchdog: no step for crtp.watchdog_s), then the stop setpoint, and no
#    thrust after it;
#  - SIGTERM to the launcher mid-flight: the same;
#  - refusals with a clear error and a non-zero exit: nobody on the Crazyflie's port (within the
#    connect timeout), log blocks refused, a radio URI with no Crazyradio plugged in, and
#    object crazyflie without real time.
# The 200 ms are measured from a wall-clock stamp taken just before the signal is sent, to the
# fakecf's CLOCK_REALTIME stamp of the first zero-thrust setpoint: an upper bound of the delay.
. "$(dirname "$0")/lib.sh"

stamp() { python3 -c 'import time; print("%.6f" % time.time())'; }

# fly_then KILL_WHAT: start a flight, wait until it is 2 s in the air, stop it as asked.
fly_then() {
  local port victim t_kill
  port=$(free_port)
  start fakecf "$BIN/cfsim-fakecf" --listen "udp://127.0.0.1:$port" --scenario paper/lemniscate \
    --events "$WORK/events.txt" --max-seconds 60
  start launch "$BIN/cfsim-launch" paper/lemniscate --realtime 1 --out "$WORK/run" \
    --set object=crazyflie --set "run.crazyflie_uri=udp://127.0.0.1:$port"
  local t0=$(now_ms)
  until grep -q ' fly$' "$WORK/events.txt" 2>/dev/null; do
    [ $(($(now_ms) - t0)) -lt 30000 ] || fail_show "the flight did not start within 30 s"
    sleep 0.05
  done
  sleep 2
  track_pid_file "$WORK/run/pids"
  if [ "$1" = master ]; then
    victim=$(pid_of "$WORK/run/pids" timemaster)
    [ -n "$victim" ] || fail_show "no time-master in $WORK/run/pids"
    t_kill=$(stamp)
    kill -9 "$victim"
  else
    t_kill=$(stamp)
    kill -TERM "$PID_launch"
  fi
  wait_gone "$PID_fakecf" 20000 || fail_show "the fakecf saw no stop within 20 s"
  wait_gone "$PID_launch" 20000 || fail_show "the launcher did not end"
  cat "$WORK/events.txt"
  grep -F "cfsim-fakecf: flight over" "$WORK/fakecf.log"
  expect_in "$WORK/fakecf.log" "cfsim-fakecf: flight over (stop setpoint)"
  expect_in "$WORK/fakecf.log" "setpoints with thrust after the stop 0"
  python3 - "$WORK/events.txt" "$t_kill" <<'PY' || fail_show "unsafe ending"
import sys
t_kill = float(sys.argv[2])
ev = [(float(t), e) for t, e in (l.split(None, 1) for l in open(sys.argv[1]))]
ev = [(t, e.strip()) for t, e in ev]
zero = [t for t, e in ev if e == "zero_thrust" and t >= t_kill - 0.5]
stop = [t for t, e in ev if e == "stop"]
resumed = [t for t, e in ev if e == "thrust_resumed" and t > t_kill]
if not zero or not stop:
    sys.exit("no zero thrust (%s) or no stop (%s) after the signal" % (zero, stop))
dz = zero[0] - t_kill
print("zero thrust %.1f ms after the signal, stop %.1f ms after it" % (1e3 * dz, 1e3 * (stop[0] - t_kill)))
if dz > 0.2:
    sys.exit("zero thrust came %.1f ms after the signal (more than 200 ms)" % (1e3 * dz))
if stop[0] < zero[0]:
    sys.exit("the stop came before the zero thrust")
if resumed:
    sys.exit("thrust resumed after the signal at %s" % resumed)
PY
}
case_kill_master() { fly_then master; }
case_term_launcher() { fly_then launcher; }

case_no_crazyflie() {
  local port rc=0 t0
  port=$(free_port) # nothing listens there
  t0=$(now_ms)
  "$BIN/cfsim-launch" paper/lemniscate --realtime 1 --out "$WORK/run" --set object=crazyflie \
    --set "run.crazyflie_uri=udp://127.0.0.1:$port" --set crtp.connect_timeout_s=1 \
    --set run.start_timeout_s=4 >"$WORK/launch.log" 2>&1 || rc=$?
  echo "launcher exit $rc after $(($(now_ms) - t0)) ms"
  [ "$rc" -ne 0 ] || fail_show "the run without a Crazyflie did not fail"
  expect_in "$WORK/launch.log" "cfsim-crtp (crazyflie): refusing to fly: the Crazyflie at udp://127.0.0.1:$port did not answer the log TOC info request (port 5) within 1.0 s (its port is closed"
}

case_log_refused() {
  local port rc=0
  port=$(free_port)
  start fakecf "$BIN/cfsim-fakecf" --listen "udp://127.0.0.1:$port" --scenario paper/lemniscate \
    --refuse-log
  "$BIN/cfsim-crtp" --scenario paper/lemniscate --set object=crazyflie --set run.realtime=1 \
    --set "run.crazyflie_uri=udp://127.0.0.1:$port" >"$WORK/crtp.log" 2>&1 || rc=$?
  [ "$rc" -eq 1 ] || fail_show "cfsim-crtp exited $rc, not 1, when its log blocks were refused"
  expect_in "$WORK/crtp.log" "cfsim-crtp (crazyflie): refusing to fly: udp://127.0.0.1:$port: the Crazyflie refused the creation of log block 0 (errno 12)"
  grep -q ' fly$' "$WORK/events.txt" 2>/dev/null && fail "a setpoint with thrust was sent" || true
}

case_radio() {
  local rc=0
  "$BIN/cfsim-crtp" --scenario paper/lemniscate --set object=crazyflie --set run.realtime=1 \
    --set run.crazyflie_uri=radio://0/80/2M/E7E7E7E7E7 >"$WORK/crtp.log" 2>&1 || rc=$?
  [ "$rc" -eq 1 ] || fail_show "cfsim-crtp exited $rc, not 1, for a radio URI"
  # this machine has no Crazyradio (a build without libusb would say so instead)
  grep -qE "no Crazyradio 0 \(found 0 with USB id 1915:7777\)|this build has no libusb" \
    "$WORK/crtp.log" || fail_show "no clear error for a radio URI without a Crazyradio"
}

case_not_realtime() {
  local rc=0
  "$BIN/cfsim-launch" paper/lemniscate --out "$WORK/run" --set object=crazyflie \
    >"$WORK/launch.log" 2>&1 || rc=$?
  [ "$rc" -ne 0 ] || fail_show "object crazyflie ran without real time"
  expect_in "$WORK/launch.log" "object: crazyflie needs run.realtime = 1 (cfsim-launch --realtime 1), not 0"
}

run_case kill_master case_kill_master
run_case term_launcher case_term_launcher
run_case no_crazyflie case_no_crazyflie
run_case log_refused case_log_refused
run_case radio case_radio
run_case not_realtime case_not_realtime
finish_cases
