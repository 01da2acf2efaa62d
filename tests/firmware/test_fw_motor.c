/* fw_motor and fw_ground_effect: battery compensation against the derived numbers of
 * docs/model/cf2-firmware.md 7.4 (the plant side: section 15), the 7000 dead zone, the linear
 * command-to-thrust chain, PWM quantisation, the motor lag's step response, the body wrench signs,
 * and the Cheeseman-Bennett ground effect. */
#include "fw_test.h"

#include "fw_ground_effect.h"
#include "fw_motor.h"
#include "fw_params.h"

static fw_motor_params motor_defaults(void) {
  fw_plant_params p;
  fw_motor_params_default(&p);
  return p.motor;
}

static void test_compensation_matches_document(void **state) {
  (void)state;
  const fw_motor_params p = motor_defaults();
  /* hover for 29 g: 38840 per motor needs about 2.40 V, duty 0.57 at 4.2 V and 0.65 at 3.7 V */
  const double hover_n = 38840.0 / 65535.0 * 0.12;
  assert_near(hover_n, 0.029 * 9.81 / 4.0, 2e-5);
  assert_near(fw_motor_voltage_for_thrust(&p, hover_n), 2.40, 0.005);
  assert_near(fw_motor_compensate(&p, 38840, 4.2) / 65535.0, 0.57, 0.005);
  assert_near(fw_motor_compensate(&p, 38840, 3.7) / 65535.0, 0.65, 0.005);
  /* the full command (0.12 N) needs about 3.08 V; the output may exceed 65535 */
  assert_near(fw_motor_voltage_for_thrust(&p, 0.12), 3.08, 0.005);
  assert_true(fw_motor_compensate(&p, 65535, 3.0) > 65535);
  /* the root is the fit's inverse */
  for (double f = 0.013; f <= 0.12; f += 0.0071)
    assert_near(fw_motor_thrust_at_voltage(&p, fw_motor_voltage_for_thrust(&p, f)), f, 1e-13);
  /* the fit never gives negative thrust */
  assert_near(fw_motor_thrust_at_voltage(&p, 0.0), 0.0, 0);
}

static void test_dead_zone_and_low_battery(void **state) {
  (void)state;
  const fw_motor_params p = motor_defaults();
  /* THRUST_MIN is exactly 7000 x THRUST_MAX / 65535 (platform_defaults_cf2.h): 6999 is in the
   * dead zone, 7000 and up are not, at any battery voltage */
  assert_true(p.thrust_min_n == 0.012817578393224994);
  assert_true(p.thrust_min_n == 7000.0 / 65535.0 * 0.12);
  const double volts[] = {3.0, 3.7, 3.9, 4.2};
  for (size_t i = 0; i < sizeof volts / sizeof volts[0]; i++) {
    const double v = volts[i];
    assert_int_equal(fw_motor_compensate(&p, 6999, v), 0);
    const int32_t at = fw_motor_compensate(&p, 7000, v), above = fw_motor_compensate(&p, 7001, v);
    /* not 0: about 0.77 V of motor voltage, 12k (4.2 V) .. 17k (3.0 V) counts */
    assert_true(at > 12000 && at < 17000);
    assert_true(above >= at && above - at < 20);
    /* and that ratio is the thrust asked for, 0.0128 N */
    assert_near(fw_motor_thrust_at_voltage(&p, at / 65535.0 * v), 0.0128176, 5e-5);
  }
  assert_int_equal(fw_motor_compensate(&p, -500, 4.0), 0);
  assert_int_equal(fw_motor_compensate(&p, 38840, 1.99), 0); /* filtered battery below 2 V */
}

static void test_chain_is_linear_in_the_command(void **state) {
  (void)state;
  fw_motor_params p = motor_defaults();
  p.pwm_bits = 0;
  const double v = p.battery_v;
  const int32_t commands[] = {7001, 20000, 38840, 52000, 60000};
  for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++) {
    const int32_t ratio = fw_motor_compensate(&p, commands[i], v);
    assert_true(ratio <= 65535);
    const double duty = fw_motor_duty(&p, (uint16_t)ratio);
    /* f = c thrust_max / 65535; the int32 ratio costs at most 1 LSB: 0.054 N/V x 3.9 / 65535 */
    assert_near(fw_motor_thrust_at_voltage(&p, duty * v), commands[i] * 0.12 / 65535.0, 4e-6);
  }
}

static void test_battery_filter_and_pwm(void **state) {
  (void)state;
  fw_motor_params p = motor_defaults();
  double vf = p.battery_filter_init_v;
  assert_near(vf, 4.2, 0);
  vf = fw_battery_filter_step(&p, vf, 3.9);
  assert_near(vf, 4.197, 1e-12);
  for (int i = 1; i < 100; i++)
    vf = fw_battery_filter_step(&p, vf, 3.9);
  assert_near(vf, 3.9 + 0.3 * pow(0.99, 100), 1e-12); /* 4.00980 after 100 ms */
  /* 8-bit PWM: duty = (ratio >> 8) / 256 */
  assert_near(fw_motor_duty(&p, 65535), 255.0 / 256.0, 0);
  assert_near(fw_motor_duty(&p, 38840), 151.0 / 256.0, 0);
  assert_near(fw_motor_duty(&p, 255), 0.0, 0);
  p.pwm_bits = 0;
  assert_near(fw_motor_duty(&p, 38840), 38840.0 / 65535.0, 0);
}

