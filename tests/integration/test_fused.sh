#!/usr/bin/env bash
# --fused (every participant in one process, no DDS) gives a log byte-identical to the
# distributed run (every block its own process), for every built-in paper scenario and both
# objects, and for swarm/64 with the largest window.
. "$(dirname "$0")/lib.sh"
n=0
for scenario in "$SRC"/services/scenarios/paper/*.yaml; do
  name="paper/$(basename "$scenario" .yaml)"
  for object in whitebox ode; do
    tag="$(basename "$scenario" .yaml)-$object"
    "$BIN/cfsim-launch" "$name" --isolate --set object=$object --out "$WORK/d-$tag" \
      >"$WORK/d-$tag.log" 2>&1 || fail_show "distributed $name object=$object"
    "$BIN/cfsim-launch" "$name" --fused --set object=$object --out "$WORK/f-$tag" \
      >"$WORK/f-$tag.log" 2>&1 || fail_show "fused $name object=$object"
    cmp "$WORK/d-$tag/run.cbor" "$WORK/f-$tag/run.cbor" \
      || fail_show "$name object=$object: fused log differs from the distributed log"
    echo "$name object=$object: fused == distributed ($(stat -c %s "$WORK/f-$tag/run.cbor") bytes)"
    n=$((n + 1))
  done
done
[ "$n" -ge 8 ] || fail "only $n scenario runs compared"

# The largest writer histories lockstep allows: 64 vehicles, a window of 128 periods. A writer
# whose history mark is below that bound waits in dds_write inside its receive thread, which
# processes the acknowledgements it waits for: the run stalls (it did with Cyclone's 30 kB).
"$BIN/cfsim-launch" swarm/64 --isolate --window 128 --out "$WORK/d-swarm64" \
  >"$WORK/d-swarm64.log" 2>&1 || fail_show "distributed swarm/64 --window 128"
"$BIN/cfsim-launch" swarm/64 --fused --out "$WORK/f-swarm64" >"$WORK/f-swarm64.log" 2>&1 ||
  fail_show "fused swarm/64"
cmp "$WORK/d-swarm64/run.cbor" "$WORK/f-swarm64/run.cbor" \
  || fail_show "swarm/64: fused log differs from the distributed log (window 128)"
echo "swarm/64 window 128: fused == distributed ($(stat -c %s "$WORK/f-swarm64/run.cbor") bytes)"
