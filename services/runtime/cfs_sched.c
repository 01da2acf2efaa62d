#include "cfs_sched.h"

uint64_t cfs_gcd(uint64_t a, uint64_t b) {
  while (b) {
    uint64_t r = a % b;
    a = b;
    b = r;
  }
  return a;
}

uint64_t cfs_lcm(uint64_t a, uint64_t b, uint64_t max) {
  if (a == 0) return b;
  if (b == 0) return a;
  uint64_t q = a / cfs_gcd(a, b);
  if (q > max / b) return 0;
  return q * b;
}

uint32_t cfs_base_rate(const uint32_t *rates_hz, int n) {
  uint64_t l = 0;
  for (int i = 0; i < n; i++) {
    if (rates_hz[i] == 0) continue;
    l = cfs_lcm(l, rates_hz[i], CFS_MAX_BASE_RATE_HZ);
    if (l == 0) return 0;
  }
  return (uint32_t)l;
}

int64_t cfs_grant_horizon(int64_t current, int64_t min_progress, int64_t window, int64_t end_tick,
                          int64_t paced_limit) {
  int64_t h = min_progress + window;
  if (h > end_tick) h = end_tick;
  if (paced_limit >= 0 && h > paced_limit) h = paced_limit;
  return h > current ? h : current;
}
