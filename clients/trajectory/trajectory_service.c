/* trajectory_service: cfsim-trajectory, the paper's agnostic client as a lockstep participant.
 * One 48 Hz task: the object's state in, the desired attitude and thrust out. The ODE object
 * takes its pitch with the opposite sign (docs/model/paper-2022.md 5.1), so the sign follows
 * `object` unless the scenario sets trajectory.pitch_sign itself.
 *
 * cf2firmware: the firmware's position and velocity PIDs (fw_position) as the agnostic client,
 * one task at fw_position.rate_hz (100 Hz) flying an fw_trajectory shape: the truth State
 * (position and velocity, the Kalman/mocap stand-in) and the estimate (Attitude: its yaw turns
 * the errors into the body-yaw frame, as in the firmware) in; out the legacy attitude setpoint
 * the controller takes: Setpoint.rpy_deg = roll, legacy pitch (+ = nose up) and the absolute
 * yaw setpoint, thrust_pwm = the thrust command, target_pos_m = the trajectory point at the
 * step's time t. Step j is the firmware's tick 10j (ticks from 1 at 1 ms): step 0 is power-on,
 * it resets the PIDs to the start position and sends thrust 0, as the firmware's first
 * position update is at tick 10. Vehicle v flies the shape offset by v * run.spacing_m in y.
 * trajectory.client = paper keeps the paper's client under cf2firmware: the firmware's attitude
 * and rate loops, mixer, motors, sensors and estimator then fly the paper's set points with
 * the paper's position law, so a paper2022 run and a cf2firmware run differ only below it. */
#include <stdlib.h>
#include <string.h>

#include "cfs_services.h"
#include "cfsim.h"
#include "fw_params.h"
#include "fw_position.h"
#include "fw_trajectory.h"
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

/* ---- cf2firmware ------------------------------------------------------------------------ */

typedef struct {
  fw_position_params position;
  fw_trajectory_params trajectory;
  fw_position_state *state; /* per vehicle */
  double *offset_y;         /* per vehicle */
} fw_trajectory_data;

static int fw_trajectory_task(void *self, const cfs_step_ctx *ctx, const void *const *in,
                              void *const *out, char *err, size_t errlen) {
  (void)err, (void)errlen;
  fw_trajectory_data *s = self;
  const cfsim_State *st = in[0];
  const cfsim_Attitude *att = in[1];
  cfsim_Setpoint *sp = out[0];
  fw_trajectory_point point;
  fw_trajectory_at(&s->trajectory, (double)ctx->index * ctx->dt_s, &point);
  for (int v = 0; v < ctx->n_vehicles; v++) {
    fw_setpoint target = point.setpoint;
    target.position_m[1] += s->offset_y[v];
    memcpy(sp[v].target_pos_m, target.position_m, sizeof sp[v].target_pos_m);
    sp[v].rpy_deg[2] = target.attitude_deg[2];
    if (ctx->index == 0) { /* power-on */
      fw_position_reset(&s->position, &s->state[v], st[v].pos_m);
      sp[v].rpy_deg[0] = sp[v].rpy_deg[1] = 0.0;
      sp[v].thrust_pwm = 0.0;
      continue;
    }
    fw_state estimate = fw_state_of(att[v].rpy_deg, st[v].quat_xyzw, st[v].pos_m, st[v].vel_ms);
    fw_position_output command;
    fw_position_update(&s->position, &s->state[v], &target, &estimate, &command);
    sp[v].rpy_deg[0] = command.roll_deg;
    sp[v].rpy_deg[1] = command.pitch_deg;
    sp[v].thrust_pwm = command.thrust;
    /* as the firmware's controllerPid: a disabled x/y takes the setpoint's roll and pitch, a
     * disabled z its thrust (the position loop still runs) */
    if (target.mode.x == FW_MODE_DISABLE || target.mode.y == FW_MODE_DISABLE) {
      sp[v].rpy_deg[0] = target.attitude_deg[0];
      sp[v].rpy_deg[1] = target.attitude_deg[1];
    }
    if (target.mode.z == FW_MODE_DISABLE) sp[v].thrust_pwm = target.thrust;
  }
  return 0;
}

static void fw_trajectory_destroy(void *self) {
  fw_trajectory_data *s = self;
  free(s->state);
  free(s->offset_y);
  free(s);
}

static int fw_trajectory_create(cfs_participant *p, const cfs_scenario *sc,
                                const cfs_run_params *run, char *err, size_t errlen) {
  fw_trajectory_data *s = calloc(1, sizeof *s);
  if (!s) return cfs_service_oom(err, errlen);
  p->self = s;
  p->destroy = fw_trajectory_destroy;
  if (cfs_scenario_apply(sc, &fw_position_param_table, &s->position, err, errlen) != 0 ||
      cfs_scenario_apply(sc, &fw_trajectory_param_table, &s->trajectory, err, errlen) != 0)
    return -1;
  s->state = calloc((size_t)run->vehicles, sizeof *s->state);
  s->offset_y = calloc((size_t)run->vehicles, sizeof *s->offset_y);
  if (!s->state || !s->offset_y) return cfs_service_oom(err, errlen);
  for (int v = 0; v < (int)run->vehicles; v++) {
    fw_position_init(&s->position, &s->state[v]);
    s->offset_y[v] = cfs_service_offset_y(run, v);
  }
  uint32_t rate;
  if (cfs_service_rate(s->position.rate_hz, "fw_position.rate_hz", &rate, err, errlen) != 0)
    return -1;
  p->n_tasks = 1;
  p->tasks[0] = (cfs_task){.name = "position",
                           .rate_hz = rate,
                           .n_in = 2,
                           .in = {{"state", "State", 0}, {"attitude", "Attitude", 0}},
                           .n_out = 1,
                           .out = {{"setpoint", "Setpoint", 0}},
                           .step = fw_trajectory_task};
  return 0;
}

/* ---- service ---------------------------------------------------------------------------- */

int trajectory_service_create(cfs_participant *p, const cfs_scenario *sc, const cfs_run_params *run,
                              char *err, size_t errlen) {
  trajectory_params params;
  if (cfs_scenario_apply(sc, &trajectory_param_table, &params, err, errlen) != 0) return -1;
  if (run->profile == CFS_PROFILE_CF2FIRMWARE && params.client == TRAJECTORY_CLIENT_PROFILE)
    return fw_trajectory_create(p, sc, run, err, errlen);
  trajectory_service_data *s = calloc(1, sizeof *s);
  if (!s) return cfs_service_oom(err, errlen);
  p->self = s;
  p->destroy = trajectory_service_destroy;
  s->p = params;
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
