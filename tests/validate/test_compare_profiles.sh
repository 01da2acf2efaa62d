#!/usr/bin/env bash
# `cfsim-compare-profiles` (./cfsim compare --profiles) flies the four paper trajectories with
# both profiles (fused: ~2 s in all) and writes a table, profiles.csv, per-trajectory CSVs and
# plots. Checked here from its outputs: every file exists, every number is finite, the printed
# table is the CSV at its printed digits, both profiles track the paper's path within bounds,
# and runs with different set points are refused (trajectory.client=profile under cf2firmware
# flies the firmware's own shape, not the paper's).
set -euo pipefail
BIN="${CFSIM_BIN:?CFSIM_BIN must point at build/bin}"
WORK="$(mktemp -d /tmp/cfsim-profiles-test.XXXXXX)"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
O="$WORK/out"

timeout 300 "$BIN/cfsim-compare-profiles" --out "$O" >"$WORK/stdout" 2>"$WORK/stderr" \
  || { cat "$WORK/stdout" "$WORK/stderr"; fail "cfsim-compare-profiles exited non-zero"; }
cat "$WORK/stdout"

for t in lemniscate line triangle rectangle; do
  for f in "$O/$t.csv" "$O/$t.png" "$O/$t.svg"; do
    [ -s "$f" ] || fail "missing or empty $f"
  done
  [ "$(head -c 8 "$O/$t.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] \
    || fail "$t.png is not a PNG"
done

python3 - "$O" "$WORK/stdout" <<'PY'
import csv, math, sys
out, stdout = sys.argv[1], sys.argv[2]
def fail(msg):
    print("FAIL:", msg); sys.exit(1)

rows = list(csv.DictReader(open(out + "/profiles.csv")))
if len(rows) != 40: fail("profiles.csv has %d rows, want 4 trajectories x 10" % len(rows))
stat = {}
for r in rows:
    v = [float(r[k]) for k in ("max_signed", "mean_abs", "std_abs")]
    if not all(math.isfinite(x) for x in v): fail("not finite: %s" % r)
    if v[1] < 0 or v[2] < 0: fail("negative mean or std: %s" % r)
    stat[(r["trajectory"], r["comparison"], r["quantity"])] = v

# the printed table is the CSV at %.4g
printed = [l.split() for l in open(stdout) if l.split() and l.split()[0] in
           ("lemniscate", "line", "triangle", "rectangle")]
if len(printed) != 40: fail("%d table lines printed, want 40" % len(printed))
for p, r in zip(printed, rows):
    # trajectory, comparison (3 words), quantity, unit, max, mean, std
    traj, comp, qty, unit, vals = p[0], " ".join(p[1:4]), p[4], p[5], p[6:9]
    if (traj, comp, qty, unit) != (r["trajectory"], r["comparison"], r["quantity"], r["unit"]):
        fail("printed %s != csv %s" % (p, r))
    for got, key in zip(vals, ("max_signed", "mean_abs", "std_abs")):
        if got != "%.4g" % float(r[key]): fail("printed %s != csv %s %s" % (got, key, r[key]))

# Tracking bounds. Lemniscate and triangle move the set point at 1 m/s along 2 m shapes; the
# paper's PID lags it by ~0.2-0.4 m, so a mean x-z distance under 0.5 m and a max under 1 m
# say the vehicle flies the shape (hovering at the start would give ~1 m mean on both).
for t in ("lemniscate", "triangle"):
    for prof in ("paper2022", "cf2firmware"):
        mx, mean, _ = stat[(t, prof + " - reference", "xz_distance")]
        if not (mean < 0.5 and mx < 1.0):
            fail("%s %s: x-z distance mean %.3f max %.3f m" % (t, prof, mean, mx))
# Line and rectangle jump between held set points, so the distance to the current one is large
# by design; instead the vehicle must come close to every held set point (x-z): within 1 m on
# the line (6 m jumps held 2.4 s, not long enough to settle; measured 0.04-0.58 m), within 0.5 m
# on the rectangle (2 m jumps held 4 s; measured 0-0.38 m). Not moving would leave it >= 2 m off.
for t, near in (("line", 1.0), ("rectangle", 0.5)):
    data = list(csv.DictReader(open("%s/%s.csv" % (out, t))))
    targets = sorted({(float(d["target_x"]), float(d["target_z"])) for d in data})
    for prof in ("paper2022", "cf2firmware"):
        for tx, tz in targets:
            best = min(math.hypot(float(d[prof + "_x"]) - tx, float(d[prof + "_z"]) - tz)
                       for d in data)
            if best > near:
                fail("%s %s never within %g m of (%g, %g): %.3f m" % (t, prof, near, tx, tz, best))
# The profiles differ below the same client: by tenths of a metre and a few degrees, not by
# a different flight (bounds 3x the values measured when this was written, README).
for t in ("lemniscate", "line", "triangle", "rectangle"):
    b = "cf2firmware - paper2022"
    for qty, bound in (("x", 1.5), ("z", 0.75), ("pitch", 25.0)):
        if not stat[(t, b, qty)][1] < bound:
            fail("%s: mean |%s| %.3g >= %g" % (t, qty, stat[(t, b, qty)][1], bound))
print("profiles.csv: 40 finite rows, printed table matches, tracking within bounds")
PY

# Different set points: refused, with a message that says so.
if "$BIN/cfsim-compare-profiles" --out "$WORK/neg" --only line --set trajectory.client=profile \
  >"$WORK/neg.out" 2>"$WORK/neg.err"; then
  fail "runs with different set points were compared"
fi
grep -q "flew different set points" "$WORK/neg.err" || { cat "$WORK/neg.err"; fail "no reason given"; }
# Bad usage: exit 2 naming the option.
set +e
"$BIN/cfsim-compare-profiles" --only circle >/dev/null 2>"$WORK/usage.err"
rc=$?
set -e
[ $rc -eq 2 ] && grep -q "circle" "$WORK/usage.err" || fail "--only circle: exit $rc"
echo "PASS"
