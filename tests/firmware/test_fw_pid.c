/* fw_pid: the firmware PID's update order and terms (docs/model/cf2-firmware.md 5.2), reset
 * (5.2, 5.4). */
#include "fw_test.h"

#include "fw_params.h"
#include "fw_pid.h"

static fw_pid_gains gains(double kp, double ki, double kd, double kff) {
  fw_pid_gains g = {kp, ki, kd, kff, 0.0, 0.0, 0, 0.0};
  return g;
}

static void test_proportional_and_feed_forward(void **state) {
  (void)state;
  fw_pid_gains g = gains(2.0, 0.0, 0.0, 0.5);
  fw_pid_state s;
  fw_pid_init(&s, &g, 0.01);
  /* P = 2 (3 - 1) = 4, FF = 0.5 x desired 3 = 1.5 */
  assert_near(fw_pid_update(&g, &s, 3.0, 1.0, false), 5.5, 1e-15);
  assert_near(s.out_p, 4.0, 1e-15);
  assert_near(s.out_ff, 1.5, 1e-15);
  assert_near(s.error, 2.0, 0);
  assert_near(s.desired, 3.0, 0);
}

static void test_integral_updated_before_use_and_clamped(void **state) {
  (void)state;
  fw_pid_gains g = gains(0.0, 10.0, 0.0, 0.0);
  fw_pid_state s;
  fw_pid_init(&s, &g, 0.01);
  /* the current sample contributes at once: integ = 1 x 0.01, I = 10 x 0.01 = 0.1 */
  assert_near(fw_pid_update(&g, &s, 1.0, 0.0, false), 0.1, 1e-15);
  assert_near(s.integ, 0.01, 1e-15);
  /* the clamp acts on the integral state (error x s), not on the I term */
  g.i_limit = 0.015;
  assert_near(fw_pid_update(&g, &s, 1.0, 0.0, false), 0.15, 1e-15);
  assert_near(s.integ, 0.015, 1e-15);
  assert_near(fw_pid_update(&g, &s, -3.0, 0.0, false), 10.0 * (0.015 - 0.03), 1e-15);
  assert_near(fw_pid_update(&g, &s, -3.0, 0.0, false), -0.15, 1e-15);
  /* i_limit 0 means no limit */
  g.i_limit = 0.0;
  for (int i = 0; i < 100; i++)
    fw_pid_update(&g, &s, -3.0, 0.0, false);
  assert_near(s.integ, -0.015 - 3.0, 1e-12);
}

static void test_derivative_on_measurement_has_no_setpoint_kick(void **state) {
  (void)state;
  fw_pid_gains g = gains(0.0, 0.0, 1.0, 0.0);
  fw_pid_state s;
  fw_pid_init(&s, &g, 0.1);
  /* prev_measured starts at 0: deriv = -(2 - 0) / 0.1 = -20 */
  assert_near(fw_pid_update(&g, &s, 0.0, 2.0, false), -20.0, 1e-12);
  /* a setpoint step with the measurement held: no derivative */
  assert_near(fw_pid_update(&g, &s, 100.0, 2.0, false), 0.0, 0);
  /* measurement falls by 0.5: deriv = +5 */
  assert_near(fw_pid_update(&g, &s, 100.0, 1.5, false), 5.0, 1e-12);
  assert_near(s.out_d, 5.0, 1e-12);
}

static void test_output_limit_without_anti_windup(void **state) {
  (void)state;
  fw_pid_gains g = gains(100.0, 1.0, 0.0, 0.0);
  g.output_limit = 50.0;
  fw_pid_state s;
  fw_pid_init(&s, &g, 0.5);
  assert_near(fw_pid_update(&g, &s, 1.0, 0.0, false), 50.0, 0);
  assert_near(fw_pid_update(&g, &s, 1.0, 0.0, false), 50.0, 0);
  /* the integral kept integrating while saturated */
  assert_near(s.integ, 1.0, 1e-15);
  assert_near(fw_pid_update(&g, &s, -1.0, 0.0, false), -50.0, 0);
  g.output_limit = 0.0; /* no limit */
  assert_near(fw_pid_update(&g, &s, 1.0, 0.0, false), 100.0 + 1.0, 1e-12);
}

