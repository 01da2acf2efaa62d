/* Unit tests of the Kooi ODE model (services/odemodel/kooi_ode.c). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>

#include "kooi_ode.h"

#define PI 3.14159265358979323846

static void assert_near(double actual, double expected, double tol) {
  if (!(fabs(actual - expected) <= tol)) {
    fail_msg("got %.12g, expected %.12g (tolerance %g)", actual, expected, tol);
  }
}

static void test_params_default_fills_table_values(void **unused) {
  (void)unused;
  kooi_ode_params p;
  kooi_ode_params_default(&p);
  assert_string_equal(kooi_ode_param_table.section, "ode");
  assert_int_equal(kooi_ode_param_table.struct_size, sizeof p);
  assert_near(p.mass_kg, 0.03303, 0);
  assert_near(p.gain, 1.1094, 0);
  assert_near(p.tau_s, 0.183806, 0);
  assert_near(p.thrust_a, -15.4666, 0);
  assert_near(p.thrust_b, 1.0, 0);
  assert_near(p.thrust_c, 3.5616e-5, 0);
  assert_near(p.thrust_d, 7.2345e-8, 0);
  assert_near(p.pwm_fit_c, 5.485e-4, 0);
  assert_near(p.drag_xy, 9.1785e-7, 0);
  assert_near(p.drag_z, 10.311e-7, 0);
  assert_near(p.gravity_mps2, 9.81, 0);
  assert_int_equal(p.rate_hz, 50);
}

static void test_force_to_pwm_nominal_hover_of_27g(void **unused) {
  (void)unused;
  kooi_ode_params p;
  kooi_ode_params_default(&p);
  /* docs/model/paper-2022.md 5.1: force_to_pwm(0.027 * 9.81) = 36503.25; c is not times 4 */
  assert_near(kooi_ode_force_to_pwm(&p, 0.26487), 36503.25, 0.01);
  /* at F = c the root is exactly 0 */
  assert_near(kooi_ode_force_to_pwm(&p, 5.485e-4), 0.0, 1e-9);
}

static void test_hover_pwm_of_33g(void **unused) {
  (void)unused;
  kooi_ode_params p;
  kooi_ode_params_default(&p);
  /* 0.03303 * 9.81 / (4 (3.5616e-5 / 15.4666 + 7.2345e-8)) = 0.3240243 / 9.50045e-6 = 34106.2 */
  assert_near(kooi_ode_hover_pwm(&p), 34106.2, 0.05);

  /* and it is an equilibrium: with T at its steady state nothing moves */
  const double pos[3] = {0.5, -0.25, 1.0};
  kooi_ode_state s, ds;
  kooi_ode_init_state(pos, &s);
  const kooi_ode_input hover = {kooi_ode_hover_pwm(&p), 0.0, 0.0};
  s.vec[KOOI_ODE_THRUST] = -p.thrust_b * hover.thrust_pwm / p.thrust_a;
  kooi_ode_derivative(&p, &s, &hover, &ds);
  for (int i = 0; i < KOOI_ODE_NSTATE; i++)
    assert_near(ds.vec[i], 0.0, 1e-9);
}

static void test_init_state_is_rest_with_zero_thrust_state(void **unused) {
  (void)unused;
  const double pos[3] = {-1.0, 0.0, 1.0};
  kooi_ode_state s;
  s.vec[KOOI_ODE_THRUST] = 99.0;
  kooi_ode_init_state(pos, &s);
  assert_near(s.vec[KOOI_ODE_X], -1.0, 0);
  assert_near(s.vec[KOOI_ODE_Y], 0.0, 0);
  assert_near(s.vec[KOOI_ODE_Z], 1.0, 0);
  for (int i = KOOI_ODE_VX; i < KOOI_ODE_NSTATE; i++)
    assert_near(s.vec[i], 0.0, 0);
}

