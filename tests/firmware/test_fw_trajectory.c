/* fw_trajectory: the shapes' positions, yaw and velocities at hand-worked times. */
#include "fw_test.h"

#include "fw_params.h"
#include "fw_trajectory.h"

static void test_helix(void **state) {
  (void)state;
  fw_trajectory_params p;
  fw_trajectory_params_default(&p);
  p.shape = FW_TRAJECTORY_HELIX;
  fw_trajectory_point pt;
  fw_trajectory_at(&p, 0.0, &pt);
  /* centre (0, 0, 0.5) + (R, 0, 0), R 0.5; all four modes absolute */
  assert_near(pt.setpoint.position_m[0], 0.5, 1e-15);
  assert_near(pt.setpoint.position_m[2], 0.5, 1e-15);
  assert_near(pt.setpoint.attitude_deg[2], 0.0, 1e-12);
  assert_int_equal(pt.setpoint.mode.x, FW_MODE_ABS);
  assert_int_equal(pt.setpoint.mode.z, FW_MODE_ABS);
  assert_int_equal(pt.setpoint.mode.yaw, FW_MODE_ABS);
  assert_int_equal(pt.setpoint.mode.roll, FW_MODE_DISABLE);
  /* a quarter lap (2.5 s of 10): (0, R, 0.5 + 0.05 x 2.5), yaw 36 x 2.5 = 90 */
  fw_trajectory_at(&p, 2.5, &pt);
  assert_near(pt.setpoint.position_m[0], 0.0, 1e-12);
  assert_near(pt.setpoint.position_m[1], 0.5, 1e-12);
  assert_near(pt.setpoint.position_m[2], 0.625, 1e-12);
  assert_near(pt.setpoint.attitude_deg[2], 90.0, 1e-12);
  assert_near(pt.setpoint.velocity_ms[0], -0.5 * 2 * 3.14159265358979 / 10, 1e-9);
  assert_near(pt.yaw_rate_dps, 36.0, 0);
  /* 6 s: yaw 216 wraps to -144 */
  fw_trajectory_at(&p, 6.0, &pt);
  assert_near(pt.setpoint.attitude_deg[2], -144.0, 1e-9);
}

static void test_figure_eight(void **state) {
  (void)state;
  fw_trajectory_params p;
  fw_trajectory_params_default(&p);
  p.shape = FW_TRAJECTORY_FIGURE_EIGHT;
  fw_trajectory_point pt, later;
  fw_trajectory_at(&p, 0.0, &pt);
  assert_near(pt.setpoint.position_m[0], 0.0, 1e-15);
  assert_near(pt.setpoint.position_m[2], 0.5, 1e-15);
  /* T/4: (Ax, 0, z0 + 2 Az), yaw +45 */
  fw_trajectory_at(&p, 2.5, &pt);
  assert_near(pt.setpoint.position_m[0], 1.0, 1e-12);
  assert_near(pt.setpoint.position_m[1], 0.0, 1e-12);
  assert_near(pt.setpoint.position_m[2], 0.9, 1e-12);
  assert_near(pt.setpoint.attitude_deg[2], 45.0, 1e-12);
  /* T/8: y at its extreme Ay, z at z0 + Az */
  fw_trajectory_at(&p, 1.25, &pt);
  assert_near(pt.setpoint.position_m[1], 0.5, 1e-12);
  assert_near(pt.setpoint.position_m[2], 0.7, 1e-12);
  /* analytic velocities match a central difference */
  fw_trajectory_at(&p, 1.2499, &pt);
  fw_trajectory_at(&p, 1.2501, &later);
  fw_trajectory_point mid;
  fw_trajectory_at(&p, 1.25, &mid);
  for (int i = 0; i < 3; i++)
    assert_near(mid.setpoint.velocity_ms[i],
                (later.setpoint.position_m[i] - pt.setpoint.position_m[i]) / 0.0002, 1e-6);
  assert_near(mid.yaw_rate_dps,
              (later.setpoint.attitude_deg[2] - pt.setpoint.attitude_deg[2]) / 0.0002, 1e-5);
}

static void test_yaw_step_and_hover(void **state) {
  (void)state;
  fw_trajectory_params p;
  fw_trajectory_params_default(&p);
  p.shape = FW_TRAJECTORY_YAW_STEP;
  fw_trajectory_point pt;
  fw_trajectory_at(&p, 1.999, &pt);
  assert_near(pt.setpoint.attitude_deg[2], 0.0, 0);
  fw_trajectory_at(&p, 2.0, &pt);
  assert_near(pt.setpoint.attitude_deg[2], 90.0, 0);
  assert_near(pt.setpoint.position_m[2], 0.5, 0);
  p.shape = FW_TRAJECTORY_HOVER;
  p.center_m[0] = 1.5;
  p.yaw_deg = 190.0;
  fw_trajectory_at(&p, 7.0, &pt);
  assert_near(pt.setpoint.position_m[0], 1.5, 0);
  assert_near(pt.setpoint.attitude_deg[2], -170.0, 1e-12);
  assert_near(pt.setpoint.velocity_ms[0], 0.0, 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_helix),
      cmocka_unit_test(test_figure_eight),
      cmocka_unit_test(test_yaw_step_and_hover),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
