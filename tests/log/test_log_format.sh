#!/usr/bin/env bash
# docs/log-format.md's Python reader (run as written in the doc, with Debian's python3-cbor2)
# reads a version-1 log (the example's golden log), a version-2 log (an episode log the version-2
# writer wrote, a fuzz seed) and a new version-3 log, and every sample it prints equals
# `./cfsim export --topic` of the same log; the topic export of a multi-vehicle
# run warns when it exports one vehicle, --all-vehicles and --json hold every sample, and a log
# cut inside a tick is exported up to its last complete tick with a warning.
set -euo pipefail
. "$(dirname "$0")/../integration/lib.sh"

# python3: Debian's interpreter (lib.sh), the one python3-cbor2 installs into
PY=python3
"$PY" -c 'import cbor2' 2>/dev/null \
  || fail "python3-cbor2 is missing (./cfsim build installs it: apt-get install python3-cbor2)"

# the reader exactly as the doc shows it: the first python block
awk '/^```python$/{on=1; next} /^```$/{if (on) exit} on' "$SRC/docs/log-format.md" >"$WORK/read_log.py"
[ "$(wc -l <"$WORK/read_log.py")" -ge 15 ] || fail "no Python reader found in docs/log-format.md"

# compare_rows READER_CSV EXPORT_CSV: the same samples, value for value (the export has a header
# and a vehicle column after the time)
compare_rows() {
  "$PY" - "$1" "$2" <<'EOF' || fail "the doc's reader and cfsim export disagree ($1, $2)"
import sys
reader = [l.split(",") for l in open(sys.argv[1]).read().splitlines()]
export = [l.split(",") for l in open(sys.argv[2]).read().splitlines()][1:]
assert len(reader) > 10, f"only {len(reader)} rows"
assert len(reader) == len(export), f"{len(reader)} reader rows, {len(export)} exported"
for i, (a, b) in enumerate(zip(reader, export)):
    b = b[:3] + b[4:]  # drop the vehicle column
    assert len(a) == len(b), f"row {i}: {len(a)} values against {len(b)}"
    assert a[:2] == b[:2], f"row {i}: episode/tick {a[:2]} against {b[:2]}"
    for x, y in zip(a[2:], b[2:]):
        assert float(x) == float(y) or (x == y == "nan"), f"row {i}: {x} against {y}"
print(f"{len(reader)} rows equal")
EOF
}

check_log() { # check_log NAME LOG
  "$PY" "$WORK/read_log.py" "$2" state 0 >"$WORK/$1-reader.csv" 2>"$WORK/$1-reader.err" \
    || fail "$1: the doc's reader failed: $(cat "$WORK/$1-reader.err")"
  grep -q "^exit: completed" "$WORK/$1-reader.err" || fail "$1: reader did not see the trailer"
  "$BIN/cfsim-export" "$2" --topic state --vehicle 0 --csv "$WORK/$1-export.csv" \
    || fail "$1: cfsim-export --topic state failed"
  echo -n "$1: "
  compare_rows "$WORK/$1-reader.csv" "$WORK/$1-export.csv"
}

# a log written before parameters became numbers (version 1)
golden="$SRC/clients/example-controller/golden/lemniscate-1s.cbor"
"$PY" -c 'import cbor2,sys; h = cbor2.load(open(sys.argv[1], "rb")); assert h["version"] == 1' \
  "$golden" || fail "$golden is no longer a version-1 log; pick another old log for this test"
check_log golden "$golden"

# a version-2 log with episodes (numbers as numbers, samples as maps)
v2="$SRC/tests/fuzz/log/seeds/policy-episodes-v2.cbor"
"$PY" -c 'import cbor2,sys; h = cbor2.load(open(sys.argv[1], "rb")); assert h["version"] == 2' \
  "$v2" || fail "$v2 is not a version-2 log"
check_log v2 "$v2"

# a new log: version 3, numbers as numbers, each topic's layout once, samples as float64 arrays
"$BIN/cfsim-launch" paper/line --fused --set trajectory.rows=480 --out "$WORK/line" >/dev/null \
  || fail "fused paper/line"
"$PY" - "$WORK/line/run.cbor" <<'EOF' || fail "new log: not the version-3 shape"
import cbor2, sys
with open(sys.argv[1], "rb") as f:
    end = f.seek(0, 2); f.seek(0); items = []
    while f.tell() < end:
        items.append(cbor2.load(f))
h = items[0]
assert h["version"] == 3, h["version"]
p = h["params"]
assert isinstance(p["physics.mass"], float) and isinstance(p["run.vehicles"], int), p
assert p["object"] == "whitebox"
streams = [i for i in items if isinstance(i, dict) and "stream" in i]
assert sorted(s["topic"] for s in streams) == sorted(t["topic"] for t in h["topics"]), streams
state = next(s for s in streams if s["topic"] == "state")
assert state["fields"][0] == ["pos_m", 3] and state["writer"] == "physics", state
samples = [i for i in items if isinstance(i, list)]
assert len(samples) == items[-1]["samples"] and all(x[3].tag == 86 for x in samples)
EOF
check_log line "$WORK/line/run.cbor"

