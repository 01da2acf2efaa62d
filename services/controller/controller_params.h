/* controller_params: gains and rates of the paper's onboard loops
 * (docs/model/paper-2022.md 5.2-5.4), shared by attitude_controller and power_distribution. Axis
 * order everywhere: roll, pitch, yaw. */
#ifndef CONTROLLER_PARAMS_H
#define CONTROLLER_PARAMS_H

#include "cfs_param.h"

/* Which attitude feeds the attitude PID. */
typedef enum {
  CONTROLLER_ATTITUDE_ESTIMATOR = 0, /* Mahony estimate (the paper's tables, commit f82ce74) */
  CONTROLLER_ATTITUDE_TRUTH = 1      /* simulator ground truth (the repo's HEAD code) */
} controller_attitude_source;

typedef struct {
  double attitude_kp[3], attitude_ki[3], attitude_kd[3]; /* deg -> deg/s */
  double rate_kp[3], rate_ki[3], rate_kd[3];             /* deg/s vs gyro rad/s -> PWM counts */
  double i_clip;        /* limit on each PID's integral term, output units */
  double pid_rate_hz;   /* attitude and rate PIDs */
  double mixer_rate_hz; /* power distribution (runs with the physics) */
  double motor_pwm_min; /* motor command clip, PWM counts */
  double motor_pwm_max;
  int attitude_source; /* controller_attitude_source */
} controller_params;

extern const cfs_param_table controller_param_table;

void controller_params_default(controller_params *p);

#endif
