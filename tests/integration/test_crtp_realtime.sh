#!/usr/bin/env bash
# Issue 6, the CRTP object: paper/lemniscate with `object: crazyflie` flies cfsim-fakecf (a
# Crazyflie stand-in on a loopback UDP port, running the white-box model in real time) over
# CRTP, paced to the wall clock. The run completes, the connection printed the gains read from
# the param TOC, and its x, z and pitch error statistics against the ODE lemniscate
# (cfsim-compare --csv) are those of the all-DDS white-box run within the bounds below; the
# maxima (one sample of the take-off transient) within 50%, as for the generic gateway's
# real-time test.
#
# Why not 15% for the mean and std: the loop carries the Crazyflie's log period, which the
# lockstep run does not have. The trajectory's position loop acts on the latest 100 Hz log
# packet, 0..10 ms old at the stamp cfsim-crtp publishes it with (measured mean 3.8-5.6 ms;
# cflib's START sets the period in 10 ms units, a real Crazyflie streams the same way). What is
# not intrinsic was cut and is printed at each run (cfsim-crtp's "latency:" line): the 400 Hz
# task takes a new Setpoint 0.83 ms after its stamp (mean, simulated; checked below: at most
# one task period) and sends it at once, 1.4-2.0 ms after its stamp's wall time; the fakecf
# runs a model step 0.1-0.4 ms after its wall time and sends log data as soon after the step it
# is of (means). Measured on 2 shared cores (uptime load 2.9-4.4):
#  - the same flight with the fakecf streaming the log every 2 ms (--log-period-ms 2, a
#    measurement aid): x, z, pitch mean and std within 6% of the white-box run (3 runs:
#    x +0.5/+1.1, -0.8/+0.3, -0.2/-0.5 %; z -1.5/-2.1, -3.1/-1.0, -4.1/-5.9 %; pitch
#    -3.0/-5.3, -3.5/-4.5, -3.2/-3.6 %): the CRTP path adds nothing but the log period;
#  - replaying the white-box run's own State through a 10 ms sample-and-hold at every phase
#    (the recording alone, no loop) changes x and pitch by < 2 %, z std by -8 %;
#  - so the rest is the loop acting on ~5 ms older positions. With the 10 ms log (8 runs):
#    x mean +3.6..+23.8 %, std +15.8..+30.0 %; pitch mean +8.1..+22.4 %, std +7.5..+27.3 %;
#    z mean -29.4..-17.3 %, std -16.4..+8.9 % (z's white-box error is a slow 2-6 cm bias below
#    the ODE, which the extra delay makes smaller). The highest values came from runs the
#    machine stalled for 40-90 ms ("behind the wall clock at most", printed on failure).
# Bounds: x and pitch mean/std -15..+35 %, z mean/std -40..+25 %. Before this, the 100 Hz task
# with its setpoint waiting for the stream measured x +30..+41 %, std +33..+48 %, pitch
# +36..+39 %, std +33..+59 %; the check on the Setpoint's pick-up is what fails that reliably.
# The time-master's real-time window floor (0.32 s) matters here: with the 80 ms that 32
# periods of 400 Hz give, a late-starting participant stalled the run ~118 ms at 0.08 s while
# the Crazyflie flew (zero thrust by the watchdog at take-off; z mean -45 %).
# crtp.max_tilt_deg = 30, the trajectory's own pitch limit (trajectory.pitch_max): the object's
# default 20 deg (the firmware's rLimit/pLimit) clamps the take-off transient, and this test
# compares the loop, not a different limit.
. "$(dirname "$0")/lib.sh"

# A loaded machine (the load average above the number of cores, and the flight fell behind the
# wall clock by more than LOADED_BEHIND_MS) makes the statistics say nothing about the loop: that
# flight is reported as measured on a loaded machine and flown again (at most ATTEMPTS times);
# if no flight could be judged, the test says so and exits 77 (ctest: skipped, not passed).
# Out of the bounds on a machine that is not loaded fails (a slow loop falls behind there too).
# The checks that do not depend on the wall clock (the run completes, the Setpoint pick-up in
# simulated time, the fakecf's events) apply to every flight.
LOADED_BEHIND_MS=5
ATTEMPTS=3
"$BIN/cfsim-launch" paper/lemniscate --out "$WORK/dds" >"$WORK/dds.log" 2>&1 ||
  fail_show "the all-DDS run failed"
"$BIN/cfsim-launch" paper/lemniscate --set object=ode --out "$WORK/ode" >"$WORK/ode.log" 2>&1 ||
  fail_show "the ODE run failed"

