#!/usr/bin/env bash
# Issue 18: the mocap client's frames (services/mocap: the truth with an origin offset and seeded
# noise) are the same distributed and fused, byte for byte, and the noise is there: the frames
# are not the State they were made of (but within 5 sigma of it plus the offset).
. "$(dirname "$0")/lib.sh"

set_noise=(--set mocap.noise_m=0.002 --set mocap.noise_deg=0.5 --set mocap.offset_y_m=0.1)
"$BIN/cfsim-launch" firmware/mocap --isolate --out "$WORK/d" "${set_noise[@]}" >"$WORK/d.log" 2>&1 ||
  fail_show "the distributed run failed"
"$BIN/cfsim-launch" firmware/mocap --fused --out "$WORK/f" "${set_noise[@]}" >"$WORK/f.log" 2>&1 ||
  fail_show "the fused run failed"
cmp "$WORK/d/run.cbor" "$WORK/f/run.cbor" || fail "the distributed and fused logs differ"
"$BIN/cfsim-export" "$WORK/d" --topic mocap --csv "$WORK/mocap.csv" >/dev/null || fail "export mocap"
"$BIN/cfsim-export" "$WORK/d" --topic state --csv "$WORK/state.csv" >/dev/null || fail "export state"
python3 - "$WORK/mocap.csv" "$WORK/state.csv" <<'PY' || fail "see above"
import csv, sys
mc = list(csv.DictReader(open(sys.argv[1])))
st = {r["tick"]: r for r in csv.DictReader(open(sys.argv[2]))}
d = [(float(r["pos_y_m"]) - float(st[r["tick"]]["pos_y_m"])) for r in mc if r["tick"] in st]
mean = sum(d) / len(d)
sd = (sum((x - mean) ** 2 for x in d) / len(d)) ** 0.5
print("%d frames at the State's ticks: y - truth %.4f m mean (offset 0.1), sd %.4f m (0.002)" % (
    len(d), mean, sd))
sys.exit(0 if len(d) >= 700 and abs(mean - 0.1) < 0.0005 and 0.0017 < sd < 0.0023 else 1)
PY
echo "PASS: the mocap frames are deterministic and carry the set offset and noise"
