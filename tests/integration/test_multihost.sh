#!/usr/bin/env bash
# Multi-host on one machine (README "Running across machines"): network namespaces as hosts, joined by veth
# links to a bridge in its own namespace, DDS discovery by unicast peers (qos/lan.xml.in). The
# processes start from the commands `cfsim-launch --hosts FILE --print` prints, one host each:
#   a: timemaster, trajectory   b: physics   c: controller, sensors, estimator   d: recorder
# 1. the multi-host log is byte-identical to a loopback run of the same resolved scenario;
# 2. with nftables dropping 10% of the packets every host sends on its link: still identical;
#    prints the packets dropped (nft counters) and the retransmits (Cyclone's trace); and with
#    30% dropped: still identical;
# 3. host c's link cut mid-run: the time-master aborts within 4 s naming a participant of c,
#    and every process exits (by PID), none hangs;
# 4. the launcher's ssh path, with a stand-in for ssh: the same log.
# Everything stays inside the namespaces (private addresses, no route out); the namespaces are
# removed on exit, also on failure. Skips only where the kernel refuses network namespaces.
. "$(dirname "$0")/lib.sh"
. "$(dirname "$0")/netns.sh"

SCENARIO=paper/lemniscate
# The runs that compare logs use a 1 s lease: under heavy load (ctest -j2 on this shared 2-core
# machine) a starved but live process can miss the default 0.25 s one, and the lease changes
# no result (the log is still compared with a loopback run). The cut case measures how fast a
# lost host is noticed through liveliness (these processes are not the launcher's children):
# the same 1 s lease plus the 1 s for which a lapsed lease must stay lapsed
# (CFS_LIVELINESS_CONFIRM_S), within 4 s (shorter leases: at load 14 a live host was
# falsely lost, 0.25 s at start-up, 0.5 s once mid-run).
SLOW_LEASE=(--set run.lease_s=1)
HOSTS=(a b c d)
command -v nft >/dev/null || fail "no 'nft' (nftables; ./cfsim installs it): cannot run the packet-loss case"
netns_hosts "${HOSTS[@]}"

cat >"$WORK/hosts" <<EOF
# name address participants
a ${ADDR[a]} timemaster,trajectory
b ${ADDR[b]} physics
c ${ADDR[c]} controller,sensors,estimator
d ${ADDR[d]} recorder
EOF

# run_hosts DIR [--trace TDIR] [--set k=v]...: write DIR's per-host configurations with the
# launcher (with --trace: plus Cyclone tracing into TDIR), start every printed command in its
# host's namespace.
run_hosts() {
  local dir="$1" host="" line name trace=""
  shift
  if [ "${1:-}" = --trace ]; then
    trace="$2"
    shift 2
  fi
  "$BIN/cfsim-launch" "$SCENARIO" --out "$dir" --hosts "$WORK/hosts" --print "$@" \
    >"$dir.commands" || fail "cfsim-launch --hosts --print failed"
  if [ -n "$trace" ]; then
    sed -i "s|</Domain>|  <Tracing><Category>trace</Category><OutputFile>$trace/\${CYCLONEDDS_PID}.log</OutputFile></Tracing>\n  </Domain>|" \
      "$dir"/cyclonedds-*.xml
  fi
  netns_new_run
  while IFS= read -r line; do
    case "$line" in
      "# host "*) read -r _ _ host _ <<<"$line" ;;
      "#"* | "") ;;
      *)
        [ -n "${NS[$host]:-}" ] || fail "command for unknown host '$host': $line"
        name="$(sed -n 's/.* --name \([^ ]*\).*/\1/p' <<<"$line")"
        name="${name:-timemaster}"
        netns_start "$(basename "$dir")" "$name" "$host" "$line"
        ;;
    esac
  done <"$dir.commands"
  [ "${#RUN_PIDS[@]}" -eq 7 ] || fail "expected 7 processes, the launcher printed ${#RUN_PIDS[@]}"
}

# nft_links RULE: on every host, count the packets sent on its link (eth0) and pass them to
# RULE ("accept", or a drop rule); fresh counters.
nft_links() {
  local h
  for h in "${HOSTS[@]}"; do
    ip netns exec "${NS[$h]}" nft delete table inet cfsim_link 2>/dev/null || true
    ip netns exec "${NS[$h]}" nft -f - <<EOF || fail "nft rules for host $h"
table inet cfsim_link {
  counter sent {}
  counter dropped {}
  chain out {
    type filter hook output priority 0; policy accept;
    oifname "eth0" counter name "sent"
    oifname "eth0" $1
  }
}
EOF
  done
}
# nft_total COUNTER: packets counted by COUNTER over all hosts.
nft_total() {
  local h n total=0
  for h in "${HOSTS[@]}"; do
    n=$(ip netns exec "${NS[$h]}" nft list counter inet cfsim_link "$1" | awk '/packets/ { print $2 }')
    total=$((total + n))
  done
  echo "$total"
}

