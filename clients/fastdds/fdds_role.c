/* fdds_role: the trajectory service's own participant, stepped for an external DDS client. */
#include "fdds_role.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfs_build.h"
#include "cfs_participant.h"
#include "cfs_sched.h"
#include "cfsim.h"

extern const cfs_service trajectory_service;

struct fdds_role {
  cfs_participant p;
  int n_vehicles;
  cfsim_State *in;
  cfsim_Setpoint *out;
};

void fdds_role_destroy(fdds_role *r) {
  if (!r) return;
  /* what cfs_participant_destroy does; that lives with the Cyclone executor (cfs_exec.c),
   * which this library must not pull in */
  if (r->p.destroy && r->p.self) r->p.destroy(r->p.self);
  free(r->in);
  free(r->out);
  free(r);
}

/* The task must be what this client moves: every input the state topic, one set point out. */
static int check_task(const cfs_participant *p, char *err, size_t errlen) {
  if (p->n_tasks != 1) {
    snprintf(err, errlen, "participant '%s' has %d tasks; this client runs exactly one", p->name,
             p->n_tasks);
    return -1;
  }
  const cfs_task *t = &p->tasks[0];
  for (int i = 0; i < t->n_in; i++)
    if (strcmp(t->in[i].topic, "state") != 0) {
      snprintf(err, errlen,
               "task '%s' reads topic '%s'; this client reads only 'state' (profile "
               "paper2022)",
               t->name, t->in[i].topic);
      return -1;
    }
  if (t->n_in != 1 || t->n_out != 1 || strcmp(t->out[0].topic, "setpoint") != 0 ||
      t->out[0].offset_periods != 0) {
    snprintf(err, errlen, "task '%s' is not 'state' in, 'setpoint' (offset 0) out", t->name);
    return -1;
  }
  return 0;
}

fdds_role *fdds_trajectory_create(const char *scenario, const char *const *sets, int n_sets,
                                  const char *name, fdds_role_info *info, char *err,
                                  size_t errlen) {
  const cfs_service *svc = &trajectory_service;
  cfs_scenario sc;
  if (cfs_scenario_load(&sc, scenario, err, errlen) != 0) return NULL;
  fdds_role *r = calloc(1, sizeof *r);
  cfs_run_params run;
  if (!r) {
    snprintf(err, errlen, "out of memory");
    goto fail;
  }
  for (int i = 0; i < n_sets; i++)
    if (cfs_scenario_set(&sc, sets[i], err, errlen) != 0) goto fail;
  snprintf(r->p.name, sizeof r->p.name, "%s", name ? name : svc->role);
  snprintf(r->p.role, sizeof r->p.role, "%s", svc->role);
  if (cfs_run_params_load(&sc, &run, err, errlen) != 0 ||
      svc->create(&r->p, &sc, &run, err, errlen) != 0 || check_task(&r->p, err, errlen) != 0)
    goto fail;
  r->n_vehicles = (int)run.vehicles;
  r->in = calloc((size_t)r->n_vehicles, sizeof *r->in);
  r->out = calloc((size_t)r->n_vehicles, sizeof *r->out);
  if (!r->in || !r->out) {
    snprintf(err, errlen, "out of memory");
    goto fail;
  }
  memset(info, 0, sizeof *info);
  snprintf(info->name, sizeof info->name, "%s", r->p.name);
  snprintf(info->role, sizeof info->role, "%s", r->p.role);
  info->rate_hz = r->p.tasks[0].rate_hz;
  info->n_vehicles = r->n_vehicles;
  info->config_digest = cfs_scenario_digest(&sc);
  info->type_hash = CFS_TYPE_HASH;
  info->build_version = CFS_BUILD_VERSION;
  info->lease_s = run.lease_s;
  info->start_timeout_s = run.start_timeout_s;
  info->wait_timeout_s = run.stall_timeout_s + 5.0; /* as cfs_node waits */
  cfs_scenario_free(&sc);
  return r;
fail:
  cfs_scenario_free(&sc);
  fdds_role_destroy(r);
  return NULL;
}

int fdds_role_step(fdds_role *r, int64_t tick, int64_t period_ticks, const fdds_state *in,
                   fdds_setpoint *out, char *err, size_t errlen) {
  const cfs_task *t = &r->p.tasks[0];
  for (int v = 0; v < r->n_vehicles; v++) {
    cfsim_State *s = &r->in[v];
    s->vehicle = (uint32_t)v; /* the task reads values only; the caller checked the stamps */
    memcpy(s->pos_m, in[v].pos_m, sizeof s->pos_m);
    memcpy(s->quat_xyzw, in[v].quat_xyzw, sizeof s->quat_xyzw);
    memcpy(s->rpy_deg, in[v].rpy_deg, sizeof s->rpy_deg);
    memcpy(s->vel_ms, in[v].vel_ms, sizeof s->vel_ms);
    memcpy(s->omega_rads, in[v].omega_rads, sizeof s->omega_rads);
  }
  memset(r->out, 0, (size_t)r->n_vehicles * sizeof *r->out);
  cfs_step_ctx ctx = {tick, tick / period_ticks, 1.0 / t->rate_hz, r->n_vehicles, t->task_ctx};
  const void *ins[1] = {r->in};
  void *outs[1] = {r->out};
  if (t->step(r->p.self, &ctx, ins, outs, err, errlen) != 0) return -1;
  for (int v = 0; v < r->n_vehicles; v++) {
    memcpy(out[v].rpy_deg, r->out[v].rpy_deg, sizeof out[v].rpy_deg);
    out[v].thrust_pwm = r->out[v].thrust_pwm;
    memcpy(out[v].target_pos_m, r->out[v].target_pos_m, sizeof out[v].target_pos_m);
  }
  return 0;
}

int64_t fdds_expected_stamp(int64_t tick, int64_t producer_period) {
  return cfs_expected_stamp(tick, producer_period);
}
