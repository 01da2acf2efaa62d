/* power_distribution: the Crazyflie legacy quad-X mixer of the paper
 * (docs/model/paper-2022.md 5.4):
 *   r = dPWM_roll / 2, p = dPWM_pitch / 2, y = dPWM_yaw
 *   M1 = T - r + p + y   M2 = T - r - p - y   M3 = T + r - p + y   M4 = T + r + p - y
 * each clipped to [motor_pwm_min, motor_pwm_max]. */
#ifndef POWER_DISTRIBUTION_H
#define POWER_DISTRIBUTION_H

#include "controller_params.h"

/* thrust_pwm: commanded thrust T; delta_pwm: rate PID output [roll, pitch, yaw]. */
void power_distribution_mix(const controller_params *p, double thrust_pwm,
                            const double delta_pwm[3], double motor_pwm[4]);

#endif
