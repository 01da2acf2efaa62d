#!/usr/bin/env bash
# Issue 18: `object: crazyflie` with crtp.ext_pos flies the Crazyflie on a motion-capture system,
# the path of a ground station. test_crtp_mocap.sh pose|position:
#   pose: crtp.ext_pos = 2 with the high-level commander (the Crazyflie's position loop flies on
#     the frames);
#   position: crtp.ext_pos = 1 with legacy RPYT setpoints (cfsim's trajectory client closes the
#     position loop over the Crazyflie's estimate, which is then the frames).
# cfsim-fakecf's plant is the room's truth and its --mocap sends frames of it (100 Hz) to
# cfsim-mocap's UDP source, which writes the `mocap` topic (logged) with a 0.3 m origin offset
# in x (a motion-capture frame that is not the world's); cfsim-crtp sends each new frame to the
# Crazyflie as its external pose or position, through a relay (tests/crtp/fw_layout_proxy.py)
# that decodes every packet with the firmware's packed struct layouts, not cfsim's codec.
# firmware/mocap: hover at (0, 0, 0.5).
#  - at connect the host writes stabilizer.estimator = 2 (the Kalman filter, the firmware's only
#    estimator that reads external positions), then kalman.resetEstimation = 1 (the filter
#    starts from the frames), each by its TOC id, and the Crazyflie answers both writes;
#  - every port 6 packet is an external pose of exactly struct CrtpExtPose after the type byte
#    8 (position: an external position of exactly struct CrtpExtPosition), nothing else, nothing
#    malformed; each one is a logged `mocap` sample (position, and the quaternion for a pose, as
#    f32), in the log's order, about 10 ms apart, and nearly all samples are sent when the run's
#    steps were on time (at most 2 % late: a run catching up replaces a frame not yet sent by a
#    newer one);
#  - the flight uses them: the Crazyflie's own estimate (the logged `state`) is the mocap frame
#    (their mean difference within 5 cm: below 0.1 mm on an idle machine, a few cm when a
#    loaded machine makes the legacy loop sway), not the truth 0.3 m away, and it holds the estimate at
#    the target, so the vehicle itself (the frames less the offset) hovers 0.3 m off in x.
# The flight is judged only when the run kept within 300 ms of the wall clock; further behind it
# exits 77 (skipped). crtp.watchdog_s = 1, crtp.data_timeout_s = 5 as in crtp_high_level.
. "$(dirname "$0")/lib.sh"

mode="${1:-pose}"
case "$mode" in
pose) fly=(--set crtp.high_level=1 --set crtp.hl_go_to_s=0.25 --set crtp.ext_pos=2) ;;
position) fly=(--set crtp.ext_pos=1) ;;
*) fail "mode $mode: pose or position" ;;
esac

mocap_port=$(free_port)
relay_flight firmware/mocap --mocap "udp://127.0.0.1:$mocap_port" -- "${fly[@]}" \
  --set "mocap.udp_port=$mocap_port" --set mocap.offset_x_m=0.3
grep -E "cfsim-crtp \(|cfsim-mocap" "$WORK/cf.log" | grep -v " gain "
expect_in "$WORK/cf.log" "stabilizer.estimator = 2 (Kalman)"
"$BIN/cfsim-export" "$WORK/cf" --topic mocap --csv "$WORK/mocap.csv" >/dev/null ||
  fail "export mocap"
"$BIN/cfsim-export" "$WORK/cf" --topic state --csv "$WORK/st.csv" >/dev/null || fail "export state"
steps="$(sed -n 's/.*crazyflie -> [^)]*): \([0-9]*\) steps.*/\1/p' "$WORK/cf.log" | head -n 1)"
late="$(sed -n 's/.*steps late \([0-9]*\),.*/\1/p' "$WORK/cf.log" | head -n 1)"
rc=0
python3 - "$WORK/packets.jsonl" "$WORK/mocap.csv" "$WORK/st.csv" "${behind:-0}" "${steps:-0}" \
  "${late:-0}" "$mode" <<'PY' || rc=$?
import bisect, csv, json, struct, sys
LOADED_BEHIND_MS, OFFSET_X, TARGET = 300, 0.3, (0.0, 0.0, 0.5)
recs = [json.loads(l) for l in open(sys.argv[1])]
up = [r for r in recs if r["dir"] == "up"]
problems = ["%s: %s" % (r["dir"], r["why"]) for r in recs if r["kind"] == "bad"]
# the Kalman filter selected by its TOC id, and the write answered
ids = {r["name"]: r["id"] for r in recs if r["kind"] == "param_item"}
writes = [r for r in up if r["kind"] == "param_write"]
answers = [r for r in recs if r["kind"] == "param_written"]
want = [{"id": ids.get("stabilizer.estimator"), "value": [2]},
        {"id": ids.get("kalman.resetEstimation"), "value": [1]}]
