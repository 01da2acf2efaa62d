/* trajectory: set-point generators (docs/model/paper-2022.md 7) and the trajectory PID (5.1). */
#include "model_test.h"

#include "trajectory.h"

#define PI 3.14159265358979323846

static void expect_setpoint(int shape, long i, double x, double z) {
  double sp[3];
  trajectory_setpoint(shape, i, sp);
  assert_near(sp[0], x, 1e-12);
  assert_near(sp[1], 0, 0);
  assert_near(sp[2], z, 1e-12);
}

static void test_params(void **state) {
  (void)state;
  trajectory_params p;
  trajectory_params_default(&p);
  assert_string_equal(trajectory_param_table.section, "trajectory");
  assert_int_equal(p.shape, TRAJECTORY_LEMNISCATE);
  assert_int_equal(p.rows, 3001);
  assert_near(p.rate_hz, 48, 0);
  assert_near(p.mass_ff_kg, 0.027, 0);
  assert_near(p.x_kd, 0.06, 0);
  assert_near(p.z_kd, 0.4, 0);
  assert_int_equal(p.pitch_sign, 1);
}

static void test_force_to_pwm(void **state) {
  (void)state;
  trajectory_params p;
  trajectory_params_default(&p);
  assert_near(trajectory_force_to_pwm(&p, 0.26487), 36503.25, 0.01);
  /* the root satisfies 4 (c2 p^2 + c1 p) + c0 = F (constant not x4) */
  const double pwm = trajectory_force_to_pwm(&p, 0.2);
  assert_near(4 * (2.130295e-11 * pwm * pwm + 1.032633e-6 * pwm) + 5.485e-4, 0.2, 1e-15);
}

static void test_start_positions(void **state) {
  (void)state;
  double pos[3];
  trajectory_start_position(TRAJECTORY_LEMNISCATE, pos);
  assert_near(pos[0], 0, 0);
  assert_near(pos[2], 2, 0);
  trajectory_start_position(TRAJECTORY_LINE, pos);
  assert_near(pos[2], 2, 0);
  trajectory_start_position(TRAJECTORY_TRIANGLE, pos);
  assert_near(pos[0], -1, 0);
  assert_near(pos[2], 1, 0);
  trajectory_start_position(TRAJECTORY_RECTANGLE, pos);
  assert_near(pos[0], -1, 0);
  assert_near(pos[2], 1, 0);
}

static void test_lemniscate(void **state) {
  (void)state;
  /* 301 samples per circle, angle -pi..pi; right circle first, then the mirrored left one */
  expect_setpoint(TRAJECTORY_LEMNISCATE, 0, 0, 2);
  expect_setpoint(TRAJECTORY_LEMNISCATE, 75, 1, 1); /* angle -pi/2: the bottom */
  expect_setpoint(TRAJECTORY_LEMNISCATE, 150, 2, 2);
  expect_setpoint(TRAJECTORY_LEMNISCATE, 300, 0, 2);
  expect_setpoint(TRAJECTORY_LEMNISCATE, 301, 0, 2); /* i/301 = 1: still the right circle */
  expect_setpoint(TRAJECTORY_LEMNISCATE, 376, -1, 1);
  expect_setpoint(TRAJECTORY_LEMNISCATE, 451, -2, 2);
  expect_setpoint(TRAJECTORY_LEMNISCATE, 602, 0, 2); /* right again */
  expect_setpoint(TRAJECTORY_LEMNISCATE, 677, 1, 1);
}

static void test_line(void **state) {
  (void)state;
  expect_setpoint(TRAJECTORY_LINE, 0, -3, 1);
  expect_setpoint(TRAJECTORY_LINE, 115, -3, 1);
  expect_setpoint(TRAJECTORY_LINE, 116, 3, 1);
  expect_setpoint(TRAJECTORY_LINE, 229, 3, 1);
  expect_setpoint(TRAJECTORY_LINE, 230, -3, 1);
  expect_setpoint(TRAJECTORY_LINE, 345, -3, 1);
  expect_setpoint(TRAJECTORY_LINE, 346, 3, 1);
}

static void test_triangle(void **state) {
  (void)state;
  const double top = 1 + sqrt(3.0);
  expect_setpoint(TRAJECTORY_TRIANGLE, 0, -1, 1);
  expect_setpoint(TRAJECTORY_TRIANGLE, 48, 0, 1);
  expect_setpoint(TRAJECTORY_TRIANGLE, 96, 1, 1);
  expect_setpoint(TRAJECTORY_TRIANGLE, 144, 0.5, (1 + top) / 2);
  expect_setpoint(TRAJECTORY_TRIANGLE, 192, 0, top);
  expect_setpoint(TRAJECTORY_TRIANGLE, 240, -0.5, (1 + top) / 2);
  expect_setpoint(TRAJECTORY_TRIANGLE, 288, -1, 1);
}