static void test_yaw_wrapping(void **state) {
  (void)state;
  fw_pid_gains g = gains(1.0, 0.0, 0.0, 0.0);
  fw_pid_state s;
  fw_pid_init(&s, &g, 0.01);
  fw_pid_reset(&s, -170.0);
  /* 170 - (-170) = 340 -> -20 */
  assert_near(fw_pid_update(&g, &s, 170.0, -170.0, true), -20.0, 1e-12);
  /* without the flag: +340 */
  fw_pid_reset(&s, -170.0);
  assert_near(fw_pid_update(&g, &s, 170.0, -170.0, false), 340.0, 1e-12);
  /* derivative across the seam: -179 -> 179 is a 2 deg step down, deriv = +2 / 0.01 */
  g = gains(0.0, 0.0, 1.0, 0.0);
  fw_pid_reset(&s, -179.0);
  assert_near(fw_pid_update(&g, &s, 0.0, 179.0, true), 200.0, 1e-9);
  /* the wrap is applied once only */
  assert_near(fw_pid_wrap_once_deg(540.0), 180.0, 0);
  assert_near(fw_pid_wrap_once_deg(-200.0), 160.0, 0);
  assert_near(fw_pid_wrap_once_deg(180.0), 180.0, 0);
}

static void test_reset_semantics(void **state) {
  (void)state;
  fw_pid_gains g = gains(1.0, 1.0, 1.0, 0.0);
  fw_pid_state s;
  fw_pid_init(&s, &g, 0.1);
  fw_pid_update(&g, &s, 3.0, 1.0, false);
  fw_pid_reset(&s, 5.0);
  assert_near(s.integ, 0.0, 0);
  assert_near(s.error, 0.0, 0);
  assert_near(s.deriv, 0.0, 0);
  assert_near(s.prev_measured, 5.0, 0);
  /* after a reset to the actual value the next derivative is 0 */
  fw_pid_update(&g, &s, 5.0, 5.0, false);
  assert_near(s.out_d, 0.0, 0);
  /* a NaN derivative becomes 0 */
  fw_pid_reset(&s, NAN);
  const double out = fw_pid_update(&g, &s, 2.0, 1.0, false);
  assert_near(s.deriv, 0.0, 0);
  assert_near(out, 1.0 + 0.1, 1e-15); /* P 1 + I 1 x (1 x 0.1) */
}

/* docs/model/cf2-firmware.md 5.4: rate PIDs reset to 0 while thrust is 0; on the first tick with
 * thrust, the roll-rate D term sees -gyro: 1 deg/s with kd 2.5 at dt 1/500 gives -1250 units. */
static void test_rate_reset_to_zero_kick(void **state) {
  (void)state;
  fw_controller_params p;
  fw_controller_params_default(&p);
  fw_pid_state s;
  fw_pid_init(&s, &p.rate[0], 1.0 / p.attitude_rate_hz);
  fw_pid_reset(&s, 0.0);
  fw_pid_update(&p.rate[0], &s, 0.0, 1.0, false);
  assert_near(s.out_d, -1250.0, 1e-9);
}

static void test_derivative_filter(void **state) {
  (void)state;
  fw_pid_gains g = gains(0.0, 0.0, 1.0, 0.0);
  g.d_filter_enable = 1;
  g.d_filter_cutoff_hz = 20.0;
  fw_pid_state s;
  fw_pid_init(&s, &g, 0.01);
  fw_lpf2p_coeffs c;
  fw_lpf2p_state f;
  assert_int_equal(fw_lpf2p_design(100.0, 20.0, &c), 0);
  fw_lpf2p_clear(&f);
  const double measured[4] = {0.3, 0.1, -0.4, 0.0};
  double prev = 0.0;
  for (int i = 0; i < 4; i++) {
    const double expected = fw_lpf2p_apply(&c, &f, -(measured[i] - prev) / 0.01);
    prev = measured[i];
    assert_near(fw_pid_update(&g, &s, 0.0, measured[i], false), expected, 1e-12);
  }
  /* a cutoff <= 0 leaves the filter off */
  g.d_filter_cutoff_hz = 0.0;
  fw_pid_init(&s, &g, 0.01);
  assert_near(fw_pid_update(&g, &s, 0.0, 0.3, false), -30.0, 1e-12);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_proportional_and_feed_forward),
      cmocka_unit_test(test_integral_updated_before_use_and_clamped),
      cmocka_unit_test(test_derivative_on_measurement_has_no_setpoint_kick),
      cmocka_unit_test(test_output_limit_without_anti_windup),
      cmocka_unit_test(test_yaw_wrapping),
      cmocka_unit_test(test_reset_semantics),
      cmocka_unit_test(test_rate_reset_to_zero_kick),
      cmocka_unit_test(test_derivative_filter),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
