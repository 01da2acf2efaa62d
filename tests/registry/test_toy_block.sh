#!/usr/bin/env bash
# A new block needs only its folder, its registry line and its CMake line: the toy block
# (toy_service.c: a model, a table, a create and one registry line; toy_main.c; this folder's
# CMakeLists.txt) joins the paper's white-box lineup as a client, distributed (its own process,
# lockstep over DDS) and fused (one process, toy-fused), and
#  - both logs are byte-identical;
#  - the toy's samples are in the log at its rate, each gain x the height of the state the
#    lockstep rule gave it (the latest state stamped at or before its tick).
. "${CFSIM_SRC:?CFSIM_SRC must point at the source tree}/tests/integration/lib.sh"
cat >"$WORK/toy.yaml" <<YAML
name: test/toy
object: whitebox
clients: [trajectory, "toy:$BIN/cfsim-toy"]
run:
  start_z: 2
trajectory:
  shape: line
  rows: 240
YAML
"$BIN/cfsim-launch" "$WORK/toy.yaml" --isolate --out "$WORK/d" >"$WORK/d.log" 2>&1 ||
  { cat "$WORK/d.log" >&2; fail "distributed run with the toy block"; }
"$BIN/toy-fused" "$WORK/toy.yaml" "$WORK/f.cbor" || fail "fused run with the toy block"
cmp "$WORK/d/run.cbor" "$WORK/f.cbor" || fail "the fused log differs from the distributed log"
echo "toy block: distributed == fused ($(stat -c %s "$WORK/f.cbor") bytes)"

"$BIN/cfsim-logdump" "$WORK/f.cbor" >"$WORK/dump" 2>/dev/null || fail "cfsim-logdump"
python3 - "$WORK/dump" <<'PY' || fail "the toy's samples"
import sys
state, toy = {}, []
for line in open(sys.argv[1]):
    f = line.split()
    if len(f) < 5 or f[0].startswith("#"):
        continue
    fields = dict(kv.split("=", 1) for kv in f[4:])
    if f[0] == "state" and f[1] == "0":
        state[int(f[2])] = float(fields["pos_m"].split(",")[2])
    elif f[0] == "toy_height":
        assert f[3] == "toy", f"toy_height written by {f[3]}"
        toy.append((int(f[2]), [float(v) for v in fields["value"].split(",")]))
assert len(toy) >= 40, f"only {len(toy)} toy samples"
ticks = sorted(state)
for i, (tick, v) in enumerate(toy):
    seen = max(t for t in ticks if t <= tick)
    assert v[0] == 2.5 * state[seen], f"tick {tick}: toy wrote {v[0]}, 2.5 x {state[seen]} expected"
    assert v[1] == i, f"tick {tick}: step index {v[1]}, expected {i}"
periods = {b[0] - a[0] for a, b in zip(toy, toy[1:])}
assert len(periods) == 1, f"uneven toy period: {periods}"
print(f"toy: {len(toy)} samples every {periods.pop()} ticks, each 2.5 x the state's height")
PY
