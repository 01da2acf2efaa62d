/* controller_service: cfsim-controller, the paper's onboard loops as a lockstep participant.
 *   100 Hz: attitude PID -> attitude-rate PID (set point, attitude feedback, gyro in; the rate
 *           loop's PWM deltas are held for the mixer)
 *   240 Hz: power distribution (thrust set point + held deltas -> motor PWMs)
 * Both tasks run in this order at a shared tick, so the mixer at 240 Hz tick k sees the rate
 * loop's output j from k = ceil(12j/5), as in the paper's runs. */
#include <stdlib.h>
#include <string.h>

#include "attitude_controller.h"
#include "cfs_services.h"
#include "cfsim.h"
#include "power_distribution.h"

typedef struct {
  controller_params p;
  int n;
  attitude_controller_state *state; /* per vehicle */
  double (*delta_pwm)[3];           /* per vehicle, held between rate-loop steps */
} controller_service_data;

static int attitude_task(void *self, const cfs_step_ctx *ctx, const void *const *in,
                         void *const *out, char *err, size_t errlen) {
  (void)out, (void)err, (void)errlen;
  controller_service_data *s = self;
  const cfsim_Setpoint *sp = in[0];
  const cfsim_Imu *imu = in[1];
  for (int v = 0; v < ctx->n_vehicles; v++) {
    /* input 2 is the estimator's Attitude or the truth State, as configured */
    const double *att = s->p.attitude_source == CONTROLLER_ATTITUDE_TRUTH
                            ? ((const cfsim_State *)in[2])[v].rpy_deg
                            : ((const cfsim_Attitude *)in[2])[v].rpy_deg;
    attitude_controller_update(&s->p, &s->state[v], sp[v].rpy_deg, att, imu[v].gyro_rads, NULL,
                               s->delta_pwm[v]);
  }
  return 0;
}

static int mixer_task(void *self, const cfs_step_ctx *ctx, const void *const *in,
                      void *const *out, char *err, size_t errlen) {
  (void)err, (void)errlen;
  controller_service_data *s = self;
  const cfsim_Setpoint *sp = in[0];
  cfsim_Motors *m = out[0];
  for (int v = 0; v < ctx->n_vehicles; v++)
    power_distribution_mix(&s->p, sp[v].thrust_pwm, s->delta_pwm[v], m[v].pwm);
  return 0;
}

static void controller_service_destroy(void *self) {
  controller_service_data *s = self;
  free(s->state);
  free(s->delta_pwm);
  free(s);
}

static int controller_service_create(cfs_participant *p, const cfs_scenario *sc,
                                     const cfs_run_params *run, char *err, size_t errlen) {
  controller_service_data *s = calloc(1, sizeof *s);
  if (!s) return cfs_service_oom(err, errlen);
  p->self = s;
  p->destroy = controller_service_destroy;
  if (cfs_scenario_apply(sc, &controller_param_table, &s->p, err, errlen) != 0) return -1;
  s->n = (int)run->vehicles;
  s->state = calloc((size_t)s->n, sizeof *s->state);
  s->delta_pwm = calloc((size_t)s->n, sizeof *s->delta_pwm);
  if (!s->state || !s->delta_pwm) return cfs_service_oom(err, errlen);
  for (int v = 0; v < s->n; v++) attitude_controller_reset(&s->state[v]);
  uint32_t pid_hz, mixer_hz;
  if (cfs_service_rate(s->p.pid_rate_hz, "controller.pid_rate_hz", &pid_hz, err, errlen) != 0 ||
      cfs_service_rate(s->p.mixer_rate_hz, "controller.mixer_rate_hz", &mixer_hz, err,
                       errlen) != 0)
    return -1;
  cfs_port feedback = s->p.attitude_source == CONTROLLER_ATTITUDE_TRUTH
                          ? (cfs_port){"state", "State", 0}
                          : (cfs_port){"attitude", "Attitude", 0};
  p->n_tasks = 2;
  p->tasks[0] = (cfs_task){.name = "attitude",
                           .rate_hz = pid_hz,
                           .n_in = 3,
                           .in = {{"setpoint", "Setpoint", 0}, {"imu", "Imu", 0}, feedback},
                           .step = attitude_task};
  p->tasks[1] = (cfs_task){.name = "mixer",
                           .rate_hz = mixer_hz,
                           .n_in = 1,
                           .in = {{"setpoint", "Setpoint", 0}},
                           .n_out = 1,
                           .out = {{"motors", "Motors", 0}},
                           .step = mixer_task};
  return 0;
}

static const cfs_param_table *const controller_tables[] = {&controller_param_table};
const cfs_service controller_service = {"controller", controller_tables, 1,
                                        controller_service_create};
