#!/usr/bin/env bash
# Issue 17: the time-master's stall watchdog blames the participant that stopped, not one
# waiting for it. Waiters repeat their unchanged progress every CFS_WAITING_REPORT_S (1 s), so
# their progress is as old as the culprit's: only who still reports tells them apart. The
# participants are started by hand (no launcher, so no freeze detection of its children fires
# first) and the hung one stays alive and answers DDS (liveliness holds), so the watchdog alone
# decides. A stall timeout of several report periods gives every waiter time to re-report.
# Only the watchdog may decide, by construction rather than by timing (with a 1 s lease the
# first version of this test ended now and then in "liveliness lost" under load, once naming
# two waiters): the lease is 30 s, so no lapse can count before the 4 s watchdog fires (a lapse
# counts after one more lease), and the participants step on their own threads
# (run.exec=waitset), so the hang blocks only the culprit's stepping thread while Cyclone's
# threads go on answering and asserting its liveliness (with run.exec=listener a step can run
# on Cyclone's receive thread, and one that never returns there stops that process's DDS). The
# blame rule is the time-master's, the same in both execution modes.
# The culprit hangs at its first tick: the waiters that cannot start either have progress as old
# as the culprit's, so blaming the oldest progress (the old rule) names the first of them in the
# line-up instead (checked by breaking the rule: the chain_b, chain_c and chain_d cases fail).
. "$(dirname "$0")/lib.sh"

# stall_blame CULPRIT [TICK]: CULPRIT stops progressing at TICK (600); the abort names it
stall_blame() {
  local culprit="$1" at="${2:-600}"
  start_chain_by_hand --set "test.hang_name=$culprit" --set "test.hang_at_tick=$at" \
    --set run.stall_timeout_s=4 --set run.lease_s=30 --set run.exec=waitset
  wait_gone "$PID_master" 30000 || fail_show "time-master still running after 30 s"
  local rc
  rc=$(exit_of "$PID_master")
  [ "$rc" -eq 3 ] || fail_show "time-master exit $rc, expected 3 (run aborted)"
  local reason
  reason=$(grep -F '"reason":' "$WORK/summary.json")
  echo "$culprit hung: $reason"
  # the stall, not liveliness
  grep -qF "made no progress" <<<"$reason" || fail_show "the abort is not the stall watchdog's"
  grep -qF "participant '$culprit' made no progress" <<<"$reason" ||
    fail_show "the abort blames another participant than $culprit"
  # every other participant is named only as waiting behind it, never as the stalled one
  for name in chain_a chain_b chain_c chain_d recorder; do
    [ "$name" = "$culprit" ] && continue
    if grep -qF "participant '$name' made no progress" <<<"$reason"; then
      fail_show "the abort blames $name, which was waiting"
    fi
  done
  grep -qF "participant '$culprit' made no progress" "$WORK/master.log" ||
    fail_show "the time-master's message does not blame $culprit"
}

for c in chain_a chain_b chain_c chain_d; do run_case "${c}_at_0" stall_blame "$c" 0; done
run_case chain_b_mid_run stall_blame chain_b 600
finish_cases
