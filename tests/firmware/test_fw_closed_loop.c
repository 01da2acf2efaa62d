/* The cf2-firmware chain closed around the Bullet plant in one process, at 1 kHz:
 *
 *   for tick k = 1, 2, ...      (state s_{k-1} after k-1 plant steps)
 *     IMU sample k from s_{k-1} (noise keyed by seed, vehicle 0, sensor, k)
 *     setpoint = trajectory at t = (k-1) dt
 *     stabilizer tick k: Mahony (every 4th) -> PIDs (attitude 500 Hz, position 100 Hz, on the
 *                        true position and velocity) -> mixer -> compensation -> cap -> duty
 *     plant step: motor lag, ground effect, rotor wrench, Bullet -> s_k
 *
 * Checks: hover at 0.5 m holds within 2 cm after 5 s with noise on (CF2.1 and CF2.0 sets); the
 * same seed gives the identical trajectory and another seed a different one; the built-in 3-D
 * trajectories with yaw stay stable. */
#include "fw_test.h"

#include <stdlib.h>
#include <string.h>

#include "fw_ground_effect.h"
#include "fw_imu.h"
#include "fw_params.h"
#include "fw_plant.h"
#include "fw_stabilizer.h"
#include "fw_trajectory.h"

#define RAD_TO_DEG (180.0 / 3.14159265358979323846)

typedef struct {
  long ticks;
  double (*pos)[3]; /* true position after each tick, m */
  double *yaw_deg;  /* true yaw after each tick */
  double *sp_yaw_deg;
  double (*sp_pos)[3];
  double max_tilt_deg;
  int all_finite;
} loop_trace;

static void trace_free(loop_trace *t) {
  free(t->pos);
  free(t->yaw_deg);
  free(t->sp_yaw_deg);
  free(t->sp_pos);
}

/* Runs the loop for duration_s; 0 on success. */
static int run_loop(const fw_params *p, double duration_s, loop_trace *t) {
  assert_near(p->plant.rate_hz, p->controller.main_rate_hz, 0); /* one plant step per tick */
  const double dt = 1.0 / p->controller.main_rate_hz;
  memset(t, 0, sizeof *t);
  t->ticks = lround(duration_s / dt);
  t->pos = malloc((size_t)t->ticks * sizeof *t->pos);
  t->sp_pos = malloc((size_t)t->ticks * sizeof *t->sp_pos);
  t->yaw_deg = malloc((size_t)t->ticks * sizeof *t->yaw_deg);
  t->sp_yaw_deg = malloc((size_t)t->ticks * sizeof *t->sp_yaw_deg);
  if (!t->pos || !t->sp_pos || !t->yaw_deg || !t->sp_yaw_deg) return -1;
  t->all_finite = 1;

  fw_trajectory_point start;
  fw_trajectory_at(&p->trajectory, 0.0, &start);
  const double start_pos[1][3] = {
      {start.setpoint.position_m[0], start.setpoint.position_m[1], start.setpoint.position_m[2]}};
  const double start_yaw = start.setpoint.attitude_deg[2];
  fw_plant_data *plant = fw_plant_create(&p->plant, 1, start_pos, &start_yaw);
  if (!plant) return -1;
  fw_imu_state imu;
  fw_stabilizer_state stab;
  if (fw_imu_init(&p->sensors, &imu) != 0 || fw_stabilizer_init(p, &stab) != 0) {
    fw_plant_destroy(plant);
    return -1;
  }

  for (long k = 1; k <= t->ticks; k++) {
    fw_plant_truth truth;
    if (fw_plant_truth_get(plant, 0, &truth) != 0) break;
    fw_imu_sample sample;
    fw_imu_step(&p->sensors, &imu, 0, (uint64_t)k, &truth.imu, &sample);
    fw_trajectory_point tp;
    fw_trajectory_at(&p->trajectory, (double)(k - 1) * dt, &tp);
    fw_stabilizer_input in;
    in.sensors = sample.filtered;
    memcpy(in.position_m, truth.position_m, sizeof in.position_m);
    memcpy(in.velocity_ms, truth.velocity_ms, sizeof in.velocity_ms);
    in.battery_v = p->plant.motor.battery_v;
    fw_stabilizer_output out;
    fw_stabilizer_step(p, &stab, &tp.setpoint, &in, &out);
    const double duty[1][FW_MOTORS] = {
        {out.motor_duty[0], out.motor_duty[1], out.motor_duty[2], out.motor_duty[3]}};
    if (fw_plant_step(&p->plant, plant, duty) != 0) break;

    fw_plant_truth after;
    if (fw_plant_truth_get(plant, 0, &after) != 0) break;
    const double *q = after.quat_xyzw;
    const double cos_tilt = 1.0 - 2.0 * (q[0] * q[0] + q[1] * q[1]);
    const double tilt = acos(fmax(-1.0, fmin(1.0, cos_tilt))) * RAD_TO_DEG;
    if (tilt > t->max_tilt_deg) t->max_tilt_deg = tilt;
    for (int i = 0; i < 3; i++) {
      t->pos[k - 1][i] = after.position_m[i];
      t->sp_pos[k - 1][i] = tp.setpoint.position_m[i];
      t->all_finite &= isfinite(after.position_m[i]) && isfinite(after.velocity_ms[i]);
    }
    t->all_finite &= isfinite(tilt);
    t->yaw_deg[k - 1] = after.rpy_deg[2];
    t->sp_yaw_deg[k - 1] = tp.setpoint.attitude_deg[2];
    if (!t->all_finite) break;
  }
  fw_plant_destroy(plant);
  return 0;
}

