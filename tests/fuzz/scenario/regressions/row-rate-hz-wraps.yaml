run:
  row_rate_hz: 4294967296
