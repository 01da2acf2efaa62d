/* controller_service: cfsim-controller, the paper's onboard loops as a lockstep participant.
 *   100 Hz: attitude PID -> attitude-rate PID (set point, attitude feedback, gyro in; the rate
 *           loop's PWM deltas are held for the mixer)
 *   240 Hz: power distribution (thrust set point + held deltas -> motor PWMs)
 * Both tasks run in this order at a shared tick, so the mixer at 240 Hz tick k sees the rate
 * loop's output j from k = ceil(12j/5), as in the paper's runs.
 *
 * cf2firmware: the firmware's controllerPid and power distribution (docs/model/cf2-firmware.md
 * sections 6-7), with the firmware's tick k (counted from 1 at t = 1 ms; step 0 of each task is
 * power-on and does nothing but publish zero motors):
 *   fw_controller.attitude_rate_hz (500 Hz), tick k = 2j: fw_controller_step on the latest
 *       setpoint, estimate (Attitude) and gyro (Imu); the control is held for the mixer
 *   fw_controller.main_rate_hz (1 kHz), tick k: power distribution -> battery filter and
 *       compensation (fw_motor.battery_voltage measured) -> cap: Motors.pwm = the uint16 PWM
 *       ratios (motor.m1..m4, 0..65535); the plant turns them into duty cycles.
 * The setpoint is the legacy attitude setpoint the position client sends: x/y/z DISABLE, roll
 * and legacy pitch ABS (Setpoint.rpy_deg), yaw ABS, thrust = Setpoint.thrust_pwm. The firmware
 * calls the controller every tick, but off attitude ticks it only holds the thrust and, while
 * the thrust is 0, resets the PIDs to the estimate, which changes only on estimator ticks (a
 * multiple of 2); so calling it on attitude ticks only gives the same control. Imu is SI at the
 * topic boundary: converted to deg/s and g (fw_sensors.gravity) here. */
#include <math.h>
#include "cfs_units.h"
#include <stdlib.h>
#include <string.h>

#include "attitude_controller.h"
#include "cfs_services.h"
#include "cfsim.h"
#include "fw_controller.h"
#include "fw_mixer.h"
#include "fw_motor.h"
#include "fw_params.h"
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

/* run.action = rates: the client's Setpoint.rpy_deg are the desired gyro rates (x, y, z), deg/s.
 * The paper's rate PID compares its set point with the gyro in rad/s (attitude_controller.h), so
 * the set point goes in converted to rad/s: the vehicle then turns at the rate asked. */
static int rates_task(void *self, const cfs_step_ctx *ctx, const void *const *in, void *const *out,
                      char *err, size_t errlen) {
  (void)out, (void)err, (void)errlen;
  controller_service_data *s = self;
  const cfsim_Setpoint *sp = in[0];
  const cfsim_Imu *imu = in[1];
  for (int v = 0; v < ctx->n_vehicles; v++) {
    double rate_des[3];
    for (int axis = 0; axis < 3; axis++)
      rate_des[axis] = sp[v].rpy_deg[axis] * CFS_DEG_TO_RAD;
    attitude_controller_rate_update(&s->p, &s->state[v], rate_des, imu[v].gyro_rads,
                                    s->delta_pwm[v]);
  }
  return 0;
}

/* run.action = motors: the client's four commands go to the motors, within the mixer's clip */
static int motors_task(void *self, const cfs_step_ctx *ctx, const void *const *in, void *const *out,
                       char *err, size_t errlen) {
  (void)err, (void)errlen;
  controller_service_data *s = self;
  const cfsim_Motors *cmd = in[0];
  cfsim_Motors *m = out[0];
  for (int v = 0; v < ctx->n_vehicles; v++)
    for (int i = 0; i < 4; i++) {
      const double pwm = cmd[v].pwm[i];
      m[v].pwm[i] = pwm < s->p.motor_pwm_min   ? s->p.motor_pwm_min
                    : pwm > s->p.motor_pwm_max ? s->p.motor_pwm_max
                                               : pwm;
    }
  return 0;
}

