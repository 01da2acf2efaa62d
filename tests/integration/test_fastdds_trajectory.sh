#!/usr/bin/env bash
# The trajectory client on a second DDS vendor: cfsim-launch leaves the trajectory participant
# out (--external trajectory), cfsim-fastdds-trajectory (Fast DDS, types from the same IDL)
# takes its place through registration, Start, grants and progress, and the run's log is
# byte-identical to the all-Cyclone run's.
. "$(dirname "$0")/lib.sh"
TRAJ="$BIN/cfsim-fastdds-trajectory"
[ -x "$TRAJ" ] || fail "$TRAJ not built (Fast DDS missing: install libfastrtps-dev fastddsgen)"

"$BIN/cfsim-launch" paper/lemniscate --out "$WORK/cyclone" >"$WORK/cyclone.log" 2>&1 \
  || fail_show "all-Cyclone paper/lemniscate failed"

# Execution-only settings (not in the log): a loaded machine can keep a second vendor's start-up
# and discovery past the default 20 s start timeout, and starve its liveliness beyond the
# default 0.25 s lease (+ 1 s); both stay bounded.
start launch "$BIN/cfsim-launch" paper/lemniscate --external trajectory --out "$WORK/mixed" \
  --set run.start_timeout_s=60 --set run.lease_s=2
wait_lines "$WORK/launch.log" 1 10000 || fail_show "the launcher said nothing"
expect_in "$WORK/launch.log" "not starting 'trajectory'"
[ -f "$WORK/mixed/scenario.yaml" ] || fail_show "no resolved scenario"
start fastdds "$TRAJ" --scenario "$WORK/mixed/scenario.yaml" --name trajectory
wait_gone "$PID_launch" 120000 || fail_show "the mixed run did not end"
[ "$(exit_of "$PID_launch")" -eq 0 ] || fail_show "the mixed run failed"
wait_gone "$PID_fastdds" 10000 || fail_show "cfsim-fastdds-trajectory did not exit after Stop"
[ "$(exit_of "$PID_fastdds")" -eq 0 ] || fail_show "cfsim-fastdds-trajectory failed"
! grep -q '"trajectory"' "$WORK/mixed/processes.json" \
  || fail "the launcher started a trajectory participant itself"
cmp "$WORK/cyclone/run.cbor" "$WORK/mixed/run.cbor" \
  || fail_show "the log with the Fast DDS trajectory client differs from the all-Cyclone log"
echo "paper/lemniscate with the Fast DDS trajectory client: log identical" \
  "($(stat -c %s "$WORK/mixed/run.cbor") bytes)"

# a participant built from another scenario is refused by the digest, with a clear message
start launch2 "$BIN/cfsim-launch" paper/lemniscate --external trajectory --out "$WORK/bad" \
  --set run.start_timeout_s=10
wait_lines "$WORK/launch2.log" 1 10000 || fail_show "the launcher said nothing"
start fastdds2 "$TRAJ" --scenario "$WORK/bad/scenario.yaml" --name trajectory \
  --set trajectory.x_kp=0.06
wait_gone "$PID_fastdds2" 40000 || fail_show "a mismatched client did not give up"
[ "$(exit_of "$PID_fastdds2")" -ne 0 ] || fail "a client with another scenario was accepted"
expect_in "$WORK/fastdds2.log" "scenario differs from the time-master's"
wait_gone "$PID_launch2" 60000 || fail_show "the refused run did not end"
[ "$(exit_of "$PID_launch2")" -ne 0 ] || fail "the run with a refused participant succeeded"
echo "a Fast DDS client with another scenario is refused"
