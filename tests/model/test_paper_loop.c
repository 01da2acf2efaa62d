/* The paper's white-box loop in one process, as a test oracle (docs/model/paper-2022.md section 4):
 *
 *   for k = 0, 1, ...  (240 Hz, state s_k)
 *     gyro, accelerometer, Mahony and the true attitude from s_k
 *     every 5th k:      trajectory PID (48 Hz) on pos_k -> attitude and thrust command (held)
 *     k = floor(12j/5): attitude + rate PID tick j (100 Hz) on attitude_k, gyro_k; its dPWM
 *                       reaches the mixer from k = ceil(12j/5) (now, or at the next tick)
 *     mixer, rotor forces at s_k, one Bullet step -> s_{k+1} = CSV row m = k + 1
 *
 * and compared row by row with the authors' logs and an independent reference run. */
#include "model_test.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "accelerometer.h"
#include "attitude_controller.h"
#include "gyro.h"
#include "mahony.h"
#include "physics_model.h"
#include "power_distribution.h"
#include "trajectory.h"

#define TOL_POS_M 1e-4
#define TOL_PITCH_DEG 0.01

typedef struct {
  double x, z, pitch_deg;
} row_xzp;

typedef struct {
  int shape;           /* trajectory_shape */
  long rows;           /* CSV rows = physics steps */
  int thrust_map;      /* rotor_thrust_map */
  int attitude_source; /* controller_attitude_source */
} loop_config;

/* Runs the loop; out[m - 1] = state after m physics steps. 0 on success. */
static int run_paper_loop(const loop_config *c, row_xzp *out) {
  physics_params phys_p;
  controller_params ctl_p;
  sensors_params sens_p;
  estimator_params est_p;
  trajectory_params traj_p;
  physics_params_default(&phys_p);
  controller_params_default(&ctl_p);
  sensors_params_default(&sens_p);
  estimator_params_default(&est_p);
  trajectory_params_default(&traj_p);
  phys_p.rotor.thrust_map = c->thrust_map;
  ctl_p.attitude_source = c->attitude_source;
  traj_p.shape = c->shape;
  traj_p.rows = c->rows;

  /* integer rate ratios of section 4: 240/48 = 5 ticks per trajectory call, 240/100 = 12/5 */
  const long physics_hz = (long)phys_p.rate_hz, pid_hz = (long)ctl_p.pid_rate_hz;
  const long traj_every = physics_hz / (long)traj_p.rate_hz;

  double start[1][3];
  trajectory_start_position(traj_p.shape, start[0]);
  physics_data *phys = physics_create(&phys_p, 1, start);
  if (!phys) return -1;

  accelerometer_state acc_s;
  mahony_state est_s;
  attitude_controller_state ctl_s;
  trajectory_state traj_s;
  accelerometer_reset(&acc_s);
  mahony_reset(&est_s);
  attitude_controller_reset(&ctl_s);
  trajectory_reset(&traj_s);

  trajectory_command cmd;
  double delta_pwm[3] = {0, 0, 0}, delta_pwm_next[3];
  int next_pending = 0;
  long pid_tick = 0; /* next 100 Hz tick j */
  physics_vehicle_state s;

  for (long k = 0; k < c->rows; k++) {
    if (physics_state(phys, 0, &s) != 0) break;
    double gyro[3], acc[3], est_deg[3];
    gyro_update(s.omega_rads, gyro);
    accelerometer_update(&sens_p, &acc_s, s.vel, s.quat_xyzw, acc);
    mahony_update(&est_p, &est_s, gyro, acc);
    mahony_attitude_deg(&est_s, est_deg);

    if (k % traj_every == 0) trajectory_step(&traj_p, &traj_s, s.pos, &cmd);

    if (next_pending) { /* output of the previous tick's PID, visible from ceil(12j/5) */
      memcpy(delta_pwm, delta_pwm_next, sizeof delta_pwm);
      next_pending = 0;
    }
    if (pid_tick * physics_hz / pid_hz == k) { /* floor(12j/5) == k */
      const double *att = attitude_controller_feedback(&ctl_p, est_deg, s.rpy_deg);
      attitude_controller_update(&ctl_p, &ctl_s, cmd.attitude_deg, att, gyro, NULL, delta_pwm_next);
      if (pid_tick * physics_hz % pid_hz == 0)
        memcpy(delta_pwm, delta_pwm_next, sizeof delta_pwm);
      else
        next_pending = 1;
      pid_tick++;
    }

    double pwm[1][ROTOR_COUNT];
    power_distribution_mix(&ctl_p, cmd.thrust_pwm, delta_pwm, pwm[0]);
    if (physics_step(&phys_p, phys, (const double(*)[ROTOR_COUNT])pwm) != 0) break;
    if (physics_state(phys, 0, &s) != 0) break;
    out[k] = (row_xzp){s.pos[0], s.pos[2], s.rpy_deg[1]};
    if (k == c->rows - 1) {
      physics_destroy(phys);
      return 0;
    }
  }
  physics_destroy(phys);
  return -1;
}

/* Reads columns x, z, pitch (1, 3, 5: the white-box run in every reference file) of `rows` data
 * rows after `header_rows` header lines. 0 on success. */
