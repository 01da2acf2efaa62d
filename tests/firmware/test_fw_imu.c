/* fw_imu: noise sigma = density / sqrt(dt), bias random walk, quantisation and range, the
 * low-pass filters, body-frame truth, and reproducible, order-independent noise. */
#include "fw_test.h"

#include <stdlib.h>

#include "fw_imu.h"
#include "fw_params.h"

#define PI 3.14159265358979323846
#define N_SAMPLES 100000

static const fw_imu_truth at_rest = {{0, 0, 0}, {0, 0, 0}};

static void test_defaults_and_sigma(void **state) {
  (void)state;
  fw_imu_params p;
  fw_sensors_params_default(&p);
  assert_near(p.gyro_lsb_dps, 4000.0 / 65536.0, 0);
  assert_near(p.acc_lsb_g, 48.0 / 65536.0, 0);
  assert_near(p.gyro_lpf_cutoff_hz, 80.0, 0);
  assert_near(p.acc_lpf_cutoff_hz, 30.0, 0);
  /* white noise: the raw samples' standard deviation is density / sqrt(dt), plus the
   * quantisation's lsb^2 / 12; 0.014 / sqrt(0.001) = 0.44272 deg/s, 175e-6 / sqrt(0.001) =
   * 5.534e-3 g */
  p.gyro_bias_rw_dps_rts = p.acc_bias_rw_g_rts = 0.0;
  fw_imu_state s;
  assert_int_equal(fw_imu_init(&p, &s), 0);
  double g_sum = 0, g_sq = 0, a_sum = 0, a_sq = 0;
  for (uint64_t t = 1; t <= N_SAMPLES; t++) {
    fw_imu_sample out;
    fw_imu_step(&p, &s, 0, t, &at_rest, &out);
    g_sum += out.gyro_raw_dps[1];
    g_sq += out.gyro_raw_dps[1] * out.gyro_raw_dps[1];
    a_sum += out.acc_raw_g[0];
    a_sq += out.acc_raw_g[0] * out.acc_raw_g[0];
  }
  const double g_sigma = sqrt(g_sq / N_SAMPLES - pow(g_sum / N_SAMPLES, 2));
  const double a_sigma = sqrt(a_sq / N_SAMPLES - pow(a_sum / N_SAMPLES, 2));
  const double g_expected = sqrt(pow(0.014 / sqrt(0.001), 2) + pow(p.gyro_lsb_dps, 2) / 12.0);
  const double a_expected = sqrt(pow(175e-6 / sqrt(0.001), 2) + pow(p.acc_lsb_g, 2) / 12.0);
  assert_near(g_expected, 0.44307, 1e-4);
  assert_near(a_expected, 5.5379e-3, 1e-6);
  /* 4 relative standard errors of a standard deviation: 4 / sqrt(2 N) = 0.9 % */
  const double rel = 4.0 / sqrt(2.0 * N_SAMPLES);
  assert_near(g_sigma, g_expected, rel * g_expected);
  assert_near(a_sigma, a_expected, rel * a_expected);
  assert_near(g_sum / N_SAMPLES, 0.0, 4.0 * g_expected / sqrt(N_SAMPLES));
}

/* Bias after n steps of a random walk: standard deviation bias_rw sqrt(n dt), here across 2000
 * independent vehicles (a different vehicle is a different stream). */
