#!/usr/bin/env bash
# Issue 8: the cf2-firmware profile as lockstep processes (fw_plant, fw_imu, Mahony, the
# firmware's PIDs and mixer, the position client), every built-in firmware/* scenario:
#  - firmware/hover: every 240 Hz row after 5 s within 2 cm of (0, 0, 0.5), with IMU noise;
#    the same seed twice gives byte-identical logs, run.seed=2 a different one; --fused gives
#    the distributed log byte for byte
#  - every firmware scenario completes, its log has no NaN, |roll| and |pitch| stay below 30 deg
#    (the position loop asks for 20 at most), and the yaw step settles within 5 deg of 90.
. "$(dirname "$0")/lib.sh"

# check CSV MODE: the exported rows (time_s,x,y,z,roll_deg,pitch_deg,yaw_deg) against MODE.
check() {
  python3 - "$1" "$2" <<'PY'
import csv, math, sys
path, mode = sys.argv[1], sys.argv[2]
rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(path))]
if len(rows) < 100:
    sys.exit(f"{path}: only {len(rows)} rows")
bad = [r for r in rows if not all(math.isfinite(v) for v in r.values())]
if bad:
    sys.exit(f"{path}: non-finite row at t = {bad[0]['time_s']}")
tilt = max(max(abs(r["roll_deg"]), abs(r["pitch_deg"])) for r in rows)
if tilt >= 30.0:
    sys.exit(f"{path}: |roll| or |pitch| reached {tilt:.2f} deg")
msg = f"{len(rows)} rows, max |roll|,|pitch| {tilt:.2f} deg"
if mode == "hover":
    late = [r for r in rows if r["time_s"] >= 5.0]
    err = max(math.dist((r["x"], r["y"], r["z"]), (0.0, 0.0, 0.5)) for r in late)
    if not late or err >= 0.02:
        sys.exit(f"{path}: hover error after 5 s {err:.4f} m (>= 0.02)")
    msg += f", hover error after 5 s {err * 1000:.2f} mm over {len(late)} rows"
elif mode == "yaw_step":
    late = [r for r in rows if r["time_s"] >= 3.0]
    err = max(abs((r["yaw_deg"] - 90.0 + 180.0) % 360.0 - 180.0) for r in late)
    if err >= 5.0:
        sys.exit(f"{path}: yaw after 3 s off the 90 deg step by {err:.2f} deg")
    msg += f", yaw error after 3 s {err:.2f} deg"
print(msg)
PY
}

# run NAME TAG [ARGS...]: launch firmware/NAME, export its rows, check the log has no NaN.
run() {
  local name="$1" tag="$2"; shift 2
  "$BIN/cfsim-launch" "firmware/$name" --out "$WORK/$tag" "$@" >"$WORK/$tag.out" 2>&1 \
    || { cat "$WORK/$tag.out" >&2; fail "firmware/$name ($tag) did not complete"; }
  grep -q '"exit": "completed"' "$WORK/$tag/summary.json" || fail "firmware/$name ($tag): not completed"
  "$BIN/cfsim-export" "$WORK/$tag" --csv "$WORK/$tag.csv" || fail "export of $tag"
  "$BIN/cfsim-logdump" "$WORK/$tag/run.cbor" >"$WORK/$tag.txt" 2>/dev/null || fail "logdump of $tag"
  if grep -qiwE 'nan|inf' "$WORK/$tag.txt"; then
    fail "firmware/$name ($tag): NaN or inf in the log"
  fi
}

run hover hover-1 --isolate
echo "firmware/hover seed 1: $(check "$WORK/hover-1.csv" hover)"
run hover hover-1b --isolate
cmp "$WORK/hover-1/run.cbor" "$WORK/hover-1b/run.cbor" || fail "same seed, different logs"
echo "firmware/hover seed 1 twice: identical logs ($(stat -c %s "$WORK/hover-1/run.cbor") bytes)"
run hover hover-2 --isolate --set run.seed=2
if cmp -s "$WORK/hover-1/run.cbor" "$WORK/hover-2/run.cbor"; then fail "seed 2 gave the seed 1 log"; fi
echo "firmware/hover seed 2: $(check "$WORK/hover-2.csv" hover), log differs from seed 1"
run hover hover-fused --fused
cmp "$WORK/hover-1/run.cbor" "$WORK/hover-fused/run.cbor" || fail "fused log differs"
echo "firmware/hover --fused: identical to the distributed log"

n=0
for scenario in "$SRC"/services/scenarios/firmware/*.yaml; do
  name="$(basename "$scenario" .yaml)"
  [ "$name" = hover ] && { n=$((n + 1)); continue; }
  run "$name" "$name" --isolate
  echo "firmware/$name: $(check "$WORK/$name.csv" "$name")"
  n=$((n + 1))
done
[ "$n" -ge 4 ] || fail "only $n firmware scenarios"