/* Vertical climb, worked by hand. PWM u = 40000 with the thrust state already at its steady
 * state T0 = u / 15.4666 = 2586.218044, level, at rest at z = 1. Then T, F and the drag stay
 * constant over the step and only vz' = a - k vz remains:
 *   F   = 4 (3.5616e-5 * 2586.218044 + 7.2345e-8 * 40000) = 4 (0.09211074 + 0.0028938)
 *       = 0.38001817 N
 *   p_d = force_to_pwm(F) = 46760.876
 *   sum omega = 4 (0.04076521 * 46760.876 + 380.8359) = 9148.2113 rad/s
 *   Dz  = 10.311e-7 * 9148.2113 = 9.4327206e-3 N/(m/s)
 *   a   = F / m - g = 0.38001817 / 0.03303 - 9.81 = 1.69524273 m/s^2
 *   k   = Dz / m = 0.28558040 1/s,  k h = 5.7116080e-3
 * RK4 stages (v0 = 0): k1 = (0, a); k2 = (h a/2, a (1 - kh/2));
 *   k3 = (h a/2 (1 - kh/2), a (1 - kh/2 + (kh)^2/4)); k4 = (h a (1 - kh/2 + (kh)^2/4), ...)
 *   z1 = z0 + h^2 a / 6 (3 - kh + (kh)^2/4)
 *      = 1 + 0.0004 * 1.69524273 / 6 * (3 - 0.0057116080 + 0.0000081555) = 1.00033840396
 *   v1 = h a / 6 (6 - 3 kh + (kh)^2 - (kh)^3/4)
 *      = 0.02 * 1.69524273 / 6 * 5.98289779 = 0.0338082131 m/s */
static void test_rk4_step_vertical_climb_by_hand(void **unused) {
  (void)unused;
  kooi_ode_params p;
  kooi_ode_params_default(&p);
  const double pos[3] = {0.0, 0.0, 1.0};
  kooi_ode_state s;
  kooi_ode_init_state(pos, &s);
  s.vec[KOOI_ODE_THRUST] = 40000.0 / 15.4666;
  const kooi_ode_input u = {40000.0, 0.0, 0.0};
  kooi_ode_rk4_step(&p, &s, &u, 0.02);
  assert_near(s.vec[KOOI_ODE_Z], 1.00033840396, 1e-11);
  assert_near(s.vec[KOOI_ODE_VZ], 0.0338082131, 1e-10);
  assert_near(s.vec[KOOI_ODE_THRUST], 2586.218044, 1e-6);
  assert_near(s.vec[KOOI_ODE_X], 0.0, 0);
  assert_near(s.vec[KOOI_ODE_VX], 0.0, 0);
  assert_near(s.vec[KOOI_ODE_PITCH], 0.0, 0);
}

/* Attitude and thrust state are linear first-order systems, y' = lambda (y - y_inf), for which
 * one RK4 step is exactly y1 = y_inf + (y0 - y_inf) P(lambda h) with
 * P(x) = 1 + x + x^2/2 + x^3/6 + x^4/24.
 * Pitch: y_inf = K theta_c = 1.1094 * 10 deg = 1.1094 * 0.174532925 = 0.193626827 rad,
 *   lambda h = -0.02 / 0.183806 = -0.108810376, P = 0.896900600,
 *   theta1 = 0.193626827 * (1 - 0.896900600) = 0.0199628097 rad.
 * Thrust state: y_inf = 14000 / 15.4666 = 905.17632, lambda h = -15.4666 * 0.02 = -0.309332,
 *   P = 1 - 0.309332 + 0.047843 - 0.004933 + 0.000381 = 0.733959499,
 *   T1 = 905.17632 * (1 - 0.733959499) = 240.813560. */
