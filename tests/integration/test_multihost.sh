#!/usr/bin/env bash
# Multi-host on one machine (DESIGN.md section 9): network namespaces as hosts, joined by veth
# links to a bridge in its own namespace, DDS discovery by unicast peers (qos/lan.xml.in). The
# processes start from the commands `cfsim-launch --hosts FILE --print` prints, one host each:
#   a: timemaster, trajectory   b: physics   c: controller, sensors, estimator   d: recorder
# 1. the multi-host log is byte-identical to a loopback run of the same resolved scenario;
# 2. with nftables dropping 10% of the packets every host sends on its link: still identical;
#    prints how many packets were dropped, hence recovered by DDS retransmission;
# 3. host c's link cut mid-run: the time-master aborts within 2 s naming a participant of c,
#    and every process exits (by PID), none hangs.
# Everything stays inside the namespaces (private addresses, no route out); the namespaces are
# removed on exit, also on failure. Skips only where the kernel refuses network namespaces.
. "$(dirname "$0")/lib.sh"

SCENARIO=paper/lemniscate
# Lease 0.5 s rather than the default 0.25 s (as test_kill9.sh): on this shared 2-core machine a
# starved but live process can miss a 0.25 s lease. The lease changes no result (the log is
# still compared with loopback) and still detects a lost host well within the 2 s asked for.
LEASE=(--set run.lease_s=0.5)
HOSTS=(a b c d)
NS_BR="cfsim-br-$$"
declare -A NS ADDR
for i in 0 1 2 3; do
  h="${HOSTS[$i]}"
  NS[$h]="cfsim-$h-$$"
  ADDR[$h]="10.231.0.$((i + 1))"
done
CREATED=()

remove_namespaces() {
  local ns
  for ns in "${CREATED[@]:-}"; do [ -n "$ns" ] && ip netns del "$ns" 2>/dev/null || true; done
}
trap 'stop_started; remove_namespaces; rm -rf "$WORK"' EXIT

command -v ip >/dev/null || fail "no 'ip' (iproute2; ./cfsim installs it)"
command -v nft >/dev/null || fail "no 'nft' (nftables; ./cfsim installs it): cannot run the packet-loss case"

# --- the network: bridge namespace with br0, one veth link per host namespace
if ! ip netns add "$NS_BR" 2>"$WORK/netns.err"; then
  echo "SKIP: the kernel refuses network namespaces: $(cat "$WORK/netns.err")"
  exit 0
fi
CREATED+=("$NS_BR")
ip -n "$NS_BR" link set lo up
ip -n "$NS_BR" link add br0 type bridge || fail "cannot create a bridge in $NS_BR"
ip -n "$NS_BR" link set br0 up
for h in "${HOSTS[@]}"; do
  ns="${NS[$h]}"
  ip netns add "$ns" || fail "cannot create network namespace $ns"
  CREATED+=("$ns")
  # both ends are created inside namespaces: nothing appears in the test's own namespace
  ip -n "$NS_BR" link add "port-$h" type veth peer name eth0 netns "$ns" || fail "veth for $h"
  ip -n "$NS_BR" link set "port-$h" master br0 up
  ip -n "$ns" link set lo up
  ip -n "$ns" addr add "${ADDR[$h]}/24" dev eth0
  ip -n "$ns" link set eth0 up
done
echo "network: bridge namespace $NS_BR, hosts ${HOSTS[*]} at 10.231.0.1-4/24"

cat >"$WORK/hosts" <<EOF
# name address participants
a ${ADDR[a]} timemaster,trajectory
b ${ADDR[b]} physics
c ${ADDR[c]} controller,sensors,estimator
d ${ADDR[d]} recorder
EOF

# run_hosts DIR [--trace TDIR] [--set k=v]...: write DIR's per-host configurations with the
# launcher (with --trace: plus Cyclone tracing into TDIR), start every printed command in its
# host's namespace. Sets RUN_NAMES/RUN_PIDS (same order).
RUN_NAMES=()
RUN_PIDS=()
run_hosts() {
  local dir="$1" host="" line name trace=""
  shift
  if [ "${1:-}" = --trace ]; then
    trace="$2"
    shift 2
  fi
  "$BIN/cfsim-launch" "$SCENARIO" --out "$dir" --hosts "$WORK/hosts" --print "${LEASE[@]}" "$@" \
    >"$dir.commands" || fail "cfsim-launch --hosts --print failed"
  if [ -n "$trace" ]; then
    sed -i "s|</Domain>|  <Tracing><Category>trace</Category><OutputFile>$trace/\${CYCLONEDDS_PID}.log</OutputFile></Tracing>\n  </Domain>|" \
      "$dir"/cyclonedds-*.xml
  fi
  RUN_NAMES=()
  RUN_PIDS=()
  while IFS= read -r line; do
    case "$line" in
      "# host "*) read -r _ _ host _ <<<"$line" ;;
      "#"* | "") ;;
      *)
        [ -n "${NS[$host]:-}" ] || fail "command for unknown host '$host': $line"
        name="$(sed -n 's/.* --name \([^ ]*\).*/\1/p' <<<"$line")"
        name="${name:-timemaster}"
        start "$(basename "$dir")_$name" ip netns exec "${NS[$host]}" bash -c "$line"
        RUN_NAMES+=("$name")
        RUN_PIDS+=("$!")
        ;;
    esac
  done <"$dir.commands"
  [ "${#RUN_PIDS[@]}" -eq 7 ] || fail "expected 7 processes, the launcher printed ${#RUN_PIDS[@]}"
}