static void test_bias_random_walk(void **state) {
  (void)state;
  fw_imu_params p;
  fw_sensors_params_default(&p);
  p.gyro_noise_density_dps_rthz = p.acc_noise_density_g_rthz = 0.0;
  p.gyro_bias_rw_dps_rts = 0.01;
  p.acc_bias_rw_g_rts = 0.002;
  enum { VEHICLES = 2000, STEPS = 1000 };
  double g_sq = 0.0, a_sq = 0.0;
  for (uint32_t v = 0; v < VEHICLES; v++) {
    fw_imu_state s;
    assert_int_equal(fw_imu_init(&p, &s), 0);
    fw_imu_sample out;
    for (uint64_t t = 1; t <= STEPS; t++)
      fw_imu_step(&p, &s, v, t, &at_rest, &out);
    g_sq += s.gyro_bias_dps[2] * s.gyro_bias_dps[2];
    a_sq += s.acc_bias_g[0] * s.acc_bias_g[0];
  }
  /* after 1 s: 0.01 deg/s and 0.002 g; 4 / sqrt(2 x 2000) = 6.3 % */
  const double rel = 4.0 / sqrt(2.0 * VEHICLES);
  assert_near(sqrt(g_sq / VEHICLES), 0.01, rel * 0.01);
  assert_near(sqrt(a_sq / VEHICLES), 0.002, rel * 0.002);
}

static void test_quantisation_range_and_filter(void **state) {
  (void)state;
  fw_imu_params p;
  fw_sensors_params_default(&p);
  p.noise_enable = 0;
  p.gyro_bias_initial_dps[2] = 0.5;
  fw_imu_state s;
  assert_int_equal(fw_imu_init(&p, &s), 0);
  const double lsb = 4000.0 / 65536.0;
  /* x: 0.04 deg/s = 0.655 LSB -> 1 LSB; y: beyond range -> 32767 LSB; z: 0.02 + bias 0.5 */
  const fw_imu_truth truth = {{0.04 * PI / 180, 3000.0 * PI / 180, 0.02 * PI / 180},
                              {0.0, 0.0, 9.81}};
  fw_imu_sample out;
  fw_imu_step(&p, &s, 0, 1, &truth, &out);
  assert_near(out.gyro_raw_dps[0], lsb, 1e-15);
  assert_near(out.gyro_raw_dps[1], 32767.0 * lsb, 1e-12);
  assert_near(out.gyro_raw_dps[2], 9.0 * lsb, 1e-15); /* 0.52 / 0.061 = 8.52 -> 9 */
  /* 1 g exactly: 1 / (48/65536) = 1365.33 LSB -> 1365 */
  assert_near(out.acc_raw_g[2], 1365.0 * 48.0 / 65536.0, 1e-15);
  /* the filters start from zero: first output b0 x raw (gyro b0 = 0.046132, acc 0.007820) */
  assert_near(out.filtered.gyro_dps[0], 0.046132 * lsb, 1e-6 * lsb);
  assert_near(out.filtered.acc_g[2], 0.007820 * out.acc_raw_g[2], 1e-6);
  for (uint64_t t = 2; t < 1000; t++)
    fw_imu_step(&p, &s, 0, t, &truth, &out);
  assert_near(out.filtered.gyro_dps[2], 9.0 * lsb, 1e-9);
  assert_near(out.filtered.acc_g[2], 1365.0 * 48.0 / 65536.0, 1e-9);
  /* negative range end is -32768 LSB */
  const fw_imu_truth spin = {{-3000.0 * PI / 180, 0, 0}, {0, 0, 0}};
  fw_imu_step(&p, &s, 0, 1000, &spin, &out);
  assert_near(out.gyro_raw_dps[0], -2000.0, 1e-12);
  /* a bad cutoff is refused */
  p.acc_lpf_cutoff_hz = 0.0;
  assert_int_equal(fw_imu_init(&p, &s), -1);
}

