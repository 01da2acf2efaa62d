#!/usr/bin/env bash
# Issue 6, real time: paper/lemniscate with the controller on a free-running cfsim-device,
# paced to the wall clock (--realtime 1), flies the lemniscate: its x, z and pitch error
# statistics against the ODE lemniscate (cfsim-compare --csv) are those of the all-DDS
# white-box run within 10% (mean and std). The maxima are printed too; they are bounded at 50%
# only: each is one sample of the take-off transient (t < 0.2 s), where a single mixer or
# attitude step taken a period late -- what free running means -- moves the peak by 10-40%.
. "$(dirname "$0")/lib.sh"

port=$(free_port)
start device "$BIN/cfsim-device" --role controller --listen "udp://127.0.0.1:$port" --sessions 1
"$BIN/cfsim-launch" paper/lemniscate --realtime 1 --out "$WORK/rt" --set run.lease_s=1 \
  --set run.gateway_for=controller --set "run.gateway_device=udp://127.0.0.1:$port" \
  >"$WORK/rt.log" 2>&1 || fail_show "the real-time gateway run failed"
wait_gone "$PID_device" 5000 || fail_show "the device did not end after its session"
"$BIN/cfsim-launch" paper/lemniscate --out "$WORK/dds" >"$WORK/dds.log" 2>&1 ||
  fail_show "the all-DDS run failed"
"$BIN/cfsim-launch" paper/lemniscate --set object=ode --out "$WORK/ode" >"$WORK/ode.log" 2>&1 ||
  fail_show "the ODE run failed"

grep -F "cfsim-gateway (" "$WORK/rt.log"
grep -F "task '" "$WORK/device.log"
expect_in "$WORK/rt.log" "cfsim-gateway (controller -> udp://127.0.0.1:$port, real time x1): 4253 inputs sent"
# paced: 12.5 s of flight take 12.5 s
python3 - "$WORK/rt/summary.json" <<'EOF' || fail_show "the real-time run was not paced"
import json, sys
s = json.load(open(sys.argv[1]))
print("real-time run: %.2f s simulated in %.2f s" % (s["sim_time_s"], s["wall_time_s"]))
sys.exit(0 if s["wall_time_s"] >= 0.99 * s["sim_time_s"] else 1)
EOF

"$BIN/cfsim-compare" "$WORK/rt" "$WORK/ode" --csv >"$WORK/rt.csv" || fail "compare rt"
"$BIN/cfsim-compare" "$WORK/dds" "$WORK/ode" --csv >"$WORK/dds.csv" || fail "compare dds"
python3 - "$WORK/dds.csv" "$WORK/rt.csv" <<'EOF' || fail_show "real-time statistics are off"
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
EOF