# complete_run DIR WHAT LIMIT_MS [run_hosts options]: a multi-host run into DIR that every
# process must complete (exit 0) within LIMIT_MS; sets RUN_MS to its wall time
complete_run() {
  local dir="$1" what="$2" limit="$3" t0 exits
  shift 3
  t0=$(now_ms)
  run_hosts "$dir" "$@" "${SLOW_LEASE[@]}"
  wait_run "$limit"
  exits="$(run_exits)"
  [ "$exits" = "timemaster=0 trajectory=0 physics=0 controller=0 sensors=0 estimator=0 recorder=0 " ] ||
    fail_show "multi-host run $what failed: $exits"
  RUN_MS=$(($(now_ms) - t0))
}

# --- 1. multi-host == loopback
nft_links accept
complete_run "$WORK/mh" "" 120000
mh_ms=$RUN_MS
sent_lossless=$(nft_total sent)
"$BIN/cfsim-launch" "$WORK/mh/scenario.yaml" --out "$WORK/loop" >"$WORK/loop.log" 2>&1 ||
  fail_show "loopback run of the same resolved scenario failed"
cmp "$WORK/mh/run.cbor" "$WORK/loop/run.cbor" || fail "multi-host log differs from the loopback log"
echo "multi-host == loopback: byte-identical run.cbor ($(stat -c %s "$WORK/mh/run.cbor") bytes); multi-host run ${mh_ms} ms, $sent_lossless packets on the links"

