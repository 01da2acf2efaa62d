#!/usr/bin/env bash
# Issue 18: `object: crazyflie` with crtp.high_level = 1 flies the Crazyflie through its
# high-level commander: every new Setpoint target (and yaw) goes out as a go_to (v2) that the
# Crazyflie's planner flies with its own position controller. Against cfsim-fakecf (the
# cf2firmware model), through a relay (tests/crtp/fw_layout_proxy.py) that decodes every packet
# with the firmware's packed struct layouts, not cfsim's codec:
#  - the host sent only go_to_2 and stop commands of exactly the firmware's struct sizes, with
#    group mask 0 (all), absolute, smooth, the configured duration; no legacy setpoint with
#    thrust (it would outrank the high-level commander); the generic stop at the end;
#  - every command was answered [cmd, ., ., 0];
#  - the go_to points are the run's logged Setpoint targets (as f32), and the yaw its yaw;
#  - the vehicle flew the figure eight: x and y follow the target (correlation > 0.98) within
#    0.08 m RMS at the best lag in 0..1 s, z within 0.08 m RMS (the firmware's PID position
#    loop has no velocity feed-forward, so it lags the target; the lag and errors are printed).
# The tracking is judged only when the run kept within 300 ms of the wall clock (printed; it
# tracked within the bounds at 271 ms behind); a run further behind exits 77 (skipped).
# crtp.watchdog_s = 1, crtp.data_timeout_s = 5: a stalled machine must not turn this into a test of the watchdog (which
# sends the high-level stop in this mode, motors off as zero thrust is in the legacy one).
. "$(dirname "$0")/lib.sh"

relay_flight firmware/figure_eight -- --set crtp.high_level=1 --set crtp.hl_go_to_s=0.25
grep -F "cfsim-crtp (" "$WORK/cf.log" | grep -v " gain "
expect_in "$WORK/cf.log" "(refused 0,"
"$BIN/cfsim-export" "$WORK/cf" --topic setpoint --csv "$WORK/sp.csv" >/dev/null ||
  fail "export setpoint"
"$BIN/cfsim-export" "$WORK/cf" --topic state --csv "$WORK/st.csv" >/dev/null || fail "export state"
rc=0
python3 - "$WORK/packets.jsonl" "$WORK/sp.csv" "$WORK/st.csv" "${behind:-0}" <<'PY' || rc=$?
import bisect, csv, json, math, struct, sys
LOADED_BEHIND_MS = 300
recs = [json.loads(l) for l in open(sys.argv[1])]
bad = [r for r in recs if r["kind"] == "bad"]
up = [r for r in recs if r["dir"] == "up"]
go = [r for r in up if r["kind"] == "go_to_2"]
stops = [r for r in up if r["kind"] == "stop"]
answers = [r for r in recs if r["kind"] == "hl_answer"]
thrust = [r for r in up if r["kind"] == "rpyt" and r["thrust"] > 0]
print("host sent %d go_to_2, %d high-level stops, %d legacy with thrust, %d generic stops; "
      "%d answers" % (len(go), len(stops), len(thrust),
                      sum(r["kind"] == "stop_setpoint" for r in up), len(answers)))
problems = ["%s: %s" % (r["dir"], r["why"]) for r in bad]
if len(go) < 100:
    problems.append("only %d go_to packets" % len(go))
for r in go:
    if (r["group_mask"], r["relative"], r["linear"]) != (0, 0, 0) or abs(r["duration"] - 0.25) > 1e-6:
        problems.append("go_to with mask/relative/linear/duration %s" % r)
        break
if thrust:
    problems.append("%d legacy setpoints with thrust" % len(thrust))
if not any(r["kind"] == "stop_setpoint" for r in up):
    problems.append("no generic stop at the end")
if any(r["result"] != 0 for r in answers) or len(answers) < len(go):
    problems.append("answers: %d of %d commands, results %s" % (
        len(answers), len(go) + len(stops), sorted({r["result"] for r in answers})))
# every go_to point is a Setpoint target of the run, as f32, with its yaw
f32 = lambda v: struct.unpack("<f", struct.pack("<f", float(v)))[0]
sp = list(csv.DictReader(open(sys.argv[2])))
targets = {(f32(r["target_pos_x_m"]), f32(r["target_pos_y_m"]), f32(r["target_pos_z_m"]),
            f32(math.radians(float(r["yaw_deg"])))) for r in sp}
missing = [r for r in go if (r["x"], r["y"], r["z"], r["yaw"]) not in targets]
if missing:
    problems.append("%d go_to points are no Setpoint target of the run, e.g. %s" % (
        len(missing), missing[0]))
# the flight follows the target, with the lag of the firmware's position loop: the best lag in
# 0..1 s for each axis, and the error at it
st = list(csv.DictReader(open(sys.argv[3])))
spt = [float(r["time_s"]) for r in sp]
def target(t, k):
    return float(sp[max(bisect.bisect_right(spt, t) - 1, 0)]["target_pos_%s_m" % "xyz"[k]])
def fit(k, lag):
    a, b = [], []
    for r in st:
        t = float(r["time_s"])
        if t >= 1.5:
            a.append(float(r["pos_%s_m" % "xyz"[k]]))
            b.append(target(t - lag, k))
    ma, mb = sum(a) / len(a), sum(b) / len(b)
    cov = sum((x - ma) * (y - mb) for x, y in zip(a, b))
    va = sum((x - ma) ** 2 for x in a); vb = sum((y - mb) ** 2 for y in b)
    rms = math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)) / len(a))
    return (cov / math.sqrt(va * vb) if va > 0 and vb > 0 else 0.0), rms
# a run that fell behind the wall clock (a stalled machine) flew a different loop: its tracking
# is printed, not judged; the packets above are judged whatever the load
judged = float(sys.argv[4]) <= LOADED_BEHIND_MS
for k in range(3):
    best = max((fit(k, 0.05 * i) + (0.05 * i,) for i in range(21)), key=lambda f: f[0])
    print("%s: correlation %.3f, RMS %.3f m with the target %.2f s earlier (at no lag: %.3f, "
          "%.3f m)" % (("xyz"[k],) + best[:1] + best[1:2] + best[2:] + fit(k, 0.0)))
    if judged and k < 2 and (best[0] < 0.98 or best[1] > 0.08):
        problems.append("%s does not follow the target" % "xyz"[k])
    if judged and k == 2 and best[1] > 0.08:
        problems.append("z strays from the target")
if not judged:
    print("tracking not judged: the run fell behind the wall clock by up to %s ms" % sys.argv[4])
for p in problems:
    print("PROBLEM:", p)
# 77 (ctest: skipped, never passed): the packets were right but the flight was not judged
sys.exit(1 if problems else (0 if judged else 77))
PY
exit_judged "$rc" "the high-level path (the tracking)"
