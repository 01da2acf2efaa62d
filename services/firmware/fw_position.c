#include "fw_position.h"

#include <math.h>
#include <string.h>

#include "cfs_units.h"

#define FW_UINT16_MAX 65535.0

static double clamp(double v, double lo, double hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

void fw_position_init(const fw_position_params *p, fw_position_state *s) {
  const double dt = 1.0 / p->rate_hz;
  for (int i = 0; i < 3; i++) {
    fw_pid_init(&s->pos[i], &p->pos[i], dt);
    fw_pid_init(&s->vel[i], &p->vel[i], dt);
  }
}

void fw_position_reset(const fw_position_params *p, fw_position_state *s,
                       const double position_m[3]) {
  for (int i = 0; i < 3; i++) {
    fw_pid_reset(&s->pos[i], position_m[i]);
    fw_pid_reset(&s->vel[i], 0.0);
    fw_pid_reset_filter(&s->pos[i], &p->pos[i]);
    fw_pid_reset_filter(&s->vel[i], &p->vel[i]);
  }
}

/* A PID's gains with its output limit replaced (the firmware refreshes these every call). */
static fw_pid_gains with_limit(const fw_pid_gains *g, double output_limit) {
  fw_pid_gains out = *g;
  out.output_limit = output_limit;
  return out;
}

fw_state fw_state_of(const double attitude_deg[3], const double quat_xyzw[4],
                     const double position_m[3], const double velocity_ms[3]) {
  fw_state s;
  memcpy(s.attitude_deg, attitude_deg, sizeof s.attitude_deg);
  memcpy(s.quat_xyzw, quat_xyzw, sizeof s.quat_xyzw);
  memcpy(s.position_m, position_m, sizeof s.position_m);
  memcpy(s.velocity_ms, velocity_ms, sizeof s.velocity_ms);
  return s;
}

void fw_position_update(const fw_position_params *p, fw_position_state *s, const fw_setpoint *sp,
                        const fw_state *state, fw_position_output *out) {
  const fw_pid_gains gx = with_limit(&p->pos[FW_X], p->vel_max_ms[FW_X] * p->vel_max_overhead);
  const fw_pid_gains gy = with_limit(&p->pos[FW_Y], p->vel_max_ms[FW_Y] * p->vel_max_overhead);
  const fw_pid_gains gz = with_limit(
      &p->pos[FW_Z], fmax(p->vel_max_ms[FW_Z], p->z_vel_max_floor_ms) * p->vel_max_overhead);
  const fw_pid_gains gvx = with_limit(&p->vel[FW_X], p->pitch_limit_deg * p->rp_limit_overhead);
  const fw_pid_gains gvy = with_limit(&p->vel[FW_Y], p->roll_limit_deg * p->rp_limit_overhead);
  /* integer halving of UINT16_MAX first, as the firmware's UINT16_MAX / 2 / thrustScale */
  const fw_pid_gains gvz = with_limit(&p->vel[FW_Z], floor(FW_UINT16_MAX / 2.0) / p->thrust_scale);

  const double yaw = state->attitude_deg[FW_YAW] * CFS_DEG_TO_RAD;
  const double c = cos(yaw), sn = sin(yaw);
  const double *sp_pos = sp->position_m, *st_pos = state->position_m;
  const double sp_body_x = sp_pos[0] * c + sp_pos[1] * sn,
               sp_body_y = -sp_pos[0] * sn + sp_pos[1] * c;
  const double st_body_x = st_pos[0] * c + st_pos[1] * sn,
               st_body_y = -st_pos[0] * sn + st_pos[1] * c;

  /* position step -> velocity setpoint */
  double *v_sp = out->velocity_sp_ms;
  const double world_vx = sp->velocity_ms[0], world_vy = sp->velocity_ms[1];
  v_sp[0] = world_vx;
  v_sp[1] = world_vy;
  v_sp[2] = sp->velocity_ms[2];
  if (sp->mode.x == FW_MODE_ABS)
    v_sp[0] = fw_pid_update(&gx, &s->pos[FW_X], sp_body_x, st_body_x, false);
  else if (!sp->velocity_body)
    v_sp[0] = world_vx * c + world_vy * sn;
  if (sp->mode.y == FW_MODE_ABS)
    v_sp[1] = fw_pid_update(&gy, &s->pos[FW_Y], sp_body_y, st_body_y, false);
  else if (!sp->velocity_body)
    v_sp[1] = -world_vx * sn + world_vy * c;
  if (sp->mode.z == FW_MODE_ABS)
    v_sp[2] = fw_pid_update(&gz, &s->pos[FW_Z], sp_pos[2], st_pos[2], false);

  /* velocity step -> attitude and thrust */
  const double *st_vel = state->velocity_ms;
  const double st_body_vx = st_vel[0] * c + st_vel[1] * sn;
  const double st_body_vy = -st_vel[0] * sn + st_vel[1] * c;
  out->pitch_deg = -fw_pid_update(&gvx, &s->vel[FW_X], v_sp[0], st_body_vx, false);
  out->roll_deg = -fw_pid_update(&gvy, &s->vel[FW_Y], v_sp[1], st_body_vy, false);
  out->roll_deg = clamp(out->roll_deg, -p->roll_limit_deg, p->roll_limit_deg);
  out->pitch_deg = clamp(out->pitch_deg, -p->pitch_limit_deg, p->pitch_limit_deg);

  const double thrust_raw = fw_pid_update(&gvz, &s->vel[FW_Z], v_sp[2], st_vel[2], false);
  double thrust = thrust_raw * p->thrust_scale + p->thrust_base;
  if (thrust < p->thrust_min) thrust = p->thrust_min;
  out->thrust = clamp(thrust, 0.0, FW_UINT16_MAX);
}
