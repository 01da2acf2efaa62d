# Network namespaces as hosts, for the multi-host tests (sourced after lib.sh). A bridge
# namespace holds a Linux bridge; every host namespace gets one veth link to it (its eth0) and
# a private address 10.231.0.N/24. Both ends of every link are created inside namespaces, and
# nothing is routed: no traffic can leave them. The namespaces (names unique with $$) are
# removed on exit, also on failure.

declare -A NS ADDR PORT # host -> namespace, address, bridge-side end of its link
NS_BR="cfsim-br-$$"
NETNS_CREATED=()

netns_remove() {
  local ns
  for ns in "${NETNS_CREATED[@]:-}"; do [ -n "$ns" ] && ip netns del "$ns" 2>/dev/null || true; done
}
trap 'stop_started; netns_remove; rm -rf "$WORK"' EXIT

# netns_hosts HOST...: the network, one namespace per host; exits 0 with "SKIP: ..." where the
# kernel refuses network namespaces.
netns_hosts() {
  local i=0 h ns
  command -v ip >/dev/null || fail "no 'ip' (iproute2; ./cfsim installs it)"
  if ! ip netns add "$NS_BR" 2>"$WORK/netns.err"; then
    echo "SKIP: the kernel refuses network namespaces: $(cat "$WORK/netns.err")"
    exit 0
  fi
  NETNS_CREATED+=("$NS_BR")
  ip -n "$NS_BR" link set lo up
  ip -n "$NS_BR" link add br0 type bridge || fail "cannot create a bridge in $NS_BR"
  ip -n "$NS_BR" link set br0 up
  for h in "$@"; do
    i=$((i + 1))
    ns="cfsim-$h-$$"
    NS[$h]="$ns"
    ADDR[$h]="10.231.0.$i"
    PORT[$h]="port-$i"
    ip netns add "$ns" || fail "cannot create network namespace $ns"
    NETNS_CREATED+=("$ns")
    ip -n "$NS_BR" link add "port-$i" type veth peer name eth0 netns "$ns" || fail "veth for $h"
    ip -n "$NS_BR" link set "port-$i" master br0 up
    ip -n "$ns" link set lo up
    ip -n "$ns" addr add "${ADDR[$h]}/24" dev eth0
    ip -n "$ns" link set eth0 up
  done
  echo "network: bridge namespace $NS_BR; hosts $* at 10.231.0.1-$i/24"
}

# The processes of one run: names and PIDs, in start order.
RUN_NAMES=()
RUN_PIDS=()
netns_new_run() {
  RUN_NAMES=()
  RUN_PIDS=()
}

# netns_start RUN NAME HOST COMMAND: run the shell COMMAND in HOST's namespace (output in
# $WORK/RUN_NAME.log); a command that ends with `exec PROGRAM ...` keeps the PID tracked.
netns_start() {
  [ -n "${NS[$3]:-}" ] || fail "no host '$3'"
  start "$1_$2" ip netns exec "${NS[$3]}" bash -c "$4"
  RUN_NAMES+=("$2")
  RUN_PIDS+=("$!")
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
