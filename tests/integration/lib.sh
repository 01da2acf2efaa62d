# Shared helpers of the integration tests (sourced). Every test:
#  - runs inside a private network namespace with only loopback where the kernel allows it,
#    on top of the loopback-only Cyclone configuration the launcher writes;
#  - stops the processes it started, by PID, also when it fails.
set -euo pipefail
BIN="${CFSIM_BIN:?CFSIM_BIN must point at build/bin}"
SRC="${CFSIM_SRC:?CFSIM_SRC must point at the source tree}"

if [ -z "${CFSIM_TEST_ISOLATED:-}" ]; then
  if unshare -n true 2>/dev/null; then
    export CFSIM_TEST_ISOLATED=1
    exec unshare -n bash -c 'ip link set lo up && exec bash "$0" "$@"' "$0" "$@"
  fi
  echo "note: network namespaces refused here; loopback configuration only"
  export CFSIM_TEST_ISOLATED=0
fi

WORK="$(mktemp -d /tmp/cfsim-test.XXXXXX)"
PIDS=()
cleanup() {
  for p in "${PIDS[@]:-}"; do [ -n "$p" ] && kill -9 "$p" 2>/dev/null || true; done
  for p in "${PIDS[@]:-}"; do [ -n "$p" ] && wait "$p" 2>/dev/null || true; done
  rm -rf "$WORK"
}
trap cleanup EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }

# A loopback Cyclone configuration with a fresh discovery tag, for processes started by hand.
loopback_config() {
  local tag="cfsim-test-$$-$RANDOM$RANDOM"
  sed "s/@TAG@/$tag/" "$SRC/qos/loopback.xml.in" >"$WORK/cyclonedds.xml"
  export CYCLONEDDS_URI="file://$WORK/cyclonedds.xml"
}

# start NAME CMD...: run CMD in the background, output to $WORK/NAME.log, remember its PID.
start() {
  local name="$1"; shift
  "$@" >"$WORK/$name.log" 2>&1 &
  PIDS+=("$!")
  eval "PID_$name=$!"
}
