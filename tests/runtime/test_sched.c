/* cfs_sched: the input-selection rule of README "Architecture" (index formulas, expected stamps,
 * a brute-force check), the base rate (LCM) and the grant rule of the time-master.
 *
 * The chain of the paper's EAGERx runs at base 1200 Hz: 240 Hz has period 5 ticks, 100 Hz 12,
 * 50 Hz 24 and 48 Hz 25. */
#include "runtime_test.h"

#include "cfs_sched.h"

#define BASE_HZ 1200
#define N_STEPS 600 /* consumer steps checked per pair: many periods of every ratio */

static int64_t period_ticks(int64_t rate_hz) {
  return BASE_HZ / rate_hz;
}

/* Latest producer step k whose time k/f_prod is not after the consumer time i/f_cons, found by
 * counting up (no division): the rule stated directly. */
static int64_t brute_index_read(int64_t i, int64_t f_cons, int64_t f_prod) {
  int64_t k = 0;
  while ((k + 1) * f_cons <= i * f_prod)
    k++;
  return k;
}

/* First consumer step i whose time is not before the producer time of step j. */
static int64_t brute_visible_from(int64_t j, int64_t f_prod, int64_t f_cons) {
  int64_t i = 0;
  while (i * f_prod < j * f_cons)
    i++;
  return i;
}

/* Index read by consumer step i, through the stamp the executor asks for at base 1200 Hz. */
static int64_t index_via_stamp(int64_t i, int64_t f_cons, int64_t f_prod) {
  int64_t t = i * period_ticks(f_cons);
  int64_t p = period_ticks(f_prod);
  int64_t stamp = cfs_expected_stamp(t, p);
  assert_int_equal(stamp % p, 0);
  return stamp / p;
}

/* A reader at 1/k of its producer's rate needs only every k-th sample: the one stamped at each
 * of its own ticks (so a thinned stream loses nothing it reads); otherwise no thinning. */
static void test_thinning(void **state) {
  (void)state;
  assert_int_equal(cfs_thinning(5, 1200, 48), 5);   /* 240 Hz state, 48 Hz trajectory */
  assert_int_equal(cfs_thinning(5, 1200, 240), 1);  /* same rate */
  assert_int_equal(cfs_thinning(24, 1200, 48), 1);  /* 50 Hz ODE state: 48 does not divide */
  assert_int_equal(cfs_thinning(25, 1200, 240), 1); /* a faster reader */
  assert_int_equal(cfs_thinning(5, 1200, 0), 1);    /* every sample (the recorder) */
  assert_int_equal(cfs_thinning(5, 1200, 80), 3);
  /* brute force: with k > 1, every tick a reader steps at is a stamp on the thinned grid */
  for (uint32_t r = 1; r <= 240; r++) {
    uint32_t k = cfs_thinning(5, 1200, r);
    if (k <= 1 || 1200 % r) continue;
    for (int64_t t = 0; t < 1200 * 3; t += 1200 / r)
      assert_int_equal(cfs_expected_stamp(t, 5) % (5 * (int64_t)k), 0);
  }
}

/* A consumer at f_cons reading a producer at f_prod: the hand-worked pairs {consumer step,
 * producer index}, then N_STEPS steps against the brute force and the closed form
 * floor(i f_prod / f_cons), by the formula and through the stamp the executor asks for. */
static void check_index_read(int64_t f_cons, int64_t f_prod, const int64_t (*hand)[2],
                             size_t n_hand) {
  for (size_t k = 0; k < n_hand; k++) {
    assert_int_equal(cfs_index_read(hand[k][0], f_cons, f_prod), hand[k][1]);
    assert_int_equal(index_via_stamp(hand[k][0], f_cons, f_prod), hand[k][1]);
  }
  for (int64_t i = 0; i < N_STEPS; i++) {
    int64_t want = brute_index_read(i, f_cons, f_prod);
    assert_int_equal(want, (f_prod * i) / f_cons);
    assert_int_equal(cfs_index_read(i, f_cons, f_prod), want);
    assert_int_equal(index_via_stamp(i, f_cons, f_prod), want);
  }
}

/* The 100 Hz controller reads 240 Hz sensor index floor(12j/5). */
static void test_100hz_reads_240hz(void **state) {
  (void)state;
  static const int64_t hand[][2] = {{0, 0}, {1, 2},  {2, 4},  {3, 7},
                                    {4, 9}, {5, 12}, {7, 16}, {100, 240}};
  check_index_read(100, 240, hand, sizeof hand / sizeof hand[0]);
}

/* The 240 Hz mixer sees the 100 Hz controller's output j from its step ceil(12j/5) on, and not
 * one step earlier. */