# a swarm: one vehicle exported warns, --all-vehicles has them all, JSON equals CSV
"$BIN/cfsim-launch" swarm/4 --fused --set trajectory.rows=120 --out "$WORK/swarm" >/dev/null \
  || fail "fused swarm/4"
"$BIN/cfsim-export" "$WORK/swarm" --topic motors --csv "$WORK/m0.csv" 2>"$WORK/m0.err" \
  || fail "export motors of vehicle 0"
grep -q "motors has 4 vehicles in this run; exported vehicle 0 only" "$WORK/m0.err" \
  || fail "no warning exporting one vehicle of four: $(cat "$WORK/m0.err")"
"$BIN/cfsim-export" "$WORK/swarm" --csv "$WORK/paper.csv" 2>"$WORK/paper.err" || fail "paper CSV"
grep -q "this run has 4 vehicles; the paper layout holds vehicle 0 only" "$WORK/paper.err" \
  || fail "no warning for the paper layout of a swarm: $(cat "$WORK/paper.err")"
"$BIN/cfsim-export" "$WORK/swarm" --topic motors --all-vehicles --csv "$WORK/mall.csv" \
  2>"$WORK/mall.err" || fail "export --all-vehicles"
[ ! -s "$WORK/mall.err" ] || fail "--all-vehicles warned: $(cat "$WORK/mall.err")"
"$BIN/cfsim-export" "$WORK/swarm" --topic motors --all-vehicles --json "$WORK/mall.json" \
  || fail "export --json"
"$PY" - "$WORK/m0.csv" "$WORK/mall.csv" "$WORK/mall.json" "$WORK/swarm/run.cbor" <<'EOF' \
  || fail "swarm export rows"
import csv, json, struct, sys, cbor2
one = list(csv.DictReader(open(sys.argv[1])))
every = list(csv.DictReader(open(sys.argv[2])))
rows = json.load(open(sys.argv[3]))
with open(sys.argv[4], "rb") as f:
    end = f.seek(0, 2); f.seek(0); items = []
    while f.tell() < end:
        items.append(cbor2.load(f))
# version 3: stream items declare the layouts, samples are [stream, vehicle, tick step, values]
streams, samples, tick = [], [], 0
for i in items[1:]:
    if isinstance(i, list):
        tick += i[2]
        if streams[i[0]]["topic"] == "motors":
            pwm = struct.unpack("<4d", i[3].value)
            samples.append({"tick": tick, "vehicle": i[1], "fields": {"pwm": list(pwm)}})
    elif "stream" in i:
        streams.append(i)
assert len(every) == len(samples) == len(rows) == 4 * len(one), (len(every), len(samples), len(rows), len(one))
assert sorted({r["vehicle"] for r in every}) == ["0", "1", "2", "3"]
assert list(rows[0].keys()) == ["episode", "tick", "time_s", "vehicle", "m1_pwm", "m2_pwm", "m3_pwm", "m4_pwm"]
for s, c, j in zip(samples, every, rows):
    assert s["tick"] == int(c["tick"]) == j["tick"] and s["vehicle"] == int(c["vehicle"]) == j["vehicle"]
    for k in range(4):
        assert s["fields"]["pwm"][k] == float(c[f"m{k + 1}_pwm"]) == j[f"m{k + 1}_pwm"]
print(f"swarm: {len(rows)} motors samples in CSV and JSON, one-vehicle export {len(one)} rows")
EOF

# a log cut inside an item: exported up to its last complete tick, with a warning, exit 0
size="$(stat -c %s "$WORK/line/run.cbor")"
head -c $((size * 2 / 3)) "$WORK/line/run.cbor" >"$WORK/cut.cbor"
rc=0
"$BIN/cfsim-export" "$WORK/cut.cbor" --topic state --csv "$WORK/cut.csv" 2>"$WORK/cut.err" || rc=$?
[ "$rc" -eq 0 ] || fail "cut log: exit $rc, expected 0"
grep -q "warning: log truncated: exported .* rows up to the last complete tick" "$WORK/cut.err" \
  || fail "cut log: no warning: $(cat "$WORK/cut.err")"
rows_cut=$(($(wc -l <"$WORK/cut.csv") - 1))
rows_full=$(($(wc -l <"$WORK/line-export.csv") - 1))
[ "$rows_cut" -gt 0 ] && [ "$rows_cut" -lt "$rows_full" ] \
  || fail "cut log: $rows_cut rows (full log $rows_full)"
cmp -s <(head -n $((rows_cut + 1)) "$WORK/line-export.csv") "$WORK/cut.csv" \
  || fail "cut log rows differ from the full log's first $rows_cut rows"
echo "cut log: $rows_cut of $rows_full rows, with a warning"

# bad usage is refused with a reason
rc=0
"$BIN/cfsim-export" "$WORK/line" --json "$WORK/x.json" 2>"$WORK/usage.err" || rc=$?
[ "$rc" -eq 2 ] && grep -q "need --topic" "$WORK/usage.err" || fail "--json without --topic: exit $rc"
echo "ok: log format doc reader and topic export"
