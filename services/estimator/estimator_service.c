/* estimator_service: cfsim-estimator, the Mahony attitude filter as a lockstep participant.
 * One 240 Hz task: IMU in, attitude estimate (deg, Crazyflie sign) out. */
#include <stdlib.h>

#include "cfs_services.h"
#include "cfsim.h"
#include "mahony.h"

typedef struct {
  estimator_params p;
  mahony_state *filter; /* per vehicle */
} estimator_service_data;

static int estimator_task(void *self, const cfs_step_ctx *ctx, const void *const *in,
                          void *const *out, char *err, size_t errlen) {
  (void)err, (void)errlen;
  estimator_service_data *s = self;
  const cfsim_Imu *imu = in[0];
  cfsim_Attitude *att = out[0];
  for (int v = 0; v < ctx->n_vehicles; v++) {
    mahony_update(&s->p, &s->filter[v], imu[v].gyro_rads, imu[v].acc_ms2);
    mahony_attitude_deg(&s->filter[v], att[v].rpy_deg);
  }
  return 0;
}

static void estimator_service_destroy(void *self) {
  estimator_service_data *s = self;
  free(s->filter);
  free(s);
}

static int estimator_service_create(cfs_participant *p, const cfs_scenario *sc,
                                    const cfs_run_params *run, char *err, size_t errlen) {
  estimator_service_data *s = calloc(1, sizeof *s);
  if (!s) return cfs_service_oom(err, errlen);
  p->self = s;
  p->destroy = estimator_service_destroy;
  if (cfs_scenario_apply(sc, &estimator_param_table, &s->p, err, errlen) != 0) return -1;
  s->filter = calloc((size_t)run->vehicles, sizeof *s->filter);
  if (!s->filter) return cfs_service_oom(err, errlen);
  for (long v = 0; v < run->vehicles; v++) mahony_reset(&s->filter[v]);
  uint32_t rate;
  if (cfs_service_rate(s->p.rate_hz, "estimator.rate_hz", &rate, err, errlen) != 0) return -1;
  p->n_tasks = 1;
  p->tasks[0] = (cfs_task){.name = "mahony",
                           .rate_hz = rate,
                           .n_in = 1,
                           .in = {{"imu", "Imu", 0}},
                           .n_out = 1,
                           .out = {{"attitude", "Attitude", 0}},
                           .step = estimator_task};
  return 0;
}

static const cfs_param_table *const estimator_tables[] = {&estimator_param_table};
const cfs_service estimator_service = {"estimator", estimator_tables, 1,
                                       estimator_service_create};