static void test_rk4_step_attitude_and_thrust_state_by_hand(void **unused) {
  (void)unused;
  kooi_ode_params p;
  kooi_ode_params_default(&p);
  const double pos[3] = {0.0, 0.0, 2.0};
  kooi_ode_state s;
  kooi_ode_init_state(pos, &s);
  const kooi_ode_input u = {14000.0, 0.0, 10.0};
  kooi_ode_rk4_step(&p, &s, &u, 0.02);
  assert_near(s.vec[KOOI_ODE_PITCH], 0.0199628097, 1e-10);
  assert_near(s.vec[KOOI_ODE_THRUST], 240.813560, 1e-6);
  assert_near(s.vec[KOOI_ODE_ROLL], 0.0, 0);
  /* positive theta pushes toward +x, and the weak thrust lets it fall */
  assert_true(s.vec[KOOI_ODE_X] > 0.0);
  assert_true(s.vec[KOOI_ODE_VZ] < 0.0);
}

/* The ODE tick rate is a parameter: kooi_ode_step integrates over 1 / rate_hz. */
static void test_step_uses_rate_parameter(void **unused) {
  (void)unused;
  kooi_ode_params p;
  kooi_ode_params_default(&p);
  p.rate_hz = 100;
  const double pos[3] = {0.0, 0.0, 2.0};
  kooi_ode_state a, b;
  kooi_ode_init_state(pos, &a);
  kooi_ode_init_state(pos, &b);
  const kooi_ode_input u = {30000.0, 5.0, -5.0};
  kooi_ode_step(&p, &a, &u);
  kooi_ode_rk4_step(&p, &b, &u, 0.01);
  for (int i = 0; i < KOOI_ODE_NSTATE; i++)
    assert_near(a.vec[i], b.vec[i], 0);
}

/* The first trajectory-PID output of the line run (docs/model/paper-2022.md 5.1), recomputed
 * exactly: set point (-3, 1), vehicle at (0, 2), Ts = 1/48, e_prev = 0 (derivative kick).
 *   PID_x: e = -3: 0.05 (-3) + 0.0001 (-3)/48 + 0.06 (-3) 48 = -0.15 - 6.25e-6 - 8.64
 *   PID_z: e = -1: 0.2 (-1) + 0.0001 (-1)/48 + 0.4 (-1) 48 = -0.2 - 2.083e-6 - 19.2
 *   Fz = 0.26487 + PID_z, Fx = PID_x, pitch = clip(-atan(Fx / Fz), +-30 deg) */
static double line_first_trajectory_pitch_deg(void) {
  const double ts_s = 1.0 / 48.0;
  const double err_x = -3.0, err_z = -1.0;
  const double fx = 0.05 * err_x + 0.0001 * err_x * ts_s + 0.06 * err_x / ts_s;
  const double fz = 0.26487 + 0.2 * err_z + 0.0001 * err_z * ts_s + 0.4 * err_z / ts_s;
  double pitch_deg = -atan(fx / fz) * 180.0 / PI;
  if (pitch_deg > 30.0) pitch_deg = 30.0;
  if (pitch_deg < -30.0) pitch_deg = -30.0;
  return pitch_deg;
}

/* First 0.02 s of the line run: T = 0 at (0, 0, 2), pwm 14000 (Fz <= 0), and the trajectory
 * client sends the ODE theta_c = -pitch_cmd = +24.672 deg. The reference (odeint) gives
 * z = 1.9981381 and a logged pitch of -2.822 deg at row 5; RK4 gives z = 1.9981377, the same
 * to 7 significant digits (1.998138). */
static void test_line_run_first_tick(void **unused) {
  (void)unused;
  const double pitch_cmd_deg = line_first_trajectory_pitch_deg();
  assert_near(pitch_cmd_deg, -24.67, 0.005);

  kooi_ode_params p;
  kooi_ode_params_default(&p);
  const double start[3] = {0.0, 0.0, 2.0};
  kooi_ode_state s;
  kooi_ode_init_state(start, &s);
  const kooi_ode_input u = {14000.0, 0.0, -pitch_cmd_deg};
  kooi_ode_step(&p, &s, &u);

  kooi_ode_output out;
  kooi_ode_export(&s, &out);
  assert_near(out.pos_m[2], 1.9981381, 5e-7);
  assert_near(out.euler_deg[1], -2.822, 0.0005);
  assert_near(out.pos_m[0], 2.264e-6, 1e-7);
  assert_true(out.vel_mps[2] < 0.0);
}

