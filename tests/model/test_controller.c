/* attitude_controller and power_distribution (docs/model/paper-2022.md 5.2-5.4). */
#include "model_test.h"

#include "attitude_controller.h"
#include "power_distribution.h"

static void test_param_defaults(void **state) {
  (void)state;
  controller_params p;
  controller_params_default(&p);
  assert_string_equal(controller_param_table.section, "controller");
  assert_near(p.attitude_kp[1], 6.0, 0.0);
  assert_near(p.attitude_ki[1], 0.6, 0.0);
  assert_near(p.attitude_kd[2], 1.75, 0.0);
  assert_near(p.rate_kp[0], 250.0, 0.0);
  assert_near(p.rate_ki[2], 3.34, 0.0);
  assert_near(p.rate_kd[1], 12.5, 0.0);
  assert_near(p.i_clip, 5000.0, 0.0);
  assert_near(p.pid_rate_hz, 100.0, 0.0);
  assert_near(p.mixer_rate_hz, 240.0, 0.0);
  assert_int_equal(p.attitude_source, CONTROLLER_ATTITUDE_ESTIMATOR);
}

static void test_first_pitch_update(void **state) {
  (void)state;
  controller_params p;
  controller_params_default(&p);
  attitude_controller_state s;
  attitude_controller_reset(&s);
  const double des[3] = {0, 10, 0}, att[3] = {0, 0, 0}, gyro[3] = {0, 0, 0};
  double rate_des[3], dpwm[3];
  attitude_controller_update(&p, &s, des, att, gyro, rate_des, dpwm);
  /* attitude: 6*10 + 0.6*10*0.01 = 60.06 deg/s */
  assert_near(rate_des[1], 60.06, 1e-12);
  /* rate (first call, kick): 250 e + 100 e 0.01 + 12.5 e / 0.01 = 1501 e */
  assert_near(dpwm[1], 1501.0 * 60.06, 1e-8);
  assert_near(dpwm[0], 0.0, 0.0);
  assert_near(dpwm[2], 0.0, 0.0);
}

static void test_roll_and_yaw_axes(void **state) {
  (void)state;
  controller_params p;
  controller_params_default(&p);
  attitude_controller_state s;
  attitude_controller_reset(&s);
  const double des[3] = {5, 0, 0}, att[3] = {2, 0, 1}, gyro[3] = {0.5, 0, 0};
  double rate_des[3], dpwm[3];
  attitude_controller_update(&p, &s, des, att, gyro, rate_des, dpwm);
  assert_near(rate_des[0], 18.018, 1e-12);     /* 6*3 + 0.6*3*0.01 */
  assert_near(dpwm[0], 1501.0 * 17.518, 1e-8); /* e = 18.018 deg/s - 0.5 rad/s */
  assert_near(rate_des[2], -181.002, 1e-12);   /* -6 - 0.002 - 1.75/0.01 */
  assert_near(dpwm[2], 120.0 * -181.002 + 3.34 * -181.002 * 0.01, 1e-8);
}

static void test_rate_loop_uses_rad_s_without_pitch_inversion(void **state) {
  (void)state;
  controller_params p;
  controller_params_default(&p);
  attitude_controller_state s;
  attitude_controller_reset(&s);
  const double zero[3] = {0, 0, 0}, gyro[3] = {0, 1.0, 0}; /* 1 rad/s, not 57.3 deg/s */
  double dpwm[3];
  attitude_controller_update(&p, &s, zero, zero, gyro, NULL, dpwm);
  /* e = 0 - 1: the gyro value is used as is, with its sign (the firmware would use -gyro.y) */
  assert_near(dpwm[1], -1501.0, 1e-9);
}

/* the rates action level: the rate PID alone equals the full update's rate loop fed the same
 * rate set point, and leaves the attitude PIDs untouched */
static void test_rate_update_is_the_rate_loop_alone(void **state) {
  (void)state;
  controller_params p;
  controller_params_default(&p);
  attitude_controller_state full, alone;
  attitude_controller_reset(&full);
  attitude_controller_reset(&alone);
  const double des[3] = {5, -3, 20}, att[3] = {1, 2, 3}, gyro[3] = {0.2, -0.1, 0.05};
  double rate_des[3], dpwm_full[3], dpwm_alone[3];
  for (int k = 0; k < 3; k++) { /* past the first call's derivative kick */
    attitude_controller_update(&p, &full, des, att, gyro, rate_des, dpwm_full);
    attitude_controller_rate_update(&p, &alone, rate_des, gyro, dpwm_alone);
    for (int axis = 0; axis < 3; axis++)
      assert_near(dpwm_alone[axis], dpwm_full[axis], 0.0);
  }
  attitude_controller_state reset;
  attitude_controller_reset(&reset);
  assert_memory_equal(&alone.attitude, &reset.attitude, sizeof reset.attitude);
}

static void test_feedback_source(void **state) {
  (void)state;
  controller_params p;
  controller_params_default(&p);
  const double est[3] = {1, 2, 3}, truth[3] = {4, 5, 6};
  assert_ptr_equal(attitude_controller_feedback(&p, est, truth), est);
  p.attitude_source = CONTROLLER_ATTITUDE_TRUTH;
  assert_ptr_equal(attitude_controller_feedback(&p, est, truth), truth);
}

static void test_mixer_signs(void **state) {
  (void)state;
  controller_params p;
  controller_params_default(&p);
  const double dpwm[3] = {1000, 2000, 300}; /* r = 500, p = 1000, y = 300 */
  double m[4];
  power_distribution_mix(&p, 30000, dpwm, m);
  assert_near(m[0], 30800, 0.0); /* T - r + p + y */
  assert_near(m[1], 28200, 0.0); /* T - r - p - y */
  assert_near(m[2], 29800, 0.0); /* T + r - p + y */
  assert_near(m[3], 31200, 0.0); /* T + r + p - y */
}

static void test_mixer_clips_to_motor_range(void **state) {
  (void)state;
  controller_params p;
  controller_params_default(&p);
  /* the line run's start-up: thrust 14000 and dPWM_pitch about -222 422 */
  const double dpwm[3] = {0, -222422, 0};
  double m[4];
  power_distribution_mix(&p, 14000, dpwm, m);
  assert_near(m[0], 0, 0.0);
  assert_near(m[1], 65535, 0.0);
  assert_near(m[2], 65535, 0.0);
  assert_near(m[3], 0, 0.0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_param_defaults),
      cmocka_unit_test(test_first_pitch_update),
      cmocka_unit_test(test_roll_and_yaw_axes),
      cmocka_unit_test(test_rate_loop_uses_rad_s_without_pitch_inversion),
      cmocka_unit_test(test_rate_update_is_the_rate_loop_alone),
      cmocka_unit_test(test_feedback_source),
      cmocka_unit_test(test_mixer_signs),
      cmocka_unit_test(test_mixer_clips_to_motor_range),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
