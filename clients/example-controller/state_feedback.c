#include "state_feedback.h"

static const double deg_per_rad = 57.29577951308232;
/* The attitude is the Crazyflie's legacy one (pitch inverted, nose up positive); the gyro is
 * right-handed: the pitch rate of the attitude is minus the gyro's y rate. */
static const double gyro_to_attitude_sign[3] = {1.0, -1.0, 1.0};

static double clip(double v, double lo, double hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

void state_feedback_default(state_feedback_params *p) {
  /* roll and pitch: stiff angle term with rate damping; yaw: softer, as its authority is low */
  *p = (state_feedback_params){.k_angle = {1400.0, 1400.0, 650.0},
                               .k_integral = {500.0, 500.0, 60.0},
                               .k_rate = {80.0, 80.0, 180.0},
                               .integral_limit_pwm = 5000.0,
                               .motor_pwm_max = 65535.0};
}

void state_feedback_update(const state_feedback_params *p, state_feedback_state *s, double dt_s,
                           const double attitude_des_deg[3], const double attitude_deg[3],
                           const double gyro_rads[3], double delta_pwm[3]) {
  for (int axis = 0; axis < 3; axis++) {
    const double error_deg = attitude_des_deg[axis] - attitude_deg[axis];
    const double limit = p->integral_limit_pwm / p->k_integral[axis];
    s->integral_deg_s[axis] = clip(s->integral_deg_s[axis] + error_deg * dt_s, -limit, limit);
    delta_pwm[axis] = p->k_angle[axis] * error_deg + p->k_integral[axis] * s->integral_deg_s[axis] -
                      p->k_rate[axis] * gyro_to_attitude_sign[axis] * gyro_rads[axis] * deg_per_rad;
  }
}

void state_feedback_mix(const state_feedback_params *p, double thrust_pwm,
                        const double delta_pwm[3], double motor_pwm[4]) {
  const double r = delta_pwm[0] / 2.0, q = delta_pwm[1] / 2.0, y = delta_pwm[2];
  const double raw[4] = {thrust_pwm - r + q + y, thrust_pwm - r - q - y, thrust_pwm + r - q + y,
                         thrust_pwm + r + q - y};
  for (int i = 0; i < 4; i++)
    motor_pwm[i] = clip(raw[i], 0.0, p->motor_pwm_max);
}
