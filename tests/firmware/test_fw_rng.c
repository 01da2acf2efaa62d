/* fw_rng: a pure function of its key; statistics of many draws. Known answers come from an
 * independent Python evaluation of the documented construction (SplitMix64 finaliser chain). */
#include "fw_test.h"

#include <stdlib.h>

#include "fw_rng.h"

#define N_DRAWS 200000

static void test_known_answers(void **state) {
  (void)state;
  const fw_rng_key zero = {0, 0, 0, 0};
  assert_true(fw_rng_bits(&zero, 0) == 0x2130748aaac80268ull);
  const fw_rng_key key = {42, 3, 2, 123456789};
  assert_true(fw_rng_bits(&key, 5) == 0xf16e5f32bcf47b18ull);
  const fw_rng_key g = {7, 1, FW_RNG_STREAM_GYRO, 1000};
  assert_near(fw_rng_gaussian(&g, 0), 0.0679188322067982, 1e-15);
}

static void test_same_key_same_value(void **state) {
  (void)state;
  const fw_rng_key a = {1234, 2, FW_RNG_STREAM_ACCEL, 99};
  fw_rng_key b = a;
  assert_true(fw_rng_bits(&a, 4) == fw_rng_bits(&b, 4));
  assert_near(fw_rng_gaussian(&a, 1), fw_rng_gaussian(&b, 1), 0);
  /* no hidden state: other draws in between change nothing */
  const double first = fw_rng_uniform(&a, 0);
  for (uint32_t i = 0; i < 1000; i++)
    (void)fw_rng_uniform(&b, i);
  assert_near(fw_rng_uniform(&a, 0), first, 0);
}

static int compare_u64(const void *x, const void *y) {
  const uint64_t a = *(const uint64_t *)x, b = *(const uint64_t *)y;
  return a < b ? -1 : (a > b);
}

/* Every field of the key matters: a grid of 8 seeds x 8 vehicles x 2 streams x 64 ticks x 4
 * indices gives 32768 distinct 64-bit values. */
static void test_every_field_changes_the_value(void **state) {
  (void)state;
  enum { N = 8 * 8 * 2 * 64 * 4 };
  uint64_t *v = malloc(N * sizeof *v);
  assert_non_null(v);
  size_t n = 0;
  for (uint64_t seed = 0; seed < 8; seed++)
    for (uint32_t veh = 0; veh < 8; veh++)
      for (uint32_t stream = 1; stream <= 2; stream++)
        for (uint64_t tick = 0; tick < 64; tick++)
          for (uint32_t idx = 0; idx < 4; idx++) {
            const fw_rng_key k = {seed, veh, stream, tick};
            v[n++] = fw_rng_bits(&k, idx);
          }
  qsort(v, n, sizeof *v, compare_u64);
  for (size_t i = 1; i < n; i++)
    assert_true(v[i] != v[i - 1]);
  free(v);
}

static void test_uniform_statistics(void **state) {
  (void)state;
  double sum = 0.0, sum_sq = 0.0;
  long bins[100] = {0};
  for (uint64_t t = 0; t < N_DRAWS; t++) {
    const fw_rng_key k = {5, 0, FW_RNG_STREAM_GYRO, t};
    const double u = fw_rng_uniform(&k, 0);
    assert_true(u >= 0.0 && u < 1.0);
    sum += u;
    sum_sq += u * u;
    bins[(int)(u * 100.0)]++;
  }
  const double mean = sum / N_DRAWS, var = sum_sq / N_DRAWS - mean * mean;
  /* 4 standard errors: sigma_mean = sqrt(1/12 / N) = 6.5e-4; sigma_var = sqrt(1/180 / N) */
  assert_near(mean, 0.5, 4.0 * sqrt(1.0 / 12.0 / N_DRAWS));
  assert_near(var, 1.0 / 12.0, 4.0 * sqrt(1.0 / 180.0 / N_DRAWS));
  /* chi-square with 99 degrees of freedom: mean 99, sd 14.1; 160 is beyond 4 sd */
  const double expected = N_DRAWS / 100.0;
  double chi2 = 0.0;
  for (int i = 0; i < 100; i++)
    chi2 += (bins[i] - expected) * (bins[i] - expected) / expected;
  assert_true(chi2 < 160.0);
}

