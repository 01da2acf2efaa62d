/* fw_mahony: sensfusion6 steps worked out by hand, the 2.5 s tilt time constant, yaw
 * integration and wrapping, atan2 roll and the legacy pitch sign
 * (docs/model/cf2-firmware.md 3.2-3.4). */
#include "fw_test.h"

#include "fw_mahony.h"
#include "fw_params.h"

#define PI 3.14159265358979323846
#define DT (1.0 / 250.0)

static fw_mahony_params defaults(void) {
  fw_controller_params p;
  fw_controller_params_default(&p);
  return p.mahony;
}

static void test_defaults(void **state) {
  (void)state;
  const fw_mahony_params p = defaults();
  assert_near(p.two_kp, 0.8, 0);
  assert_near(p.two_ki, 0.002, 0);
  assert_int_equal(p.fast_invsqrt, 0); /* off: existing runs keep their logs */
}

/* fw_mahony.fast_invsqrt: the firmware's normalisation. Its one Newton step gives 0.99831 for 1,
 * so at rest |q| settles just below 1 (the flashed firmware's 0.9983); exact normalisation keeps
 * |q| = 1. */
static void test_fast_invsqrt(void **state) {
  (void)state;
  assert_near(fw_mahony_fast_invsqrt(1.0f), 0.998307, 1e-6);
  assert_near(fw_mahony_fast_invsqrt(4.0f), 0.5 * 0.998307, 1e-6);
  for (float x = 0.01f; x < 100.0f; x *= 1.7f) /* within the method's 0.18 % everywhere */
    assert_near(fw_mahony_fast_invsqrt(x) * sqrtf(x), 1.0, 1.8e-3);
  fw_mahony_params p = defaults();
  const double gyro[3] = {1.0, -2.0, 0.5}, acc[3] = {0.0, 0.0, 1.0};
  for (int fast = 0; fast <= 1; fast++) {
    p.fast_invsqrt = fast;
    fw_mahony_state s;
    fw_mahony_reset(&s);
    for (int k = 0; k < 2500; k++)
      fw_mahony_update(&p, &s, gyro, acc, DT);
    double n2 = 0;
    for (int i = 0; i < 4; i++)
      n2 += s.q_wxyz[i] * s.q_wxyz[i];
    if (fast) {
      assert_true(sqrt(n2) > 0.998 && sqrt(n2) < 0.9986);
    } else {
      assert_near(sqrt(n2), 1.0, 1e-12);
    }
  }
}

static void test_gyro_only_step_deg_to_rad(void **state) {
  (void)state;
  const fw_mahony_params p = defaults();
  fw_mahony_state s;
  fw_mahony_reset(&s);
  /* level accelerometer: no error. +10 deg/s about body y = nose down */
  const double gyro[3] = {0, 10.0, 0}, acc[3] = {0, 0, 1};
  fw_mahony_update(&p, &s, gyro, acc, DT);
  const double h = 10.0 * PI / 180.0 * DT / 2.0, n = sqrt(1.0 + h * h);
  assert_near(s.q_wxyz[0], 1.0 / n, 1e-15);
  assert_near(s.q_wxyz[2], h / n, 1e-15);
  assert_near(s.integral_rads[1], 0.0, 0);
  double rpy[3];
  fw_mahony_attitude_deg(&s, rpy);
  /* legacy pitch = asin(g_x), g_x = -2 w y = -2h / (1 + h^2): nose down is negative */
  assert_near(rpy[1], -asin(2.0 * h / (1.0 + h * h)) * 180.0 / PI, 1e-12);
  assert_near(rpy[1], -0.04, 1e-5);
  assert_near(rpy[0], 0.0, 1e-15);
  double q[4];
  fw_mahony_quat_xyzw(&s, q);
  assert_near(q[1], h / n, 1e-15); /* the quaternion is not pitch-inverted */
  assert_near(q[3], 1.0 / n, 1e-15);
}

static void test_accelerometer_feedback_step(void **state) {
  (void)state;
  const fw_mahony_params p = defaults();
  fw_mahony_state s;
  fw_mahony_reset(&s);
  /* the accelerometer of a vehicle pitched nose down by th, as a 2 g unnormalised vector */
  const double th = 0.2, gyro[3] = {0, 0, 0};
  const double acc[3] = {-2.0 * sin(th), 0, 2.0 * cos(th)};
  fw_mahony_update(&p, &s, gyro, acc, DT);
  /* h = (0, 0, 1/2); e = a_hat x h: e_y = a_z h_x - a_x h_z = sin(th) / 2 */
  const double ey = 0.5 * sin(th);
  assert_near(s.integral_rads[1], 0.002 * ey * DT, 1e-18);
  const double wy = s.integral_rads[1] + 0.8 * ey, h = wy * DT / 2.0, n = sqrt(1.0 + h * h);
  assert_near(s.q_wxyz[2], h / n, 1e-15);
  assert_near(s.q_wxyz[1], 0.0, 0);
  assert_near(s.q_wxyz[3], 0.0, 0);
}

