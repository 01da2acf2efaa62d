#!/usr/bin/env bash
# Issue 21: the cfsim package (Gymnasium API): vector == single == distributed lockstep, the API
# shape, render, errors, and no files left behind (gym_env.py says what exactly); the rates and
# motors action levels (gym_levels.py); the gymnasium.Env subclass path against a labelled
# stand-in of the API (gym_standin.py: it tests our use of the API, not Gymnasium).
. "$(dirname "$0")/lib.sh"
PY="$(python_with_numpy)" || fail "no python3 with numpy (Debian: python3-numpy)"
mkdir -p "$WORK/tmp"
# the lockstep runs' processes, started by the library, are ours to stop if the test fails
TMPDIR="$WORK/tmp" CFSIM_SRC="$SRC" "$PY" "$SRC/tests/integration/gym_env.py" || fail "gym_env.py failed"
# the rates and motors action levels: fused == lockstep for both profiles, and they do what they say
TMPDIR="$WORK/tmp" CFSIM_SRC="$SRC" "$PY" "$SRC/tests/integration/gym_levels.py" || fail "gym_levels.py failed"
[ -z "$(ls -A "$WORK/tmp")" ] || fail "the action-level runs left files behind: $(ls "$WORK/tmp")"
# cfsim's use of the Gymnasium API when gymnasium is importable, against a stand-in module
# named gymnasium (NOT Gymnasium: tests/integration/gymnasium_api_standin/README.md)
TMPDIR="$WORK/tmp" CFSIM_SRC="$SRC" "$PY" "$SRC/tests/integration/gym_standin.py" || fail "gym_standin.py failed"