static void test_motor_lag_step_response(void **state) {
  (void)state;
  fw_motor_params p = motor_defaults();
  assert_near(p.lag_time_constant_s, 0.03, 0);
  fw_motor_state s;
  fw_motor_reset(&s, 0.0);
  const double duty[4] = {0.6, 0.6, 0.6, 0.0};
  const double target = fw_motor_thrust_at_voltage(&p, 0.6 * p.battery_v);
  for (int i = 0; i < 30; i++) /* one time constant at 1 kHz */
    fw_motor_step(&p, &s, duty, 0.001);
  assert_near(s.thrust_n[0], target * (1.0 - exp(-1.0)), 1e-12);
  for (int i = 0; i < 120; i++)
    fw_motor_step(&p, &s, duty, 0.001);
  assert_near(s.thrust_n[1], target * (1.0 - exp(-5.0)), 1e-12);
  assert_near(s.thrust_n[3], 0.0, 0);
  /* and back down with the same time constant */
  const double off[4] = {0, 0, 0, 0}, start = s.thrust_n[2];
  for (int i = 0; i < 30; i++)
    fw_motor_step(&p, &s, off, 0.001);
  assert_near(s.thrust_n[2], start * exp(-1.0), 1e-12);
  /* no lag: the static thrust at once */
  p.lag_time_constant_s = 0.0;
  fw_motor_step(&p, &s, duty, 0.001);
  assert_near(s.thrust_n[0], target, 0);
}

static void test_body_wrench_signs(void **state) {
  (void)state;
  const fw_motor_params p = motor_defaults();
  const double d = 0.046 / sqrt(2.0), k = 0.0069929, f = 0.07, e = 0.001;
  double force[3], torque[3];
  const double hover[4] = {f, f, f, f};
  fw_motor_body_wrench(&p, hover, 1.0, force, torque);
  assert_near(force[2], 4 * f, 1e-15);
  for (int i = 0; i < 3; i++)
    assert_near(torque[i], 0.0, 1e-18);
  /* M3/M4 up: +x torque (right side down) */
  const double roll[4] = {f - e, f - e, f + e, f + e};
  fw_motor_body_wrench(&p, roll, 1.0, force, torque);
  assert_near(torque[0], 4 * d * e, 1e-15);
  assert_near(torque[1], 0.0, 1e-18);
  /* M1/M4 up: -y torque (nose up) */
  const double pitch[4] = {f + e, f - e, f - e, f + e};
  fw_motor_body_wrench(&p, pitch, 1.0, force, torque);
  assert_near(torque[1], -4 * d * e, 1e-15);
  /* M2/M4 up (CW props): +z torque (counter-clockwise) */
  const double yaw[4] = {f - e, f + e, f - e, f + e};
  fw_motor_body_wrench(&p, yaw, 1.0, force, torque);
  assert_near(torque[2], 4 * k * e, 1e-15);
  /* the lift gain scales lift and arm moments, not the reaction torque */
  fw_motor_body_wrench(&p, yaw, 1.2, force, torque);
  assert_near(force[2], 1.2 * 4 * f, 1e-15);
  assert_near(torque[2], 4 * k * e, 1e-15);
}

static void test_ground_effect(void **state) {
  (void)state;
  fw_plant_params pp;
  fw_motor_params_default(&pp);
  fw_ground_effect_params p = pp.ground_effect;
  const double r = p.rotor_radius_m;
  assert_near(r, 0.0225, 0);
  /* 1 / (1 - (R / 4h)^2) */
  assert_near(fw_ground_effect_gain(&p, 2 * r), 1.0 / (1.0 - 1.0 / 64.0), 1e-12); /* 1.015873 */
  assert_near(fw_ground_effect_gain(&p, r), 16.0 / 15.0, 1e-12);                  /* 1.066667 */
  assert_near(fw_ground_effect_gain(&p, r / 2), 4.0 / 3.0, 1e-12);                /* 1.333333 */
  assert_near(fw_ground_effect_gain(&p, 0.5), 1.0 / (1.0 - pow(r / 2.0, 2)), 1e-12);
  assert_near(fw_ground_effect_gain(&p, 0.5), 1.0, 2e-4);
  /* capped at max_gain 1.5 from h = R / (4 sqrt(1/3)) = 0.433 R down to and below the ground */
  const double h_cap = r / (4.0 * sqrt(1.0 - 1.0 / 1.5));
  assert_near(fw_ground_effect_gain(&p, h_cap * 0.999), 1.5, 1e-12);
  assert_near(fw_ground_effect_gain(&p, 0.0), 1.5, 1e-12);
  assert_near(fw_ground_effect_gain(&p, -1.0), 1.5, 1e-12);
  /* continuous across the cap */
  assert_near(fw_ground_effect_gain(&p, h_cap * 1.000001), 1.5, 1e-5);
  /* the ground height shifts it; max_gain 1 turns it off */
  p.ground_height_m = 0.3;
  assert_near(fw_ground_effect_gain(&p, 0.3 + r), 16.0 / 15.0, 1e-12);
  p.max_gain = 1.0;
  assert_near(fw_ground_effect_gain(&p, 0.3 + r), 1.0, 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_compensation_matches_document),
      cmocka_unit_test(test_dead_zone_and_low_battery),
      cmocka_unit_test(test_chain_is_linear_in_the_command),
      cmocka_unit_test(test_battery_filter_and_pwm),
      cmocka_unit_test(test_motor_lag_step_response),
      cmocka_unit_test(test_body_wrench_signs),
      cmocka_unit_test(test_ground_effect),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