# wait_run MS [T0]: every process of the run ends within MS ms; with T0 (now_ms), sets GONE_MS
# to "name=ms ..." (when each was first seen gone, after T0).
GONE_MS=""
wait_run() {
  local deadline=$(($(now_ms) + $1)) i left
  local -A gone=()
  GONE_MS=""
  while :; do
    left=0
    for i in "${!RUN_PIDS[@]}"; do
      [ -n "${gone[$i]:-}" ] && continue
      if kill -0 "${RUN_PIDS[$i]}" 2>/dev/null; then
        left=$((left + 1))
      else
        gone[$i]=$(($(now_ms) - ${2:-0}))
      fi
    done
    [ "$left" -eq 0 ] && break
    if [ "$(now_ms)" -ge "$deadline" ]; then
      for i in "${!RUN_PIDS[@]}"; do
        [ -n "${gone[$i]:-}" ] || echo "still running after $1 ms: ${RUN_NAMES[$i]} (pid ${RUN_PIDS[$i]})" >&2
      done
      fail_show "processes of the run did not end within $1 ms"
    fi
    sleep 0.02
  done
  for i in "${!RUN_PIDS[@]}"; do GONE_MS+="${RUN_NAMES[$i]}=${gone[$i]} "; done
}

# exit status of every process of the run: "name=rc ..."
run_exits() {
  local i out=""
  for i in "${!RUN_PIDS[@]}"; do out+="${RUN_NAMES[$i]}=$(exit_of "${RUN_PIDS[$i]}") "; done
  echo "$out"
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

# --- 1. multi-host == loopback
nft_links accept
t0=$(now_ms)
run_hosts "$WORK/mh"
wait_run 120000
exits="$(run_exits)"
[ "$exits" = "timemaster=0 trajectory=0 physics=0 controller=0 sensors=0 estimator=0 recorder=0 " ] ||
  fail_show "multi-host run failed: $exits"
mh_ms=$(($(now_ms) - t0))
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
t0=$(now_ms)
run_hosts "$WORK/loss" --trace "$WORK/trace"
wait_run 240000
exits="$(run_exits)"
[ "$exits" = "timemaster=0 trajectory=0 physics=0 controller=0 sensors=0 estimator=0 recorder=0 " ] ||
  fail_show "multi-host run with 10% loss failed: $exits"
loss_ms=$(($(now_ms) - t0))
cmp "$WORK/loss/run.cbor" "$WORK/loop/run.cbor" || fail "with 10% loss the log differs from the loopback log"
sent=$(nft_total sent)
dropped=$(nft_total dropped)
rexmit=$(cat "$WORK"/trace/*.log | grep -o ' rexmit#[0-9]*' | awk -F'#' '{ n += $2 } END { print n + 0 }')
[ "$dropped" -gt 0 ] || fail "nftables dropped no packet"
[ "$rexmit" -gt 0 ] || fail "packets were dropped but Cyclone's trace shows no retransmit"
echo "10% loss: byte-identical to loopback; nftables dropped $dropped of $sent packets" \
  "($sent_lossless without loss); Cyclone resent $rexmit messages in answer to NACKs" \
  "(sum of rexmit#N in its trace); run ${loss_ms} ms, traced"
nft_links accept

# --- 3. cut host c's link mid-run (paced to wall clock, so the run is surely still going)
run_hosts "$WORK/cut" --set run.realtime=1
wait_growing "$WORK/cut/run.cbor" 15000 || fail_show "the run is not progressing (run.cbor does not grow)"
[ ! -e "$WORK/cut/summary.json" ] || fail_show "the run ended before the cut"
t0=$(now_ms)
ip -n "$NS_BR" link set port-c down
until grep -qF '"exit": "aborted"' "$WORK/cut/summary.json" 2>/dev/null; do
  [ $(($(now_ms) - t0)) -lt 5000 ] || fail_show "no abort in summary.json 5 s after cutting host c"
  sleep 0.02
done
abort_ms=$(($(now_ms) - t0))
reason="$(python3 -c "import json; print(json.load(open('$WORK/cut/summary.json'))['reason'])")"
echo "host c cut: time-master aborted after ${abort_ms} ms: $reason"
[ "$abort_ms" -le 2000 ] || fail_show "the abort took ${abort_ms} ms (limit 2000 ms)"
case "$reason" in
  "participant 'controller' "* | "participant 'sensors' "* | "participant 'estimator' "*)
    grep -qF "(liveliness lost)" <<<"$reason" || fail_show "reason is not a lost participant: $reason" ;;
  *) fail_show "the abort does not name a participant of host c: $reason" ;;
esac
wait_run 10000 "$t0"
exits="$(run_exits)"
echo "every process exited; ms after the cut: $GONE_MS"
echo "exit codes: $exits"
case "$exits" in timemaster=3\ *) ;; *) fail_show "time-master exit is not 3 (aborted): $exits" ;; esac
for name in trajectory physics controller sensors estimator recorder; do
  grep -qE "(^| )$name=0 " <<<"$exits" && fail_show "$name exited 0 from an aborted run"
done
echo "all multi-host cases passed"
