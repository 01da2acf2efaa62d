#!/usr/bin/env bash
# cfsim-check (issue 11): identical runs match; one changed parameter gives the header difference
# and the exact first divergence (computed here independently from cfsim-logdump's text);
# tolerances move or remove the divergence exactly as their definition says; unreadable input
# exits 2, distinct from a mismatch (1).
. "$(dirname "$0")/../integration/lib.sh"

ROWS=(--set trajectory.rows=120)
CHECK="$BIN/cfsim-check"

run() { # run NAME [--set ...]: a short paper/line run into $WORK/NAME
  local name="$1" rc=0
  shift
  track_pid_file "$WORK/$name/pids"
  timeout 60 "$BIN/cfsim-launch" paper/line --out "$WORK/$name" "${ROWS[@]}" "$@" \
    >"$WORK/$name.log" 2>&1 || rc=$?
  [ "$rc" -eq 0 ] || fail_show "run $name: launcher exit $rc"
  "$BIN/cfsim-logdump" "$WORK/$name/run.cbor" >"$WORK/$name.txt" 2>/dev/null
}

# expected RUN GOLDEN [topic.field=abs|field=abs]...: the first divergence line cfsim-check must
# print, from the text dumps (values there are %.17g, as cfsim-check prints them), or "match".
expected() {
  python3 - "$WORK/$1.txt" "$WORK/$2.txt" "${@:3}" <<'PY'
import sys
run, gold = (open(p).read().split("\n") for p in sys.argv[1:3])
tol = dict(a.split("=") for a in sys.argv[3:])
def fields(words):
    return [(f.split("=")[0], f.split("=")[1].split(",")) for f in words[4:]]
for i, (r, g) in enumerate(zip(run, gold)):
    if r == g:
        continue
    rw, gw = r.split(), g.split()
    assert rw[:4] == gw[:4], "streams misaligned"
    rf = dict(fields(rw))
    for name, gv in fields(gw):
        t = tol.get(gw[0] + "." + name, tol.get(name))
        for k, (a, b) in enumerate(zip(rf[name], gv)):
            if a == b or (t is not None and abs(float(a) - float(b)) <= float(t)):
                continue
            print("first divergence at sample %d: topic %s, vehicle %s, tick %s, writer %s, "
                  "field %s[%d]: run %s, golden %s" % (i, gw[0], gw[1], gw[2], gw[3], name, k, a, b))
            sys.exit(0)
print("match")
PY
}

# max_diffs RUN GOLDEN: per topic.field, the largest |difference|, as "topic.field=max" lines.
max_diffs() {
  python3 - "$WORK/$1.txt" "$WORK/$2.txt" <<'PY'
import sys
run, gold = (open(p).read().split("\n") for p in sys.argv[1:3])
m = {}
for r, g in zip(run, gold):
    for fr, fg in zip(r.split()[4:], g.split()[4:]):
        key = g.split()[0] + "." + fg.split("=")[0]
        d = max(abs(float(a) - float(b)) for a, b in
                zip(fr.split("=")[1].split(","), fg.split("=")[1].split(",")))
        m[key] = max(m.get(key, 0.0), d)
for k, v in sorted(m.items()):
    print("%s=%r" % (k, v))
PY
}

check() { # check OUT EXPECTED_RC ARGS...: cfsim-check with output in $WORK/OUT
  local out="$1" want="$2" rc=0
  shift 2
  "$CHECK" "$@" >"$WORK/$out" 2>&1 || rc=$?
  [ "$rc" -eq "$want" ] || { cat "$WORK/$out" >&2; fail "cfsim-check $*: exit $rc, expected $want"; }
}

identical_case() {
  run a
  run b
  check same.out 0 "$WORK/b" --against "$WORK/a"
  expect_in "$WORK/same.out" "cfsim-check: match: $(wc -l <"$WORK/a.txt") samples"
  # a .cbor file works as well as a run directory
  check same_file.out 0 "$WORK/b/run.cbor" --against "$WORK/a/run.cbor"
}

