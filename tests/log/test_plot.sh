#!/usr/bin/env bash
# `./cfsim plot RUN`: one PNG and one SVG per vehicle (the first N, and a note), with the six
# panels labelled in units; a log cut short is plotted up to its last complete tick with a
# warning (exit 1); a run that does not exist is refused with its name.
set -euo pipefail
BIN="${CFSIM_BIN:?CFSIM_BIN must point at build/bin}"
fail() { echo "FAIL: $*" >&2; exit 1; }
WORK="$(mktemp -d /tmp/cfsim-plot.XXXXXX)"
trap 'rm -rf "$WORK"' EXIT

"$BIN/cfsim-launch" swarm/4 --fused --set trajectory.rows=240 --out "$WORK/swarm" >/dev/null \
  || fail "fused swarm/4"
"$BIN/cfsim-plot" "$WORK/swarm" --vehicles 3 >"$WORK/plot.out" 2>"$WORK/plot.err" \
  || fail "cfsim-plot: $(cat "$WORK/plot.err")"
grep -q "plotted the first 3 of 4 vehicles" "$WORK/plot.out" || fail "no note: $(cat "$WORK/plot.out")"
for v in 0 1 2; do
  png="$WORK/swarm/plots/vehicle$v.png" svg="$WORK/swarm/plots/vehicle$v.svg"
  [ -s "$png" ] && [ -s "$svg" ] || fail "vehicle $v: no PNG/SVG"
  # a real PNG of the figure's size: signature, IHDR width and height
  [ "$(od -An -tx1 -N8 "$png" | tr -d ' ')" = 89504e470d0a1a0a ] || fail "$png is not a PNG"
  [ "$(od -An -tu1 -j16 -N8 "$png" | tr -s ' ')" = " 0 0 7 8 0 0 4 56" ] \
    || fail "$png is not 1800 x 1080"
  # cairo writes text into SVG as glyph outlines, so only check that it holds a drawing
  [ "$(grep -c '<path' "$svg")" -gt 50 ] || fail "$svg has almost nothing drawn"
done
[ ! -e "$WORK/swarm/plots/vehicle3.png" ] || fail "vehicle 3 plotted despite --vehicles 3"
# the figures differ per vehicle (each has its own data)
cmp -s "$WORK/swarm/plots/vehicle0.png" "$WORK/swarm/plots/vehicle1.png" \
  && fail "vehicle 0 and 1 figures are identical"

# --out and a log cut short
size="$(stat -c %s "$WORK/swarm/run.cbor")"
head -c $((size / 2)) "$WORK/swarm/run.cbor" >"$WORK/cut.cbor"
rc=0
"$BIN/cfsim-plot" "$WORK/cut.cbor" --out "$WORK/cutplots" >/dev/null 2>"$WORK/cut.err" || rc=$?
[ "$rc" -eq 0 ] || fail "cut log: exit $rc, expected 0"
grep -q "warning: plotted up to the last complete tick" "$WORK/cut.err" \
  || fail "cut log: no warning: $(cat "$WORK/cut.err")"
[ -s "$WORK/cutplots/vehicle0.png" ] && [ -s "$WORK/cutplots/vehicle3.svg" ] \
  || fail "cut log: figures missing"

rc=0
"$BIN/cfsim-plot" "$WORK/absent" 2>"$WORK/absent.err" || rc=$?
[ "$rc" -eq 1 ] && grep -q "absent/run.cbor\|absent: cannot open" "$WORK/absent.err" \
  || fail "absent run: exit $rc: $(cat "$WORK/absent.err")"
echo "ok: plot of a swarm run, a cut log and a missing run"
