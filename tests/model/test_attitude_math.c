/* attitude_math: PyBullet Euler angles and the Crazyflie sign convention. */
#include "model_test.h"

#include "attitude_math.h"

#define PI 3.14159265358979323846

static void test_single_axis_angles(void **state) {
  (void)state;
  const double h = 0.25; /* half angle, rad */
  double rpy[3], cf[3];
  const double about_x[4] = {sin(h), 0, 0, cos(h)};
  quat_to_euler_rad(about_x, rpy);
  assert_near(rpy[0], 2 * h, 1e-15);
  assert_near(rpy[1], 0, 1e-15);
  const double about_y[4] = {0, sin(h), 0, cos(h)};
  quat_to_euler_rad(about_y, rpy);
  assert_near(rpy[1], 2 * h, 1e-15);
  /* Crazyflie: only pitch changes sign, in degrees */
  quat_to_crazyflie_deg(about_y, cf);
  assert_near(cf[1], -2 * h * 180 / PI, 1e-12);
  const double about_z[4] = {0, 0, sin(h), cos(h)};
  quat_to_crazyflie_deg(about_z, cf);
  assert_near(cf[2], 2 * h * 180 / PI, 1e-12);
  quat_to_crazyflie_deg(about_x, cf);
  assert_near(cf[0], 2 * h * 180 / PI, 1e-12);
}

static void test_zyx_composition(void **state) {
  (void)state;
  /* q = qz(yaw) qy(pitch) qx(roll) must give back (roll, pitch, yaw) */
  const double r = 0.3, p = -0.4, y = 1.1;
  const double cr = cos(r / 2), sr = sin(r / 2), cp = cos(p / 2), sp = sin(p / 2);
  const double cy = cos(y / 2), sy = sin(y / 2);
  const double q[4] = {sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                       cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy};
  double rpy[3];
  quat_to_euler_rad(q, rpy);
  assert_near(rpy[0], r, 1e-14);
  assert_near(rpy[1], p, 1e-14);
  assert_near(rpy[2], y, 1e-14);
}

static void test_rotation_matrix(void **state) {
  (void)state;
  /* 90 deg about z takes body x to world y */
  const double q[4] = {0, 0, sin(PI / 4), cos(PI / 4)}, x[3] = {1, 0, 0};
  double out[3], conj[4], back[3];
  quat_rotate(q, x, out);
  assert_near(out[0], 0, 1e-15);
  assert_near(out[1], 1, 1e-15);
  quat_conjugate(q, conj);
  quat_rotate(conj, out, back);
  assert_near(back[0], 1, 1e-15);
  assert_near(back[1], 0, 1e-15);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_single_axis_angles),
      cmocka_unit_test(test_zyx_composition),
      cmocka_unit_test(test_rotation_matrix),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
