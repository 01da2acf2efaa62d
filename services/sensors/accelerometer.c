#include "accelerometer.h"

#include "attitude_math.h"

#include <math.h>

void accelerometer_reset(accelerometer_state *s) {
  s->prev_vel[0] = s->prev_vel[1] = s->prev_vel[2] = 0.0;
  s->has_prev = 0;
}

void accelerometer_update(const sensors_params *p, accelerometer_state *s, const double vel[3],
                          const double quat_xyzw[4], double acc[3]) {
  double rpy[3];
  quat_to_euler_rad(quat_xyzw, rpy);
  const double roll = rpy[0], pitch = rpy[1];
  const double gravity_b[3] = {-p->gravity * sin(pitch), p->gravity * sin(roll) * cos(pitch),
                               p->gravity * cos(roll) * cos(pitch)};
  for (int i = 0; i < 3; i++) {
    const double dv_dt = s->has_prev ? (vel[i] - s->prev_vel[i]) * p->rate_hz : 0.0;
    acc[i] = dv_dt + gravity_b[i];
    s->prev_vel[i] = vel[i];
  }
  s->has_prev = 1;
}
