/* physics_service: cfsim-physics, the white-box rigid body on Bullet as a lockstep participant.
 * paper2022: one 240 Hz task: motor PWMs at t in, state at t + 1/240 out (the state at 0 is the
 * start).
 * cf2firmware: fw_plant, one task at fw_motor.rate_hz (1 kHz): the firmware's capped PWM ratios
 * (0..65535, Motors.pwm) at t in, duty -> motor lag -> ground effect -> rotor wrench -> Bullet,
 * state at t + 1 ms out. Step 0 is the firmware's power-on: its tick counter starts at 1, at
 * t = 1 ms, so the plant holds the start state (motors spinning at hover thrust) through step 0
 * and the motors of step k >= 1 are the stabilizer's tick k. Every vehicle starts level, at yaw
 * 0, at run.start_* (+ its swarm offset). */
#include <stdlib.h>
#include <string.h>

#include "cfs_services.h"
#include "cfsim.h"
#include "fw_params.h"
#include "fw_plant.h"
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
  for (int v = 0; v < ctx->n_vehicles; v++)
    memcpy(s->pwm[v], m[v].pwm, sizeof s->pwm[v]);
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

/* ---- cf2firmware ------------------------------------------------------------------------ */

typedef struct {
  fw_plant_params p;
  fw_plant_data *d;
  double (*duty)[FW_MOTORS];
} fw_physics_data;

static int fw_physics_state_out(const fw_physics_data *s, int n, cfsim_State *out, char *err,
                                size_t errlen) {
  for (int v = 0; v < n; v++) {
    fw_plant_truth t;
    if (fw_plant_truth_get(s->d, v, &t) != 0) {
      snprintf(err, errlen, "no plant state of vehicle %d", v);
      return -1;
    }
    memcpy(out[v].pos_m, t.position_m, sizeof t.position_m);
    memcpy(out[v].quat_xyzw, t.quat_xyzw, sizeof t.quat_xyzw);
    memcpy(out[v].rpy_deg, t.rpy_deg, sizeof t.rpy_deg);
    memcpy(out[v].vel_ms, t.velocity_ms, sizeof t.velocity_ms);
    memcpy(out[v].omega_rads, t.omega_world_rads, sizeof t.omega_world_rads);
  }
  return 0;
}

static int fw_physics_initial(void *self, const cfs_step_ctx *ctx, const void *const *in,
                              void *const *out, char *err, size_t errlen) {
  (void)in;
  return fw_physics_state_out(self, ctx->n_vehicles, out[0], err, errlen);
}

static int fw_physics_task(void *self, const cfs_step_ctx *ctx, const void *const *in,
                           void *const *out, char *err, size_t errlen) {
  fw_physics_data *s = self;
  if (ctx->index > 0) { /* step 0: power-on, the start state is held (see the top) */
    const cfsim_Motors *m = in[0];
    for (int v = 0; v < ctx->n_vehicles; v++)
      for (int i = 0; i < FW_MOTORS; i++) {
        /* the uint16 ratio the firmware wrote to the timer (the runtime admits 0..65535 only) */
        s->duty[v][i] = fw_motor_duty(&s->p.motor, (uint16_t)m[v].pwm[i]);
      }
    if (fw_plant_step(&s->p, s->d, (const double(*)[FW_MOTORS])s->duty) != 0) {
      snprintf(err, errlen, "firmware plant step failed at tick %lld", (long long)ctx->tick);
      return -1;
    }
  }
  return fw_physics_state_out(s, ctx->n_vehicles, out[0], err, errlen);
}

static void fw_physics_destroy(void *self) {
  fw_physics_data *s = self;
  fw_plant_destroy(s->d);
  free(s->duty);
  free(s);
}

/* ---- shared by both profiles ----------------------------------------------------------- */

/* One task, whatever the profile: the motors in, the vehicle's state out. */
static void declare_step(cfs_participant *p, uint32_t rate_hz, cfs_step_fn step,
                         cfs_step_fn initial) {
  p->n_tasks = 1;
  p->tasks[0] = (cfs_task){.name = "step",
                           .rate_hz = rate_hz,
                           .n_in = 1,
                           .in = {{"motors", "Motors", 0}},
                           .n_out = 1,
                           .out = {{"state", "State", 1}},
                           .step = step,
                           .initial = initial};
}

/* Every vehicle's start position (run.start_*, the swarm grid), or NULL when out of memory. */
static double (*start_positions(const cfs_run_params *run))[3] {
  double(*start)[3] = calloc((size_t)run->vehicles, sizeof *start);
  if (start)
    for (int v = 0; v < (int)run->vehicles; v++)
      cfs_service_start_position(run, v, start[v]);
  return start;
}

int fw_physics_create(cfs_participant *p, const cfs_scenario *sc, const cfs_run_params *run,
                      char *err, size_t errlen) {
  fw_physics_data *s = calloc(1, sizeof *s);
  if (!s) return cfs_service_oom(err, errlen);
  p->self = s;
  p->destroy = fw_physics_destroy;
  if (cfs_scenario_apply(sc, &fw_motor_param_table, &s->p, err, errlen) != 0) return -1;
  uint32_t rate;
  if (cfs_service_rate(s->p.rate_hz, "fw_motor.rate_hz", &rate, err, errlen) != 0) return -1;
  declare_step(p, rate, fw_physics_task, fw_physics_initial);
  if (p->tasks_only) return 0; /* no plant */
  const int n = (int)run->vehicles;
  double(*start)[3] = start_positions(run);
  s->duty = calloc((size_t)n, sizeof *s->duty);
  if (!start || !s->duty) {
    free(start);
    return cfs_service_oom(err, errlen);
  }
  s->d = fw_plant_create(&s->p, n, (const double(*)[3])start, NULL);
  free(start);
  if (!s->d) {
    snprintf(err, errlen, "cannot create the firmware plant (fw_motor parameters?)");
    return -1;
  }
  return 0;
}

/* ---- service ---------------------------------------------------------------------------- */

int physics_service_create(cfs_participant *p, const cfs_scenario *sc, const cfs_run_params *run,
                           char *err, size_t errlen) {
  physics_service_data *s = calloc(1, sizeof *s);
  if (!s) return cfs_service_oom(err, errlen);
  p->self = s;
  p->destroy = physics_service_destroy;
  if (cfs_scenario_apply(sc, &physics_param_table, &s->p, err, errlen) != 0) return -1;
  uint32_t rate;
  if (cfs_service_rate(s->p.rate_hz, "physics.rate_hz", &rate, err, errlen) != 0) return -1;
  declare_step(p, rate, physics_task, physics_initial);
  if (p->tasks_only) return 0; /* no Bullet world */
  const int n = (int)run->vehicles;
  double(*start)[3] = start_positions(run);
  s->pwm = calloc((size_t)n, sizeof *s->pwm);
  if (!start || !s->pwm) {
    free(start);
    return cfs_service_oom(err, errlen);
  }
  s->d = physics_create(&s->p, n, (const double(*)[3])start);
  free(start);
  if (!s->d) {
    snprintf(err, errlen, "cannot create the Bullet world");
    return -1;
  }
  return 0;
}
