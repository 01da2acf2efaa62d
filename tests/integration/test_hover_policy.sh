#!/usr/bin/env bash
# Issue 21: clients/python/examples/hover_policy.py with a small training budget: CEM on the
# vector environment learns a hover policy, written to a file, that then flies (read back from
# the file) fused, distributed in lockstep on the white-box object (bit-identical to the fused
# flight, the example checks), on the ODE object, and against cfsim-fakecf (paper-2022, stated)
# over CRTP in real time; every flight ends within 0.4 m of the target over its last second
# (the deterministic lockstep white-box flight within 0.15 m; the Crazyflie flight runs on the
# wall clock, where a busy machine costs accuracy, so it gets the general bound). The example
# stops what it starts.
# The Crazyflie flight and a loaded machine: the run fell behind the wall clock while the
# Crazyflie flew on (seen: 0.92 m off at load 17-27). A failure that is the Crazyflie flight's
# alone, in a run more than LOADED_BEHIND_MS behind on a loaded machine (load average above the
# cores), is reported and the policy file flown again (ATTEMPTS flights in all); if no flight
# could be judged the test says so and exits 77 (ctest: skipped, never passed). A flight within
# the bound passes however far behind it was (measured: 378 ms behind at load 30, 0.25 m).
# The deterministic flights are judged every time.
LOADED_BEHIND_MS=100
ATTEMPTS=3
. "$(dirname "$0")/lib.sh"
PY="$(python_with_numpy)" || fail "no python3 with numpy (Debian: python3-numpy)"
export CFSIM_BIN="$BIN"

# crazyflie_late FILE: status 0 if the example's output FILE failed on the Crazyflie flight
# alone (every other flight within 0.4 m), and that run fell behind the wall clock by more than
# LOADED_BEHIND_MS on a loaded machine
crazyflie_late() {
  awk -v behind_max="$LOADED_BEHIND_MS" '
    /^crazyflie flight: behind the wall clock at most/ { behind = $9 }
    /^(fused|lockstep|crazyflie \(cfsim-fakecf\))/ && $NF ~ /^[0-9.]+$/ {
      if ($1 == "crazyflie") cf = $NF; else if ($NF > 0.4) other = 1 }
    END { exit !(cf > 0.4 && !other && behind + 0 > behind_max) }' "$1" && machine_loaded
}

rc=0
"$PY" "$SRC/clients/python/examples/hover_policy.py" --iterations 4 --population 16 --starts 2 \
  --work "$WORK/policy" --max-error 0.4 >"$WORK/out.txt" 2>&1 || rc=$?
cat "$WORK/out.txt"
crazyflie_judged=1
if [ "$rc" -ne 0 ]; then
  crazyflie_late "$WORK/out.txt" || fail "the training or one of the flights failed"
  crazyflie_judged=0
  echo "the Crazyflie flight fell behind the wall clock on a loaded machine: not judged"
fi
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
# the Crazyflie flight again, from the file, if the first one could not be judged
for ((attempt = 2; attempt <= ATTEMPTS && crazyflie_judged == 0; attempt++)); do
  rc=0
  "$PY" "$SRC/clients/python/examples/hover_policy.py" --policy "$WORK/policy/policy.json" \
    --work "$WORK/fly$attempt" --max-error 0.4 >"$WORK/fly$attempt.txt" 2>&1 || rc=$?
  cat "$WORK/fly$attempt.txt"
  if [ "$rc" -eq 0 ]; then
    crazyflie_judged=1
  else
    crazyflie_late "$WORK/fly$attempt.txt" || fail "flying the policy file (flight $attempt) failed"
    echo "flight $attempt: the Crazyflie flight fell behind the wall clock on a loaded machine: not judged"
  fi
done
if [ "$crazyflie_judged" -eq 0 ]; then
  echo "NOT JUDGED: the Crazyflie flight fell behind the wall clock by more than $LOADED_BEHIND_MS ms on a loaded machine in each of $ATTEMPTS flights; the other flights passed"
  exit 77
fi
echo "policy trained on the vector environment, flown from its file on four objects"
