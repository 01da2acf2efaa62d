#!/usr/bin/env bash
# Issue 6, real time: paper/lemniscate with the controller on a free-running cfsim-device,
# paced to the wall clock (--realtime 1), flies the lemniscate: its x, z and pitch error
# statistics against the ODE lemniscate (cfsim-compare --csv) are those of the all-DDS
# white-box run within 10% (mean and std). The maxima are printed too; they are bounded at 50%
# only: each is one sample of the take-off transient (t < 0.2 s), where a single mixer or
# attitude step taken a period late -- what free running means -- moves the peak by 10-40%.
#
# Every flight is first asked whether the device is slow: it counts the answers that took it
# over 0.5 ms to make and send, its waits for a CPU (runnable, not running: the kernel's
# schedstat) not counted. More than LATE_MAX_PERCENT of them fails the test, whatever the
# statistics: a device holding every answer 2 ms still flies within the bounds (pitch max
# -10 %, the rest within 3 %), so the statistics alone would not catch it.
# Otherwise a flight within the bounds passes, however late its answers came (once in the
# suite: 1245 of 4253 outputs from late answers, 34 of them after a wait of the device, every
# statistic within 0.1 %: the delays were the gateway's and the loopback's). A flight off the
# bounds can be the machine's doing, though: an output from a late answer is a controller step
# applied a period (or more) late, a different loop. So a flight off the bounds fails when its
# answers came in time: at most LATE_MAX_PERCENT of its outputs came from late answers (the
# gateway's count) and at most LATE_MAX_PERCENT of the device's steps ran on the inputs of the
# step before (the device's count). A later flight off the bounds is one of two things:
#  - the machine made it late: it kept the device waiting for a CPU before at least
#    LOADED_MIN_PERCENT of its answers, and those answers plus the device's steps on old inputs
#    (inputs the loaded run sent late) account for all but at most UNEXPLAINED_MAX_PERCENT of
#    the outputs. Such a flight is printed, not judged, and flown again (at most ATTEMPTS
#    times); if none could be judged the test says so and exits 77 (ctest: skipped, never
#    passed). Not all of a loaded machine's late answers show as a wait of the device (the
#    gateway waits too, and the loopback slows), hence the margin (measured: up to 17 % of the
#    outputs at load 5-35);
#  - else the gateway or the loopback is slow, and the test fails.
# Measured on 2 shared cores at load 4-9 (diff against the all-DDS run): flights with up to 12 %
# of the outputs from late answers had pitch max -10..+22 %; the one that failed the suite at
# load 2-3 had 38 % and +59.8 %; the means and stds stayed within 8 % throughout.
# The checks that do not depend on the wall clock (the run completes with every input sent,
# paced) apply to every flight.
. "$(dirname "$0")/lib.sh"

LATE_MAX_PERCENT=5
LOADED_MIN_PERCENT=1
UNEXPLAINED_MAX_PERCENT=50
ATTEMPTS=3

"$BIN/cfsim-launch" paper/lemniscate --out "$WORK/dds" >"$WORK/dds.log" 2>&1 ||
  fail_show "the all-DDS run failed"
"$BIN/cfsim-launch" paper/lemniscate --set object=ode --out "$WORK/ode" >"$WORK/ode.log" 2>&1 ||
  fail_show "the ODE run failed"
"$BIN/cfsim-compare" "$WORK/dds" "$WORK/ode" --csv >"$WORK/dds.csv" || fail "compare dds"

# fly: one real-time flight through the gateway to a fresh device into $WORK/rt
fly() {
  rm -rf "$WORK/rt"
  local port
  port=$(free_port)
  start device "$BIN/cfsim-device" --role controller --listen "udp://127.0.0.1:$port" --sessions 1
  "$BIN/cfsim-launch" paper/lemniscate --realtime 1 --out "$WORK/rt" --set run.lease_s=1 \
    --set run.gateway_for=controller --set "run.gateway_device=udp://127.0.0.1:$port" \
    >"$WORK/rt.log" 2>&1 || fail_show "the real-time gateway run failed"
  wait_gone "$PID_device" 20000 || fail_show "the device did not end after its session"
  grep -F "cfsim-gateway (" "$WORK/rt.log"
  grep -F "task '" "$WORK/device.log"
  grep -F "waited for a CPU" "$WORK/device.log" || echo "(the device did not say how long it waited for a CPU)"
  expect_in "$WORK/rt.log" "cfsim-gateway (controller -> udp://127.0.0.1:$port, real time x1): 4253 inputs sent"
  # paced: 12.5 s of flight take 12.5 s
  python3 - "$WORK/rt/summary.json" <<'PY' || fail_show "the real-time run was not paced"
import json, sys
s = json.load(open(sys.argv[1]))
print("real-time run: %.2f s simulated in %.2f s" % (s["sim_time_s"], s["wall_time_s"]))
sys.exit(0 if s["wall_time_s"] >= 0.99 * s["sim_time_s"] else 1)
PY
}