static void test_truth_from_world(void **state) {
  (void)state;
  const double th = 0.3, zero[3] = {0, 0, 0};
  /* pitched nose down by th (right-handed about +y), at rest: reads (-sin th, 0, cos th) g */
  const double nose_down[4] = {0, sin(th / 2), 0, cos(th / 2)};
  fw_imu_truth t;
  fw_imu_truth_from_world(nose_down, zero, zero, 9.81, &t);
  assert_near(t.specific_force_body_ms2[0], -9.81 * sin(th), 1e-12);
  assert_near(t.specific_force_body_ms2[1], 0.0, 1e-12);
  assert_near(t.specific_force_body_ms2[2], 9.81 * cos(th), 1e-12);
  /* rolled 90 deg about x, yawing in the world: the rate shows on body y */
  const double rolled[4] = {sin(PI / 4), 0, 0, cos(PI / 4)}, yaw_rate[3] = {0, 0, 1.0};
  fw_imu_truth_from_world(rolled, yaw_rate, zero, 9.81, &t);
  assert_near(t.omega_body_rads[0], 0.0, 1e-12);
  assert_near(t.omega_body_rads[1], 1.0, 1e-12);
  assert_near(t.omega_body_rads[2], 0.0, 1e-12);
  /* free fall reads zero */
  const double level[4] = {0, 0, 0, 1}, falling[3] = {0, 0, -9.81};
  fw_imu_truth_from_world(level, zero, falling, 9.81, &t);
  assert_near(t.specific_force_body_ms2[2], 0.0, 1e-12);
}

static void test_reproducible_and_order_independent(void **state) {
  (void)state;
  fw_imu_params p;
  fw_sensors_params_default(&p);
  fw_imu_state a, b, c;
  assert_int_equal(fw_imu_init(&p, &a), 0);
  assert_int_equal(fw_imu_init(&p, &b), 0);
  assert_int_equal(fw_imu_init(&p, &c), 0);
  fw_imu_sample sa, sb, sc;
  int differs_vehicle = 0;
  for (uint64_t t = 1; t <= 200; t++) {
    fw_imu_step(&p, &a, 0, t, &at_rest, &sa);
    fw_imu_step(&p, &b, 0, t, &at_rest, &sb);
    fw_imu_step(&p, &c, 1, t, &at_rest, &sc);
    for (int i = 0; i < 3; i++) {
      assert_near(sa.filtered.gyro_dps[i], sb.filtered.gyro_dps[i], 0);
      assert_near(sa.filtered.acc_g[i], sb.filtered.acc_g[i], 0);
      differs_vehicle += sa.gyro_raw_dps[i] != sc.gyro_raw_dps[i];
    }
  }
  assert_true(differs_vehicle > 500); /* of 600; a few may coincide after quantisation */
  /* the white noise of tick 150 does not depend on which ticks ran before (no bias walk) */
  p.gyro_bias_rw_dps_rts = p.acc_bias_rw_g_rts = 0.0;
  assert_int_equal(fw_imu_init(&p, &a), 0);
  assert_int_equal(fw_imu_init(&p, &b), 0);
  for (uint64_t t = 1; t < 150; t++)
    fw_imu_step(&p, &a, 0, t, &at_rest, &sa);
  fw_imu_step(&p, &a, 0, 150, &at_rest, &sa);
  fw_imu_step(&p, &b, 0, 150, &at_rest, &sb);
  for (int i = 0; i < 3; i++)
    assert_near(sa.gyro_raw_dps[i], sb.gyro_raw_dps[i], 0);
  /* another seed gives other noise */
  p.seed = 2;
  assert_int_equal(fw_imu_init(&p, &c), 0);
  fw_imu_step(&p, &c, 0, 150, &at_rest, &sc);
  assert_true(sc.gyro_raw_dps[0] != sb.gyro_raw_dps[0] || sc.gyro_raw_dps[1] != sb.gyro_raw_dps[1]);
  /* noise off: exactly the quantised truth */
  p.noise_enable = 0;
  assert_int_equal(fw_imu_init(&p, &c), 0);
  fw_imu_step(&p, &c, 0, 150, &at_rest, &sc);
  assert_near(sc.gyro_raw_dps[0], 0.0, 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_defaults_and_sigma),
      cmocka_unit_test(test_bias_random_walk),
      cmocka_unit_test(test_quantisation_range_and_filter),
      cmocka_unit_test(test_truth_from_world),
      cmocka_unit_test(test_reproducible_and_order_independent),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