static int read_reference(const char *name, int header_rows, long rows, row_xzp *ref) {
  char path[512], line[1024];
  snprintf(path, sizeof path, "%s/%s", CFSIM_REFERENCE_DIR, name);
  FILE *f = fopen(path, "r");
  if (!f) {
    fprintf(stderr, "cannot open %s\n", path);
    return -1;
  }
  long n = 0;
  for (int h = 0; h < header_rows && fgets(line, sizeof line, f); h++) {
  }
  while (n < rows && fgets(line, sizeof line, f)) {
    double col[6];
    char *p = line, *end;
    int ok = 1;
    for (int i = 0; i < 6 && ok; i++) {
      col[i] = strtod(p, &end);
      ok = end != p && (*end == ',' || i == 5);
      p = end + 1;
    }
    if (!ok) break;
    ref[n++] = (row_xzp){col[1], col[3], col[5]};
  }
  fclose(f);
  return n == rows ? 0 : -1;
}

typedef struct {
  double x, z, pitch_deg;
  long row_x, row_z, row_pitch;
} max_dev;

static max_dev compare_rows(const row_xzp *sim, const row_xzp *ref, long rows) {
  max_dev d = {0, 0, 0, 0, 0, 0};
  for (long m = 0; m < rows; m++) {
    const double dx = fabs(sim[m].x - ref[m].x), dz = fabs(sim[m].z - ref[m].z);
    const double dp = fabs(sim[m].pitch_deg - ref[m].pitch_deg);
    if (!(dx <= d.x)) d.x = dx, d.row_x = m + 1;
    if (!(dz <= d.z)) d.z = dz, d.row_z = m + 1;
    if (!(dp <= d.pitch_deg)) d.pitch_deg = dp, d.row_pitch = m + 1;
  }
  return d;
}

static void check_against(const char *name, int header_rows, const loop_config *c) {
  row_xzp *sim = calloc((size_t)c->rows, sizeof *sim);
  row_xzp *ref = calloc((size_t)c->rows, sizeof *ref);
  assert_non_null(sim);
  assert_non_null(ref);
  assert_int_equal(read_reference(name, header_rows, c->rows, ref), 0);
  assert_int_equal(run_paper_loop(c, sim), 0);
  const max_dev d = compare_rows(sim, ref, c->rows);
  printf("%s (%ld rows): max |dx| %.3g m (row %ld), max |dz| %.3g m (row %ld), "
         "max |dpitch| %.3g deg (row %ld)\n",
         name, c->rows, d.x, d.row_x, d.z, d.row_z, d.pitch_deg, d.row_pitch);
  /* written so that a NaN deviation fails too */
  assert_true(d.x <= TOL_POS_M);
  assert_true(d.z <= TOL_POS_M);
  assert_true(d.pitch_deg <= TOL_PITCH_DEG);
  free(sim);
  free(ref);
}

/* (a) Table IV configuration: factor 1.03, Mahony feedback, line, 1701 rows. */
static void test_reference_line_paper2022(void **state) {
  (void)state;
  const loop_config c = {TRAJECTORY_LINE, 1701, ROTOR_THRUST_FACTOR, CONTROLLER_ATTITUDE_ESTIMATOR};
  check_against("reference-line-paper2022.csv", 1, &c);
}

/* (b) Table III configuration, the authors' log of commit f82ce74: lemniscate, 3001 rows. */
static void test_seed_log_lemniscate_f82ce74(void **state) {
  (void)state;
  const loop_config c = {TRAJECTORY_LEMNISCATE, 3001, ROTOR_THRUST_FACTOR,
                         CONTROLLER_ATTITUDE_ESTIMATOR};
  check_against("seed-log-lemniscate-f82ce74.csv", 2, &c);
}

/* (c) the repo's HEAD configuration, the authors' log of 51f614d: offset 1000, truth feedback. */
static void test_seed_log_line_head_51f614d(void **state) {
  (void)state;
  const loop_config c = {TRAJECTORY_LINE, 1751, ROTOR_THRUST_OFFSET, CONTROLLER_ATTITUDE_TRUTH};
  check_against("seed-log-line-head-51f614d.csv", 2, &c);
}

/* The per-row reference numbers of docs/model/paper-2022.md section 10 (HEAD config, line). */
static void test_head_line_reference_rows(void **state) {
  (void)state;
  const loop_config c = {TRAJECTORY_LINE, 1751, ROTOR_THRUST_OFFSET, CONTROLLER_ATTITUDE_TRUTH};
  row_xzp *sim = calloc((size_t)c.rows, sizeof *sim);
  assert_non_null(sim);
  assert_int_equal(run_paper_loop(&c, sim), 0);
  /* m = 1: no x motion yet, z 2.0000421, pitch -0.23815 deg */
  assert_near(sim[0].x, 0.0, 1e-12);
  assert_near(sim[0].z, 2.0000421, 1e-7);
  assert_near(sim[0].pitch_deg, -0.23815, 1e-5);
  /* m = 3 */
  assert_near(sim[2].x, 4.4e-6, 1e-7);
  assert_near(sim[2].z, 2.0002523, 1e-7);
  assert_near(sim[2].pitch_deg, -1.42848, 1e-5);
  /* m = 1751, the last row */
  assert_near(sim[1750].x, -2.0904678, 1e-6);
  assert_near(sim[1750].z, 1.0206715, 1e-6);
  assert_near(sim[1750].pitch_deg, -25.68051, 1e-4);
  free(sim);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_reference_line_paper2022),
      cmocka_unit_test(test_seed_log_lemniscate_f82ce74),
      cmocka_unit_test(test_seed_log_line_head_51f614d),
      cmocka_unit_test(test_head_line_reference_rows),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