static void test_export_layout_and_quaternion(void **unused) {
  (void)unused;
  kooi_ode_state s = {{1.0, 2.0, 3.0, 0.1, 0.2, 0.3, 0.0, 0.0, 500.0}};
  kooi_ode_output out;

  /* pitch only: theta = 0.4 rad -> q = (0, sin 0.2, 0, cos 0.2), logged pitch = -22.918 deg */
  s.vec[KOOI_ODE_PITCH] = 0.4;
  kooi_ode_export(&s, &out);
  assert_near(out.pos_m[0], 1.0, 0);
  assert_near(out.pos_m[1], 2.0, 0);
  assert_near(out.pos_m[2], 3.0, 0);
  assert_near(out.vel_mps[0], 0.1, 0);
  assert_near(out.vel_mps[1], 0.2, 0);
  assert_near(out.vel_mps[2], 0.3, 0);
  assert_near(out.euler_deg[0], 0.0, 0);
  assert_near(out.euler_deg[1], -0.4 * 180.0 / PI, 1e-12);
  assert_near(out.euler_deg[2], 0.0, 0);
  assert_near(out.quat_xyzw[0], 0.0, 1e-15);
  assert_near(out.quat_xyzw[1], sin(0.2), 1e-15);
  assert_near(out.quat_xyzw[2], 0.0, 1e-15);
  assert_near(out.quat_xyzw[3], cos(0.2), 1e-15);

  /* roll 0.6 and pitch 0.4: q = qy(0.4) * qx(0.6)
   *   = (cos0.2 sin0.3, sin0.2 cos0.3, -sin0.2 sin0.3, cos0.2 cos0.3)
   * and its rotation of the body z axis is R e_z = (cos(roll) sin(pitch), -sin(roll), cos cos) */
  s.vec[KOOI_ODE_ROLL] = 0.6;
  kooi_ode_export(&s, &out);
  assert_near(out.euler_deg[0], 0.6 * 180.0 / PI, 1e-12);
  const double *q = out.quat_xyzw;
  assert_near(q[0], cos(0.2) * sin(0.3), 1e-15);
  assert_near(q[1], sin(0.2) * cos(0.3), 1e-15);
  assert_near(q[2], -sin(0.2) * sin(0.3), 1e-15);
  assert_near(q[3], cos(0.2) * cos(0.3), 1e-15);
  const double ez_x = 2.0 * (q[0] * q[2] + q[3] * q[1]);
  const double ez_y = 2.0 * (q[1] * q[2] - q[3] * q[0]);
  const double ez_z = 1.0 - 2.0 * (q[0] * q[0] + q[1] * q[1]);
  assert_near(ez_x, cos(0.6) * sin(0.4), 1e-14);
  assert_near(ez_y, -sin(0.6), 1e-14);
  assert_near(ez_z, cos(0.6) * cos(0.4), 1e-14);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_params_default_fills_table_values),
      cmocka_unit_test(test_force_to_pwm_nominal_hover_of_27g),
      cmocka_unit_test(test_hover_pwm_of_33g),
      cmocka_unit_test(test_init_state_is_rest_with_zero_thrust_state),
      cmocka_unit_test(test_rk4_step_vertical_climb_by_hand),
      cmocka_unit_test(test_rk4_step_attitude_and_thrust_state_by_hand),
      cmocka_unit_test(test_step_uses_rate_parameter),
      cmocka_unit_test(test_line_run_first_tick),
      cmocka_unit_test(test_export_layout_and_quaternion),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
