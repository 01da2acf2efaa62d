/* accelerometer and gyro (docs/model/paper-2022.md 5.7). */
#include "model_test.h"

#include "accelerometer.h"
#include "gyro.h"

#define PI 3.14159265358979323846

static void test_params(void **state) {
  (void)state;
  sensors_params p;
  sensors_params_default(&p);
  assert_string_equal(sensors_param_table.section, "sensors");
  assert_near(p.gravity, 9.81, 0.0);
  assert_near(p.rate_hz, 240.0, 0.0);
}

static void test_at_rest_reads_gravity(void **state) {
  (void)state;
  sensors_params p;
  sensors_params_default(&p);
  accelerometer_state s;
  accelerometer_reset(&s);
  const double v[3] = {0, 0, 0}, level[4] = {0, 0, 0, 1};
  double acc[3];
  for (int k = 0; k < 3; k++) {
    accelerometer_update(&p, &s, v, level, acc);
    assert_near(acc[0], 0, 0);
    assert_near(acc[1], 0, 0);
    assert_near(acc[2], 9.81, 1e-15);
  }
}

static void test_free_fall_reads_zero(void **state) {
  (void)state;
  sensors_params p;
  sensors_params_default(&p);
  accelerometer_state s;
  accelerometer_reset(&s);
  const double level[4] = {0, 0, 0, 1};
  double v[3] = {0, 0, 0}, acc[3];
  accelerometer_update(&p, &s, v, level, acc);
  for (int k = 1; k <= 3; k++) {
    v[2] = -9.81 * k / 240.0;
    accelerometer_update(&p, &s, v, level, acc);
    assert_near(acc[2], 0, 1e-12);
  }
}

static void test_first_call_has_no_difference_term(void **state) {
  (void)state;
  sensors_params p;
  sensors_params_default(&p);
  accelerometer_state s;
  accelerometer_reset(&s);
  const double v[3] = {1, 2, 3}, level[4] = {0, 0, 0, 1};
  double acc[3];
  accelerometer_update(&p, &s, v, level, acc);
  assert_near(acc[0], 0, 0);
  assert_near(acc[2], 9.81, 1e-15);
  const double v2[3] = {1, 2, 3.5};
  accelerometer_update(&p, &s, v2, level, acc);
  assert_near(acc[2], 0.5 * 240 + 9.81, 1e-9);
}

static void test_tilted_gravity_and_world_frame_difference(void **state) {
  (void)state;
  sensors_params p;
  sensors_params_default(&p);
  accelerometer_state s;
  accelerometer_reset(&s);
  const double th = 30 * PI / 180, q[4] = {0, sin(th / 2), 0, cos(th / 2)}; /* PyBullet pitch */
  double v[3] = {0, 0, 0}, acc[3];
  accelerometer_update(&p, &s, v, q, acc);
  assert_near(acc[0], -9.81 * 0.5, 1e-12); /* -g sin(pitch) */
  assert_near(acc[1], 0, 1e-15);
  assert_near(acc[2], 9.81 * cos(th), 1e-12);
  /* +0.01 m/s along WORLD x in one tick: added to body x unrotated (the code's quirk) */
  v[0] = 0.01;
  accelerometer_update(&p, &s, v, q, acc);
  assert_near(acc[0], 2.4 - 9.81 * 0.5, 1e-12);
  assert_near(acc[2], 9.81 * cos(th), 1e-12);
}

static void test_gyro_passthrough(void **state) {
  (void)state;
  const double omega[3] = {0.1, -0.2, 0.3};
  double gyro[3];
  gyro_update(omega, gyro);
  for (int i = 0; i < 3; i++)
    assert_near(gyro[i], omega[i], 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_params),
      cmocka_unit_test(test_at_rest_reads_gravity),
      cmocka_unit_test(test_free_fall_reads_zero),
      cmocka_unit_test(test_first_call_has_no_difference_term),
      cmocka_unit_test(test_tilted_gravity_and_world_frame_difference),
      cmocka_unit_test(test_gyro_passthrough),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
