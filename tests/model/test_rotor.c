/* rotor: thrust maps, rotor speed, torques, drag and the R^2 drag quirk
 * (docs/model/paper-2022.md 5.5). */
#include "model_test.h"

#include "attitude_math.h"
#include "physics_model.h"
#include "rotor.h"

#define PI 3.14159265358979323846

static rotor_params default_rotor(int map) {
  physics_params p;
  physics_params_default(&p);
  p.rotor.thrust_map = map;
  return p.rotor;
}

static void test_thrust_map_limits(void **state) {
  (void)state;
  const rotor_params factor = default_rotor(ROTOR_THRUST_FACTOR);
  const rotor_params offset = default_rotor(ROTOR_THRUST_OFFSET);
  /* the table of docs/model/paper-2022.md 5.5 */
  assert_near(rotor_thrust_n(&factor, 0), 5.48456e-4, 1e-12);
  assert_near(rotor_thrust_n(&factor, 65535), 0.16732, 1e-5);
  assert_near(rotor_thrust_n(&offset, 0), 0.0016024, 1e-7);
  assert_near(rotor_thrust_n(&offset, 65535), 0.163561, 1e-6);
  /* factor 1.03 evaluates the fit at q = 1.03 PWM */
  const double q = 1.03 * 36000;
  assert_near(rotor_thrust_n(&factor, 36000), 2.130295e-11 * q * q + 1.032633e-6 * q + 5.48456e-4,
              1e-15);
}

static void test_speed_and_yaw_torque(void **state) {
  (void)state;
  const rotor_params p = default_rotor(ROTOR_THRUST_FACTOR);
  assert_near(rotor_speed_rads(&p, 0), 380.8359, 1e-12);
  assert_near(rotor_speed_rads(&p, 65535), 0.04076521 * 65535 + 380.8359, 1e-9);
  assert_near(rotor_yaw_torque_nm(&p, 0.1), 0.005964552 * 0.1 + 1.563383e-5, 1e-15);
}

static void test_body_torque_arms_and_yaw_signs(void **state) {
  (void)state;
  const rotor_params p = default_rotor(ROTOR_THRUST_FACTOR);
  double tau[3];
  /* 1 N on M1 at (+0.028, -0.028): r x F = (ry F, -rx F); yaw sign +1. The constant yaw
   * torque of the three idle rotors cancels with M1's (signs + - + -). */
  const double m1[4] = {1, 0, 0, 0};
  rotor_body_torque(&p, m1, tau);
  assert_near(tau[0], -0.028, 1e-15);
  assert_near(tau[1], -0.028, 1e-15);
  assert_near(tau[2], 0.005964552, 1e-15);
  /* M2 (back-right) has yaw sign -1 */
  const double m2[4] = {0, 1, 0, 0};
  rotor_body_torque(&p, m2, tau);
  assert_near(tau[0], -0.028, 1e-15);
  assert_near(tau[1], 0.028, 1e-15);
  assert_near(tau[2], -0.005964552, 1e-15);
  /* equal thrust: no torque */
  const double even[4] = {0.07, 0.07, 0.07, 0.07};
  rotor_body_torque(&p, even, tau);
  assert_near(tau[0], 0, 1e-15);
  assert_near(tau[1], 0, 1e-15);
  assert_near(tau[2], 0, 1e-15);
  /* more thrust on the front motors M1 and M4: negative torque about y = nose up */
  const double front[4] = {0.1, 0.05, 0.05, 0.1};
  rotor_body_torque(&p, front, tau);
  assert_near(tau[0], 0, 1e-15);
  assert_near(tau[1], -2 * 0.028 * 0.05, 1e-15);
}

static void test_drag_opposes_world_velocity(void **state) {
  (void)state;
  const rotor_params p = default_rotor(ROTOR_THRUST_FACTOR);
  const double pwm[4] = {0, 0, 0, 0}, vel[3] = {1, 0, -2};
  double drag[3];
  rotor_drag_world(&p, pwm, vel, drag);
  const double speed_sum = 4 * 380.8359; /* sum of omega_i, no factor 2 */
  assert_near(drag[0], -9.1785e-7 * speed_sum, 1e-15);
  assert_near(drag[1], 0, 0);
  assert_near(drag[2], 10.311e-7 * speed_sum * 2, 1e-15);
}

static void test_wrench_level_is_thrust_plus_drag(void **state) {
  (void)state;
  const rotor_params p = default_rotor(ROTOR_THRUST_OFFSET);
  const double pwm[4] = {30000, 30000, 30000, 30000}, level[4] = {0, 0, 0, 1};
  const double vel[3] = {0.5, 0, 0};
  double f[3], tau[3];
  rotor_body_wrench(&p, pwm, level, vel, f, tau);
  const double speed_sum = 4 * (0.04076521 * 30000 + 380.8359);
  assert_near(f[0], -9.1785e-7 * speed_sum * 0.5, 1e-15);
  assert_near(f[2], 4 * rotor_thrust_n(&p, 30000), 1e-15);
  assert_near(tau[1], 0, 1e-15);
}

static void test_drag_is_rotated_twice(void **state) {
  (void)state;
  /* pitched 30 deg about +y, moving along world +x: the code turns the world drag by R into the
   * body force, and the body force is turned by R again, so the world drag is rotated by 60 deg */
  const rotor_params p = default_rotor(ROTOR_THRUST_FACTOR);
  const double pwm[4] = {20000, 20000, 20000, 20000}, vel[3] = {1, 0, 0};
  const double th = 30 * PI / 180, q[4] = {0, sin(th / 2), 0, cos(th / 2)};
  double f[3], tau[3], drag[3];
  rotor_drag_world(&p, pwm, vel, drag);
  const double k = -drag[0]; /* drag magnitude, N */
  rotor_body_wrench(&p, pwm, q, vel, f, tau);
  const double thrust = 4 * rotor_thrust_n(&p, 20000);
  assert_near(f[0], -k * cos(th), 1e-15);
  assert_near(f[2], thrust + k * sin(th), 1e-15);
  double f_world[3];
  quat_rotate(q, f, f_world);
  /* world = R (0, 0, T) + R^2 d */
  assert_near(f_world[0], thrust * sin(th) - k * cos(2 * th), 1e-15);
  assert_near(f_world[2], thrust * cos(th) + k * sin(2 * th), 1e-15);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_thrust_map_limits),
      cmocka_unit_test(test_speed_and_yaw_torque),
      cmocka_unit_test(test_body_torque_arms_and_yaw_signs),
      cmocka_unit_test(test_drag_opposes_world_velocity),
      cmocka_unit_test(test_wrench_level_is_thrust_plus_drag),
      cmocka_unit_test(test_drag_is_rotated_twice),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