# --- 2. 10% loss on every host's link. Cyclone's trace (added to the launcher's per-host
# configurations for this run only) logs "rexmit#N" whenever a writer answers a reader's NACK
# with N messages (the lost samples again, or a gap): their sum is the retransmit count.
nft_links 'numgen random mod 10 == 0 counter name "dropped" drop'
mkdir -p "$WORK/trace"
complete_run "$WORK/loss" "with 10% loss" 240000 --trace "$WORK/trace"
loss_ms=$RUN_MS
cmp "$WORK/loss/run.cbor" "$WORK/loop/run.cbor" || fail "with 10% loss the log differs from the loopback log"
sent=$(nft_total sent)
dropped=$(nft_total dropped)
rexmit=$(cat "$WORK"/trace/*.log | grep -o ' rexmit#[0-9]*' | awk -F'#' '{ n += $2 } END { print n + 0 }')
[ "$dropped" -gt 0 ] || fail "nftables dropped no packet"
[ "$rexmit" -gt 0 ] || fail "packets were dropped but Cyclone's trace shows no retransmit"
echo "10% loss: byte-identical to loopback; nftables dropped $dropped of $sent packets" \
  "($sent_lossless without loss); Cyclone resent $rexmit messages in answer to NACKs" \
  "(sum of rexmit#N in its trace); run ${loss_ms} ms, traced"

# --- 2b. 30% loss on every link: retransmitting writers fill their histories, and writes wait
# for acknowledgements; Cyclone's receive thread, which processes those, never waits
# (cfs_exec.c), so the run completes with the same log (it once stalled: 3 runs of 3)
nft_links 'numgen random mod 10 < 3 counter name "dropped" drop'
complete_run "$WORK/loss30" "with 30% loss" 240000
loss30_ms=$RUN_MS
cmp "$WORK/loss30/run.cbor" "$WORK/loop/run.cbor" || fail "with 30% loss the log differs from the loopback log"
echo "30% loss: byte-identical to loopback; nftables dropped $(nft_total dropped) of" \
  "$(nft_total sent) packets; run ${loss30_ms} ms"
nft_links accept

# --- 3. cut host c's link mid-run (paced to wall clock, so the run is surely still going)
run_hosts "$WORK/cut" --set run.realtime=1 "${SLOW_LEASE[@]}"
wait_growing "$WORK/cut/run.cbor" 15000 || fail_show "the run is not progressing (run.cbor does not grow)"
[ ! -e "$WORK/cut/summary.json" ] || fail_show "the run ended before the cut"
t0=$(now_ms)
ip -n "$NS_BR" link set "${PORT[c]}" down
until grep -qF '"exit": "aborted"' "$WORK/cut/summary.json" 2>/dev/null; do
  [ $(($(now_ms) - t0)) -lt 6000 ] || fail_show "no abort in summary.json 6 s after cutting host c"
  sleep 0.02
done
abort_ms=$(($(now_ms) - t0))
reason="$(python3 -c "import json; print(json.load(open('$WORK/cut/summary.json'))['reason'])")"
echo "host c cut: time-master aborted after ${abort_ms} ms: $reason"
[ "$abort_ms" -le 4000 ] || fail_show "the abort took ${abort_ms} ms (limit 4000 ms)"
# every participant of host c is named (they are lost together), and nobody else
grep -qF "(liveliness lost)" <<<"$reason" || fail_show "reason is not a lost participant: $reason"
for p in controller sensors estimator; do
  grep -qF "'$p' (pid" <<<"$reason" || fail_show "the abort does not name $p of host c: $reason"
done
for p in timemaster trajectory physics recorder; do
  ! grep -qF "'$p' (pid" <<<"$reason" || fail_show "the abort names $p, which is alive: $reason"
done
wait_run 10000 "$t0"
exits="$(run_exits)"
echo "every process exited; ms after the cut: $GONE_MS"
echo "exit codes: $exits"
for name in "${RUN_NAMES[@]}"; do echo "  $name: $(tail -n 1 "$WORK/cut_$name.log")"; done
case "$exits" in timemaster=3\ *) ;; *) fail_show "time-master exit is not 3 (aborted): $exits" ;; esac
for name in trajectory physics controller sensors estimator recorder; do
  grep -qE "(^| )$name=0 " <<<"$exits" && fail_show "$name exited 0 from an aborted run"
done
ip -n "$NS_BR" link set "${PORT[c]}" up # host c back for the next case

# --- 4. the launcher's own ssh path (without --print), with a stand-in for ssh and scp: "ssh
# [options] ADDRESS COMMAND" runs COMMAND in the namespace of the host with that address, scp
# has nothing to copy (one file system). Real ssh (keys, -tt, SIGHUP) stays untested here.
mkdir -p "$WORK/shim"
{
  echo '#!/usr/bin/env bash'
  echo "echo \"ssh \$*\" >>'$WORK/ssh.log'"
  echo 'while [ "${1:0:1}" = - ]; do [ "$1" = -o ] && shift; shift; done # options: ignored'
  echo 'case "$1" in'
  for h in "${HOSTS[@]}"; do echo "  ${ADDR[$h]}) ns=${NS[$h]} ;;"; done
  echo '  *) echo "ssh stand-in: unknown host $1" >&2; exit 255 ;;'
  echo 'esac'
  echo 'shift; exec ip netns exec "$ns" bash -c "$*"'
} >"$WORK/shim/ssh"
printf '#!/bin/sh\necho "scp $*" >>"%s/ssh.log"\n' "$WORK" >"$WORK/shim/scp"
chmod +x "$WORK/shim/ssh" "$WORK/shim/scp"
track_pid_file "$WORK/ssh/pids"
t0=$(now_ms)
start ssh_launcher env PATH="$WORK/shim:$PATH" "$BIN/cfsim-launch" "$SCENARIO" --out "$WORK/ssh" \
  --hosts "$WORK/hosts" "${SLOW_LEASE[@]}"
wait_gone "$PID_ssh_launcher" 60000 || fail_show "the launcher (ssh path) still runs after 60 s"
rc=$(exit_of "$PID_ssh_launcher")
[ "$rc" -eq 0 ] || fail_show "the launcher (ssh path) exited $rc"
none_alive "$WORK/ssh/pids"
cmp "$WORK/ssh/run.cbor" "$WORK/loop/run.cbor" || fail "the ssh-path run's log differs from loopback"
starts=$(grep -c "^ssh -n -tt -o BatchMode=yes 10.231.0.[1-4] cd $WORK/ssh && CYCLONEDDS_URI=" "$WORK/ssh.log" || true)
[ "$starts" -eq 7 ] || fail_show "expected 7 process starts over ssh, saw $starts: $(cat "$WORK/ssh.log")"
echo "ssh path (stand-in ssh): 4 hosts prepared, 7 processes started and supervised, run" \
  "$(($(now_ms) - t0)) ms, log byte-identical to loopback"
echo "all multi-host cases passed"
