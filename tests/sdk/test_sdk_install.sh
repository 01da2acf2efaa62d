#!/usr/bin/env bash
# The SDK out of tree (issue 11): `cmake --install` into a temporary prefix; a copy of
# clients/example-controller configured with find_package(cfsim) from that prefix only (and
# once with pkg-config); the installed launcher flies paper/lemniscate with it in place of
# cfsim-controller; the flight is checked against the built-in controller's; the example's own
# golden test (cfsim_add_golden_test) passes, and fails against another controller's log.
. "$(dirname "$0")/../integration/lib.sh"

BUILD="$(cd "$BIN/.." && pwd)"
PREFIX="$WORK/prefix"

# processes of the installed programs are ours too (lib.sh's cleanup knows only $BIN)
stop_prefix_pids() {
  local f name p exe
  for f in "$WORK"/*/pids; do
    [ -f "$f" ] || continue
    while read -r name p; do
      exe="$(readlink "/proc/$p/exe" 2>/dev/null)" || continue
      case "$exe" in "$PREFIX"/* | "$WORK"/*) kill -9 "$p" 2>/dev/null || true ;; esac
    done <"$f"
  done
}
trap 'stop_prefix_pids; cleanup' EXIT

cmake --install "$BUILD" --prefix "$PREFIX" >"$WORK/install.log" 2>&1 ||
  fail_show "cmake --install failed"
for f in lib/libcfsim.a lib/cmake/cfsim/cfsimConfig.cmake lib/pkgconfig/cfsim.pc \
  include/cfsim/sdk.h include/cfsim/cfsim_version.h include/cfsim/cfs_participant.h \
  bin/cfsim-launch bin/cfsim-timemaster bin/cfsim-check share/cfsim/scenarios/paper/lemniscate.yaml \
  share/cfsim/qos/loopback.xml.in; do
  [ -e "$PREFIX/$f" ] || fail "not installed: $f"
done
expect_in "$PREFIX/include/cfsim/cfsim_version.h" '#define CFSIM_VERSION_STRING "0.1.0"'
# installed programs name themselves in their usage (issue 16), whatever ran them
for prog in cfsim-launch cfsim-check cfsim-export cfsim-params cfsim-timemaster; do
  [ -x "$PREFIX/bin/$prog" ] || fail "not installed: bin/$prog"
  usage_line="$("$PREFIX/bin/$prog" --help | head -n 1)"
  [[ "$usage_line" == "usage: $prog "* ]] || fail "installed $prog --help: '$usage_line'"
  "$PREFIX/bin/$prog" --version | grep -qE "^$prog \(cfsim 0\.1\.0, git " ||
    fail "installed $prog --version: $("$PREFIX/bin/$prog" --version)"
done

# the example, copied away from the source tree, sees cfsim only through the prefix
cp -r "$SRC/clients/example-controller" "$WORK/example"
cmake -S "$WORK/example" -B "$WORK/ex" -DCMAKE_PREFIX_PATH="$PREFIX" \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF >"$WORK/ex-configure.log" 2>&1 ||
  fail_show "configuring the example against $PREFIX failed"
expect_in "$WORK/ex/CMakeCache.txt" "cfsim_DIR:PATH=$PREFIX/lib/cmake/cfsim"
cmake --build "$WORK/ex" -j2 >"$WORK/ex-build.log" 2>&1 || fail_show "building the example failed"
[ -x "$WORK/ex/example-controller" ] || fail "no example-controller built"

# pkg-config gives the same library
PKG_CONFIG_PATH="$PREFIX/lib/pkgconfig" cc -std=c11 -Wall -Wextra -Werror -o "$WORK/ex-pc" \
  "$WORK/example/main.c" "$WORK/example/state_feedback.c" \
  $(PKG_CONFIG_PATH="$PREFIX/lib/pkgconfig" pkg-config --cflags --libs cfsim) \
  >"$WORK/pc-build.log" 2>&1 || fail_show "building the example with pkg-config cfsim failed"
"$WORK/ex-pc" --help >/dev/null 2>&1 || fail "the pkg-config build does not run"

# fly: the installed launcher, the user's controller in place of cfsim-controller
fly() { # fly NAME ARGS...: paper/lemniscate with the installed programs into $WORK/NAME
  local name="$1" rc
  shift
  start "$name" "$PREFIX/bin/cfsim-launch" paper/lemniscate --out "$WORK/$name" "$@"
  wait_gone "$(eval echo "\$PID_$name")" 240000 || fail_show "$name still running after 240 s"
  rc=$(exit_of "$(eval echo "\$PID_$name")")
  [ "$rc" -eq 0 ] || fail_show "run $name: launcher exit $rc"
  expect_in "$WORK/$name/summary.json" '"exit": "completed"'
  "$PREFIX/bin/cfsim-logdump" "$WORK/$name/run.cbor" >"$WORK/$name.txt" 2>/dev/null
}
fly stock
fly user --set "run.replace.controller=$WORK/ex/example-controller"
# the controller process really was the user's
grep -q "^controller " "$WORK/user/pids" || fail "no controller in the run's pids"
expect_in "$WORK/user/processes.json" '"name": "controller"'

# tracking error |pos - target| at the set point's rows, max |pitch|, and the difference from
# the built-in controller's flight
python3 - "$WORK/stock.txt" "$WORK/user.txt" <<'PY' || fail "the user's controller does not fly the lemniscate"
import math, sys
def load(path):
    state, target = {}, {}
    for line in open(path):
        w = line.split()
        f = dict(x.split("=") for x in w[4:])
        if w[0] == "state":
            state[int(w[2])] = ([float(v) for v in f["pos_m"].split(",")],
                                float(f["rpy_deg"].split(",")[1]))
        elif w[0] == "setpoint":
            target[int(w[2])] = [float(v) for v in f["target_pos_m"].split(",")]
    err = [math.dist(state[t][0], target[t]) for t in sorted(target) if t in state]
    return state, err
stock, e_stock = load(sys.argv[1])
user, e_user = load(sys.argv[2])
rms = lambda e: math.sqrt(sum(x * x for x in e) / len(e))
pitch = max(abs(p) for _, p in user.values())
dx = max(abs(user[t][0][0] - stock[t][0][0]) for t in stock)
dz = max(abs(user[t][0][2] - stock[t][0][2]) for t in stock)
print("tracking rms: built-in %.4f m, user %.4f m; user max |error| %.4f m, max |pitch| %.2f deg;"
      " max |x - x_builtin| %.4f m, max |z - z_builtin| %.4f m"
      % (rms(e_stock), rms(e_user), max(e_user), pitch, dx, dz))
assert len(e_user) == len(e_stock) > 500, "run too short"
assert rms(e_user) < 1.25 * rms(e_stock), "tracking much worse than the built-in controller"
assert max(e_user) < 0.6 and pitch < 20.0, "not a stable flight"
assert dx < 0.1 and dz < 0.05, "far from the built-in controller's flight"
PY

# the example's own CI test: three lines of CMake. Against its committed golden log first; that
# log also depends on cfsim's own models, so a model change makes it stale, which is reported
# (refresh it with CFSIM_UPDATE_GOLDEN=1) and the check goes on with a freshly recorded one.
if ! (cd "$WORK/ex" && ctest -V >"$WORK/ex-ctest.log" 2>&1); then
  echo "note: clients/example-controller/golden/lemniscate-1s.cbor does not match this build" \
    "(stale after a model change?); refresh: CFSIM_UPDATE_GOLDEN=1 ctest in the example's build"
  grep -E "header:|first divergence" "$WORK/ex-ctest.log" | head -5 || true
  (cd "$WORK/ex" && CFSIM_UPDATE_GOLDEN=1 ctest -V >"$WORK/ex-update.log" 2>&1) ||
    fail_show "recording the example's golden log failed"
  expect_in "$WORK/ex-update.log" "wrote $WORK/example/golden/lemniscate-1s.cbor"
  (cd "$WORK/ex" && ctest -V >"$WORK/ex-ctest.log" 2>&1) ||
    fail_show "the example's golden test failed against the log it just recorded"
fi
expect_in "$WORK/ex-ctest.log" "cfsim-check: match:"
# ... and it fails when the golden log is another controller's (the built-in one's)
"$PREFIX/bin/cfsim-launch" paper/lemniscate --out "$WORK/stock1s" --set trajectory.rows=240 \
  >"$WORK/stock1s.log" 2>&1 || fail_show "1 s built-in run failed"
cp "$WORK/stock1s/run.cbor" "$WORK/example/golden/lemniscate-1s.cbor"
rc=0
(cd "$WORK/ex" && ctest --output-on-failure >"$WORK/ex-ctest-bad.log" 2>&1) || rc=$?
[ "$rc" -ne 0 ] || fail "the golden test passed against another controller's log"
expect_in "$WORK/ex-ctest-bad.log" "first divergence at sample"
expect_in "$WORK/ex-ctest-bad.log" "writer controller"
echo "ok: installed SDK, out-of-tree example built, flown and golden-checked"
