/* physics_service: cfsim-physics, the white-box rigid body on Bullet as a lockstep participant.
 * One 240 Hz task: motor PWMs at t in, state at t + 1/240 out (the state at 0 is the start). */
#include <stdlib.h>
#include <string.h>

#include "cfs_services.h"
#include "cfsim.h"
#include "physics_model.h"

typedef struct {
  physics_params p;
  physics_data *d;
  double (*pwm)[ROTOR_COUNT];
} physics_service_data;

static void state_out(const physics_service_data *s, int n, cfsim_State *out) {
  for (int v = 0; v < n; v++) {
    physics_vehicle_state st;
    physics_state(s->d, v, &st);
    memcpy(out[v].pos_m, st.pos, sizeof st.pos);
    memcpy(out[v].quat_xyzw, st.quat_xyzw, sizeof st.quat_xyzw);
    memcpy(out[v].rpy_deg, st.rpy_deg, sizeof st.rpy_deg);
    memcpy(out[v].vel_ms, st.vel, sizeof st.vel);
    memcpy(out[v].omega_rads, st.omega_rads, sizeof st.omega_rads);
  }
}

static int physics_initial(void *self, const cfs_step_ctx *ctx, const void *const *in,
                           void *const *out, char *err, size_t errlen) {
  (void)in, (void)err, (void)errlen;
  state_out(self, ctx->n_vehicles, out[0]);
  return 0;
}

static int physics_task(void *self, const cfs_step_ctx *ctx, const void *const *in,
                        void *const *out, char *err, size_t errlen) {
  physics_service_data *s = self;
  const cfsim_Motors *m = in[0];
  for (int v = 0; v < ctx->n_vehicles; v++) memcpy(s->pwm[v], m[v].pwm, sizeof s->pwm[v]);
  if (physics_step(&s->p, s->d, (const double(*)[ROTOR_COUNT])s->pwm) != 0) {
    snprintf(err, errlen, "physics step failed at tick %lld", (long long)ctx->tick);
    return -1;
  }
  state_out(s, ctx->n_vehicles, out[0]);
  return 0;
}

static void physics_service_destroy(void *self) {
  physics_service_data *s = self;
  physics_destroy(s->d);
  free(s->pwm);
  free(s);
}

static int physics_service_create(cfs_participant *p, const cfs_scenario *sc,
                                  const cfs_run_params *run, char *err, size_t errlen) {
  physics_service_data *s = calloc(1, sizeof *s);
  if (!s) return cfs_service_oom(err, errlen);
  p->self = s;
  p->destroy = physics_service_destroy;
  if (cfs_scenario_apply(sc, &physics_param_table, &s->p, err, errlen) != 0) return -1;
  int n = (int)run->vehicles;
  double(*start)[3] = calloc((size_t)n, sizeof *start);
  s->pwm = calloc((size_t)n, sizeof *s->pwm);
  if (!start || !s->pwm) {
    free(start);
    return cfs_service_oom(err, errlen);
  }
  for (int v = 0; v < n; v++) cfs_service_start_position(run, v, start[v]);
  s->d = physics_create(&s->p, n, (const double(*)[3])start);
  free(start);
  if (!s->d) {
    snprintf(err, errlen, "cannot create the Bullet world");
    return -1;
  }
  uint32_t rate;
  if (cfs_service_rate(s->p.rate_hz, "physics.rate_hz", &rate, err, errlen) != 0) return -1;
  p->n_tasks = 1;
  p->tasks[0] = (cfs_task){.name = "step",
                           .rate_hz = rate,
                           .n_in = 1,
                           .in = {{"motors", "Motors", 0}},
                           .n_out = 1,
                           .out = {{"state", "State", 1}},
                           .step = physics_task,
                           .initial = physics_initial};
  return 0;
}

static const cfs_param_table *const physics_tables[] = {&physics_param_table};
const cfs_service physics_service = {"physics", physics_tables, 1, physics_service_create};