static void test_rectangle(void **state) {
  (void)state;
  expect_setpoint(TRAJECTORY_RECTANGLE, 0, 1, 1);
  expect_setpoint(TRAJECTORY_RECTANGLE, 191, 1, 1);
  expect_setpoint(TRAJECTORY_RECTANGLE, 192, 1, 3);
  expect_setpoint(TRAJECTORY_RECTANGLE, 384, -1, 3);
  expect_setpoint(TRAJECTORY_RECTANGLE, 576, -1, 1);
  expect_setpoint(TRAJECTORY_RECTANGLE, 768, 1, 1);
}

static void test_line_start_up_quirk(void **state) {
  (void)state;
  trajectory_params p;
  trajectory_params_default(&p);
  p.shape = TRAJECTORY_LINE;
  trajectory_state s;
  trajectory_reset(&s);
  const double pos[3] = {0, 0, 2};
  trajectory_command c;
  trajectory_step(&p, &s, pos, &c);
  assert_near(c.setpoint[0], -3, 0);
  assert_near(c.setpoint[2], 1, 0);
  /* derivative kick of the first call: 0.4 * (-1) * 48 and 0.06 * (-3) * 48 */
  assert_near(c.force_z_n, -19.135, 5e-4);
  assert_near(c.force_z_n, 0.26487 - 0.2 - 0.0001 / 48 - 19.2, 1e-12);
  assert_near(c.force_x_n, -8.790, 5e-4);
  /* atan of a positive ratio although the target is at -x: the drone heads for +x */
  assert_near(c.pitch_deg, -24.67, 5e-3);
  assert_near(c.attitude_deg[1], c.pitch_deg, 0);
  assert_near(c.attitude_deg[0], 0, 0);
  assert_near(c.attitude_deg[2], 0, 0);
  assert_near(c.thrust_pwm, 14000, 0); /* Fz <= 0 */
  assert_int_equal(s.index, 1);

  /* the ODE object gets the opposite pitch sign */
  p.pitch_sign = -1;
  trajectory_reset(&s);
  trajectory_step(&p, &s, pos, &c);
  assert_near(c.attitude_deg[1], 24.672385103, 1e-8);
}

static void test_hover_and_clips(void **state) {
  (void)state;
  trajectory_params p;
  trajectory_params_default(&p);
  trajectory_state s;
  trajectory_command c;

  const double at_start[3] = {0, 0, 2}; /* lemniscate starts at its first set point */
  trajectory_reset(&s);
  trajectory_step(&p, &s, at_start, &c);
  assert_near(c.force_z_n, 0.027 * 9.81, 1e-12);
  assert_near(c.pitch_deg, 0, 0);
  assert_near(c.thrust_pwm, 36503.25, 0.01);

  const double far_below[3] = {0, 0, 0};
  trajectory_reset(&s);
  trajectory_step(&p, &s, far_below, &c);
  assert_near(c.thrust_pwm, 60000, 0);

  const double slightly_above[3] = {0, 0, 2.0125}; /* Fz = 0.0224 N: below PWM 10000 */
  trajectory_reset(&s);
  trajectory_step(&p, &s, slightly_above, &c);
  assert_true(c.force_z_n > 0);
  assert_near(c.thrust_pwm, 10000, 0);

  const double far_behind[3] = {-3, 0, 2}; /* -atan(8.79 / 0.265) = -88 deg, clipped */
  trajectory_reset(&s);
  trajectory_step(&p, &s, far_behind, &c);
  assert_near(c.pitch_deg, -30, 0);
  /* the thrust uses the clipped pitch: cos(30 deg) Fz */
  assert_near(c.thrust_pwm, trajectory_force_to_pwm(&p, cos(PI / 6) * 0.26487), 1e-6);
  assert_near(c.thrust_pwm, 32972.564, 1e-3);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_params),
      cmocka_unit_test(test_force_to_pwm),
      cmocka_unit_test(test_start_positions),
      cmocka_unit_test(test_lemniscate),
      cmocka_unit_test(test_line),
      cmocka_unit_test(test_triangle),
      cmocka_unit_test(test_rectangle),
      cmocka_unit_test(test_line_start_up_quirk),
      cmocka_unit_test(test_hover_and_clips),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