if [{"id": r["id"], "value": r["value"]} for r in writes] != want:
    problems.append("param writes %s, expected only stabilizer.estimator (id %s) = 2, then "
                    "kalman.resetEstimation (id %s) = 1" % (writes, want[0]["id"], want[1]["id"]))
for w, name in zip(want, ("stabilizer.estimator", "kalman.resetEstimation")):
    if not any(r["id"] == w["id"] and r["value"] == w["value"] for r in answers):
        problems.append("the write of %s was not answered" % name)
# every external pose (position) is a logged mocap frame, in order
pose = sys.argv[7] == "pose"
kind, other = ("ext_pose", "ext_position") if pose else ("ext_position", "ext_pose")
poses = [r for r in up if r["kind"] == kind]
if any(r["kind"] == other for r in up):
    problems.append("%s packets sent in %s mode" % (other, sys.argv[7]))
f32 = lambda v: struct.unpack("<f", struct.pack("<f", float(v)))[0]
KEYS = ["pos_x_m", "pos_y_m", "pos_z_m", "quat_x", "quat_y", "quat_z", "quat_w"]
FIELDS = ["x", "y", "z", "qx", "qy", "qz", "qw"][:7 if pose else 3]
mc = list(csv.DictReader(open(sys.argv[2])))
frames = [tuple(f32(r[k]) for k in KEYS[:len(FIELDS)]) for r in mc]
sent = [tuple(r[k] for k in FIELDS) for r in poses]
at, unmatched = 0, 0
for p in sent:  # a subsequence of the log's frames
    look = at
    while look < len(frames) and frames[look] != p:
        look += 1
    if look == len(frames):
        unmatched += 1
    else:
        at = look + 1
print("%d mocap frames logged, %d %s sent, %d not a logged frame in order" % (
    len(frames), len(sent), kind, unmatched))
if unmatched:
    problems.append("%d %s packets are no logged mocap frame in order" % (unmatched, kind))
# a frame not sent yet is replaced by a newer one (the newest is what an estimator wants): on
# time, nearly every frame goes out; a run catching up (late steps back to back) sends fewer
steps, late = int(sys.argv[5]), int(sys.argv[6])
if late <= 0.02 * steps and len(sent) < 0.95 * len(frames):
    problems.append("only %d of %d mocap frames were sent" % (len(sent), len(frames)))
if late > 0.02 * steps:
    print("frames sent not judged: %d of %d steps were late (catching up)" % (late, steps))
gaps = sorted(b["t"] - a["t"] for a, b in zip(poses, poses[1:]))
median = gaps[len(gaps) // 2] if gaps else 0
print("%s packets %.1f ms apart (median)" % (kind, 1e3 * median))
if not 0.008 <= median <= 0.012:
    problems.append("%s packets %.1f ms apart, the frames are 10 ms apart" % (kind, 1e3 * median))
# the flight: the estimate is the frame, the vehicle hovers the offset away from the target
st = list(csv.DictReader(open(sys.argv[3])))
mt = [float(r["time_s"]) for r in mc]
def frame_at(t, k):
    return float(mc[max(bisect.bisect_right(mt, t) - 1, 0)][KEYS[k]])
hover = [r for r in st if float(r["time_s"]) >= 3.0]
judged = float(sys.argv[4]) <= LOADED_BEHIND_MS
for k in range(3):
    est = [float(r["pos_%s_m" % "xyz"[k]]) for r in hover]
    fr = [frame_at(float(r["time_s"]), k) for r in hover]
    truth = [f - (OFFSET_X if k == 0 else 0.0) for f in fr]
    # the mean difference: the two reach the log by different paths (the Crazyflie's log
    # data, the frames' topic), so a vehicle in motion differs by its speed times their lags
    d = sum(a - b for a, b in zip(est, fr)) / len(est)
    rms = (sum((a - b) ** 2 for a, b in zip(est, fr)) / len(est)) ** 0.5
    m_est, m_truth = sum(est) / len(est), sum(truth) / len(truth)
    print("%s: estimate %.3f m (target %.2f), estimate - frame %.4f m mean (RMS %.4f), "
          "vehicle %.3f m" % ("xyz"[k], m_est, TARGET[k], d, rms, m_truth))
    if judged and abs(d) > 0.05:  # 0.3 m if the estimate were the truth
        problems.append("%s: the estimate is not the motion-capture frame" % "xyz"[k])
    if judged and abs(m_est - TARGET[k]) > 0.05:
        problems.append("%s: the estimate does not hold the target" % "xyz"[k])
    if judged and abs(m_truth - (TARGET[k] - (OFFSET_X if k == 0 else 0.0))) > 0.05:
        problems.append("%s: the vehicle is not where the frames put it" % "xyz"[k])
if not judged:
    print("flight not judged: the run fell behind the wall clock by up to %s ms" % sys.argv[4])
for p in problems:
    print("PROBLEM:", p)
sys.exit(1 if problems else (0 if judged else 77))
PY
exit_judged "$rc" "motion capture through the gateway (the flight)"