# timeliness: prints "in_time|loaded|slow" and why, from the gateway's and the device's counts
timeliness() {
  python3 - "$WORK/rt.log" "$WORK/device.log" "$LATE_MAX_PERCENT" "$LOADED_MIN_PERCENT" \
    "$UNEXPLAINED_MAX_PERCENT" "$(nproc)" <<'PY'
import os, re, sys
gw, dev = open(sys.argv[1]).read(), open(sys.argv[2]).read()
late_max, loaded_min, unexplained_max = (float(a) for a in sys.argv[3:6])
cores = int(sys.argv[6])
outputs = int(re.search(r"real time x1\): (\d+) inputs sent", gw).group(1))
late = int(re.search(r"outputs from late answers (\d+)", gw).group(1))
steps = re.findall(r"task '\w+': (\d+) steps on new inputs, (\d+) on those of the step before", dev)
old = sum(int(b) for a, b in steps)
all_steps = sum(int(a) + int(b) for a, b in steps)
m = re.search(r"(\d+) of (\d+) answers made after a wait of more than", dev)
slow = re.search(r"(\d+) of (\d+) answers took over [0-9.]+ ms to make and send", dev)
why = "%d of %d outputs from late answers, %d of %d device steps on old inputs" % (
    late, outputs, old, all_steps)
pct = lambda n, of: 100.0 * n / max(of, 1)
if not slow:
    print("slow", why + "; the device did not say how long its answers took to make")
elif pct(int(slow.group(1)), int(slow.group(2))) > late_max:
    print("slow", why + "; %s of %s answers took the device over 0.5 ms to make and send, "
          "waits for a CPU not counted" % (slow.group(1), slow.group(2)))
elif pct(late, outputs) <= late_max and pct(old, all_steps) <= late_max:
    print("in_time", why)
elif not m:  # no schedstat: the load average is all there is to go by
    load = os.getloadavg()[0]
    print("loaded" if load > cores else "unexplained", why + "; the device did not say how "
          "long it waited for a CPU (no schedstat), load average %.1f on %d cores" % (load, cores))
else:
    waited, answers = int(m.group(1)), int(m.group(2))
    why += "; %d of %d answers made after waiting for a CPU, %d late outputs not accounted " \
        "for by those" % (waited, answers, max(late - waited - old, 0))
    unexplained = late - waited - old
    loaded = pct(waited, answers) >= loaded_min and pct(unexplained, outputs) <= unexplained_max
    print("loaded" if loaded else "unexplained", why)
PY
}

# judge: the statistics of $WORK/rt against the all-DDS run's (status 0 within the bounds)
judge() {
  "$BIN/cfsim-compare" "$WORK/rt" "$WORK/ode" --csv >"$WORK/rt.csv" || fail "compare rt"
  python3 - "$WORK/dds.csv" "$WORK/rt.csv" <<'PY'
import csv, sys
ref = {r["quantity"]: r for r in csv.DictReader(open(sys.argv[1]))}
got = {r["quantity"]: r for r in csv.DictReader(open(sys.argv[2]))}
bad = []
print("%-6s %-11s %12s %12s %8s" % ("", "", "all-DDS", "real time", "diff"))
for q in ("x", "z", "pitch"):
    for stat, limit in (("max_signed", 0.5), ("mean_abs", 0.1), ("std_abs", 0.1)):
        a, b = float(ref[q][stat]), float(got[q][stat])
        d = (b - a) / abs(a)
        mark = "" if abs(d) <= limit else "  <-- beyond %d%%" % (100 * limit)
        print("%-6s %-11s %12.6g %12.6g %+7.1f%%%s" % (q, stat, a, b, 100 * d, mark))
        if mark:
            bad.append("%s %s" % (q, stat))
sys.exit(1 if bad else 0)
PY
}

for ((attempt = 1; attempt <= ATTEMPTS; attempt++)); do
  fly
  read -r verdict why <<<"$(timeliness)"
  grep -F "to make and send" "$WORK/device.log" || true
  if [ "$verdict" = slow ]; then
    judge || true
    fail_show "the device is slow to answer (flight $attempt: $why)"
  fi
  if judge; then
    # within the bounds: what the test claims holds, however late the answers came
    echo "flight $attempt: within the bounds ($verdict); $why"
    exit 0
  fi
  case "$verdict" in
  in_time)
    fail_show "the real-time statistics are off (flight $attempt: $why)"
    ;;
  loaded)
    echo "flight $attempt: off the bounds with answers late on a loaded machine, not judged: $why"
    ;;
  *)
    fail_show "the statistics are off and the device's answers came late, more than the machine's waits account for: the gateway or the loopback is slow (flight $attempt: $why)"
    ;;
  esac
done
echo "NOT JUDGED: in each of $ATTEMPTS flights the statistics were off with more than $LATE_MAX_PERCENT % of the answers late because the machine kept the device waiting for a CPU (a loaded machine); the statistics say nothing about the loop there"
exit 77
