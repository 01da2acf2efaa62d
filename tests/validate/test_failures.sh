#!/usr/bin/env bash
# cfsim-validate reports a failed run with its reason and exits non-zero, still prints the other
# tables; with --check a figure that differs from the paper is marked and fails the check.
set -euo pipefail
BIN="${CFSIM_BIN:?CFSIM_BIN must point at build/bin}"
SRC="${CFSIM_SRC:?CFSIM_SRC must point at the source tree}"
REFERENCE="${CFSIM_REFERENCE:?CFSIM_REFERENCE must point at data/reference}"
WORK="$(mktemp -d /tmp/cfsim-validate-fail.XXXXXX)"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# the built-in scenarios, with paper/triangle made invalid
cp -r "$SRC/services/scenarios" "$WORK/scenarios"
printf 'bogus_section:\n  key: 1\n' >>"$WORK/scenarios/paper/triangle.yaml"
# the paper's figures, with Table III's x max error changed from 0.243 to 0.244
sed 's/^III,lemniscate,3001,0,2,x,m,0.243,/III,lemniscate,3001,0,2,x,m,0.244,/' \
  "$REFERENCE/paper-tables.csv" >"$WORK/paper.csv"
grep -q '^III,lemniscate,3001,0,2,x,m,0.244,' "$WORK/paper.csv" || fail "could not edit the figures"

rc=0
CFSIM_SCENARIO_DIR="$WORK/scenarios" "$BIN/cfsim-validate" --check --jobs 2 --out "$WORK/v" \
  --paper-tables "$WORK/paper.csv" >"$WORK/stdout" 2>"$WORK/stderr" || rc=$?
cat "$WORK/stdout" "$WORK/stderr"
[ "$rc" = 1 ] || fail "exit status $rc, want 1"
grep -q "triangle-whitebox: exit 2: cfsim run: .*unknown parameter 'bogus_section.key'" \
  "$WORK/stderr" || fail "the failed run's reason is not reported"
grep -q "^Table V  triangle: not available, a run failed" "$WORK/stdout" || fail "Table V line"
# the other tables are still there, the changed figure marked; the rest unmarked
grep -Eq "^  x \[m\] +0\.243 +\*\(0\.244\)" "$WORK/stdout" || fail "Table III x max not marked"
[ "$(grep -c '\*(' "$WORK/stdout")" = 1 ] || fail "want exactly one marked figure"
grep -q "^Table VII  lemniscate-33g" "$WORK/stdout" || fail "Table VII missing"
grep -q "check failed" "$WORK/stderr" || fail "no check failure message"
[ ! -e "$WORK/v/triangle.csv" ] || fail "triangle.csv written without its run"