static void test_240hz_sees_100hz(void **state) {
  (void)state;
  static const int64_t hand[][2] = {{0, 0}, {1, 3}, {2, 5}, {3, 8}, {5, 12}, {10, 24}};
  for (size_t k = 0; k < sizeof hand / sizeof hand[0]; k++)
    assert_int_equal(cfs_index_visible_from(hand[k][0], 100, 240), hand[k][1]);
  for (int64_t j = 0; j < N_STEPS; j++) {
    int64_t from = cfs_index_visible_from(j, 100, 240);
    assert_int_equal(from, brute_visible_from(j, 100, 240));
    assert_int_equal(from, (12 * j + 4) / 5);
    /* through the stamps: mixer step `from` reads index >= j, step from-1 still reads < j */
    assert_true(index_via_stamp(from, 240, 100) >= j);
    if (from > 0) assert_true(index_via_stamp(from - 1, 240, 100) < j);
  }
}

/* The 50 Hz ODE at step n reads 48 Hz trajectory output floor(48n/50). */
static void test_50hz_reads_48hz(void **state) {
  (void)state;
  static const int64_t hand[][2] = {{0, 0},   {1, 0},   {25, 24}, {26, 24},
                                    {50, 48}, {51, 48}, {52, 49}};
  check_index_read(50, 48, hand, sizeof hand / sizeof hand[0]);
}

/* The 48 Hz trajectory client at step i reads 50 Hz ODE position floor(50i/48). */
static void test_48hz_reads_50hz(void **state) {
  (void)state;
  static const int64_t hand[][2] = {{0, 0}, {1, 1}, {23, 23}, {24, 25}, {47, 48}, {48, 50}};
  check_index_read(48, 50, hand, sizeof hand / sizeof hand[0]);
}

/* At every tick, the stamp picked is the latest producer stamp <= t, found by listing the
 * producer's stamps 0, P, 2P, ... */
static void test_expected_stamp_brute_force(void **state) {
  (void)state;
  static const int64_t periods[] = {1, 5, 12, 24, 25, 1200};
  for (size_t k = 0; k < sizeof periods / sizeof periods[0]; k++) {
    int64_t p = periods[k];
    for (int64_t t = 0; t <= 6 * BASE_HZ; t++) {
      int64_t latest = 0;
      for (int64_t s = 0; s <= t; s += p)
        latest = s;
      int64_t got = cfs_expected_stamp(t, p);
      assert_int_equal(got, latest);
      assert_true(got <= t && t < got + p);
    }
  }
}

/* 240, 100, 50 and 48 Hz give 1200 Hz; adding 1000, 500 and 250 Hz gives 6000 Hz. */
static void test_base_rate(void **state) {
  (void)state;
  const uint32_t paper[] = {240, 100, 50, 48};
  const uint32_t reordered[] = {48, 50, 100, 240};
  const uint32_t fast[] = {240, 100, 50, 48, 1000, 500, 250};
  const uint32_t with_zeros[] = {0, 240, 0, 100, 50, 0, 48};
  const uint32_t zeros[] = {0, 0};
  const uint32_t one[] = {7};
  assert_int_equal(cfs_base_rate(paper, 4), 1200);
  assert_int_equal(cfs_base_rate(reordered, 4), 1200);
  assert_int_equal(cfs_base_rate(fast, 7), 6000);
  assert_int_equal(cfs_base_rate(with_zeros, 7), 1200); /* the recorder declares 0 */
  assert_int_equal(cfs_base_rate(one, 1), 7);
  assert_int_equal(cfs_base_rate(zeros, 2), 0);
  assert_int_equal(cfs_base_rate(paper, 0), 0);
}

/* The limit is the planner's 1 MHz base clock (a tick of 1 us): an LCM of exactly 1 MHz is
 * the base rate, one above it is refused with 0 rather than wrapped or accepted. */
static void test_base_rate_overflow(void **state) {
  (void)state;
  const uint32_t primes[] = {999983, 999979}; /* two primes: LCM ~1e12 */
  const uint32_t at_limit[] = {1000000, 500000, 250};
  const uint32_t above_limit[] = {1000000, 3};
  const uint32_t just_above[] = {500000, 3}; /* 1.5 MHz */
  const uint32_t below_limit[] = {200000, 3};
  assert_int_equal(CFS_MAX_BASE_RATE_HZ, 1000000);
  assert_int_equal(cfs_base_rate(primes, 2), 0);
  assert_int_equal(cfs_base_rate(at_limit, 3), 1000000);
  assert_int_equal(cfs_base_rate(above_limit, 2), 0);
  assert_int_equal(cfs_base_rate(just_above, 2), 0);
  assert_int_equal(cfs_base_rate(below_limit, 2), 600000);
}

static void test_gcd_lcm(void **state) {
  (void)state;
  assert_int_equal(cfs_gcd(1200, 1000), 200);
  assert_int_equal(cfs_gcd(0, 5), 5);
  assert_int_equal(cfs_lcm(4, 6, 100), 12);
  assert_int_equal(cfs_lcm(4, 6, 12), 12); /* exactly max is allowed */
  assert_int_equal(cfs_lcm(4, 6, 11), 0);
  assert_int_equal(cfs_lcm(0, 9, 100), 9);
  assert_int_equal(cfs_lcm(9, 0, 100), 9);
  assert_int_equal(cfs_lcm(1ull << 63, 3, UINT64_MAX), 0); /* 3 * 2^63 does not fit */
}