# fly: one real-time flight against a fresh fakecf into $WORK/cf
fly() {
rm -rf "$WORK/cf" "$WORK/events.txt"
port=$(free_port)
start fakecf "$BIN/cfsim-fakecf" --listen "udp://127.0.0.1:$port" --scenario paper/lemniscate \
  --events "$WORK/events.txt" --max-seconds 60
"$BIN/cfsim-launch" paper/lemniscate --realtime 1 --out "$WORK/cf" --set run.lease_s=1 \
  --set object=crazyflie --set "run.crazyflie_uri=udp://127.0.0.1:$port" \
  --set crtp.max_tilt_deg=30 \
  >"$WORK/cf.log" 2>&1 || fail_show "the real-time crazyflie run failed"
wait_gone "$PID_fakecf" 5000 || fail_show "the fakecf did not end after the stop setpoint"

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

}

# judge: the statistics of $WORK/cf against the all-DDS run (status 0 within the bounds)
judge() {
"$BIN/cfsim-compare" "$WORK/cf" "$WORK/ode" --csv >"$WORK/cf.csv" || fail "compare crazyflie"
"$BIN/cfsim-compare" "$WORK/dds" "$WORK/ode" --csv >"$WORK/dds.csv" || fail "compare dds"
grep -F "latency:" "$WORK/cf.log" || fail_show "cfsim-crtp printed no latencies"
python3 - "$WORK/dds.csv" "$WORK/cf.csv" "$WORK/cf.log" <<'PY'
import csv, re, sys
ref = {r["quantity"]: r for r in csv.DictReader(open(sys.argv[1]))}
got = {r["quantity"]: r for r in csv.DictReader(open(sys.argv[2]))}
# (low, high) of (crazyflie - all-DDS) / all-DDS; see the header for where they come from
bounds = {"max_signed": (-0.5, 0.5)}
mean_std = {"x": (-0.15, 0.35), "pitch": (-0.15, 0.35), "z": (-0.40, 0.25)}
bad = []
log = open(sys.argv[3]).read()
# a new Setpoint is taken at the task's next step: within one 400 Hz period (simulated time)
m = re.search(r"a new Setpoint taken ([0-9.]+) ms after its stamp \(simulated; max ([0-9.]+)\)", log)
if not m or float(m.group(2)) > 2.5 + 1e-6:
    bad.append("setpoint pick-up (%s)" % (m.group(0) if m else "no latency line"))
print("%-6s %-11s %12s %12s %8s" % ("", "", "all-DDS", "crazyflie", "diff"))
for q in ("x", "z", "pitch"):
    for stat in ("max_signed", "mean_abs", "std_abs"):
        lo, hi = bounds.get(stat, mean_std[q])
        a, b = float(ref[q][stat]), float(got[q][stat])
        d = (b - a) / abs(a)
        mark = "" if lo <= d <= hi else "  <-- outside %+d..%+d%%" % (100 * lo, 100 * hi)
        print("%-6s %-11s %12.6g %12.6g %+7.1f%%%s" % (q, stat, a, b, 100 * d, mark))
        if mark:
            bad.append("%s %s" % (q, stat))
if bad:
    m = re.search(r"behind the wall clock at most ([0-9.]+ ms \(at [0-9.]+ s\))", log)
    print("outside the bounds: %s; the run fell behind the wall clock by at most %s (a stalled "
          "machine shows here)" % (", ".join(bad), m.group(1) if m else "?"))
sys.exit(1 if bad else 0)
PY
}

behind_ms() { sed -n 's/.*behind the wall clock at most \([0-9.]*\) ms.*/\1/p' "$WORK/cf.log" | head -n 1; }

for ((attempt = 1; attempt <= ATTEMPTS; attempt++)); do
  fly
  behind="$(behind_ms)"
  late=$(awk -v b="${behind:-0}" -v l="$LOADED_BEHIND_MS" 'BEGIN { print (b > l) ? 1 : 0 }')
  if [ "$late" -eq 1 ] && machine_loaded; then
    echo "flight $attempt: behind the wall clock by up to $behind ms on a loaded machine (load average $(cut -d' ' -f1 /proc/loadavg), $(nproc) cores): not judged"
    judge || true
    continue
  fi
  judge || fail_show "the crazyflie run's statistics are off (flight $attempt: behind the wall clock by at most $behind ms, load average $(cut -d' ' -f1 /proc/loadavg) on $(nproc) cores)"
  echo "flight $attempt: within the bounds, behind the wall clock by at most $behind ms"
  exit 0
done
echo "NOT JUDGED: every one of $ATTEMPTS flights ran on a loaded machine (behind the wall clock by more than $LOADED_BEHIND_MS ms, load average above $(nproc)); the statistics say nothing about the loop there"
exit 77
