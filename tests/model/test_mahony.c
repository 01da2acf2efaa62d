/* mahony: sensfusion6 steps and the attitude output (docs/model/paper-2022.md 5.7). */
#include "model_test.h"

#include "mahony.h"

#define RAD_TO_DEG (180.0 / 3.14159265358979323846)

static void test_params(void **state) {
  (void)state;
  estimator_params p;
  estimator_params_default(&p);
  assert_string_equal(estimator_param_table.section, "estimator");
  assert_near(p.two_kp, 0.8, 0.0);
  assert_near(p.two_ki, 0.001, 0.0);
  assert_near(p.rate_hz, 240.0, 0.0);
}

static void test_gyro_only_step(void **state) {
  (void)state;
  estimator_params p;
  estimator_params_default(&p);
  mahony_state s;
  mahony_reset(&s);
  /* level acc: measured and predicted gravity agree, so no feedback */
  const double gyro[3] = {0, 0.1, 0}, acc[3] = {0, 0, 9.81};
  mahony_update(&p, &s, gyro, acc);
  const double h = 0.1 * 0.5 / 240, n = sqrt(1 + h * h);
  assert_near(s.q[0], 1 / n, 1e-15);
  assert_near(s.q[2], h / n, 1e-15);
  assert_near(s.integral[1], 0, 0);
  double rpy[3];
  mahony_attitude_deg(&s, rpy);
  /* a positive world omega_y (nose down) is a negative Crazyflie pitch */
  assert_near(rpy[1], -0.023873241118, 1e-11);
  assert_near(rpy[0], 0, 1e-15);
}

static void test_accelerometer_feedback_step(void **state) {
  (void)state;
  estimator_params p;
  estimator_params_default(&p);
  mahony_state s;
  mahony_reset(&s);
  /* what the accelerometer reads at PyBullet pitch 0.1 rad, here as an unnormalised vector */
  const double th = 0.1, gyro[3] = {0, 0, 0};
  const double acc[3] = {-9.81 * sin(th), 0, 9.81 * cos(th)};
  mahony_update(&p, &s, gyro, acc);
  /* half error e_y = az hv_x - ax hv_z = 0.5 sin(th); integral += twoKi e dt; g = integral + twoKp
   * e */
  const double half_ey = 0.5 * sin(th);
  assert_near(s.integral[1], 0.001 * half_ey / 240, 1e-18);
  const double gy = s.integral[1] + 0.8 * half_ey, h = gy * 0.5 / 240, n = sqrt(1 + h * h);
  assert_near(s.q[0], 1 / n, 1e-15);
  assert_near(s.q[1], 0, 0);
  assert_near(s.q[2], h / n, 1e-15);
  assert_near(s.q[2], 8.319494688920e-05, 1e-15);
}

static void test_zero_acc_skips_feedback_and_no_ki_resets(void **state) {
  (void)state;
  estimator_params p;
  estimator_params_default(&p);
  mahony_state s;
  mahony_reset(&s);
  const double gyro[3] = {0, 0, 0}, tilted[3] = {-1, 0, 1}, zero[3] = {0, 0, 0};
  mahony_update(&p, &s, gyro, tilted);
  const double integral = s.integral[1], q2 = s.q[2];
  assert_true(integral > 0);
  mahony_update(&p, &s, gyro, zero);
  assert_near(s.integral[1], integral, 0);
  assert_near(s.q[2], q2, 1e-18);
  p.two_ki = 0;
  mahony_update(&p, &s, gyro, tilted);
  assert_near(s.integral[1], 0, 0);
}

static void test_single_argument_atan(void **state) {
  (void)state;
  mahony_state s;
  mahony_reset(&s);
  /* roll 120 deg: atan(gravY / gravZ) folds it to -60 (atan2 would give 120) */
  const double h = 60 / RAD_TO_DEG;
  s.q[0] = cos(h);
  s.q[1] = sin(h);
  double rpy[3];
  mahony_attitude_deg(&s, rpy);
  assert_near(rpy[0], -60, 1e-12);
  /* yaw 30 deg about z */
  mahony_reset(&s);
  s.q[0] = cos(15 / RAD_TO_DEG);
  s.q[3] = sin(15 / RAD_TO_DEG);
  mahony_attitude_deg(&s, rpy);
  assert_near(rpy[2], 30, 1e-12);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_params),
      cmocka_unit_test(test_gyro_only_step),
      cmocka_unit_test(test_accelerometer_feedback_step),
      cmocka_unit_test(test_zero_acc_skips_feedback_and_no_ki_resets),
      cmocka_unit_test(test_single_argument_atan),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
