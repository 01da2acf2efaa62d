/* sensors_service: cfsim-sensors, the IMU as a lockstep participant.
 * paper2022: the paper's IMU, one 240 Hz task: state in, accelerometer and gyroscope out.
 * cf2firmware: fw_imu (BMI088 noise, bias walk, quantisation, lpf2p), one task at
 * fw_sensors.sample_rate_hz (1 kHz): state at t in, the filtered sample at t out. Sample k is
 * the firmware's tick k (step 0 is power-on: no sample yet, zeros). The body-frame truth comes
 * from the State alone: omega_b = R^T omega_w, and the specific force from the velocity change
 * of the last plant step, f_b = R_prev^T ((v - v_prev) / dt + (0, 0, g)), exact for the plant's
 * constant wrench over a step (R_prev: the attitude the wrench was applied at).
 * Units at the topic boundary: Imu keeps its documented SI units (gyro_rads, acc_ms2); the
 * firmware's deg/s and g are converted with fw_sensors.gravity here and back in the consumers.
 * Noise streams are keyed by (seed, vehicle, sensor, sample k); the seed is run.seed unless the
 * scenario sets fw_sensors.seed itself. */
#include <stdlib.h>
#include "cfs_units.h"
#include <string.h>

#include "accelerometer.h"
#include "attitude_math.h"
#include "cfs_services.h"
#include "cfsim.h"
#include "fw_imu.h"
#include "fw_params.h"
#include "gyro.h"

typedef struct {
  sensors_params p;
  accelerometer_state *acc; /* per vehicle */
} sensors_service_data;

static int sensors_task(void *self, const cfs_step_ctx *ctx, const void *const *in,
                        void *const *out, char *err, size_t errlen) {
  (void)err, (void)errlen;
  sensors_service_data *s = self;
  const cfsim_State *st = in[0];
  cfsim_Imu *imu = out[0];
  for (int v = 0; v < ctx->n_vehicles; v++) {
    accelerometer_update(&s->p, &s->acc[v], st[v].vel_ms, st[v].quat_xyzw, imu[v].acc_ms2);
    gyro_update(st[v].omega_rads, imu[v].gyro_rads);
  }
  return 0;
}

static void sensors_service_destroy(void *self) {
  sensors_service_data *s = self;
  free(s->acc);
  free(s);
}

/* ---- shared by both profiles ----------------------------------------------------------- */

/* One task, whatever the profile: the state in, the IMU sample out. */
static void declare_imu(cfs_participant *p, uint32_t rate_hz, cfs_step_fn step) {
  p->n_tasks = 1;
  p->tasks[0] = (cfs_task){.name = "imu",
                           .rate_hz = rate_hz,
                           .n_in = 1,
                           .in = {{"state", "State", 0}},
                           .n_out = 1,
                           .out = {{"imu", "Imu", 0}},
                           .step = step};
}

/* ---- cf2firmware ------------------------------------------------------------------------ */

typedef struct {
  double velocity_ms[3]; /* world velocity of the previous sample's state */
  double quat_xyzw[4];   /* and its attitude */
} fw_sensors_previous;

typedef struct {
  fw_imu_params p;
  double plant_gravity_ms2; /* fw_motor.gravity: what the specific force excludes */
  fw_imu_state *imu;        /* per vehicle */
  fw_sensors_previous *prev;
} fw_sensors_data;

static void fw_sensors_remember(fw_sensors_previous *prev, const cfsim_State *st) {
  memcpy(prev->velocity_ms, st->vel_ms, sizeof prev->velocity_ms);
  memcpy(prev->quat_xyzw, st->quat_xyzw, sizeof prev->quat_xyzw);
}

