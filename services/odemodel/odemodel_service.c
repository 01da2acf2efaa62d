/* odemodel_service: cfsim-odemodel, the Kooi black-box ODE object as a lockstep participant.
 * One 50 Hz task: the desired attitude and thrust in, the state one RK4 step later out (the
 * state at 0 is the start). Inputs and outputs are the white-box object's, so a scenario swaps
 * objects with `object: ode` and nothing else. */
#include <stdlib.h>
#include <string.h>

#include "cfs_services.h"
#include "cfsim.h"
#include "kooi_ode.h"

typedef struct {
  kooi_ode_params p;
  kooi_ode_state *state; /* per vehicle */
} odemodel_service_data;

static void state_out(const odemodel_service_data *s, int n, cfsim_State *out) {
  for (int v = 0; v < n; v++) {
    kooi_ode_output o;
    kooi_ode_export(&s->state[v], &o);
    memcpy(out[v].pos_m, o.pos_m, sizeof o.pos_m);
    memcpy(out[v].quat_xyzw, o.quat_xyzw, sizeof o.quat_xyzw);
    memcpy(out[v].rpy_deg, o.euler_deg, sizeof o.euler_deg);
    memcpy(out[v].vel_ms, o.vel_mps, sizeof o.vel_mps);
    memset(out[v].omega_rads, 0, sizeof out[v].omega_rads); /* the model has no body rates */
  }
}

static int odemodel_initial(void *self, const cfs_step_ctx *ctx, const void *const *in,
                            void *const *out, char *err, size_t errlen) {
  (void)in, (void)err, (void)errlen;
  state_out(self, ctx->n_vehicles, out[0]);
  return 0;
}

static int odemodel_task(void *self, const cfs_step_ctx *ctx, const void *const *in,
                         void *const *out, char *err, size_t errlen) {
  (void)err, (void)errlen;
  odemodel_service_data *s = self;
  const cfsim_Setpoint *sp = in[0];
  for (int v = 0; v < ctx->n_vehicles; v++) {
    kooi_ode_input u = {sp[v].thrust_pwm, sp[v].rpy_deg[0], sp[v].rpy_deg[1]};
    kooi_ode_rk4_step(&s->p, &s->state[v], &u, ctx->dt_s);
  }
  state_out(s, ctx->n_vehicles, out[0]);
  return 0;
}

static void odemodel_service_destroy(void *self) {
  odemodel_service_data *s = self;
  free(s->state);
  free(s);
}

int odemodel_service_create(cfs_participant *p, const cfs_scenario *sc, const cfs_run_params *run,
                            char *err, size_t errlen) {
  odemodel_service_data *s = calloc(1, sizeof *s);
  if (!s) return cfs_service_oom(err, errlen);
  p->self = s;
  p->destroy = odemodel_service_destroy;
  if (cfs_scenario_apply(sc, &kooi_ode_param_table, &s->p, err, errlen) != 0) return -1;
  s->state = calloc((size_t)run->vehicles, sizeof *s->state);
  if (!s->state) return cfs_service_oom(err, errlen);
  for (int v = 0; v < (int)run->vehicles; v++) {
    double start[3];
    cfs_service_start_position(run, v, start);
    kooi_ode_init_state(start, &s->state[v]);
  }
  uint32_t rate;
  if (cfs_service_rate((double)s->p.rate_hz, "ode.rate_hz", &rate, err, errlen) != 0) return -1;
  p->n_tasks = 1;
  p->tasks[0] = (cfs_task){.name = "rk4",
                           .rate_hz = rate,
                           .n_in = 1,
                           .in = {{"setpoint", "Setpoint", 0}},
                           .n_out = 1,
                           .out = {{"state", "State", 1}},
                           .step = odemodel_task,
                           .initial = odemodel_initial};
  return 0;
}
