/* estimator_service: cfsim-estimator, the Mahony attitude filter as a lockstep participant.
 * paper2022: one 240 Hz task: IMU in, attitude estimate (deg, Crazyflie sign) out.
 * cf2firmware: sensfusion6 (fw_mahony), one task at fw_controller.estimator_rate_hz (250 Hz):
 * the latest IMU sample in, roll / legacy pitch / yaw in deg out, with the firmware's fixed
 * dt = 1 / estimator_rate_hz. Its step j runs at the firmware's tick 4j (ticks count from 1 at
 * t = 1 ms, so tick k is at k ms): step 0 is power-on and publishes the level start estimate
 * without an update, as the firmware's first update is at tick 4. The Imu topic is SI; the
 * filter takes deg/s and g (fw_sensors.gravity, the constant the sensors convert with). */
#include <stdlib.h>
#include "cfs_units.h"

#include "cfs_services.h"
#include "cfsim.h"
#include "fw_controller.h"
#include "fw_mahony.h"
#include "fw_params.h"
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

/* ---- shared by both profiles ----------------------------------------------------------- */

/* One task, whatever the profile: the IMU in, the attitude out. */
static void declare_mahony(cfs_participant *p, uint32_t rate_hz, cfs_step_fn step) {
  p->n_tasks = 1;
  p->tasks[0] = (cfs_task){.name = "mahony",
                           .rate_hz = rate_hz,
                           .n_in = 1,
                           .in = {{"imu", "Imu", 0}},
                           .n_out = 1,
                           .out = {{"attitude", "Attitude", 0}},
                           .step = step};
}

/* ---- cf2firmware ------------------------------------------------------------------------ */

typedef struct {
  fw_controller_params p;
  double gravity_ms2;      /* fw_sensors.gravity: one g of the Imu topic's acc_ms2 */
  fw_mahony_state *filter; /* per vehicle */
} fw_estimator_data;

static int fw_estimator_task(void *self, const cfs_step_ctx *ctx, const void *const *in,
                             void *const *out, char *err, size_t errlen) {
  (void)err, (void)errlen;
  fw_estimator_data *s = self;
  const cfsim_Imu *imu = in[0];
  cfsim_Attitude *att = out[0];
  for (int v = 0; v < ctx->n_vehicles; v++) {
    if (ctx->index > 0) {
      double gyro_dps[3], acc_g[3];
      for (int i = 0; i < 3; i++) {
        gyro_dps[i] = imu[v].gyro_rads[i] * CFS_RAD_TO_DEG;
        acc_g[i] = imu[v].acc_ms2[i] / s->gravity_ms2;
      }
      fw_mahony_update(&s->p.mahony, &s->filter[v], gyro_dps, acc_g, 1.0 / s->p.estimator_rate_hz);
    }
    fw_mahony_attitude_deg(&s->filter[v], att[v].rpy_deg);
  }
  return 0;
}

static void fw_estimator_destroy(void *self) {
  fw_estimator_data *s = self;
  free(s->filter);
  free(s);
}

int fw_estimator_create(cfs_participant *p, const cfs_scenario *sc, const cfs_run_params *run,
                        char *err, size_t errlen) {
  fw_estimator_data *s = calloc(1, sizeof *s);
  if (!s) return cfs_service_oom(err, errlen);
  p->self = s;
  p->destroy = fw_estimator_destroy;
  fw_imu_params sensors;
  if (cfs_scenario_apply(sc, &fw_controller_param_table, &s->p, err, errlen) != 0 ||
      cfs_scenario_apply(sc, &fw_mahony_param_table, &s->p.mahony, err, errlen) != 0 ||
      cfs_scenario_apply(sc, &fw_sensors_param_table, &sensors, err, errlen) != 0)
    return -1;
  s->gravity_ms2 = sensors.gravity_ms2; /* > 0: its table's range */
  if (fw_rate_check(s->p.main_rate_hz, s->p.estimator_rate_hz) != 0) {
    snprintf(err, errlen, "fw_controller.estimator_rate_hz = %g must divide main_rate_hz = %g",
             s->p.estimator_rate_hz, s->p.main_rate_hz);
    return -1;
  }
  s->filter = calloc((size_t)run->vehicles, sizeof *s->filter);
  if (!s->filter) return cfs_service_oom(err, errlen);
  for (long v = 0; v < run->vehicles; v++)
    fw_mahony_reset(&s->filter[v]);
  uint32_t rate;
  if (cfs_service_rate(s->p.estimator_rate_hz, "fw_controller.estimator_rate_hz", &rate, err,
                       errlen) != 0)
    return -1;
  declare_mahony(p, rate, fw_estimator_task);
  return 0;
}

/* ---- service ---------------------------------------------------------------------------- */

int estimator_service_create(cfs_participant *p, const cfs_scenario *sc, const cfs_run_params *run,
                             char *err, size_t errlen) {
  estimator_service_data *s = calloc(1, sizeof *s);
  if (!s) return cfs_service_oom(err, errlen);
  p->self = s;
  p->destroy = estimator_service_destroy;
  if (cfs_scenario_apply(sc, &estimator_param_table, &s->p, err, errlen) != 0) return -1;
  s->filter = calloc((size_t)run->vehicles, sizeof *s->filter);
  if (!s->filter) return cfs_service_oom(err, errlen);
  for (long v = 0; v < run->vehicles; v++)
    mahony_reset(&s->filter[v]);
  uint32_t rate;
  if (cfs_service_rate(s->p.rate_hz, "estimator.rate_hz", &rate, err, errlen) != 0) return -1;
  declare_mahony(p, rate, estimator_task);
  return 0;
}
