/* sensors_service: cfsim-sensors, the paper's IMU as a lockstep participant. One 240 Hz task:
 * state in, accelerometer and gyroscope out. */
#include <stdlib.h>

#include "accelerometer.h"
#include "cfs_services.h"
#include "cfsim.h"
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

static int sensors_service_create(cfs_participant *p, const cfs_scenario *sc,
                                  const cfs_run_params *run, char *err, size_t errlen) {
  sensors_service_data *s = calloc(1, sizeof *s);
  if (!s) return cfs_service_oom(err, errlen);
  p->self = s;
  p->destroy = sensors_service_destroy;
  if (cfs_scenario_apply(sc, &sensors_param_table, &s->p, err, errlen) != 0) return -1;
  s->acc = calloc((size_t)run->vehicles, sizeof *s->acc);
  if (!s->acc) return cfs_service_oom(err, errlen);
  for (long v = 0; v < run->vehicles; v++) accelerometer_reset(&s->acc[v]);
  uint32_t rate;
  if (cfs_service_rate(s->p.rate_hz, "sensors.rate_hz", &rate, err, errlen) != 0) return -1;
  p->n_tasks = 1;
  p->tasks[0] = (cfs_task){.name = "imu",
                           .rate_hz = rate,
                           .n_in = 1,
                           .in = {{"state", "State", 0}},
                           .n_out = 1,
                           .out = {{"imu", "Imu", 0}},
                           .step = sensors_task};
  return 0;
}

static const cfs_param_table *const sensors_tables[] = {&sensors_param_table};
const cfs_service sensors_service = {"sensors", sensors_tables, 1, sensors_service_create};
