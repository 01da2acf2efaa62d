/* trajectory_service: cfsim-trajectory, the paper's agnostic client as a lockstep participant.
 * One 48 Hz task: the object's state in, the desired attitude and thrust out. The ODE object
 * takes its pitch with the opposite sign (paper-2022.md 5.1), so the sign follows `object`
 * unless the scenario sets trajectory.pitch_sign itself. */
#include <stdlib.h>
#include <string.h>

#include "cfs_services.h"
#include "cfsim.h"
#include "trajectory.h"

typedef struct {
  trajectory_params p;
  trajectory_state *state; /* per vehicle */
  double *offset_y;        /* per vehicle: its path is the shape shifted in y (swarms) */
} trajectory_service_data;

static int trajectory_task(void *self, const cfs_step_ctx *ctx, const void *const *in,
                           void *const *out, char *err, size_t errlen) {
  (void)err, (void)errlen;
  trajectory_service_data *s = self;
  const cfsim_State *st = in[0];
  cfsim_Setpoint *sp = out[0];
  for (int v = 0; v < ctx->n_vehicles; v++) {
    trajectory_command cmd;
    trajectory_step(&s->p, &s->state[v], st[v].pos_m, &cmd);
    memcpy(sp[v].rpy_deg, cmd.attitude_deg, sizeof sp[v].rpy_deg);
    sp[v].thrust_pwm = cmd.thrust_pwm;
    memcpy(sp[v].target_pos_m, cmd.setpoint, sizeof sp[v].target_pos_m);
    /* the PID acts in x-z only; the y offset just says which path this vehicle flies */
    sp[v].target_pos_m[1] += s->offset_y[v];
  }
  return 0;
}

static void trajectory_service_destroy(void *self) {
  trajectory_service_data *s = self;
  free(s->state);
  free(s->offset_y);
  free(s);
}

static int trajectory_service_create(cfs_participant *p, const cfs_scenario *sc,
                                     const cfs_run_params *run, char *err, size_t errlen) {
  trajectory_service_data *s = calloc(1, sizeof *s);
  if (!s) return cfs_service_oom(err, errlen);
  p->self = s;
  p->destroy = trajectory_service_destroy;
  if (cfs_scenario_apply(sc, &trajectory_param_table, &s->p, err, errlen) != 0) return -1;
  if (!cfs_scenario_get(sc, "trajectory.pitch_sign"))
    s->p.pitch_sign = run->object == CFS_OBJECT_ODE ? -1 : 1;
  s->state = calloc((size_t)run->vehicles, sizeof *s->state);
  s->offset_y = calloc((size_t)run->vehicles, sizeof *s->offset_y);
  if (!s->state || !s->offset_y) return cfs_service_oom(err, errlen);
  for (int v = 0; v < (int)run->vehicles; v++) {
    trajectory_reset(&s->state[v]);
    s->offset_y[v] = cfs_service_offset_y(run, v);
  }
  uint32_t rate;
  if (cfs_service_rate(s->p.rate_hz, "trajectory.rate_hz", &rate, err, errlen) != 0) return -1;
  p->n_tasks = 1;
  p->tasks[0] = (cfs_task){.name = "pid",
                           .rate_hz = rate,
                           .n_in = 1,
                           .in = {{"state", "State", 0}},
                           .n_out = 1,
                           .out = {{"setpoint", "Setpoint", 0}},
                           .step = trajectory_task};
  return 0;
}

static const cfs_param_table *const trajectory_tables[] = {&trajectory_param_table};
const cfs_service trajectory_service = {"trajectory", trajectory_tables, 1,
                                        trajectory_service_create};