static double distance(const double a[3], const double b[3]) {
  return sqrt(pow(a[0] - b[0], 2) + pow(a[1] - b[1], 2) + pow(a[2] - b[2], 2));
}

static double wrap180(double a) {
  while (a > 180.0)
    a -= 360.0;
  while (a < -180.0)
    a += 360.0;
  return a;
}

/* Largest 3-D position error from tick `from` on. */
static double max_error_from(const loop_trace *t, long from) {
  double worst = 0.0;
  for (long k = from; k < t->ticks; k++)
    worst = fmax(worst, distance(t->pos[k], t->sp_pos[k]));
  return worst;
}

static void hover_holds(int airframe) {
  fw_params p;
  fw_params_default(&p);
  p.plant.airframe = airframe;
  assert_int_equal(p.sensors.noise_enable, 1);
  assert_near(p.trajectory.center_m[2], 0.5, 0);
  loop_trace t;
  assert_int_equal(run_loop(&p, 8.0, &t), 0);
  assert_true(t.all_finite);
  const double err = max_error_from(&t, 5000);
  print_message("hover (airframe %d): max position error after 5 s %.4f m, max tilt %.3f deg\n",
                airframe, err, t.max_tilt_deg);
  assert_true(err < 0.02);
  trace_free(&t);
}

static void test_hover_cf21(void **state) {
  (void)state;
  hover_holds(FW_AIRFRAME_CF21);
}

static void test_hover_cf20(void **state) {
  (void)state;
  hover_holds(FW_AIRFRAME_CF20);
}

static void test_seed_reproducibility(void **state) {
  (void)state;
  fw_params p;
  fw_params_default(&p);
  loop_trace a, b, c;
  assert_int_equal(run_loop(&p, 2.0, &a), 0);
  assert_int_equal(run_loop(&p, 2.0, &b), 0);
  p.sensors.seed = 2;
  assert_int_equal(run_loop(&p, 2.0, &c), 0);
  assert_int_equal(memcmp(a.pos, b.pos, (size_t)a.ticks * sizeof *a.pos), 0);
  assert_int_equal(memcmp(a.yaw_deg, b.yaw_deg, (size_t)a.ticks * sizeof *a.yaw_deg), 0);
  double largest = 0.0;
  for (long k = 0; k < a.ticks; k++)
    largest = fmax(largest, distance(a.pos[k], c.pos[k]));
  print_message("seed 1 vs seed 2: largest position difference %.3g m\n", largest);
  assert_true(largest > 1e-6);
  trace_free(&a);
  trace_free(&b);
  trace_free(&c);
}

/* Stable: finite, tilt below 30 deg (the position loop asks for 20 at most), position error
 * within pos_tol_m throughout, and in the second half the yaw within yaw_tol_deg. A P-only
 * position loop (kp 2 /s) lags by about |v| / 2, which sets the position tolerances. */