static int fw_sensors_task(void *self, const cfs_step_ctx *ctx, const void *const *in,
                           void *const *out, char *err, size_t errlen) {
  (void)err, (void)errlen;
  fw_sensors_data *s = self;
  const cfsim_State *st = in[0];
  cfsim_Imu *imu = out[0];
  for (int v = 0; v < ctx->n_vehicles; v++) {
    fw_sensors_previous *prev = &s->prev[v];
    if (ctx->index == 0) { /* power-on: no sample yet */
      memset(imu[v].gyro_rads, 0, sizeof imu[v].gyro_rads);
      memset(imu[v].acc_ms2, 0, sizeof imu[v].acc_ms2);
      fw_sensors_remember(prev, &st[v]);
      continue;
    }
    double r_now[3][3], r_prev[3][3], force_w[3];
    quat_to_matrix(st[v].quat_xyzw, r_now);
    quat_to_matrix(prev->quat_xyzw, r_prev);
    for (int i = 0; i < 3; i++)
      force_w[i] = (st[v].vel_ms[i] - prev->velocity_ms[i]) / ctx->dt_s;
    force_w[2] += s->plant_gravity_ms2;
    fw_imu_truth truth;
    for (int i = 0; i < 3; i++) {
      truth.omega_body_rads[i] = r_now[0][i] * st[v].omega_rads[0] +
                                 r_now[1][i] * st[v].omega_rads[1] +
                                 r_now[2][i] * st[v].omega_rads[2];
      truth.specific_force_body_ms2[i] =
          r_prev[0][i] * force_w[0] + r_prev[1][i] * force_w[1] + r_prev[2][i] * force_w[2];
    }
    fw_imu_sample sample;
    fw_imu_step(&s->p, &s->imu[v], (uint32_t)v, (uint64_t)ctx->index, &truth, &sample);
    for (int i = 0; i < 3; i++) {
      imu[v].gyro_rads[i] = sample.filtered.gyro_dps[i] * CFS_DEG_TO_RAD;
      imu[v].acc_ms2[i] = sample.filtered.acc_g[i] * s->p.gravity_ms2;
    }
    fw_sensors_remember(prev, &st[v]);
  }
  return 0;
}

static void fw_sensors_destroy(void *self) {
  fw_sensors_data *s = self;
  free(s->imu);
  free(s->prev);
  free(s);
}

int fw_sensors_create(cfs_participant *p, const cfs_scenario *sc, const cfs_run_params *run,
                      char *err, size_t errlen) {
  fw_sensors_data *s = calloc(1, sizeof *s);
  if (!s) return cfs_service_oom(err, errlen);
  p->self = s;
  p->destroy = fw_sensors_destroy;
  fw_plant_params plant;
  if (cfs_scenario_apply(sc, &fw_sensors_param_table, &s->p, err, errlen) != 0 ||
      cfs_scenario_apply(sc, &fw_motor_param_table, &plant, err, errlen) != 0)
    return -1;
  s->plant_gravity_ms2 = plant.gravity_ms2;
  if (!cfs_scenario_get(sc, "fw_sensors.seed")) s->p.seed = run->seed;
  s->imu = calloc((size_t)run->vehicles, sizeof *s->imu);
  s->prev = calloc((size_t)run->vehicles, sizeof *s->prev);
  if (!s->imu || !s->prev) return cfs_service_oom(err, errlen);
  for (long v = 0; v < run->vehicles; v++)
    if (fw_imu_init(&s->p, &s->imu[v]) != 0) {
      snprintf(err, errlen, "fw_sensors: a low-pass cutoff does not fit the sample rate");
      return -1;
    }
  uint32_t rate;
  if (cfs_service_rate(s->p.sample_rate_hz, "fw_sensors.sample_rate_hz", &rate, err, errlen) != 0)
    return -1;
  declare_imu(p, rate, fw_sensors_task);
  return 0;
}

/* ---- service ---------------------------------------------------------------------------- */

int sensors_service_create(cfs_participant *p, const cfs_scenario *sc, const cfs_run_params *run,
                           char *err, size_t errlen) {
  sensors_service_data *s = calloc(1, sizeof *s);
  if (!s) return cfs_service_oom(err, errlen);
  p->self = s;
  p->destroy = sensors_service_destroy;
  if (cfs_scenario_apply(sc, &sensors_param_table, &s->p, err, errlen) != 0) return -1;
  s->acc = calloc((size_t)run->vehicles, sizeof *s->acc);
  if (!s->acc) return cfs_service_oom(err, errlen);
  for (long v = 0; v < run->vehicles; v++)
    accelerometer_reset(&s->acc[v]);
  uint32_t rate;
  if (cfs_service_rate(s->p.rate_hz, "sensors.rate_hz", &rate, err, errlen) != 0) return -1;
  declare_imu(p, rate, sensors_task);
  return 0;
}