static int mixer_task(void *self, const cfs_step_ctx *ctx, const void *const *in, void *const *out,
                      char *err, size_t errlen) {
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

/* ---- cf2firmware ------------------------------------------------------------------------ */

typedef struct {
  fw_params p;        /* fw_controller, fw_position (the controller always runs it), fw_motor */
  double gravity_ms2; /* fw_sensors.gravity: one g of the Imu topic's acc_ms2 */
  fw_controller_state *controller; /* per vehicle */
  fw_control *control;             /* per vehicle, held between attitude ticks */
  double *battery_filtered_v;      /* per vehicle */
  int rates;                       /* run.action = rates */
} fw_controller_data;

/* The firmware's tick of a task's step: steps of a task at rate r are main_rate / r ticks apart. */
static uint64_t fw_controller_tick(const fw_controller_data *s, const cfs_step_ctx *ctx) {
  return (uint64_t)llround((double)ctx->index * ctx->dt_s * s->p.controller.main_rate_hz);
}

static int fw_pid_task(void *self, const cfs_step_ctx *ctx, const void *const *in, void *const *out,
                       char *err, size_t errlen) {
  (void)out, (void)err, (void)errlen;
  fw_controller_data *s = self;
  if (ctx->index == 0) return 0; /* power-on */
  const cfsim_Setpoint *sp = in[0];
  const cfsim_Imu *imu = in[1];
  const cfsim_Attitude *att = in[2];
  const uint64_t tick = fw_controller_tick(s, ctx);
  for (int v = 0; v < ctx->n_vehicles; v++) {
    fw_setpoint setpoint;
    memset(&setpoint, 0, sizeof setpoint);
    /* rates: the firmware's rate mode (VELOCITY): roll and pitch rates go to the rate PIDs, the
     * yaw rate moves the desired yaw (fw_controller_step) */
    const fw_mode angle_mode = s->rates ? FW_MODE_VELOCITY : FW_MODE_ABS;
    setpoint.mode = (fw_setpoint_modes){.x = FW_MODE_DISABLE,
                                        .y = FW_MODE_DISABLE,
                                        .z = FW_MODE_DISABLE,
                                        .roll = angle_mode,
                                        .pitch = angle_mode,
                                        .yaw = angle_mode,
                                        .quat = FW_MODE_DISABLE};
    if (s->rates)
      memcpy(setpoint.attitude_rate_dps, sp[v].rpy_deg, sizeof setpoint.attitude_rate_dps);
    else
      memcpy(setpoint.attitude_deg, sp[v].rpy_deg, sizeof setpoint.attitude_deg);
    setpoint.thrust = sp[v].thrust_pwm;
    setpoint.quat_xyzw[3] = 1.0;
    /* the estimate: attitude only (position and velocity feed the position loop, which the
     * DISABLE modes leave without effect here; the position client flies it) */
    fw_state state;
    memset(&state, 0, sizeof state);
    memcpy(state.attitude_deg, att[v].rpy_deg, sizeof state.attitude_deg);
    state.quat_xyzw[3] = 1.0;
    fw_sensor_data sensors;
    for (int i = 0; i < 3; i++) {
      sensors.gyro_dps[i] = imu[v].gyro_rads[i] * CFS_RAD_TO_DEG;
      sensors.acc_g[i] = imu[v].acc_ms2[i] / s->gravity_ms2;
    }
    fw_controller_step(&s->p, &s->controller[v], &setpoint, &sensors, &state, tick, &s->control[v]);
  }
  return 0;
}

static int fw_mixer_task(void *self, const cfs_step_ctx *ctx, const void *const *in,
                         void *const *out, char *err, size_t errlen) {
  (void)in, (void)err, (void)errlen;
  fw_controller_data *s = self;
  const fw_motor_params *mp = &s->p.plant.motor;
  cfsim_Motors *m = out[0];
  for (int v = 0; v < ctx->n_vehicles; v++) {
    if (ctx->index == 0) { /* power-on */
      memset(m[v].pwm, 0, sizeof m[v].pwm);
      continue;
    }
    int32_t uncapped[FW_MOTORS], req[FW_MOTORS];
    uint16_t ratio[FW_MOTORS];
    fw_mixer_distribute(&s->control[v], uncapped);
    s->battery_filtered_v[v] = fw_battery_filter_step(mp, s->battery_filtered_v[v], mp->battery_v);
    for (int i = 0; i < FW_MOTORS; i++)
      req[i] = fw_motor_compensate(mp, uncapped[i], s->battery_filtered_v[v]);
    fw_mixer_cap(&s->p.controller.mixer, req, ratio);
    for (int i = 0; i < FW_MOTORS; i++)
      m[v].pwm[i] = ratio[i];
  }
  return 0;
}

/* run.action = motors: the firmware's motor power override (motorPowerSet, enable 1), which
 * sets the four PWM ratios as given, past the mixer, the battery compensation and the cap; the
 * ratios are uint16, so the fraction is dropped as the parameter's conversion does. */
static int fw_motors_task(void *self, const cfs_step_ctx *ctx, const void *const *in,
                          void *const *out, char *err, size_t errlen) {
  (void)self, (void)err, (void)errlen;
  const cfsim_Motors *cmd = in[0];
  cfsim_Motors *m = out[0];
  for (int v = 0; v < ctx->n_vehicles; v++)
    for (int i = 0; i < FW_MOTORS; i++)
      m[v].pwm[i] = ctx->index == 0 ? 0.0 : (double)(uint16_t)cmd[v].pwm[i]; /* power-on: 0 */
  return 0;
}

static void fw_controller_destroy(void *self) {
  fw_controller_data *s = self;
  free(s->controller);
  free(s->control);
  free(s->battery_filtered_v);
  free(s);
}

int fw_controller_create(cfs_participant *p, const cfs_scenario *sc, const cfs_run_params *run,
                         char *err, size_t errlen) {
  fw_controller_data *s = calloc(1, sizeof *s);
  if (!s) return cfs_service_oom(err, errlen);
  p->self = s;
  p->destroy = fw_controller_destroy;
  fw_params_default(&s->p);
  if (cfs_scenario_apply(sc, &fw_controller_param_table, &s->p.controller, err, errlen) != 0 ||
      cfs_scenario_apply(sc, &fw_position_param_table, &s->p.position, err, errlen) != 0 ||
      cfs_scenario_apply(sc, &fw_motor_param_table, &s->p.plant, err, errlen) != 0 ||
      cfs_scenario_apply(sc, &fw_sensors_param_table, &s->p.sensors, err, errlen) != 0)
    return -1;
  s->gravity_ms2 = s->p.sensors.gravity_ms2; /* > 0: its table's range */
  const fw_controller_params *cp = &s->p.controller;
  if (fw_rate_check(cp->main_rate_hz, cp->attitude_rate_hz) != 0 ||
      fw_rate_check(cp->main_rate_hz, s->p.position.rate_hz) != 0) {
    snprintf(err, errlen,
             "fw_controller: attitude_rate_hz = %g and fw_position.rate_hz = %g must divide "
             "main_rate_hz = %g",
             cp->attitude_rate_hz, s->p.position.rate_hz, cp->main_rate_hz);
    return -1;
  }
  const size_t n = (size_t)run->vehicles;
  s->controller = calloc(n, sizeof *s->controller);
  s->control = calloc(n, sizeof *s->control);
  s->battery_filtered_v = calloc(n, sizeof *s->battery_filtered_v);
  if (!s->controller || !s->control || !s->battery_filtered_v) return cfs_service_oom(err, errlen);
  for (size_t v = 0; v < n; v++) {
    fw_controller_init(&s->p, &s->controller[v]);
    s->battery_filtered_v[v] = s->p.plant.motor.battery_filter_init_v;
  }
  uint32_t pid_hz, mixer_hz;
  if (cfs_service_rate(cp->attitude_rate_hz, "fw_controller.attitude_rate_hz", &pid_hz, err,
                       errlen) != 0 ||
      cfs_service_rate(cp->main_rate_hz, "fw_controller.main_rate_hz", &mixer_hz, err, errlen) != 0)
    return -1;
  if (run->action == CFS_ACTION_MOTORS) {
    p->n_tasks = 1;
    p->tasks[0] = (cfs_task){.name = "motors",
                             .rate_hz = mixer_hz,
                             .n_in = 1,
                             .in = {{"motor_command", "Motors", 0}},
                             .n_out = 1,
                             .out = {{"motors", "Motors", 0}},
                             .step = fw_motors_task};
    return 0;
  }
  s->rates = run->action == CFS_ACTION_RATES;
  p->n_tasks = 2;
  p->tasks[0] = (cfs_task){
      .name = "pid",
      .rate_hz = pid_hz,
      .n_in = 3,
      .in = {{"setpoint", "Setpoint", 0}, {"imu", "Imu", 0}, {"attitude", "Attitude", 0}},
      .step = fw_pid_task};
  p->tasks[1] = (cfs_task){.name = "mixer",
                           .rate_hz = mixer_hz,
                           .n_in = 0,
                           .n_out = 1,
                           .out = {{"motors", "Motors", 0}},
                           .step = fw_mixer_task};
  return 0;
}

/* ---- service ---------------------------------------------------------------------------- */

int controller_service_create(cfs_participant *p, const cfs_scenario *sc, const cfs_run_params *run,
                              char *err, size_t errlen) {
  controller_service_data *s = calloc(1, sizeof *s);
  if (!s) return cfs_service_oom(err, errlen);
  p->self = s;
  p->destroy = controller_service_destroy;
  if (cfs_scenario_apply(sc, &controller_param_table, &s->p, err, errlen) != 0) return -1;
  s->n = (int)run->vehicles;
  s->state = calloc((size_t)s->n, sizeof *s->state);
  s->delta_pwm = calloc((size_t)s->n, sizeof *s->delta_pwm);
  if (!s->state || !s->delta_pwm) return cfs_service_oom(err, errlen);
  for (int v = 0; v < s->n; v++)
    attitude_controller_reset(&s->state[v]);
  uint32_t pid_hz, mixer_hz;
  if (cfs_service_rate(s->p.pid_rate_hz, "controller.pid_rate_hz", &pid_hz, err, errlen) != 0 ||
      cfs_service_rate(s->p.mixer_rate_hz, "controller.mixer_rate_hz", &mixer_hz, err, errlen) != 0)
    return -1;
  if (run->action == CFS_ACTION_MOTORS) {
    p->n_tasks = 1;
    p->tasks[0] = (cfs_task){.name = "motors",
                             .rate_hz = mixer_hz,
                             .n_in = 1,
                             .in = {{"motor_command", "Motors", 0}},
                             .n_out = 1,
                             .out = {{"motors", "Motors", 0}},
                             .step = motors_task};
    return 0;
  }
  cfs_port feedback = s->p.attitude_source == CONTROLLER_ATTITUDE_TRUTH
                          ? (cfs_port){"state", "State", 0}
                          : (cfs_port){"attitude", "Attitude", 0};
  p->n_tasks = 2;
  if (run->action == CFS_ACTION_RATES) { /* no attitude feedback: the client closes that loop */
    p->tasks[0] = (cfs_task){.name = "rates",
                             .rate_hz = pid_hz,
                             .n_in = 2,
                             .in = {{"setpoint", "Setpoint", 0}, {"imu", "Imu", 0}},
                             .step = rates_task};
  } else {
    p->tasks[0] = (cfs_task){.name = "attitude",
                             .rate_hz = pid_hz,
                             .n_in = 3,
                             .in = {{"setpoint", "Setpoint", 0}, {"imu", "Imu", 0}, feedback},
                             .step = attitude_task};
  }
  p->tasks[1] = (cfs_task){.name = "mixer",
                           .rate_hz = mixer_hz,
                           .n_in = 1,
                           .in = {{"setpoint", "Setpoint", 0}},
                           .n_out = 1,
                           .out = {{"motors", "Motors", 0}},
                           .step = mixer_task};
  return 0;
}