static void trajectory_stays_stable(int shape, double duration_s, double pos_tol_m,
                                    double yaw_tol_deg) {
  fw_params p;
  fw_params_default(&p);
  p.trajectory.shape = shape;
  loop_trace t;
  assert_int_equal(run_loop(&p, duration_s, &t), 0);
  assert_true(t.all_finite);
  double yaw_err = 0.0;
  for (long k = t.ticks / 2; k < t.ticks; k++)
    yaw_err = fmax(yaw_err, fabs(wrap180(t.yaw_deg[k] - t.sp_yaw_deg[k])));
  const double pos_err = max_error_from(&t, 0);
  print_message("%s: max tilt %.2f deg, max position error %.3f m, yaw error (2nd half) %.2f deg\n",
                fw_trajectory_shape_names[shape], t.max_tilt_deg, pos_err, yaw_err);
  assert_true(t.max_tilt_deg < 30.0);
  assert_true(pos_err < pos_tol_m);
  assert_true(yaw_err < yaw_tol_deg);
  trace_free(&t);
}

static void test_helix_stable(void **state) {
  (void)state;
  /* 0.31 m/s along the circle: lag about 0.16 m */
  trajectory_stays_stable(FW_TRAJECTORY_HELIX, 20.0, 0.3, 15.0);
}

static void test_figure_eight_stable(void **state) {
  (void)state;
  /* up to 0.89 m/s at the crossing: lag about 0.45 m */
  trajectory_stays_stable(FW_TRAJECTORY_FIGURE_EIGHT, 20.0, 0.6, 15.0);
}

static void test_yaw_step_stable(void **state) {
  (void)state;
  /* 90 deg at 2 s; a hover otherwise. The second half (3..6 s) must have settled */
  trajectory_stays_stable(FW_TRAJECTORY_YAW_STEP, 6.0, 0.1, 5.0);
}

/* The plant alone: at hover thrust it stays put and its accelerometer truth is 1 g; in ground
 * effect at h = R the lift is 16/15 of it, an upward 1/15 g; a roll differential accelerates
 * about body x at torque / Ixx. */
static void test_plant_equilibrium_and_ground_effect(void **state) {
  (void)state;
  fw_params p;
  fw_params_default(&p);
  p.plant.motor.pwm_bits = 0;
  const fw_airframe_params *af = fw_plant_airframe(&p.plant);
  const double g = p.plant.gravity_ms2, hover_n = af->mass_kg * g / 4.0;
  const double hover_duty =
      fw_motor_voltage_for_thrust(&p.plant.motor, hover_n) / p.plant.motor.battery_v;
  const double start[1][3] = {{0.3, -0.2, 1.0}};
  fw_plant_data *plant = fw_plant_create(&p.plant, 1, start, NULL);
  assert_non_null(plant);
  const double duty[1][4] = {{hover_duty, hover_duty, hover_duty, hover_duty}};
  for (int i = 0; i < 1000; i++)
    assert_int_equal(fw_plant_step(&p.plant, plant, duty), 0);
  fw_plant_truth t;
  assert_int_equal(fw_plant_truth_get(plant, 0, &t), 0);
  /* the ground-effect gain at 1 m is 1 + 3.2e-5: 1 s of it moves the body by about 0.16 mm */
  assert_near(t.position_m[2], 1.0, 3e-4);
  assert_near(t.position_m[0], 0.3, 1e-12);
  assert_near(t.imu.specific_force_body_ms2[2], g, 1e-3);
  assert_near(t.motor_thrust_n[2], hover_n, 1e-12);

  /* at h = R the lift is 16/15 of the weight: v after one 1 ms step = g/15 x 1e-3 */
  const double low[3] = {0.0, 0.0, p.plant.ground_effect.rotor_radius_m};
  assert_int_equal(fw_plant_reset_vehicle(&p.plant, plant, 0, low, 0.0), 0);
  assert_int_equal(fw_plant_step(&p.plant, plant, duty), 0);
  assert_int_equal(fw_plant_truth_get(plant, 0, &t), 0);
  assert_near(t.velocity_ms[2], g / 15.0 * 1e-3, 1e-9);
  assert_near(t.imu.specific_force_body_ms2[2], g * 16.0 / 15.0, 1e-9);

  /* roll: M3/M4 at +df, M1/M2 at -df with no lag: tau_x = 4 d df */
  p.plant.motor.lag_time_constant_s = 0.0;
  const double up =
      fw_motor_voltage_for_thrust(&p.plant.motor, hover_n + 0.001) / p.plant.motor.battery_v;
  const double down =
      fw_motor_voltage_for_thrust(&p.plant.motor, hover_n - 0.001) / p.plant.motor.battery_v;
  const double roll_duty[1][4] = {{down, down, up, up}};
  const double high[3] = {0, 0, 1.0};
  assert_int_equal(fw_plant_reset_vehicle(&p.plant, plant, 0, high, 30.0), 0);
  assert_int_equal(fw_plant_step(&p.plant, plant, roll_duty), 0);
  assert_int_equal(fw_plant_truth_get(plant, 0, &t), 0);
  /* the arm moments carry the ground-effect gain too (1 + 3.2e-5 at 1 m) */
  const double alpha = fw_ground_effect_gain(&p.plant.ground_effect, 1.0) * 4.0 * 0.046 /
                       sqrt(2.0) * 0.001 / af->inertia_kgm2[0];
  assert_near(t.imu.omega_body_rads[0], alpha * 1e-3, 1e-6 * alpha * 1e-3);
  assert_near(t.rpy_deg[2], 30.0, 1e-3);
  fw_plant_destroy(plant);
}

