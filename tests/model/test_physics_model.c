/* physics_model over Bullet: parameters, inertia scaling, one-step dynamics with damping and
 * rotor drag, torque response, several vehicles (docs/model/paper-2022.md 5.5-5.6). */
#include <string.h>

#include "cfs_scenario.h"
#include "model_test.h"

#include <string.h>

#include "physics_model.h"

#define DT (1.0 / 240.0)
#define RAD_TO_DEG (180.0 / 3.14159265358979323846)

static const cfs_param_def *find_def(const cfs_param_table *t, const char *key) {
  for (size_t i = 0; i < t->n_defs; i++)
    if (strcmp(t->defs[i].key, key) == 0) return &t->defs[i];
  return NULL;
}

static void test_param_table(void **state) {
  (void)state;
  physics_params p;
  physics_params_default(&p);
  assert_string_equal(physics_param_table.section, "physics");
  assert_near(p.mass_kg, 0.027, 0.0);
  assert_near(p.rotor.pwm_factor, 1.03, 0.0);
  assert_near(p.rotor.pwm_offset, 1000.0, 0.0);
  assert_near(p.damping_linear, 0.04, 0.0);
  assert_near(p.damping_angular, 0.04, 0.0);
  assert_near(p.gravity, 9.81, 0.0);
  assert_near(p.rate_hz, 240.0, 0.0);
  assert_near(p.rotor.arm_m, 0.028, 0.0);
  assert_int_equal(p.rotor.thrust_map, ROTOR_THRUST_FACTOR);
  const cfs_param_def *map = find_def(&physics_param_table, "physics.thrust_map");
  assert_non_null(map);
  assert_int_equal(map->type, CFS_PARAM_ENUM);
  assert_string_equal(map->choices[ROTOR_THRUST_FACTOR], "factor");
  assert_string_equal(map->choices[ROTOR_THRUST_OFFSET], "offset");
  assert_null(map->choices[2]);
  assert_non_null(find_def(&physics_param_table, "physics.mass"));
}

static void test_inertia_scales_with_mass(void **state) {
  (void)state;
  physics_params p;
  physics_params_default(&p);
  double i27[3], i33[3];
  physics_inertia(&p, i27);
  /* PyBullet's value for the collision box of the 27 g URDF: m/12 (0.126^2 + 0.031^2) */
  assert_near(i27[0], 3.788325e-5, 1e-18);
  assert_near(i27[1], 0.027 / 12 * (0.126 * 0.126 + 0.031 * 0.031), 1e-18);
  assert_near(i27[2], 7.1442e-5, 1e-18);
  p.mass_kg = 0.03303; /* the only change */
  physics_inertia(&p, i33);
  for (int i = 0; i < 3; i++)
    assert_near(i33[i] / i27[i], 33.03 / 27.0, 1e-14);
}

/* The same through the scenario machinery a user drives with --set physics.mass=0.03303. */
static void test_inertia_follows_set_mass(void **state) {
  (void)state;
  cfs_scenario sc;
  memset(&sc, 0, sizeof sc);
  char err[256];
  const char *yaml = "name: t\nphysics:\n  mass: 0.027\n";
  assert_int_equal(cfs_scenario_parse(&sc, yaml, strlen(yaml), "t.yaml", err, sizeof err), 0);
  physics_params p27, p33;
  assert_int_equal(cfs_scenario_apply(&sc, &physics_param_table, &p27, err, sizeof err), 0);
  assert_int_equal(cfs_scenario_set(&sc, "physics.mass=0.03303", err, sizeof err), 0);
  assert_int_equal(cfs_scenario_apply(&sc, &physics_param_table, &p33, err, sizeof err), 0);
  double i27[3], i33[3];
  physics_inertia(&p27, i27);
  physics_inertia(&p33, i33);
  assert_near(p33.mass_kg, 0.03303, 0.0);
  for (int i = 0; i < 3; i++)
    assert_near(i33[i] / i27[i], 33.03 / 27.0, 1e-14);
  cfs_scenario_free(&sc);
}

/* One vehicle at (0, 0, 2), all motors at PWM 0 (thrust 4 F(0), rotor speed sum 4 x 380.8). */
static void test_vertical_steps_with_damping_and_drag(void **state) {
  (void)state;
  physics_params p;
  physics_params_default(&p);
  const double start[1][3] = {{0, 0, 2}}, pwm[1][4] = {{0, 0, 0, 0}};
  physics_data *d = physics_create(&p, 1, start);
  assert_non_null(d);
  const double thrust = 4 * rotor_thrust_n(&p.rotor, 0);
  const double drag_per_v = p.rotor.drag_z * 4 * rotor_speed_rads(&p.rotor, 0);

  /* step 1 from rest: no damping or drag yet; semi-implicit Euler */
  const double a1 = thrust / p.mass_kg - 9.81, v1 = a1 * DT, z1 = 2 + v1 * DT;
  assert_int_equal(physics_step(&p, d, pwm), 0);
  physics_vehicle_state s;
  assert_int_equal(physics_state(d, 0, &s), 0);
  assert_near(s.vel[2], v1, 1e-14);
  assert_near(s.pos[2], z1, 1e-14);
  assert_near(s.pos[0], 0, 0);

  /* step 2: rotor drag -K_z sum(omega) v and Bullet's damping -0.04 (1 + |v|) v */
  const double a2 = (thrust - drag_per_v * v1) / p.mass_kg - 9.81 - 0.04 * (1 + fabs(v1)) * v1;
  const double v2 = v1 + a2 * DT, z2 = z1 + v2 * DT;
  assert_int_equal(physics_step(&p, d, pwm), 0);
  assert_int_equal(physics_state(d, 0, &s), 0);
  assert_near(s.vel[2], v2, 1e-14);
  assert_near(s.pos[2], z2, 1e-14);
  /* the damping term is visible at this precision: without it v2 would differ by 0.04 v1 dt */
  assert_true(fabs(0.04 * (1 + fabs(v1)) * v1 * DT) > 1e-6);
  physics_destroy(d);
}