static void test_gaussian_statistics(void **state) {
  (void)state;
  double sum = 0.0, sum_sq = 0.0, sum_4 = 0.0;
  long within_one_sigma = 0;
  for (uint64_t t = 0; t < N_DRAWS; t++) {
    const fw_rng_key k = {11, 1, FW_RNG_STREAM_ACCEL, t};
    const double z = fw_rng_gaussian(&k, 2);
    assert_true(isfinite(z));
    sum += z;
    sum_sq += z * z;
    sum_4 += z * z * z * z;
    within_one_sigma += fabs(z) < 1.0;
  }
  const double mean = sum / N_DRAWS, var = sum_sq / N_DRAWS - mean * mean;
  assert_near(mean, 0.0, 4.0 / sqrt(N_DRAWS));                   /* 0.0089 */
  assert_near(sqrt(var), 1.0, 4.0 / sqrt(2.0 * N_DRAWS));        /* 0.0063 */
  assert_near(sum_4 / N_DRAWS, 3.0, 4.0 * sqrt(96.0 / N_DRAWS)); /* kurtosis 3, var(z^4) = 96 */
  const double p = 0.682689492;                                  /* P(|z| < 1) */
  assert_near((double)within_one_sigma / N_DRAWS, p, 4.0 * sqrt(p * (1 - p) / N_DRAWS));
}

/* Sample correlation of the Gaussians of two keys that differ in one field. */
static double correlation(fw_rng_key (*make_a)(uint64_t), fw_rng_key (*make_b)(uint64_t)) {
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
  for (uint64_t t = 0; t < N_DRAWS; t++) {
    const fw_rng_key ka = make_a(t), kb = make_b(t);
    const double a = fw_rng_gaussian(&ka, 0), b = fw_rng_gaussian(&kb, 0);
    sa += a;
    sb += b;
    saa += a * a;
    sbb += b * b;
    sab += a * b;
  }
  const double n = N_DRAWS;
  return (sab / n - sa / n * sb / n) /
         sqrt((saa / n - sa / n * sa / n) * (sbb / n - sb / n * sb / n));
}

static fw_rng_key gyro_v0(uint64_t t) {
  return (fw_rng_key){3, 0, FW_RNG_STREAM_GYRO, t};
}
static fw_rng_key accel_v0(uint64_t t) {
  return (fw_rng_key){3, 0, FW_RNG_STREAM_ACCEL, t};
}
static fw_rng_key gyro_v1(uint64_t t) {
  return (fw_rng_key){3, 1, FW_RNG_STREAM_GYRO, t};
}
static fw_rng_key gyro_next_tick(uint64_t t) {
  return (fw_rng_key){3, 0, FW_RNG_STREAM_GYRO, t + 1};
}
static fw_rng_key gyro_seed4(uint64_t t) {
  return (fw_rng_key){4, 0, FW_RNG_STREAM_GYRO, t};
}

static void test_streams_are_uncorrelated(void **state) {
  (void)state;
  const double bound = 4.0 / sqrt(N_DRAWS); /* 4 standard errors of r under independence */
  assert_true(fabs(correlation(gyro_v0, accel_v0)) < bound);
  assert_true(fabs(correlation(gyro_v0, gyro_v1)) < bound);
  assert_true(fabs(correlation(gyro_v0, gyro_next_tick)) < bound);
  assert_true(fabs(correlation(gyro_v0, gyro_seed4)) < bound);
  /* and the check itself can fail: a stream against itself */
  assert_near(correlation(gyro_v0, gyro_v0), 1.0, 1e-12);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_known_answers),
      cmocka_unit_test(test_same_key_same_value),
      cmocka_unit_test(test_every_field_changes_the_value),
      cmocka_unit_test(test_uniform_statistics),
      cmocka_unit_test(test_gaussian_statistics),
      cmocka_unit_test(test_streams_are_uncorrelated),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
