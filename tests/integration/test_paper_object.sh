#!/usr/bin/env bash
# A paper scenario, every block its own process, matches a reference run row by row.
#   test_paper_object.sh SCENARIO REFERENCE COLUMNS [--set k=v]...
. "$(dirname "$0")/lib.sh"
scenario="$1" ref="$2" cols="$3"; shift 3
"$BIN/cfsim-launch" "$scenario" --isolate --out "$WORK/run" "$@" || fail "run $scenario $*"
"$BIN/cfsim-export" "$WORK/run" --csv "$WORK/run.csv" || fail "export"
python3 "$SRC/tests/integration/match_reference.py" "$WORK/run.csv" "$ref" "$cols" \
  || fail "$scenario $* does not match $(basename "$ref") ($cols)"
