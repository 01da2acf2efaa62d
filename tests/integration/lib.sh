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

# Debian's interpreter, which has the python3-* packages ./cfsim installs (a python3 earlier on
# PATH, such as a pyenv shim, may not). A link on PATH, not a shell function: a function started
# in the background would be a subshell whose PID is not the interpreter's.
if [ -x /usr/bin/python3 ]; then
  mkdir -p "$WORK/.python"
  ln -s /usr/bin/python3 "$WORK/.python/python3"
  export PATH="$WORK/.python:$PATH"
fi
PIDS=()
PID_FILES=() # "name pid" files (a launcher's DIR/pids) whose processes are ours too
BIN_REAL="$(cd "$BIN" && pwd -P)"

# Kill (SIGKILL) and reap what this test started: every PID in PIDS, and every PID listed in a
# tracked PID file that still runs one of our programs (a PID of a long-gone process may have
# been reused by someone else's).
stop_started() {
  local f name p exe
  for f in "${PID_FILES[@]:-}"; do
    [ -n "$f" ] && [ -f "$f" ] || continue
    while read -r name p; do
      exe="$(readlink "/proc/$p/exe" 2>/dev/null)" || continue
      case "$exe" in "$BIN_REAL"/*) kill -9 "$p" 2>/dev/null || true ;; esac
    done <"$f"
  done
  for p in "${PIDS[@]:-}"; do [ -n "$p" ] && kill -9 "$p" 2>/dev/null || true; done
  for p in "${PIDS[@]:-}"; do [ -n "$p" ] && wait "$p" 2>/dev/null || true; done
}
cleanup() {
  stop_started
  rm -rf "$WORK"
}
trap cleanup EXIT
trap 'exit 143' TERM # run the EXIT trap (and its cleanup) when the test is stopped
trap 'exit 130' INT

fail() { echo "FAIL: $*" >&2; exit 1; }

# A loopback Cyclone configuration with a fresh discovery tag, for processes started by hand
# (writer histories as the launcher sizes them for up to 64 vehicles at the default window).
loopback_config() {
  local tag="cfsim-test-$$-$RANDOM$RANDOM"
  sed -e "s/@TAG@/$tag/" -e "s/@WHC_HIGH_INIT@/2 MB/" "$SRC/qos/loopback.xml.in" >"$WORK/cyclonedds.xml"
  export CYCLONEDDS_URI="file://$WORK/cyclonedds.xml"
}

# start NAME CMD...: run CMD in the background, output to $WORK/NAME.log, remember its PID.
start() {
  local name="$1"; shift
  "$@" >"$WORK/$name.log" 2>&1 &
  PIDS+=("$!")
  eval "PID_$name=$!"
}

# track_pid_file FILE: the processes FILE lists ("name pid" lines) are stopped by the cleanup.
track_pid_file() { PID_FILES+=("$1"); }

# A UDP port on loopback that is free now (the kernel's pick), for a fakecf or a device to bind.
free_port() {
  python3 -c 'import socket; s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

# A python3 that imports numpy: the one on PATH, else Debian's (python3-numpy). The real
# executable, not a shim that may pick another interpreter in another directory.
python_with_numpy() {
  local p
  for p in python3 /usr/bin/python3; do
    if command -v "$p" >/dev/null && "$p" -c "import numpy" 2>/dev/null; then
      "$p" -c "import sys; print(sys.executable)"
      return 0
    fi
  done
  return 1
}

# machine_loaded: status 0 if the 1-minute load average is above the number of cores (a
# wall-clock bound then also measures how long the machine kept the process waiting).
machine_loaded() { awk -v cores="$(nproc)" '{ exit !($1 > cores) }' /proc/loadavg; }

# Milliseconds of wall-clock time (no fork of date).
now_ms() {
  local us="${EPOCHREALTIME//[!0-9]/}"
  echo $((us / 1000))
}

# wait_gone PID MS: wait up to MS ms for PID to end; status 1 if it is still there.
wait_gone() {
  local deadline=$(($(now_ms) + $2))
  while kill -0 "$1" 2>/dev/null; do
    [ "$(now_ms)" -lt "$deadline" ] || return 1
    sleep 0.05
  done
}

# start_chain_by_hand ARG...: the test/chain run started by hand, no launcher (so no supervision
# of its children): the time-master (summary in $WORK/summary.json), chain_a to chain_d and the
# recorder ($WORK/run.cbor), each with --scenario test/chain ARG..., on a fresh loopback tag.
start_chain_by_hand() {
  loopback_config
  local s=(--scenario test/chain "$@") name
  start master "$BIN/cfsim-timemaster" "${s[@]}" --summary "$WORK/summary.json"
  for name in chain_a chain_b chain_c chain_d; do
    start "$name" "$BIN/cfsim-testchain" "${s[@]}" --name "$name"
  done
  start recorder "$BIN/cfsim-recorder" "${s[@]}" --log "$WORK/run.cbor"
}

# mtime_ms FILE: when FILE was last written, in the milliseconds of now_ms.
mtime_ms() {
  local t
  t=$(stat -c %.3Y "$1")
  echo "${t/./}"
}

# exit_of PID: prints the exit status of a background child of this shell that has ended.
exit_of() {
  local rc=0
  wait "$1" || rc=$?
  echo "$rc"
}

# pid_of FILE NAME: the PID recorded for NAME in a launcher's pids file.
pid_of() { awk -v n="$2" '$1 == n { print $2 }' "$1"; }

# wait_lines FILE N MS: wait up to MS ms until FILE has at least N lines.
wait_lines() {
  local deadline=$(($(now_ms) + $3))
  until [ -f "$1" ] && [ "$(wc -l <"$1")" -ge "$2" ]; do
    [ "$(now_ms)" -lt "$deadline" ] || return 1
    sleep 0.05
  done
}

# wait_growing FILE MS: wait up to MS ms until FILE exists and grows within 0.2 s.
wait_growing() {
  local deadline=$(($(now_ms) + $2)) size
  while :; do
    if [ -f "$1" ]; then
      size=$(stat -c %s "$1")
      sleep 0.2
      [ "$(stat -c %s "$1")" -gt "$size" ] && return 0
    else
      sleep 0.05
    fi
    [ "$(now_ms)" -lt "$deadline" ] || return 1
  done
}

# expect_in FILE TEXT: fail unless FILE contains TEXT (a fixed string); shows FILE if not.
expect_in() {
  grep -qF -- "$2" "$1" 2>/dev/null && return 0
  echo "--- $1:" >&2
  cat "$1" >&2 2>/dev/null || true
  fail "$1 does not contain: $2"
}

# none_alive FILE: fail if a process listed in FILE ("name pid" lines) still exists.
none_alive() {
  local name p
  while read -r name p; do
    ! kill -0 "$p" 2>/dev/null || fail "$name (pid $p) is still alive"
  done <"$1"
}

# run_case NAME FUNCTION: run one case of a test in a subshell with its own directory
# ($WORK/NAME) and cleanup, so a failing case neither hides the others nor leaves processes.
# finish_cases fails the test if any case failed.
CASES_FAILED=()
run_case() {
  local name="$1" rc=0 t0
  shift
  echo "== $name"
  t0=$(now_ms)
  set +e
  (
    set -e
    WORK="$WORK/$name"
    mkdir -p "$WORK"
    PIDS=()
    PID_FILES=()
    trap stop_started EXIT
    "$@"
  )
  rc=$?
  set -e
  if [ "$rc" -eq 0 ]; then echo "ok: $name ($(($(now_ms) - t0)) ms)"; else
    echo "FAILED: $name ($(($(now_ms) - t0)) ms)"
    CASES_FAILED+=("$name")
  fi
}
finish_cases() {
  [ "${#CASES_FAILED[@]}" -eq 0 ] || fail "failed cases: ${CASES_FAILED[*]}"
  echo "all cases passed"
}

# fail_show MESSAGE: fail, first showing the tail of every log and summary under $WORK.
fail_show() {
  local f
  for f in "$WORK"/*.log "$WORK"/*/summary.json; do
    [ -f "$f" ] || continue
    echo "--- $f (last 20 lines):" >&2
    tail -n 20 "$f" >&2
  done
  fail "$@"
}

