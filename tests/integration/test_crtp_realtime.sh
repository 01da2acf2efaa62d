#!/usr/bin/env bash
# Issue 6, the CRTP object: paper/lemniscate with `object: crazyflie` flies cfsim-fakecf (a
# Crazyflie stand-in on a loopback UDP port, running the white-box model in real time) over
# CRTP, paced to the wall clock. The run completes, the connection printed the gains read from
# the param TOC, and its x, z and pitch error statistics against the ODE lemniscate
# (cfsim-compare --csv) are those of the all-DDS white-box run within 15% (mean and std); the
# maxima (one sample of the take-off transient) within 50%, as for the generic gateway's
# real-time test. 15% rather than the gateway's 10%: on top of free running, this loop adds
# the CRTP link's own latency -- the pose is the latest 100 Hz log packet (up to 10 ms old) and
# the setpoint reaches the model at the next 100 Hz send -- which the lockstep run does not have.
# crtp.max_tilt_deg = 30, the trajectory's own pitch limit (trajectory.pitch_max): the object's
# default 20 deg (the firmware's rLimit/pLimit) clamps the take-off transient, and this test
# compares the loop, not a different limit.
. "$(dirname "$0")/lib.sh"

port=$(python3 -c 'import socket; s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
start fakecf "$BIN/cfsim-fakecf" --listen "udp://127.0.0.1:$port" --scenario paper/lemniscate \
  --events "$WORK/events.txt" --max-seconds 60
"$BIN/cfsim-launch" paper/lemniscate --realtime 1 --out "$WORK/cf" --set run.lease_s=1 \
  --set object=crazyflie --set "run.crazyflie_uri=udp://127.0.0.1:$port" \
  --set crtp.max_tilt_deg=30 \
  >"$WORK/cf.log" 2>&1 || fail_show "the real-time crazyflie run failed"
wait_gone "$PID_fakecf" 5000 || fail_show "the fakecf did not end after the stop setpoint"
"$BIN/cfsim-launch" paper/lemniscate --out "$WORK/dds" >"$WORK/dds.log" 2>&1 ||
  fail_show "the all-DDS run failed"
"$BIN/cfsim-launch" paper/lemniscate --set object=ode --out "$WORK/ode" >"$WORK/ode.log" 2>&1 ||
  fail_show "the ODE run failed"

grep -F "cfsim-crtp (" "$WORK/cf.log"
cat "$WORK/fakecf.log"
expect_in "$WORK/cf.log" "cfsim-crtp (crazyflie): connected to udp://127.0.0.1:$port: log TOC 16 variables"
expect_in "$WORK/cf.log" "cfsim-crtp (crazyflie): gain pid_attitude.roll_kp = "
expect_in "$WORK/fakecf.log" "cfsim-fakecf: flight over (stop setpoint)"
expect_in "$WORK/fakecf.log" "setpoints with thrust after the stop 0"
for e in unlock fly zero_thrust stop; do
  grep -q " $e\$" "$WORK/events.txt" || fail_show "the fakecf saw no '$e' event"
done
python3 - "$WORK/cf/summary.json" <<'PY' || fail_show "the crazyflie run was not paced or not complete"
import json, sys
s = json.load(open(sys.argv[1]))
print("crazyflie run: %.2f s simulated in %.2f s, exit %s" % (s["sim_time_s"], s["wall_time_s"], s["exit"]))
sys.exit(0 if s["exit"] == "completed" and s["wall_time_s"] >= 0.99 * s["sim_time_s"] else 1)
PY

"$BIN/cfsim-compare" "$WORK/cf" "$WORK/ode" --csv >"$WORK/cf.csv" || fail "compare crazyflie"
"$BIN/cfsim-compare" "$WORK/dds" "$WORK/ode" --csv >"$WORK/dds.csv" || fail "compare dds"
python3 - "$WORK/dds.csv" "$WORK/cf.csv" <<'PY' || fail_show "the crazyflie run's statistics are off"
import csv, sys
ref = {r["quantity"]: r for r in csv.DictReader(open(sys.argv[1]))}
got = {r["quantity"]: r for r in csv.DictReader(open(sys.argv[2]))}
bad = []
print("%-6s %-11s %12s %12s %8s" % ("", "", "all-DDS", "crazyflie", "diff"))
for q in ("x", "z", "pitch"):
    for stat, limit in (("max_signed", 0.5), ("mean_abs", 0.15), ("std_abs", 0.15)):
        a, b = float(ref[q][stat]), float(got[q][stat])
        d = (b - a) / abs(a)
        mark = "" if abs(d) <= limit else "  <-- beyond %d%%" % (100 * limit)
        print("%-6s %-11s %12.6g %12.6g %+7.1f%%%s" % (q, stat, a, b, 100 * d, mark))
        if mark:
            bad.append("%s %s" % (q, stat))
sys.exit(1 if bad else 0)
PY
