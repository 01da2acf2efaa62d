#!/usr/bin/env bash
# Issue 10: clients/client/examples/hover_search.py with a small search budget learns a policy
# that holds the target within 0.3 m over the last second on the white-box object, then flies
# it unchanged on the ODE object and, through the CRTP gateway, against cfsim-fakecf in real
# time, within the same bound. The example stops what it starts (cfsim-fakecf by its PID).
. "$(dirname "$0")/lib.sh"
export CFSIM_CLIENT_LIB="$BIN/../lib/libcfsim-client.so" CFSIM_BIN="$BIN"
python3 "$SRC/clients/client/examples/hover_search.py" --iterations 4 --population 8 \
  --work "$WORK/hover" --max-error 0.3 >"$WORK/out.txt" 2>&1 || {
  cat "$WORK/out.txt"
  fail "the policy search or one of its flights failed"
}
cat "$WORK/out.txt"
for object in white-box ode crazyflie; do
  grep -q "^$object" "$WORK/out.txt" || fail "no flight on $object"
done
grep -q "flight over (stop setpoint)" "$WORK/hover/fakecf.log" || fail "fakecf did not see the stop"