# relay_flight SCENARIO FAKECF_ARGS... -- LAUNCH_ARGS...: a real-time `object: crazyflie` flight
# of SCENARIO into $WORK/cf (output in $WORK/cf.log) on a fresh cfsim-fakecf (FAKECF_ARGS
# added), through the relay that decodes every packet with the firmware's struct layouts
# (tests/crtp/fw_layout_proxy.py, records in $WORK/packets.jsonl); both end after the stop
# setpoint. Sets behind: how far cfsim-crtp fell behind the wall clock, ms.
relay_flight() {
  local scenario="$1" dev_port relay_port
  shift
  local fake_args=()
  while [ "$#" -gt 0 ] && [ "$1" != -- ]; do
    fake_args+=("$1")
    shift
  done
  [ "$#" -gt 0 ] && shift
  dev_port=$(free_port)
  relay_port=$(free_port)
  start fakecf "$BIN/cfsim-fakecf" --listen "udp://127.0.0.1:$dev_port" --max-seconds 60 \
    "${fake_args[@]}"
  start relay python3 "$SRC/tests/crtp/fw_layout_proxy.py" "$relay_port" "$dev_port" \
    "$WORK/packets.jsonl" 60
  "$BIN/cfsim-launch" "$scenario" --realtime 1 --out "$WORK/cf" --set run.lease_s=1 \
    --set object=crazyflie --set "run.crazyflie_uri=udp://127.0.0.1:$relay_port" \
    --set crtp.watchdog_s=1 --set crtp.data_timeout_s=5 "$@" \
    >"$WORK/cf.log" 2>&1 || fail_show "the $scenario crazyflie run failed"
  wait_gone "$PID_fakecf" 5000 || fail_show "the fakecf did not end after the stop setpoint"
  wait_gone "$PID_relay" 6000 || fail_show "the relay did not end after the stop setpoint"
  cat "$WORK/fakecf.log"
  expect_in "$WORK/fakecf.log" "cfsim-fakecf: flight over (stop setpoint)"
  behind="$(sed -n 's/.*behind the wall clock at most \([0-9.]*\) ms.*/\1/p' "$WORK/cf.log" |
    head -n 1)"
}

# exit_judged RC WHAT: the end of a test whose flight is judged only when it kept up with the
# wall clock: RC 77 (its packets were right, the flight not judged) exits 77, which ctest shows
# as skipped, never passed; any other non-zero RC fails.
exit_judged() {
  if [ "$1" -eq 77 ]; then
    echo "SKIP: packets as the firmware reads them, but $2 was flown on a loaded machine"
    exit 77
  fi
  [ "$1" -eq 0 ] || fail_show "see above"
  echo "PASS: $2 as the firmware reads it"
}
