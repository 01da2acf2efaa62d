# Synthetic multi-rate chain (240/100/48/50 Hz) with a feedback loop, for runtime tests.
name: test/chain
object: none
clients: ["chain_a:cfsim-testchain", "chain_b:cfsim-testchain", "chain_c:cfsim-testchain",
          "chain_d:cfsim-testchain"]
run:
  rows: 600          # 2.5 s of 240 Hz rows
  record: 1
test:
  gain: 0.5
  bias: 1.0
