#t/chai   d:c#fsim-testchain"]
run:
  rows: 00000000004210592024325259264     # fw_trae4