parameter_case() {
  run a
  run mass --set physics.mass=0.027000001
  check mass.out 1 "$WORK/mass" --against "$WORK/a"
  expect_in "$WORK/mass.out" "header: parameter physics.mass: run 0.0270000009999"
  expect_in "$WORK/mass.out" ", golden 0.027"
  expect_in "$WORK/mass.out" "header: parameter digest: run "
  local first
  first=$(expected mass a)
  [ "$first" != match ] || fail "the changed mass changed no sample"
  echo "expected: $first"
  expect_in "$WORK/mass.out" "$first (difference"
  expect_in "$WORK/mass.out" "cfsim-check: MISMATCH: 1 header difference"

  # --ignore-param: the header difference becomes a note, the samples still differ
  check ignore.out 1 "$WORK/mass" --against "$WORK/a" --ignore-param physics.mass
  expect_in "$WORK/ignore.out" "note: parameter physics.mass"
  expect_in "$WORK/ignore.out" "cfsim-check: MISMATCH: 0 header differences"

  # every field within twice its largest difference: a match
  local tols=() line
  while read -r line; do
    tols+=(--tolerance "${line%%=*}=$(python3 -c "print(2 * ${line#*=} + 1e-300)")")
  done < <(max_diffs mass a)
  [ "${#tols[@]}" -gt 0 ] || fail "no differing field found"
  check tol_all.out 0 "$WORK/mass" --against "$WORK/a" --ignore-param physics.mass "${tols[@]}"

  # a field-wide tolerance covers every topic, a topic.field one overrides it: the first
  # divergence moves to where the reference comparison says
  check tol_some.out 1 "$WORK/mass" --against "$WORK/a" --ignore-param physics.mass \
    --tolerance rpy_deg=1 --tolerance state.rpy_deg=0
  first=$(expected mass a rpy_deg=1 state.rpy_deg=0)
  echo "expected with tolerances: $first"
  [ "$first" != match ] || fail "the tolerances left nothing to find"
  expect_in "$WORK/tol_some.out" "$first (difference"
  grep -q "topic attitude.*field rpy_deg" "$WORK/tol_some.out" &&
    fail "attitude.rpy_deg reported despite --tolerance rpy_deg=1"

  # a tolerance that matches no field is refused (a typo would check nothing)
  check typo.out 2 "$WORK/mass" --against "$WORK/a" --tolerance state.pos=1
  expect_in "$WORK/typo.out" "--tolerance state.pos matches no field of any sample"
}

# drop_param IN OUT KEY: a copy of log IN whose header lacks parameter KEY, as a log written
# before KEY existed would be (Debian's python3-cbor2)
drop_param() {
  /usr/bin/python3 - "$@" <<'PY'
import io, sys, cbor2
src, dst, key = sys.argv[1:4]
with open(src, "rb") as f:
    data = f.read()
inp = io.BytesIO(data)
header = cbor2.CBORDecoder(inp).decode()
assert key in header["params"], key
del header["params"][key]
with open(dst, "wb") as f:
    f.write(cbor2.dumps(header))
    f.write(data[inp.tell():])
PY
}

one_sided_param_case() {
  run a
  run mass --set physics.mass=0.027000001
  # a golden log made before physics.thrust_map existed: the run holds its default (an enum
  # choice, formatted as the header writes it), so it is equal, with a note
  drop_param "$WORK/a/run.cbor" "$WORK/old_thrust_map.cbor" physics.thrust_map
  check old_default.out 0 "$WORK/a" --against "$WORK/old_thrust_map.cbor"
  expect_in "$WORK/old_default.out" "note: parameter physics.thrust_map: only in run, at its default"
  expect_in "$WORK/old_default.out" "cfsim-check: match:"
  # the same on the other side: the run is the older log
  check old_run.out 0 "$WORK/old_thrust_map.cbor" --against "$WORK/a"
  expect_in "$WORK/old_run.out" "note: parameter physics.thrust_map: only in golden, at its default"
  # a one-sided parameter away from its default is a difference
  drop_param "$WORK/a/run.cbor" "$WORK/old_mass.cbor" physics.mass
  check old_mass.out 1 "$WORK/mass" --against "$WORK/old_mass.cbor"
  expect_in "$WORK/old_mass.out" "header: parameter physics.mass: only in run (0.0270000009999"
}

unreadable_case() {
  run a
  check missing.out 2 "$WORK/nothing" --against "$WORK/a"
  expect_in "$WORK/missing.out" "cfsim-check: run log: $WORK/nothing"
  head -c 20000 "$WORK/a/run.cbor" >"$WORK/cut.cbor"
  check cut.out 2 "$WORK/cut.cbor" --against "$WORK/a"
  echo "not a log" >"$WORK/text.cbor"
  check text.out 2 "$WORK/a" --against "$WORK/text.cbor"
  expect_in "$WORK/text.out" "golden log: $WORK/text.cbor"
  check usage.out 2 "$WORK/a"
  check badtol.out 2 "$WORK/a" --against "$WORK/a" --tolerance pos_m=-1
  expect_in "$WORK/badtol.out" "ABS must be a finite number >= 0"
}

run_case identical identical_case
run_case parameter parameter_case
run_case one_sided_param one_sided_param_case
run_case unreadable unreadable_case
finish_cases
