#include "power_distribution.h"

static double clip(double v, double lo, double hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

void power_distribution_mix(const controller_params *p, double thrust_pwm,
                            const double delta_pwm[3], double motor_pwm[4]) {
  const double r = delta_pwm[0] / 2.0, q = delta_pwm[1] / 2.0, y = delta_pwm[2];
  const double raw[4] = {thrust_pwm - r + q + y, thrust_pwm - r - q - y, thrust_pwm + r - q + y,
                         thrust_pwm + r + q - y};
  for (int i = 0; i < 4; i++)
    motor_pwm[i] = clip(raw[i], p->motor_pwm_min, p->motor_pwm_max);
}
