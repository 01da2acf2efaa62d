#include "fw_controller.h"
#include "cfs_units.h"

#include <math.h>
#include <string.h>

static long rate_divisor(double main_rate_hz, double rate_hz) {
  if (!(main_rate_hz > 0.0) || !(rate_hz > 0.0)) return 0;
  const double ratio = main_rate_hz / rate_hz;
  const long divisor = lround(ratio);
  return divisor >= 1 && fabs(ratio - (double)divisor) < 1e-9 * ratio ? divisor : 0;
}

int fw_rate_check(double main_rate_hz, double rate_hz) {
  return rate_divisor(main_rate_hz, rate_hz) > 0 ? 0 : -1;
}

bool fw_rate_due(double main_rate_hz, double rate_hz, uint64_t tick) {
  const long divisor = rate_divisor(main_rate_hz, rate_hz);
  return divisor > 0 && tick % (uint64_t)divisor == 0;
}

/* capAngle: wraps into [-180, 180] by repeated +-360. */
static double cap_angle(double a) {
  while (a > 180.0)
    a -= 360.0;
  while (a < -180.0)
    a += 360.0;
  return a;
}

/* ZYX yaw of a quaternion (x, y, z, w), deg (quat2rpy's z). */
static double quat_yaw_deg(const double q[4]) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  return atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)) * CFS_RAD_TO_DEG;
}

static void reset_all_pids(const fw_params *p, fw_controller_state *s, const fw_state *state) {
  fw_position_reset(&p->position, &s->position, state->position_m);
  fw_attitude_reset(&s->attitude, state->attitude_deg);
  s->attitude_desired_deg[FW_ROLL] = state->attitude_deg[FW_ROLL];
  s->attitude_desired_deg[FW_PITCH] = state->attitude_deg[FW_PITCH];
}

void fw_controller_init(const fw_params *p, fw_controller_state *s) {
  memset(s, 0, sizeof *s);
  fw_attitude_init(&p->controller, &s->attitude);
  fw_position_init(&p->position, &s->position);
}

static void update_desired_yaw(const fw_controller_params *cp, fw_controller_state *s,
                               const fw_setpoint *sp, const fw_state *state) {
  double *yaw_d = &s->attitude_desired_deg[FW_YAW];
  const double yaw = state->attitude_deg[FW_YAW];
  if (sp->mode.yaw == FW_MODE_VELOCITY) {
    *yaw_d = cap_angle(*yaw_d + sp->attitude_rate_dps[FW_YAW] / cp->attitude_rate_hz);
    if (cp->yaw_max_delta_deg != 0.0) {
      const double delta = cap_angle(*yaw_d - yaw);
      if (delta > cp->yaw_max_delta_deg)
        *yaw_d = yaw + cp->yaw_max_delta_deg;
      else if (delta < -cp->yaw_max_delta_deg)
        *yaw_d = yaw - cp->yaw_max_delta_deg;
    }
  } else if (sp->mode.yaw == FW_MODE_ABS) {
    *yaw_d = sp->attitude_deg[FW_YAW];
  } else if (sp->mode.quat == FW_MODE_ABS) {
    *yaw_d = quat_yaw_deg(sp->quat_xyzw);
  }
  *yaw_d = cap_angle(*yaw_d);
}

void fw_controller_step(const fw_params *p, fw_controller_state *s, const fw_setpoint *sp,
                        const fw_sensor_data *sensors, const fw_state *state, uint64_t tick,
                        fw_control *out) {
  const fw_controller_params *cp = &p->controller;
  const bool attitude_tick = fw_rate_due(cp->main_rate_hz, cp->attitude_rate_hz, tick);
  const bool position_tick = fw_rate_due(cp->main_rate_hz, p->position.rate_hz, tick);

  if (memcmp(&sp->mode, &s->last_modes, sizeof sp->mode) != 0) reset_all_pids(p, s, state);
  s->last_modes = sp->mode;

  if (attitude_tick) update_desired_yaw(cp, s, sp, state);

  if (position_tick) {
    fw_position_update(&p->position, &s->position, sp, state, &s->position_out);
    s->actuator_thrust = s->position_out.thrust;
    s->attitude_desired_deg[FW_ROLL] = s->position_out.roll_deg;
    s->attitude_desired_deg[FW_PITCH] = s->position_out.pitch_deg;
  }

  if (attitude_tick) {
    if (sp->mode.z == FW_MODE_DISABLE) s->actuator_thrust = sp->thrust;
    if (sp->mode.x == FW_MODE_DISABLE || sp->mode.y == FW_MODE_DISABLE) {
      s->attitude_desired_deg[FW_ROLL] = sp->attitude_deg[FW_ROLL];
      s->attitude_desired_deg[FW_PITCH] = sp->attitude_deg[FW_PITCH];
    }
    fw_attitude_angle_update(cp, &s->attitude, s->attitude_desired_deg, state->attitude_deg,
                             s->rate_desired_dps);
    /* the angle PIDs ran (and integrated) anyway; their roll/pitch output is discarded */
    if (sp->mode.roll == FW_MODE_VELOCITY)
      s->rate_desired_dps[FW_ROLL] = sp->attitude_rate_dps[FW_ROLL];
    if (sp->mode.pitch == FW_MODE_VELOCITY)
      s->rate_desired_dps[FW_PITCH] = sp->attitude_rate_dps[FW_PITCH];
    fw_attitude_rate_update(cp, &s->attitude, s->rate_desired_dps, sensors->gyro_dps, &s->control);
  }

  s->control.thrust = s->actuator_thrust;
  if (s->control.thrust == 0.0) {
    s->control.roll = s->control.pitch = s->control.yaw = 0;
    reset_all_pids(p, s, state);
    s->attitude_desired_deg[FW_YAW] = state->attitude_deg[FW_YAW];
  }
  *out = s->control;
}
