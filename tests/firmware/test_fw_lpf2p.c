/* fw_lpf2p: coefficients against the table of docs/model/cf2-firmware.md 2.3 (6 digits), the Direct
 * Form II recursion, preload, the non-finite guard and the low-frequency group delays. */
#include "fw_test.h"

#include "fw_lpf2p.h"

typedef struct {
  double fs, fc, b0, a1, a2, group_delay_ms, delay_tol_ms;
} lpf_row;

/* docs/model/cf2-firmware.md 2.3, coefficients rounded there to 6 decimals; the delays to the last
 * digit given ("2.8", "15", "10"), so the tolerance is half that digit */
static const lpf_row table[] = {
    {1000, 80, 0.046132, -1.307285, 0.491812, 2.8, 0.05}, /* gyro */
    {1000, 30, 0.007820, -1.734726, 0.766007, 7.5, 0.05}, /* accelerometer */
    {500, 30, 0.027860, -1.475480, 0.586920, 7.4, 0.05},  /* rate-PID D filter */
    {500, 15, 0.007820, -1.734726, 0.766007, 15.0, 0.5},  /* attitude-PID D filter */
    {100, 20, 0.206572, -0.369527, 0.195816, 10.0, 0.5},  /* position/velocity D filter */
};

static void test_coefficients_match_document(void **state) {
  (void)state;
  for (size_t i = 0; i < sizeof table / sizeof table[0]; i++) {
    fw_lpf2p_coeffs c;
    assert_int_equal(fw_lpf2p_design(table[i].fs, table[i].fc, &c), 0);
    assert_near(c.b0, table[i].b0, 5e-7);
    assert_near(c.b1, 2.0 * table[i].b0, 1e-6);
    assert_near(c.b2, table[i].b0, 5e-7);
    assert_near(c.a1, table[i].a1, 5e-7);
    assert_near(c.a2, table[i].a2, 5e-7);
    /* DC gain 1: b0 + b1 + b2 = 1 + a1 + a2 */
    assert_near(c.b0 + c.b1 + c.b2, 1.0 + c.a1 + c.a2, 1e-15);
    /* low-frequency group delay of b0 (1 + z^-1)^2 / (1 + a1 z^-1 + a2 z^-2), in samples:
     * 1 - (a1 + 2 a2) / (1 + a1 + a2) */
    const double delay_ms =
        (1.0 - (c.a1 + 2.0 * c.a2) / (1.0 + c.a1 + c.a2)) * 1000.0 / table[i].fs;
    assert_near(delay_ms, table[i].group_delay_ms, table[i].delay_tol_ms);
  }
}

static void test_first_samples_from_zero_state(void **state) {
  (void)state;
  fw_lpf2p_coeffs c;
  fw_lpf2p_state s;
  assert_int_equal(fw_lpf2p_design(1000, 80, &c), 0);
  fw_lpf2p_clear(&s);
  /* unit step: w0 = 1, y0 = b0; w1 = 1 - a1, y1 = b0 (1 - a1) + b1 = b0 (3 - a1) */
  assert_near(fw_lpf2p_apply(&c, &s, 1.0), c.b0, 1e-15);
  assert_near(fw_lpf2p_apply(&c, &s, 1.0), c.b0 * (3.0 - c.a1), 1e-15);
  /* w2 = 1 - a1 (1 - a1) - a2, y2 = b0 (w2 + 2 w1 + w0) */
  const double w1 = 1.0 - c.a1, w2 = 1.0 - c.a1 * w1 - c.a2;
  assert_near(fw_lpf2p_apply(&c, &s, 1.0), c.b0 * (w2 + 2.0 * w1 + 1.0), 1e-15);
  for (int i = 0; i < 2000; i++)
    fw_lpf2p_apply(&c, &s, 1.0);
  assert_near(fw_lpf2p_apply(&c, &s, 1.0), 1.0, 1e-12);
}

static void test_preload_starts_in_steady_state(void **state) {
  (void)state;
  fw_lpf2p_coeffs c;
  fw_lpf2p_state s;
  assert_int_equal(fw_lpf2p_design(1000, 30, &c), 0);
  fw_lpf2p_preload(&c, &s, 2.5);
  for (int i = 0; i < 5; i++)
    assert_near(fw_lpf2p_apply(&c, &s, 2.5), 2.5, 1e-12);
}

static void test_bad_cutoff_keeps_coefficients(void **state) {
  (void)state;
  fw_lpf2p_coeffs c = {1, 2, 3, 4, 5};
  assert_int_equal(fw_lpf2p_design(1000, 0.0, &c), -1);
  assert_int_equal(fw_lpf2p_design(1000, -5.0, &c), -1);
  assert_int_equal(fw_lpf2p_design(1000, 500.0, &c), -1); /* at Nyquist */
  assert_near(c.b0, 1, 0);
  assert_near(c.a2, 5, 0);
}

static void test_non_finite_state_recovers(void **state) {
  (void)state;
  fw_lpf2p_coeffs c;
  fw_lpf2p_state s;
  assert_int_equal(fw_lpf2p_design(1000, 80, &c), 0);
  fw_lpf2p_clear(&s);
  s.d1 = NAN;
  /* w is replaced by x, but the NaN still sits in the delay line for two samples */
  assert_true(isnan(fw_lpf2p_apply(&c, &s, 1.0)));
  assert_near(s.d1, 1.0, 0);
  assert_true(isnan(fw_lpf2p_apply(&c, &s, 1.0)));
  assert_true(isfinite(fw_lpf2p_apply(&c, &s, 1.0)));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_coefficients_match_document),
      cmocka_unit_test(test_first_samples_from_zero_state),
      cmocka_unit_test(test_preload_starts_in_steady_state),
      cmocka_unit_test(test_bad_cutoff_keeps_coefficients),
      cmocka_unit_test(test_non_finite_state_recovers),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
