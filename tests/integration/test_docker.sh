#!/usr/bin/env bash
# docker/ without a Docker engine (none here):
# 1. compose.yaml and docker/hosts: one service per participant, image, command,
#    CYCLONEDDS_URI, shared volume, peers by service name, start order (check_docker.py);
#    `docker compose config` and `docker-compose config` (Debian 12's 1.29) where they exist;
# 2. Dockerfile lint: named stages on debian:12, COPY sources exist, no compiler in the runtime
#    stage, its packages exist and cover every shared library of the built programs;
# 3. compose's setup step for real (cfsim-launch --hosts docker/hosts --print): the per-service
#    LAN configurations, and the printed commands equal compose's;
# 4. compose played on network namespaces: each service in its own namespace (its "container"),
#    service names resolved through a hosts file, started in compose's order with compose's
#    commands and environment: the run completes and its log is byte-identical to loopback.
. "$(dirname "$0")/lib.sh"
. "$(dirname "$0")/netns.sh"
CHECK="$SRC/tests/integration/check_docker.py"
python3 -c 'import yaml' 2>/dev/null || fail "python3 has no yaml module (python3-yaml; ./cfsim installs it)"

python3 "$CHECK" compose "$SRC" || fail "docker/compose.yaml or docker/hosts"
# the participants in compose's start order (configs below checks them against the lineup)
python3 "$CHECK" commands "$SRC" >"$WORK/commands" || fail "no start order from compose.yaml"
mapfile -t SERVICES < <(cut -f 1 "$WORK/commands")
N=${#SERVICES[@]}
echo "compose.yaml: $((N + 1)) services (setup + $N participants) agree with docker/hosts"
# both Compose implementations where present: v2 (the plugin) and Debian 12's docker-compose 1.29
composers=0
if docker compose version >/dev/null 2>&1; then
  docker compose -f "$SRC/docker/compose.yaml" config -q || fail "docker compose config rejects compose.yaml"
  echo "docker compose config: valid"
  composers=$((composers + 1))
fi
if docker-compose version >/dev/null 2>&1; then
  docker-compose -f "$SRC/docker/compose.yaml" config -q || fail "docker-compose config rejects compose.yaml"
  echo "docker-compose $(docker-compose version --short 2>/dev/null) config: valid"
  composers=$((composers + 1))
fi
[ "$composers" -gt 0 ] || echo "note: no docker compose here; compose.yaml checked by check_docker.py only"
python3 "$CHECK" dockerfile "$SRC" "$BIN" || fail "docker/Dockerfile"
echo "Dockerfile: stages build, runtime on debian:12; sources exist; runtime libraries complete"

# compose's setup, with the run directory in place of the /out volume (and a 1 s lease: under
# heavy load a starved live process can miss the default 0.25 s; no result depends on it)
RUN="$WORK/out"
"$BIN/cfsim-launch" paper/line --out "$RUN" --hosts "$SRC/docker/hosts" --print \
  --set run.lease_s=1 >"$WORK/printed" ||
  fail "cfsim-launch --hosts docker/hosts --print failed"
python3 "$CHECK" configs "$SRC" "$RUN" "$WORK/printed" || fail "setup output differs from compose.yaml"
echo "setup: $N LAN configurations (peers by service name), printed commands == compose's (the lineup)"

# compose on namespaces
netns_hosts "${SERVICES[@]}"
# Docker's DNS knows a service once its container runs: a service started in compose's order
# resolves itself and those before it, not those after it (Cyclone warns "unknown address" and
# goes on; the later ones find it). Each "container" gets such a hosts file.
echo "127.0.0.1 localhost" >"$WORK/etc-hosts"
netns_new_run
while IFS=$'\t' read -r svc uri prog args; do
  # what the container would run: the image's PATH is our build, /out our run directory
  cmd="exec $BIN/$prog ${args//$'\t'/ }"
  cmd="${cmd//\/out/$RUN}"
  uri="${uri//\/out/$RUN}"
  echo "${ADDR[$svc]} $svc" >>"$WORK/etc-hosts"
  cp "$WORK/etc-hosts" "$WORK/etc-hosts-$svc"
  # a private mount namespace per "container", where only its /etc/hosts is replaced
  netns_start compose "$svc" "$svc" "exec unshare -m --propagation private bash -c \
    'mount --bind $WORK/etc-hosts-$svc /etc/hosts && cd $RUN && CYCLONEDDS_URI=$uri $cmd'"
  sleep 0.2 # depends_on: service_started
done <"$WORK/commands"
[ "${#RUN_PIDS[@]}" -eq "$N" ] || fail "started ${#RUN_PIDS[@]} services, expected $N"
wait_run 60000
exits="$(run_exits)"
expected_exits="$(printf '%s=0 ' "${SERVICES[@]}")"
[ "$exits" = "$expected_exits" ] || fail_show "compose run failed: $exits (expected $expected_exits)"
"$BIN/cfsim-launch" "$RUN/scenario.yaml" --out "$WORK/loop" >"$WORK/loop.log" 2>&1 ||
  fail_show "loopback run failed"
cmp "$RUN/run.cbor" "$WORK/loop/run.cbor" || fail "the compose run's log differs from loopback"
first=$(head -n 1 "$WORK/commands" | cut -f 1)
unknown=$(grep -c "unknown address" "$WORK/compose_$first.log" || true)
[ "$unknown" -eq $((N - 1)) ] ||
  fail_show "$first, started first, resolved $((N - 1 - unknown)) later service names (expected none)"
echo "compose on namespaces: completed ($first started knowing no other service);" \
  "run.cbor byte-identical to loopback ($(stat -c %s "$RUN/run.cbor") bytes)"
