/* example-controller: a user's attitude controller run by cfsim in place of cfsim-controller
 * (scenario key run.replace.controller). The participant declares the same two tasks as the
 * built-in one, so the run's schedule is unchanged:
 *   100 Hz  attitude: setpoint, imu, attitude in -> PWM deltas held for the mixer
 *   240 Hz  mixer:    setpoint in -> motors out
 * Registration, stamped input selection, grants, liveliness, abort and logging are the SDK's
 * (cfs_service_main). */
#include <stdlib.h>

#include <cfsim/sdk.h>

#include "state_feedback.h"

typedef struct {
  state_feedback_params p;
  state_feedback_state *state; /* per vehicle */
  double (*delta_pwm)[3];      /* per vehicle, held between attitude steps */
} controller;

static int attitude_step(void *self, const cfs_step_ctx *ctx, const void *const *in,
                         void *const *out, char *err, size_t errlen) {
  (void)out, (void)err, (void)errlen;
  controller *c = self;
  const cfsim_Setpoint *sp = in[0];
  const cfsim_Imu *imu = in[1];
  const cfsim_Attitude *att = in[2];
  for (int v = 0; v < ctx->n_vehicles; v++)
    state_feedback_update(&c->p, &c->state[v], ctx->dt_s, sp[v].rpy_deg, att[v].rpy_deg,
                          imu[v].gyro_rads, c->delta_pwm[v]);
  return 0;
}

static int mixer_step(void *self, const cfs_step_ctx *ctx, const void *const *in, void *const *out,
                      char *err, size_t errlen) {
  (void)err, (void)errlen;
  controller *c = self;
  const cfsim_Setpoint *sp = in[0];
  cfsim_Motors *m = out[0];
  for (int v = 0; v < ctx->n_vehicles; v++)
    state_feedback_mix(&c->p, sp[v].thrust_pwm, c->delta_pwm[v], m[v].pwm);
  return 0;
}

static void controller_destroy(void *self) {
  controller *c = self;
  free(c->state);
  free(c->delta_pwm);
  free(c);
}

static int controller_create(cfs_participant *p, const cfs_scenario *sc, const cfs_run_params *run,
                             char *err, size_t errlen) {
  (void)sc; /* this controller's gains are its own constants, not scenario keys */
  controller *c = calloc(1, sizeof *c);
  if (!c) return cfs_service_oom(err, errlen);
  p->self = c;
  p->destroy = controller_destroy;
  state_feedback_default(&c->p);
  c->state = calloc((size_t)run->vehicles, sizeof *c->state);
  c->delta_pwm = calloc((size_t)run->vehicles, sizeof *c->delta_pwm);
  if (!c->state || !c->delta_pwm) return cfs_service_oom(err, errlen);
  p->n_tasks = 2;
  p->tasks[0] = (cfs_task){
      .name = "attitude",
      .rate_hz = 100,
      .n_in = 3,
      .in = {{"setpoint", "Setpoint", 0}, {"imu", "Imu", 0}, {"attitude", "Attitude", 0}},
      .step = attitude_step};
  p->tasks[1] = (cfs_task){.name = "mixer",
                           .rate_hz = 240,
                           .n_in = 1,
                           .in = {{"setpoint", "Setpoint", 0}},
                           .n_out = 1,
                           .out = {{"motors", "Motors", 0}},
                           .step = mixer_step};
  return 0;
}

static const cfs_service example_controller = {"controller", NULL, 0, controller_create};

int main(int argc, char **argv) {
  return cfs_service_main(argc, argv, &example_controller);
}
