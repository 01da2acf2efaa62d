/* fw_params: the five tables are well formed and scenario-settable, and the defaults are the cf2
 * platform's (docs/model/cf2-firmware.md 6.2, 6.4, 7.4). */
#include "fw_test.h"

#include <string.h>

#include "fw_params.h"

static const cfs_param_table *const tables[] = {
    &fw_controller_param_table, &fw_sensors_param_table,    &fw_motor_param_table,
    &fw_position_param_table,   &fw_trajectory_param_table, &fw_mahony_param_table};
static const char *const sections[] = {"fw_controller", "fw_sensors",    "fw_motor",
                                       "fw_position",   "fw_trajectory", "fw_mahony"};

static void test_tables_well_formed(void **state) {
  (void)state;
  size_t total = 0;
  for (size_t t = 0; t < sizeof tables / sizeof tables[0]; t++) {
    const cfs_param_table *tab = tables[t];
    assert_string_equal(tab->section, sections[t]);
    const size_t prefix = strlen(sections[t]);
    for (size_t i = 0; i < tab->n_defs; i++) {
      const cfs_param_def *d = &tab->defs[i];
      assert_int_equal(strncmp(d->key, sections[t], prefix), 0);
      assert_int_equal(d->key[prefix], '.');
      assert_non_null(d->help);
      assert_true(strlen(d->help) > 10);
      assert_true(d->offset < tab->struct_size);
      /* keys are unique within the table */
      for (size_t j = 0; j < i; j++)
        assert_true(strcmp(d->key, tab->defs[j].key) != 0);
      /* and fields are not mapped twice */
      for (size_t j = 0; j < i; j++)
        assert_true(d->offset != tab->defs[j].offset);
    }
    total += tab->n_defs;
  }
  assert_true(total > 150);
}

static void test_defaults_are_the_platform_values(void **state) {
  (void)state;
  fw_params p;
  fw_params_default(&p);
  const fw_controller_params *c = &p.controller;
  assert_near(c->main_rate_hz, 1000, 0);
  assert_near(c->attitude_rate_hz, 500, 0);
  assert_near(c->estimator_rate_hz, 250, 0);
  /* attitude: 6/3/0 i 20 (roll, pitch), 6/1/0.35 i 360 (yaw); rate: 250/500/2.5 i 33.3,
   * 120/16.7/0 i 166.7 */
  assert_near(c->attitude[1].kp, 6.0, 0);
  assert_near(c->attitude[1].ki, 3.0, 0);
  assert_near(c->attitude[1].i_limit, 20.0, 0);
  assert_near(c->attitude[2].kd, 0.35, 0);
  assert_near(c->attitude[2].i_limit, 360.0, 0);
  assert_near(c->rate[0].kp, 250.0, 0);
  assert_near(c->rate[1].ki, 500.0, 0);
  assert_near(c->rate[1].kd, 2.5, 0);
  assert_near(c->rate[0].i_limit, 33.3, 0);
  assert_near(c->rate[2].kp, 120.0, 0);
  assert_near(c->rate[2].ki, 16.7, 0);
  assert_near(c->rate[2].i_limit, 166.7, 0);
  assert_int_equal(c->rate[0].d_filter_enable, 0);
  assert_near(c->rate[0].output_limit, 0.0, 0);
  /* position: x/y 2/0, z 2/0.5; vx/vy 25/1; vz 25/15; i limit 5000; D filters 20 Hz on */
  const fw_position_params *q = &p.position;
  assert_near(q->rate_hz, 100, 0);
  assert_near(q->pos[0].kp, 2.0, 0);
  assert_near(q->pos[2].ki, 0.5, 0);
  assert_near(q->vel[1].kp, 25.0, 0);
  assert_near(q->vel[2].ki, 15.0, 0);
  assert_near(q->vel[2].i_limit, 5000.0, 0);
  assert_int_equal(q->vel[0].d_filter_enable, 1);
  assert_near(q->vel[0].d_filter_cutoff_hz, 20.0, 0);
  assert_near(q->thrust_base, 36000, 0);
  assert_near(q->thrust_min, 20000, 0);
  /* plant: CF2.1 by default, 2.1+ props */
  assert_int_equal(p.plant.airframe, FW_AIRFRAME_CF21);
  assert_near(fw_plant_airframe(&p.plant)->mass_kg, 0.029, 0);
  assert_near(p.plant.motor.thrust_c3, 0.006776789, 0);
  assert_near(p.plant.motor.thrust_max_n, 0.12, 0);
  assert_int_equal(p.plant.motor.pwm_bits, 8);
  assert_int_equal(p.trajectory.shape, FW_TRAJECTORY_HOVER);
}

static void test_scenario_overrides(void **state) {
  (void)state;
  fw_plant_params p;
  fw_motor_params_default(&p);
  char err[128];
  assert_int_equal(
      cfs_params_set(&fw_motor_param_table, &p, "fw_motor.airframe", "cf20", err, sizeof err), 0);
  assert_int_equal(p.airframe, FW_AIRFRAME_CF20);
  const fw_airframe_params *af = fw_plant_airframe(&p);
  assert_near(af->mass_kg, 0.0282, 0);
  assert_near(af->inertia_kgm2[2], 2.9262e-5, 0);
  assert_int_equal(
      cfs_params_set(&fw_motor_param_table, &p, "fw_motor.cf20_mass", "0.031", err, sizeof err), 0);
  assert_near(fw_plant_airframe(&p)->mass_kg, 0.031, 0);
  assert_int_equal(
      cfs_params_set(&fw_motor_param_table, &p, "fw_motor.airframe", "cf3", err, sizeof err), -1);
  fw_controller_params c;
  fw_controller_params_default(&c);
  assert_int_equal(cfs_params_set(&fw_controller_param_table, &c, "fw_controller.rate_yaw_kp", "99",
                                  err, sizeof err),
                   0);
  assert_near(c.rate[2].kp, 99.0, 0);
  fw_trajectory_params t;
  fw_trajectory_params_default(&t);
  assert_int_equal(cfs_params_set(&fw_trajectory_param_table, &t, "fw_trajectory.shape",
                                  "figure_eight", err, sizeof err),
                   0);
  assert_int_equal(t.shape, FW_TRAJECTORY_FIGURE_EIGHT);
  fw_imu_params s;
  fw_sensors_params_default(&s);
  assert_int_equal(
      cfs_params_set(&fw_sensors_param_table, &s, "fw_sensors.seed", "77", err, sizeof err), 0);
  assert_int_equal(s.seed, 77);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_tables_well_formed),
      cmocka_unit_test(test_defaults_are_the_platform_values),
      cmocka_unit_test(test_scenario_overrides),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