/* Error x = true - estimated tilt, small angles: x' = -(Kp x + Ki int x) with Kp = two_kp / 2 =
 * 0.4 /s and Ki = two_ki / 2 = 0.001 /s^2, so x'' + 0.4 x' + 0.001 x = 0, x(0) = x0,
 * x'(0) = -0.4 x0: a fast mode (tau 2.5 s) and a slow integral mode (tau 400 s) that leaves a
 * small overshoot of about 0.6 % of the step. */
static double tilt_error_deg(double x0, double t) {
  const double kp = 0.4, ki = 0.001, root = sqrt(kp * kp - 4.0 * ki);
  const double r1 = (-kp + root) / 2.0, r2 = (-kp - root) / 2.0; /* -0.0025, -0.3975 */
  const double a = x0 * (-kp - r2) / (r1 - r2), b = x0 - a;
  return a * exp(r1 * t) + b * exp(r2 * t);
}

static void test_tilt_time_constant(void **state) {
  (void)state;
  const fw_mahony_params p = defaults();
  fw_mahony_state s;
  fw_mahony_reset(&s);
  /* held 10 deg nose up (legacy +10) */
  const double th = -10.0 * PI / 180.0, gyro[3] = {0, 0, 0};
  const double acc[3] = {-sin(th), 0, cos(th)};
  double rpy[3];
  for (int i = 0; i < 625; i++) /* 2.5 s */
    fw_mahony_update(&p, &s, gyro, acc, DT);
  fw_mahony_attitude_deg(&s, rpy);
  assert_near(rpy[1], 10.0 - tilt_error_deg(10.0, 2.5), 0.05); /* 6.34 */
  assert_near(rpy[1], 10.0 * (1.0 - exp(-1.0)), 0.05);         /* about one time constant */
  for (int i = 0; i < 5000; i++)                               /* 20 s more */
    fw_mahony_update(&p, &s, gyro, acc, DT);
  fw_mahony_attitude_deg(&s, rpy);
  assert_near(rpy[1], 10.0 - tilt_error_deg(10.0, 22.5), 0.01); /* 10.06: the integral overshoot */
  assert_true(rpy[1] > 10.03);
}

static void test_yaw_integration_and_wrap(void **state) {
  (void)state;
  const fw_mahony_params p = defaults();
  fw_mahony_state s;
  fw_mahony_reset(&s);
  const double gyro[3] = {0, 0, 90.0}, acc[3] = {0, 0, 1};
  double rpy[3];
  for (int i = 0; i < 250; i++)
    fw_mahony_update(&p, &s, gyro, acc, DT);
  fw_mahony_attitude_deg(&s, rpy);
  /* each normalised Euler step turns 2 atan(w dt / 2), 3.3e-6 relative short of w dt */
  assert_near(rpy[2], 90.0, 1e-3);
  for (int i = 0; i < 500; i++)
    fw_mahony_update(&p, &s, gyro, acc, DT);
  fw_mahony_attitude_deg(&s, rpy);
  assert_near(rpy[2], -90.0, 3e-3); /* 270 deg, wrapped by atan2 */
  assert_near(rpy[0], 0.0, 1e-9);
}

static void test_atan2_roll_and_zero_acc(void **state) {
  (void)state;
  fw_mahony_params p = defaults();
  fw_mahony_state s;
  fw_mahony_reset(&s);
  const double roll = 120.0 * PI / 180.0;
  s.q_wxyz[0] = cos(roll / 2);
  s.q_wxyz[1] = sin(roll / 2);
  s.integral_rads[0] = 0.01;
  /* all-zero acc: no feedback, integral untouched; zero gyro: q unchanged */
  const double zero[3] = {0, 0, 0};
  fw_mahony_update(&p, &s, zero, zero, DT);
  assert_near(s.integral_rads[0], 0.01, 0);
  assert_near(s.q_wxyz[1], sin(roll / 2), 1e-15);
  double rpy[3];
  fw_mahony_attitude_deg(&s, rpy);
  assert_near(rpy[0], 120.0, 1e-12); /* single-argument atan would give -60 */
  assert_near(rpy[1], 0.0, 1e-12);
  /* two_ki <= 0 zeroes the integral when there is an accelerometer reading */
  p.two_ki = 0.0;
  const double acc[3] = {0, 0, 1};
  fw_mahony_update(&p, &s, zero, acc, DT);
  assert_near(s.integral_rads[0], 0.0, 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_defaults),
      cmocka_unit_test(test_fast_invsqrt),
      cmocka_unit_test(test_gyro_only_step_deg_to_rad),
      cmocka_unit_test(test_accelerometer_feedback_step),
      cmocka_unit_test(test_tilt_time_constant),
      cmocka_unit_test(test_yaw_integration_and_wrap),
      cmocka_unit_test(test_atan2_roll_and_zero_acc),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
