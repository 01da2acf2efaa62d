/* fw_mixer and the regression checks of docs/model/cf2-firmware.md section 10 through the real
 * attitude and rate PIDs: hover gives four equal motors; +roll rate error raises M3/M4; +legacy
 * pitch error raises M1/M4; +yaw rate error raises M2/M4. Then truncation and cap edge cases. */
#include "fw_test.h"

#include "fw_attitude.h"
#include "fw_mixer.h"
#include "fw_params.h"

enum { M1, M2, M3, M4 };

/* One 500 Hz attitude + rate update from a fresh controller; returns the mixed motors. */
static void attitude_to_motors(const double desired_deg[3], const double attitude_deg[3],
                               const double gyro_dps[3], const double *rate_override, double thrust,
                               fw_control *control, int32_t motors[4]) {
  fw_controller_params p;
  fw_controller_params_default(&p);
  fw_attitude_state s;
  fw_attitude_init(&p, &s);
  double rate_desired[3];
  fw_attitude_angle_update(&p, &s, desired_deg, attitude_deg, rate_desired);
  if (rate_override)
    for (int i = 0; i < 3; i++)
      rate_desired[i] = rate_override[i];
  fw_attitude_rate_update(&p, &s, rate_desired, gyro_dps, control);
  control->thrust = thrust;
  fw_mixer_distribute(control, motors);
}

static const double zero[3] = {0, 0, 0};

static void test_hover_gives_four_equal_motors(void **state) {
  (void)state;
  fw_control c;
  int32_t m[4];
  attitude_to_motors(zero, zero, zero, NULL, 38840.0, &c, m);
  assert_int_equal(c.roll, 0);
  assert_int_equal(c.pitch, 0);
  assert_int_equal(c.yaw, 0);
  for (int i = 0; i < 4; i++)
    assert_int_equal(m[i], 38840);
}

static void test_roll_rate_error_raises_m3_m4(void **state) {
  (void)state;
  fw_control c;
  int32_t m[4];
  const double rate[3] = {10.0, 0, 0};
  attitude_to_motors(zero, zero, zero, rate, 30000.0, &c, m);
  /* 250 x 10 + 500 x (10 x 0.002) = 2510 -> r = 1255 */
  assert_int_equal(c.roll, 2510);
  assert_int_equal(m[M1], 30000 - 1255);
  assert_int_equal(m[M2], 30000 - 1255);
  assert_int_equal(m[M3], 30000 + 1255);
  assert_int_equal(m[M4], 30000 + 1255);
}

static void test_legacy_pitch_error_raises_m1_m4(void **state) {
  (void)state;
  fw_control c;
  int32_t m[4];
  /* desired legacy pitch +5 (nose up), level: rate_d = 6 x 5 + 3 x (5 x 0.002) = 30.03 deg/s;
   * rate loop 250 x 30.03 + 500 x (30.03 x 0.002) = 7537.53 -> 7537 -> p = trunc(3768.5) */
  const double desired[3] = {0, 5.0, 0};
  attitude_to_motors(desired, zero, zero, NULL, 30000.0, &c, m);
  assert_int_equal(c.pitch, 7537);
  assert_int_equal(m[M1], 30000 + 3768);
  assert_int_equal(m[M4], 30000 + 3768);
  assert_int_equal(m[M2], 30000 - 3768);
  assert_int_equal(m[M3], 30000 - 3768);
  /* the same through the gyro: nose-down rate (+gyro.y) -> -gyro.y measured -> nose-up command */
  const double nose_down[3] = {0, 2.0, 0};
  attitude_to_motors(zero, zero, nose_down, NULL, 30000.0, &c, m);
  /* error +2: 250 x 2 + 500 x 0.004 + 2.5 x (2 / 0.002) = 500 + 2 + 2500 */
  assert_int_equal(c.pitch, 3002);
  assert_true(m[M1] > m[M2] && m[M4] > m[M3]);
}

static void test_yaw_rate_error_raises_m2_m4(void **state) {
  (void)state;
  fw_control c;
  int32_t m[4];
  const double rate[3] = {0, 0, 10.0};
  attitude_to_motors(zero, zero, zero, rate, 30000.0, &c, m);
  /* 120 x 10 + 16.7 x 0.02 = 1200.334 -> 1200, negated for the mixer */
  assert_int_equal(c.yaw, -1200);
  assert_int_equal(m[M1], 30000 - 1200);
  assert_int_equal(m[M2], 30000 + 1200);
  assert_int_equal(m[M3], 30000 - 1200);
  assert_int_equal(m[M4], 30000 + 1200);
}

static void test_truncation_toward_zero(void **state) {
  (void)state;
  int32_t m[4];
  /* roll 3 -> 1; pitch -3 -> -1 (floor would give -2); thrust 1000.9 -> 1000 */
  fw_control c = {3, -3, 0, 1000.9};
  fw_mixer_distribute(&c, m);
  assert_int_equal(m[M1], 1000 - 1 - 1); /* T - r + p */
  assert_int_equal(m[M2], 1000 - 1 + 1);
  assert_int_equal(m[M3], 1000 + 1 + 1);
  assert_int_equal(m[M4], 1000 + 1 - 1);
  c = (fw_control){1, -1, 0, 500.0}; /* +-0.5 -> 0 */
  fw_mixer_distribute(&c, m);
  for (int i = 0; i < 4; i++)
    assert_int_equal(m[i], 500);
  /* uncapped and signed: values below 0 and above 65535 are kept */
  c = (fw_control){32767, 0, 32767, 60000.0};
  fw_mixer_distribute(&c, m);
  assert_int_equal(m[M1], 60000 - 16383 + 32767);
  assert_int_equal(m[M2], 60000 - 16383 - 32767);
  c = (fw_control){0, 0, -32767, 100.0};
  fw_mixer_distribute(&c, m);
  assert_int_equal(m[M1], 100 - 32767);
  assert_int_equal(m[M2], 100 + 32767);
}

static void test_cap_uniform_reduction_and_idle(void **state) {
  (void)state;
  fw_mixer_params p = {0.0};
  uint16_t out[4];
  /* max 70000: every motor loses 4465, so the 10000 difference between M1 and M2 survives */
  const int32_t over[4] = {70000, 60000, 1000, -500};
  fw_mixer_cap(&p, over, out);
  assert_int_equal(out[M1], 65535);
  assert_int_equal(out[M2], 55535);
  assert_int_equal(out[M3], 0);
  assert_int_equal(out[M4], 0);
  /* within range: unchanged, negatives to 0 */
  const int32_t in_range[4] = {65535, 0, 12345, -1};
  fw_mixer_cap(&p, in_range, out);
  assert_int_equal(out[M1], 65535);
  assert_int_equal(out[M2], 0);
  assert_int_equal(out[M3], 12345);
  assert_int_equal(out[M4], 0);
  /* idle floor */
  p.idle_thrust = 3000.0;
  const int32_t low[4] = {100, -5, 40000, 2999};
  fw_mixer_cap(&p, low, out);
  assert_int_equal(out[M1], 3000);
  assert_int_equal(out[M2], 3000);
  assert_int_equal(out[M3], 40000);
  assert_int_equal(out[M4], 3000);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_hover_gives_four_equal_motors),
      cmocka_unit_test(test_roll_rate_error_raises_m3_m4),
      cmocka_unit_test(test_legacy_pitch_error_raises_m1_m4),
      cmocka_unit_test(test_yaw_rate_error_raises_m2_m4),
      cmocka_unit_test(test_truncation_toward_zero),
      cmocka_unit_test(test_cap_uniform_reduction_and_idle),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
