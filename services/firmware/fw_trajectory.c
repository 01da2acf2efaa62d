#include "fw_trajectory.h"

#include <math.h>
#include <string.h>

#define FW_TWO_PI 6.28318530717958647692

const char *const fw_trajectory_shape_names[] = {"hover",    "helix",     "figure_eight",
                                                 "yaw_step", "roll_step", NULL};

static double wrap180(double a) {
  a = fmod(a + 180.0, 360.0);
  if (a < 0.0) a += 360.0;
  return a - 180.0;
}

void fw_trajectory_at(const fw_trajectory_params *p, double t, fw_trajectory_point *out) {
  memset(out, 0, sizeof *out);
  fw_setpoint *sp = &out->setpoint;
  sp->mode.x = sp->mode.y = sp->mode.z = sp->mode.yaw = FW_MODE_ABS;
  sp->quat_xyzw[3] = 1.0;
  const double w = p->period_s > 0.0 ? FW_TWO_PI / p->period_s : 0.0;
  double pos[3] = {0, 0, 0}, vel[3] = {0, 0, 0}, yaw = p->yaw_deg, yaw_rate = 0.0;
  switch (p->shape) {
  case FW_TRAJECTORY_HELIX:
    pos[0] = p->helix_radius_m * cos(w * t);
    pos[1] = p->helix_radius_m * sin(w * t);
    pos[2] = p->helix_climb_ms * t;
    vel[0] = -p->helix_radius_m * w * sin(w * t);
    vel[1] = p->helix_radius_m * w * cos(w * t);
    vel[2] = p->helix_climb_ms;
    yaw_rate = p->helix_yaw_rate_dps;
    yaw += yaw_rate * t;
    break;
  case FW_TRAJECTORY_FIGURE_EIGHT: {
    const double *a = p->eight_amplitude_m;
    pos[0] = a[0] * sin(w * t);
    pos[1] = a[1] * sin(2.0 * w * t);
    pos[2] = a[2] * (1.0 - cos(2.0 * w * t));
    vel[0] = a[0] * w * cos(w * t);
    vel[1] = 2.0 * a[1] * w * cos(2.0 * w * t);
    vel[2] = 2.0 * a[2] * w * sin(2.0 * w * t);
    yaw += p->eight_yaw_amplitude_deg * sin(w * t);
    yaw_rate = p->eight_yaw_amplitude_deg * w * cos(w * t);
    break;
  }
  case FW_TRAJECTORY_YAW_STEP:
    if (t >= p->step_time_s) yaw += p->step_yaw_deg;
    break;
  default: /* hover */
    break;
  }
  for (int i = 0; i < 3; i++) {
    sp->position_m[i] = p->center_m[i] + pos[i];
    sp->velocity_ms[i] = vel[i];
  }
  sp->attitude_deg[FW_YAW] = wrap180(yaw);
  sp->attitude_rate_dps[FW_YAW] = yaw_rate;
  out->yaw_rate_dps = yaw_rate;
  if (p->shape == FW_TRAJECTORY_ROLL_STEP) {
    sp->mode.x = sp->mode.y = FW_MODE_DISABLE;
    sp->mode.roll = sp->mode.pitch = FW_MODE_ABS;
    sp->attitude_deg[FW_ROLL] = t >= p->step_time_s ? p->step_roll_deg : 0.0;
    if (p->step_thrust > 0.0) {
      sp->mode.z = FW_MODE_DISABLE;
      sp->thrust = p->step_thrust;
    }
  }
}