static void test_no_damping_when_set_to_zero(void **state) {
  (void)state;
  physics_params p;
  physics_params_default(&p);
  p.damping_linear = 0;
  p.rotor.drag_z = 0;
  const double start[1][3] = {{0, 0, 2}}, pwm[1][4] = {{0, 0, 0, 0}};
  physics_data *d = physics_create(&p, 1, start);
  assert_non_null(d);
  const double a = 4 * rotor_thrust_n(&p.rotor, 0) / p.mass_kg - 9.81;
  for (int k = 0; k < 2; k++)
    assert_int_equal(physics_step(&p, d, pwm), 0);
  physics_vehicle_state s;
  assert_int_equal(physics_state(d, 0, &s), 0);
  assert_near(s.vel[2], 2 * a * DT, 1e-14);
  assert_near(s.pos[2], 2 + 3 * a * DT * DT, 1e-14);
  physics_destroy(d);
}

/* Front motors M1, M4 at PWM 40000, back at 0: nose-up torque about -y. */
static double pitch_rate_after_one_step(double mass_kg, double *crazyflie_pitch_deg) {
  physics_params p;
  physics_params_default(&p);
  p.mass_kg = mass_kg;
  const double start[1][3] = {{0, 0, 2}}, pwm[1][4] = {{40000, 0, 0, 40000}};
  physics_data *d = physics_create(&p, 1, start);
  assert_non_null(d);
  assert_int_equal(physics_step(&p, d, pwm), 0);
  physics_vehicle_state s;
  assert_int_equal(physics_state(d, 0, &s), 0);
  physics_destroy(d);
  *crazyflie_pitch_deg = s.rpy_deg[1];
  return s.omega_rads[1];
}

static void test_torque_response_and_inertia(void **state) {
  (void)state;
  physics_params p;
  physics_params_default(&p);
  const double thrust[4] = {rotor_thrust_n(&p.rotor, 40000), rotor_thrust_n(&p.rotor, 0),
                            rotor_thrust_n(&p.rotor, 0), rotor_thrust_n(&p.rotor, 40000)};
  double tau[3];
  rotor_body_torque(&p.rotor, thrust, tau);
  assert_true(tau[1] < 0);

  double pitch_deg;
  const double omega_y = pitch_rate_after_one_step(0.027, &pitch_deg);
  /* from rest neither the gyroscopic term nor the damping acts: omega = tau / Iyy dt */
  assert_near(omega_y, tau[1] / 3.788325e-5 * DT, 1e-12);
  /* rotated by |omega| dt about y; nose up is a positive Crazyflie pitch */
  assert_near(pitch_deg, -omega_y * DT * RAD_TO_DEG, 1e-10);
  assert_true(pitch_deg > 0);

  double pitch33;
  const double omega33 = pitch_rate_after_one_step(0.03303, &pitch33);
  assert_near(omega33 / omega_y, 27.0 / 33.03, 1e-12);
}

static void test_vehicles_are_independent(void **state) {
  (void)state;
  physics_params p;
  physics_params_default(&p);
  const double start[2][3] = {{0, 0, 2}, {5, 1, 3}};
  const double pwm[2][4] = {{0, 0, 0, 0}, {60000, 60000, 60000, 60000}};
  physics_data *d = physics_create(&p, 2, start);
  assert_non_null(d);
  assert_int_equal(physics_step(&p, d, pwm), 0);
  physics_vehicle_state s0, s1;
  assert_int_equal(physics_state(d, 0, &s0), 0);
  assert_int_equal(physics_state(d, 1, &s1), 0);
  const double a0 = 4 * rotor_thrust_n(&p.rotor, 0) / p.mass_kg - 9.81;
  const double a1 = 4 * rotor_thrust_n(&p.rotor, 60000) / p.mass_kg - 9.81;
  assert_near(s0.pos[2], 2 + a0 * DT * DT, 1e-14);
  assert_near(s1.pos[2], 3 + a1 * DT * DT, 1e-14);
  assert_near(s1.pos[0], 5, 0);
  assert_near(s1.pos[1], 1, 0);
  assert_true(a1 > 0 && a0 < 0);

  assert_int_equal(physics_reset_vehicle(d, 1, start[0]), 0);
  assert_int_equal(physics_state(d, 1, &s1), 0);
  assert_near(s1.pos[2], 2, 0);
  assert_near(s1.vel[2], 0, 0);
  assert_near(s1.quat_xyzw[3], 1, 0);
  assert_int_equal(physics_state(d, 2, &s1), -1);
  assert_int_equal(physics_reset_vehicle(d, -1, start[0]), -1);
  physics_destroy(d);
  assert_null(physics_create(&p, 0, start));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_param_table),
      cmocka_unit_test(test_inertia_scales_with_mass),
      cmocka_unit_test(test_inertia_follows_set_mass),
      cmocka_unit_test(test_vertical_steps_with_damping_and_drag),
      cmocka_unit_test(test_no_damping_when_set_to_zero),
      cmocka_unit_test(test_torque_response_and_inertia),
      cmocka_unit_test(test_vehicles_are_independent),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
