#!/usr/bin/env bash
# The synthetic multi-rate chain, distributed over DDS, equals the single-process reference;
# two runs give byte-identical logs; window 1 and window 64 give identical logs.
. "$(dirname "$0")/lib.sh"
"$BIN/cfsim-launch" test/chain --isolate --out "$WORK/w1" --window 1 || fail "run (window 1)"
"$BIN/cfsim-launch" test/chain --isolate --out "$WORK/w1b" --window 1 || fail "second run"
"$BIN/cfsim-launch" test/chain --isolate --out "$WORK/w64" --window 64 || fail "run (window 64)"
"$BIN/cfsim-logdump" "$WORK/w1/run.cbor" >"$WORK/dist.txt" || fail "log unreadable"
end=$(python3 -c "import json;print(json.load(open('$WORK/w1/summary.json'))['end_tick'])")
"$BIN/chain_ref" "$end" 0.5 1.0 >"$WORK/ref.txt"
lines=$(wc -l <"$WORK/ref.txt")
[ "$lines" -gt 1000 ] || fail "reference too short ($lines lines)"
diff "$WORK/ref.txt" "$WORK/dist.txt" >"$WORK/diff.txt" || { head "$WORK/diff.txt"; fail "distributed chain differs from the single-process reference"; }
echo "distributed chain == reference: $lines samples"
cmp "$WORK/w1/run.cbor" "$WORK/w1b/run.cbor" || fail "two runs gave different logs"
echo "two runs: byte-identical logs"
cmp "$WORK/w1/run.cbor" "$WORK/w64/run.cbor" || fail "window 1 and window 64 differ"
echo "window 1 == window 64: byte-identical logs"