/* fw_motor.floor: a vehicle started on the ground rests there with the motors off (level, still,
 * the accelerometer reading the floor's 1 g), a tilted or falling one is put back on it level at
 * its yaw, and it lifts off when the rotors give more than its weight. */
static void test_floor(void **state) {
  (void)state;
  fw_params p;
  fw_params_default(&p);
  p.plant.floor = 1;
  const double g = p.plant.gravity_ms2;
  const fw_airframe_params *af = fw_plant_airframe(&p.plant);
  const double start[1][3] = {{0.2, 0.1, 0.0}}, yaw = 30.0;
  fw_plant_data *plant = fw_plant_create(&p.plant, 1, start, &yaw);
  assert_non_null(plant);
  const double off[1][4] = {{0, 0, 0, 0}};
  for (int i = 0; i < 500; i++)
    assert_int_equal(fw_plant_step(&p.plant, plant, off), 0);
  fw_plant_truth t;
  assert_int_equal(fw_plant_truth_get(plant, 0, &t), 0);
  assert_true(t.position_m[2] == 0.0 && t.velocity_ms[2] == 0.0);
  assert_near(t.position_m[0], 0.2, 1e-12);
  assert_near(t.rpy_deg[2], 30.0, 1e-9);
  assert_near(t.imu.specific_force_body_ms2[2], g, 1e-12);
  assert_true(t.motor_thrust_n[0] == 0.0);
  /* dropped from 0.2 m with a rolling torque: on the floor, level, at its yaw */
  const double high[3] = {0, 0, 0.2};
  assert_int_equal(fw_plant_reset_vehicle(&p.plant, plant, 0, high, 45.0), 0);
  const double tilt_duty =
      fw_motor_voltage_for_thrust(&p.plant.motor, 0.01) / p.plant.motor.battery_v;
  const double tilt[1][4] = {{0, 0, tilt_duty, tilt_duty}};
  for (int i = 0; i < 1000; i++)
    assert_int_equal(fw_plant_step(&p.plant, plant, tilt), 0);
  assert_int_equal(fw_plant_truth_get(plant, 0, &t), 0);
  assert_true(t.position_m[2] == 0.0);
  assert_near(t.rpy_deg[0], 0.0, 1e-9);
  assert_near(t.rpy_deg[1], 0.0, 1e-9);
  /* 1.2 x the weight: off the floor within a few motor time constants, and climbing */
  const double lift = fw_motor_voltage_for_thrust(&p.plant.motor, 1.2 * af->mass_kg * g / 4.0) /
                      p.plant.motor.battery_v;
  const double up[1][4] = {{lift, lift, lift, lift}};
  for (int i = 0; i < 500; i++)
    assert_int_equal(fw_plant_step(&p.plant, plant, up), 0);
  assert_int_equal(fw_plant_truth_get(plant, 0, &t), 0);
  assert_true(t.position_m[2] > 0.1 && t.velocity_ms[2] > 0.5);
  fw_plant_destroy(plant);
  /* without the floor (the default) the same start falls through it */
  p.plant.floor = 0;
  plant = fw_plant_create(&p.plant, 1, start, &yaw);
  assert_non_null(plant);
  for (int i = 0; i < 100; i++)
    assert_int_equal(fw_plant_step(&p.plant, plant, off), 0);
  assert_int_equal(fw_plant_truth_get(plant, 0, &t), 0);
  assert_true(t.position_m[2] < -0.01);
  fw_plant_destroy(plant);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_plant_equilibrium_and_ground_effect),
      cmocka_unit_test(test_floor),
      cmocka_unit_test(test_hover_cf21),
      cmocka_unit_test(test_hover_cf20),
      cmocka_unit_test(test_seed_reproducibility),
      cmocka_unit_test(test_helix_stable),
      cmocka_unit_test(test_figure_eight_stable),
      cmocka_unit_test(test_yaw_step_stable),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
