/* cfs_sched: integer time arithmetic of the lockstep rule (README "Architecture", time and
 * lockstep).
 *
 * Time is a count of base-clock ticks; the base rate is the LCM of every declared rate, so
 * every period is a whole number of ticks. A consumer stepping at tick t uses, from each input,
 * the latest sample stamped <= t: with a producer of period P that is stamp floor(t/P)*P. */
#ifndef CFS_SCHED_H
#define CFS_SCHED_H

#include <stdint.h>

/* The fastest base clock a run may have: a tick of 1 us. 239 Hz beside 240 Hz needs 57360 Hz and
 * is accepted, 999983 Hz is not. The planner (cfs_plan) and cfs_base_rate both stop here. */
#define CFS_MAX_BASE_RATE_HZ 1000000u

uint64_t cfs_gcd(uint64_t a, uint64_t b);
/* Least common multiple; 0 if it would exceed max (guards against absurd rate sets). */
uint64_t cfs_lcm(uint64_t a, uint64_t b, uint64_t max);
/* Base rate for a set of rates (zeros ignored); 0 if none or above CFS_MAX_BASE_RATE_HZ. */
uint32_t cfs_base_rate(const uint32_t *rates_hz, int n);

/* Stamp of the sample a consumer at tick t reads from a producer of the given period. */
static inline int64_t cfs_expected_stamp(int64_t t, int64_t producer_period) {
  return t - t % producer_period;
}

/* How much a reader at read_rate_hz may thin a producer of the given period: k when the
 * producer's rate is k > 1 times the reader's, so every tick the reader steps at is one of
 * every k-th producer stamps and the others are never read; 1 otherwise (0: every sample). */
static inline uint32_t cfs_thinning(int64_t producer_period, uint32_t base_rate_hz,
                                    uint32_t read_rate_hz) {
  if (producer_period <= 0 || read_rate_hz == 0 || base_rate_hz % producer_period) return 1;
  uint32_t producer_rate = base_rate_hz / (uint32_t)producer_period;
  if (producer_rate % read_rate_hz) return 1;
  return producer_rate / read_rate_hz;
}

/* Index (producer step number) read by consumer step i, both as step counts of their own
 * rates: floor(i * f_prod / f_cons). A 100 Hz consumer of 240 Hz data reads floor(12i/5). */
static inline int64_t cfs_index_read(int64_t i, int64_t f_cons, int64_t f_prod) {
  return (i * f_prod) / f_cons;
}

/* First consumer step that sees producer output j: ceil(j * f_cons / f_prod). A 240 Hz consumer
 * of a 100 Hz producer sees output j from ceil(12j/5). */
static inline int64_t cfs_index_visible_from(int64_t j, int64_t f_prod, int64_t f_cons) {
  return (j * f_cons + f_prod - 1) / f_prod;
}

/* The grant rule of the time-master: the horizon slides to the slowest participant's progress
 * plus the window, never past the end tick, never past paced_limit when the run is paced to
 * the wall clock (paced_limit < 0: not paced), and never backwards. With every participant
 * reporting progress whenever it blocks on the horizon, this cannot deadlock. */
int64_t cfs_grant_horizon(int64_t current, int64_t min_progress, int64_t window, int64_t end_tick,
                          int64_t paced_limit);

#endif
