#!/usr/bin/env bash
# Issue 21: clients/python/examples/hover_policy.py with a small training budget: CEM on the
# vector environment learns a hover policy, written to a file, that then flies (read back from
# the file) fused, distributed in lockstep on the white-box object (bit-identical to the fused
# flight, the example checks), on the ODE object, and against cfsim-fakecf (paper-2022, stated)
# over CRTP in real time; every flight ends within 0.4 m of the target over its last second
# (the deterministic lockstep white-box flight within 0.15 m; the Crazyflie flight runs on the
# wall clock, where a busy machine costs accuracy, so it gets the general bound). The example
# stops what it starts.
. "$(dirname "$0")/lib.sh"
PY="$(python_with_numpy)" || fail "no python3 with numpy (Debian: python3-numpy)"
export CFSIM_BIN="$BIN"
"$PY" "$SRC/clients/python/examples/hover_policy.py" --iterations 4 --population 16 --starts 2 \
  --work "$WORK/policy" --max-error 0.4 >"$WORK/out.txt" 2>&1 || {
  cat "$WORK/out.txt"
  fail "the training or one of the flights failed"
}
cat "$WORK/out.txt"
[ -s "$WORK/policy/policy.json" ] || fail "no policy file written"
for flight in "fused (training env)" "lockstep, white-box" "lockstep, ODE object" "crazyflie (cfsim-fakecf)"; do
  grep -q "^$flight " "$WORK/out.txt" || fail "no flight '$flight'"
done
awk '/^lockstep, white-box/ { if ($NF > 0.15) bad = bad " " $0 } END { if (bad) { print bad; exit 1 } }' \
  "$WORK/out.txt" || fail "the lockstep white-box flight ends farther than 0.15 m from the target"
grep -q "flight over (stop setpoint)" "$WORK/policy/fakecf.log" || fail "fakecf did not see the stop"
# the file alone flies the same again (no training)
"$PY" "$SRC/clients/python/examples/hover_policy.py" --policy "$WORK/policy/policy.json" \
  --skip-crazyflie --work "$WORK/again" --max-error 0.4 >"$WORK/again.txt" 2>&1 ||
  { cat "$WORK/again.txt"; fail "flying the policy file again failed"; }
diff <(grep "^lockstep" "$WORK/out.txt") <(grep "^lockstep" "$WORK/again.txt") ||
  fail "the policy file flies differently the second time"
echo "policy trained on the vector environment, flown from its file on four objects"