/* Strict lockstep at 240 Hz (window 5 ticks): the first grant lets ticks 0..4 run, then the
 * horizon follows the slowest participant. */
static void test_grant_slides(void **state) {
  (void)state;
  assert_int_equal(cfs_grant_horizon(-1, -1, 5, 1000, -1), 4);
  assert_int_equal(cfs_grant_horizon(4, 4, 5, 1000, -1), 9);
  assert_int_equal(cfs_grant_horizon(9, 7, 5, 1000, -1), 12);
  assert_int_equal(cfs_grant_horizon(12, 12, 320, 1000, -1), 332); /* window 64 periods */
}

static void test_grant_capped_at_end(void **state) {
  (void)state;
  assert_int_equal(cfs_grant_horizon(995, 997, 5, 1000, -1), 1000);
  assert_int_equal(cfs_grant_horizon(1000, 1000, 5, 1000, -1), 1000);
  assert_int_equal(cfs_grant_horizon(700, 699, 320, 1000, -1), 1000);
}

/* Paced runs never grant ticks whose wall-clock time has not come; 0 is a real limit, < 0 means
 * not paced. */
static void test_grant_paced(void **state) {
  (void)state;
  assert_int_equal(cfs_grant_horizon(-1, -1, 5, 1000, 0), 0);
  assert_int_equal(cfs_grant_horizon(10, 100, 5, 1000, 50), 50);
  assert_int_equal(cfs_grant_horizon(10, 100, 5, 1000, -1), 105);
  assert_int_equal(cfs_grant_horizon(10, 100, 5, 1000, 2000), 105);
}

static void test_grant_never_backwards(void **state) {
  (void)state;
  assert_int_equal(cfs_grant_horizon(12, 3, 5, 1000, -1), 12);       /* late progress report */
  assert_int_equal(cfs_grant_horizon(60, 100, 5, 1000, 40), 60);     /* pacing limit behind */
  assert_int_equal(cfs_grant_horizon(1000, 1000, 5, 900, -1), 1000); /* end below current */
}

/* The rule cannot deadlock: participants at 240/100/50/48 Hz that step up to the horizon and
 * report, and a master that re-grants, reach the end tick in at most end/window + 2 rounds,
 * with a horizon that only grows and never passes the end. */
static void run_lockstep(int64_t window, int64_t end, int64_t pace_per_round) {
  static const int64_t periods[] = {5, 12, 24, 25};
  enum { N = 4 };
  int64_t next[N] = {0, 0, 0, 0}, progress[N] = {-1, -1, -1, -1};
  int64_t horizon = -1, rounds = 0, paced = pace_per_round > 0 ? 0 : -1;
  for (;;) {
    int64_t minp = progress[0];
    for (int i = 1; i < N; i++)
      if (progress[i] < minp) minp = progress[i];
    if (minp >= end) break;
    int64_t h = cfs_grant_horizon(horizon, minp, window, end, paced);
    assert_true(h >= horizon);
    assert_true(h <= end);
    if (paced >= 0) assert_true(h <= paced || h == horizon);
    horizon = h;
    for (int i = 0; i < N; i++) {
      while (next[i] <= horizon)
        next[i] += periods[i]; /* step at ticks <= horizon only */
      progress[i] = next[i] - 1 > end ? end : next[i] - 1;
    }
    if (paced >= 0) paced += pace_per_round;
    assert_true(++rounds <= (pace_per_round > 0 ? end / pace_per_round : end / window) + 2);
  }
  assert_int_equal(horizon, end);
}

static void test_grant_lockstep_terminates(void **state) {
  (void)state;
  run_lockstep(5, 6000, 0);   /* strict */
  run_lockstep(320, 6000, 0); /* window 64 */
  run_lockstep(5, 6001, 0);   /* end tick not a multiple of any period */
  run_lockstep(320, 6000, 7); /* paced: the wall clock, not the window, limits */
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_thinning),
      cmocka_unit_test(test_100hz_reads_240hz),
      cmocka_unit_test(test_240hz_sees_100hz),
      cmocka_unit_test(test_50hz_reads_48hz),
      cmocka_unit_test(test_48hz_reads_50hz),
      cmocka_unit_test(test_expected_stamp_brute_force),
      cmocka_unit_test(test_base_rate),
      cmocka_unit_test(test_base_rate_overflow),
      cmocka_unit_test(test_gcd_lcm),
      cmocka_unit_test(test_grant_slides),
      cmocka_unit_test(test_grant_capped_at_end),
      cmocka_unit_test(test_grant_paced),
      cmocka_unit_test(test_grant_never_backwards),
      cmocka_unit_test(test_grant_lockstep_terminates),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
