/* accelerometer: the paper's simulated accelerometer (docs/model/paper-2022.md 5.7).
 *
 *   acc = (v_now - v_prev) * rate_hz + g_B,   g_B = g (-sin pitch, sin roll cos pitch,
 *                                                      cos roll cos pitch)
 * with PyBullet's roll and pitch (not the Crazyflie sign). g_B is body-frame gravity for zero
 * yaw; the velocity difference stays in the WORLD frame (a quirk of the paper's code).
 * On the first call there is no previous velocity and the difference term is 0. */
#ifndef ACCELEROMETER_H
#define ACCELEROMETER_H

#include "sensors_params.h"

typedef struct {
  double prev_vel[3]; /* m/s, world */
  int has_prev;       /* 0 until the first update */
} accelerometer_state;

void accelerometer_reset(accelerometer_state *s);

/* vel: world-frame velocity now, m/s; quat_xyzw: body to world; acc: m/s^2. */
void accelerometer_update(const sensors_params *p, accelerometer_state *s, const double vel[3],
                          const double quat_xyzw[4], double acc[3]);

#endif
