#!/usr/bin/env bash
# --fused (every participant in one process, no DDS) gives a log byte-identical to the
# distributed run (every block its own process), for every built-in paper scenario and both
# objects.
. "$(dirname "$0")/lib.sh"
n=0
for scenario in "$SRC"/services/scenarios/paper/*.yaml; do
  name="paper/$(basename "$scenario" .yaml)"
  for object in whitebox ode; do
    tag="$(basename "$scenario" .yaml)-$object"
    "$BIN/cfsim-launch" "$name" --isolate --set object=$object --out "$WORK/d-$tag" >/dev/null \
      || fail "distributed $name object=$object"
    "$BIN/cfsim-launch" "$name" --fused --set object=$object --out "$WORK/f-$tag" >/dev/null \
      || fail "fused $name object=$object"
    cmp "$WORK/d-$tag/run.cbor" "$WORK/f-$tag/run.cbor" \
      || fail "$name object=$object: fused log differs from the distributed log"
    echo "$name object=$object: fused == distributed ($(stat -c %s "$WORK/f-$tag/run.cbor") bytes)"
    n=$((n + 1))
  done
done
[ "$n" -ge 8 ] || fail "only $n scenario runs compared"
