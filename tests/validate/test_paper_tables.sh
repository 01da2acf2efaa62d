#!/usr/bin/env bash
# `cfsim-validate --check` reproduces every figure of the paper's Tables III-VII at its printed
# digits (checked here independently of the tool's own check, from its CSV outputs), and
# cfsim-compare agrees with it and refuses runs that cannot be compared row by row.
set -euo pipefail
BIN="${CFSIM_BIN:?CFSIM_BIN must point at build/bin}"
REFERENCE="${CFSIM_REFERENCE:?CFSIM_REFERENCE must point at data/reference}"
PAPER="$REFERENCE/paper-tables.csv"
WORK="$(mktemp -d /tmp/cfsim-validate-test.XXXXXX)"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
V="$WORK/v"

start=$(date +%s)
"$BIN/cfsim-validate" --check --out "$V" >"$WORK/stdout" 2>"$WORK/stderr" \
  || { cat "$WORK/stdout" "$WORK/stderr"; fail "cfsim-validate --check exited non-zero"; }
echo "cfsim-validate --check: $(($(date +%s) - start)) s"
cat "$WORK/stdout"
grep -q "^Check passed" "$WORK/stdout" || fail "no 'Check passed' line"

# 1. the 45 figures of tables.csv against paper-tables.csv, both rounded to 3 significant digits
head -1 "$V/tables.csv" | grep -qx "trajectory,quantity,max_signed,mean_abs,std_abs" \
  || fail "tables.csv header"
awk -F, '
  FNR == 1 { next }
  NR == FNR { paper[$2 "," $6] = $8 "," $9 "," $10; n_paper++; next }
  {
    key = $1 "," $2
    if (!(key in paper)) { print "no paper row for " key; bad++; next }
    split(paper[key], p, ",")
    for (k = 1; k <= 3; k++) {
      mine = sprintf("%.3g", $(k + 2)); theirs = sprintf("%.3g", p[k])
      if (mine == theirs) equal++; else { print key " figure " k ": " mine " != paper " theirs; bad++ }
    }
    rows++
  }
  END {
    printf "tables.csv: %d of %d figures equal the paper (%d paper rows)\n", equal, 3 * n_paper, n_paper
    exit !(bad == 0 && equal == 45 && rows == 15 && n_paper == 15)
  }' "$PAPER" "$V/tables.csv" || fail "tables.csv differs from the paper"

# 2. per trajectory CSV: the reference layout, the paper's row count, max |ODE pitch| at 2 decimals
ref_header=$(head -1 "$REFERENCE/reference-line-paper2022.csv")
for traj in lemniscate line triangle rectangle lemniscate-33g; do
  csv="$V/$traj.csv"
  [ "$(head -1 "$csv")" = "$ref_header" ] || fail "$csv: header differs from the reference layout"
  want_rows=$(awk -F, -v t="$traj" '$2 == t { print $3; exit }' "$PAPER")
  rows=$(($(wc -l <"$csv") - 1))
  [ "$rows" = "$want_rows" ] || fail "$csv: $rows rows, the paper's run has $want_rows"
  [ "$(head -c 8 "$V/$traj.png" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] \
    || fail "$traj.png is not a PNG"
  grep -q "<svg" "$V/$traj.svg" || fail "$traj.svg is not an SVG"
  [ "$traj" = lemniscate-33g ] && continue
  want=$(awk -F, -v t="$traj" '$2 == t { print $11; exit }' "$PAPER")
  got=$(awk -F, 'NR > 1 { v = $12 < 0 ? -$12 : $12; if (v > m) m = v } END { printf "%.2f", m }' "$csv")
  [ "$got" = "$want" ] || fail "$traj: max |ODE pitch| $got, paper $want"
  echo "$traj: $rows rows, max |ODE pitch| $got deg = paper"
done

# 3. cfsim-compare on validate's runs gives the same Table VII figures, to the last bit
R="$V/runs"
"$BIN/cfsim-compare" "$R/lemniscate-33g-whitebox" "$R/lemniscate-ode/run.cbor" --csv >"$WORK/cmp.csv" \
  || fail "cfsim-compare failed"
{ echo "quantity,max_signed,mean_abs,std_abs"; grep '^lemniscate-33g,' "$V/tables.csv" | cut -d, -f2-; } \
  >"$WORK/want.csv"
diff "$WORK/want.csv" "$WORK/cmp.csv" || fail "cfsim-compare --csv differs from tables.csv"
"$BIN/cfsim-compare" "$R/line-whitebox" "$R/line-ode" >"$WORK/table.txt" || fail "compare table"
grep -Eq "^x \[m\] +0\.3532" "$WORK/table.txt" || { cat "$WORK/table.txt"; fail "compare table x row"; }
grep -q "B 31.93 deg" "$WORK/table.txt" || fail "compare table: max |pitch| of the ODE run"
echo "cfsim-compare: same figures as cfsim-validate"

# 4. runs that cannot be compared row by row
if "$BIN/cfsim-compare" "$R/lemniscate-whitebox" "$R/line-ode" >/dev/null 2>"$WORK/err"; then
  fail "compare of a 3001-row and a 1701-row run succeeded"
fi
grep -q "3001 rows" "$WORK/err" && grep -q "1701 rows" "$WORK/err" \
  || { cat "$WORK/err"; fail "row-count error does not name both counts"; }
echo "row-count mismatch: $(cat "$WORK/err")"
size=$(stat -c %s "$R/line-ode/run.cbor")
head -c $((size / 2)) "$R/line-ode/run.cbor" >"$WORK/cut.cbor"
if "$BIN/cfsim-compare" "$R/line-whitebox" "$WORK/cut.cbor" >/dev/null 2>"$WORK/err"; then
  fail "compare with a truncated log succeeded"
fi
grep -q "$WORK/cut.cbor" "$WORK/err" || { cat "$WORK/err"; fail "truncation error does not name the file"; }
echo "truncated log: $(cat "$WORK/err")"
