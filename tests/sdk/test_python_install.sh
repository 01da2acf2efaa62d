#!/usr/bin/env bash
# Issue 21: cfsim installed, used from outside the source tree. `cmake --install` into a
# temporary prefix puts libcfsim-client.so, its headers, the Python package (in
# lib/python3/dist-packages), the IDL and the example there; Debian's python3 with only
# PYTHONPATH set imports cfsim from the prefix, which finds the prefix's library, programs and
# scenarios (not the build tree's); the README's Python example runs as written, a distributed
# lockstep run and a vector environment step, and nothing is left in TMPDIR. Then the same with
# the package pip-installed (offline) into a virtual environment.
. "$(dirname "$0")/../integration/lib.sh"
PY="$(python_with_numpy)" || fail "no python3 with numpy (Debian: python3-numpy)"
BUILD="$(cd "$BIN/.." && pwd)"
PREFIX="$WORK/prefix"

stop_prefix_pids() { # the installed programs' processes are ours too
  local f name p exe
  for f in "$WORK"/tmp/*/pids; do
    [ -f "$f" ] || continue
    while read -r name p; do
      exe="$(readlink "/proc/$p/exe" 2>/dev/null)" || continue
      case "$exe" in "$PREFIX"/*) kill -9 "$p" 2>/dev/null || true ;; esac
    done <"$f"
  done
}
trap 'stop_prefix_pids; cleanup' EXIT

cmake --install "$BUILD" --prefix "$PREFIX" >"$WORK/install.log" 2>&1 ||
  fail_show "cmake --install failed"
for f in lib/libcfsim-client.so include/cfsim/cfsim_client.h include/cfsim/cfsim_vec.h \
  lib/python3/dist-packages/cfsim/__init__.py lib/python3/dist-packages/cfsim/_install.py \
  share/cfsim/idl/cfsim.idl share/cfsim/examples/hover_policy.py bin/cfsim-launch bin/cfsim-fakecf \
  bin/cfsim-crtp; do
  [ -e "$PREFIX/$f" ] || fail "not installed: $f"
done

# the README's Python example, as written, from a directory outside the tree
awk '/^```python$/ { block = ""; on = 1; next } on && /^```$/ { if (block ~ /cfsim from an install/) { printf "%s", block; exit } on = 0; next } on { block = block $0 "\n" }' \
  "$SRC/README.md" >"$WORK/readme_example.py"
grep -q "cfsim.make_vec" "$WORK/readme_example.py" || fail "README's Python example not found"
mkdir -p "$WORK/elsewhere" "$WORK/tmp"
run_py() {
  (cd "$WORK/elsewhere" && env -u CFSIM_BIN -u CFSIM_CLIENT_LIB -u CFSIM_SCENARIO_DIR -u CFSIM_SRC \
    TMPDIR="$WORK/tmp" PYTHONPATH="$PREFIX/lib/python3/dist-packages" "$PY" "$@")
}
run_py - "$PREFIX" <<'PYEOF' >"$WORK/paths.out" 2>&1 || { cat "$WORK/paths.out"; fail "import from the prefix failed"; }
import os, sys
import cfsim
from cfsim import client
prefix = os.path.realpath(sys.argv[1])
for what, path in (("package", cfsim.__file__), ("library", client._find_library()),
                   ("programs", client.default_bin_dir())):
    if not os.path.realpath(path).startswith(prefix + "/"):
        sys.exit("%s from %s, not from the prefix %s" % (what, path, prefix))
client.load()
if not os.environ["CFSIM_SCENARIO_DIR"].startswith(sys.argv[1]):
    sys.exit("scenarios from %s" % os.environ["CFSIM_SCENARIO_DIR"])
print("package, library, programs and scenarios from the prefix")
PYEOF
cat "$WORK/paths.out"
run_py "$WORK/readme_example.py" >"$WORK/readme.out" 2>&1 || { cat "$WORK/readme.out"; fail "the README's Python example failed from the install"; }
[ -z "$(ls -A "$WORK/tmp")" ] || fail "files left in TMPDIR: $(ls -A "$WORK/tmp")"
echo "README's Python example ran from the install (lockstep and vector); nothing left in TMPDIR"

# pip: `pip install ./clients/python` into a new virtual environment, offline (--no-index; the
# build backend is Debian's setuptools, seen through --system-site-packages with numpy, so
# --no-build-isolation). From a copy: setuptools writes build/ and cfsim.egg-info beside the
# sources. The package then finds the prefix's library through CFSIM_CLIENT_LIB alone, and the
# programs and scenarios beside it; the README example runs from outside the tree.
"$PY" -m venv --help >/dev/null 2>&1 || fail "python3 has no venv module (Debian: python3-venv)"
cp -r "$SRC/clients/python" "$WORK/pkg"
"$PY" -m venv --system-site-packages "$WORK/venv" >"$WORK/venv.log" 2>&1 ||
  { cat "$WORK/venv.log"; fail "python3 -m venv failed (Debian: python3-venv)"; }
"$WORK/venv/bin/python" -m pip --version >/dev/null 2>&1 || fail "the venv has no pip (Debian: python3-pip)"
"$WORK/venv/bin/python" -m pip install --no-index --no-build-isolation "$WORK/pkg" \
  >"$WORK/pip.log" 2>&1 || { cat "$WORK/pip.log"; fail "pip install ./clients/python failed"; }
run_venv() {
  (cd "$WORK/elsewhere" && env -u CFSIM_BIN -u CFSIM_SCENARIO_DIR -u CFSIM_SRC -u PYTHONPATH \
    CFSIM_CLIENT_LIB="$PREFIX/lib/libcfsim-client.so" TMPDIR="$WORK/tmp" "$WORK/venv/bin/python" "$@")
}
run_venv - "$WORK/venv" "$PREFIX" <<'PYEOF' >"$WORK/pip_paths.out" 2>&1 || { cat "$WORK/pip_paths.out"; fail "import of the pip-installed cfsim failed"; }
import os, sys
import cfsim
from cfsim import client
venv, prefix = os.path.realpath(sys.argv[1]), os.path.realpath(sys.argv[2])
if not os.path.realpath(cfsim.__file__).startswith(venv + "/"):
    sys.exit("package from %s, not from the venv %s" % (cfsim.__file__, venv))
for what, path in (("library", client._find_library()), ("programs", client.default_bin_dir())):
    if not os.path.realpath(path).startswith(prefix + "/"):
        sys.exit("%s from %s, not from the prefix %s" % (what, path, prefix))
client.load()
if not os.path.realpath(os.environ.get("CFSIM_SCENARIO_DIR", "")).startswith(prefix + "/"):
    sys.exit("scenarios from %s" % os.environ.get("CFSIM_SCENARIO_DIR"))
print("pip-installed package from the venv; library, programs and scenarios from the prefix")
PYEOF
cat "$WORK/pip_paths.out"
run_venv "$WORK/readme_example.py" >"$WORK/pip_readme.out" 2>&1 ||
  { cat "$WORK/pip_readme.out"; fail "the README's Python example failed with the pip-installed package"; }
[ -z "$(ls -A "$WORK/tmp")" ] || fail "files left in TMPDIR: $(ls -A "$WORK/tmp")"
echo "pip install ./clients/python (offline, in a venv): the README's Python example ran from it"
