#include "controller_params.h"

#include <string.h>

static const char *const attitude_source_choices[] = {"estimator", "truth", NULL};

#define P(field, key, def, range, help) CFS_PARAM_D(controller_params, field, key, def, range, help)
static const cfs_param_def controller_defs[] = {
    P(attitude_kp[0], "controller.attitude_roll_kp", 6.0, (0, 1000),
      "attitude PID roll kp, (deg/s)/deg"),
    P(attitude_ki[0], "controller.attitude_roll_ki", 0.6, (0, 1000),
      "attitude PID roll ki, (deg/s)/(deg s)"),
    P(attitude_kd[0], "controller.attitude_roll_kd", 0.0, (0, 1000),
      "attitude PID roll kd, (deg/s)/(deg/s)"),
    P(attitude_kp[1], "controller.attitude_pitch_kp", 6.0, (0, 1000),
      "attitude PID pitch kp, (deg/s)/deg"),
    P(attitude_ki[1], "controller.attitude_pitch_ki", 0.6, (0, 1000),
      "attitude PID pitch ki, (deg/s)/(deg s)"),
    P(attitude_kd[1], "controller.attitude_pitch_kd", 0.0, (0, 1000),
      "attitude PID pitch kd, (deg/s)/(deg/s)"),
    P(attitude_kp[2], "controller.attitude_yaw_kp", 6.0, (0, 1000),
      "attitude PID yaw kp, (deg/s)/deg"),
    P(attitude_ki[2], "controller.attitude_yaw_ki", 0.2, (0, 1000),
      "attitude PID yaw ki, (deg/s)/(deg s)"),
    P(attitude_kd[2], "controller.attitude_yaw_kd", 1.75, (0, 1000),
      "attitude PID yaw kd, (deg/s)/(deg/s)"),
    P(rate_kp[0], "controller.rate_roll_kp", 250.0, (0, 1e5),
      "rate PID roll kp, PWM per rate unit"),
    P(rate_ki[0], "controller.rate_roll_ki", 100.0, (0, 1e5),
      "rate PID roll ki, PWM per rate unit s"),
    P(rate_kd[0], "controller.rate_roll_kd", 12.5, (0, 1e5),
      "rate PID roll kd, PWM s per rate unit"),
    P(rate_kp[1], "controller.rate_pitch_kp", 250.0, (0, 1e5),
      "rate PID pitch kp, PWM per rate unit"),
    P(rate_ki[1], "controller.rate_pitch_ki", 100.0, (0, 1e5),
      "rate PID pitch ki, PWM per rate unit s"),
    P(rate_kd[1], "controller.rate_pitch_kd", 12.5, (0, 1e5),
      "rate PID pitch kd, PWM s per rate unit"),
    P(rate_kp[2], "controller.rate_yaw_kp", 120.0, (0, 1e5), "rate PID yaw kp, PWM per rate unit"),
    P(rate_ki[2], "controller.rate_yaw_ki", 3.34, (0, 1e5), "rate PID yaw ki, PWM per rate unit s"),
    P(rate_kd[2], "controller.rate_yaw_kd", 0.0, (0, 1e5), "rate PID yaw kd, PWM s per rate unit"),
    P(i_clip, "controller.i_clip", 5000.0, (0, 1e6),
      "limit on each PID's integral term, output units"),
    P(pid_rate_hz, "controller.pid_rate_hz", 100.0, (1, 10000), "attitude and rate PID rate, Hz"),
    P(mixer_rate_hz, "controller.mixer_rate_hz", 240.0, (1, 10000), "power distribution rate, Hz"),
    P(motor_pwm_min, "controller.motor_pwm_min", 0.0, (0, 65535),
      "lowest motor command, PWM counts"),
    P(motor_pwm_max, "controller.motor_pwm_max", 65535.0, (0, 65535),
      "highest motor command, PWM counts"),
    CFS_PARAM_E(controller_params, attitude_source, "controller.attitude_source",
                CONTROLLER_ATTITUDE_ESTIMATOR, attitude_source_choices,
                "attitude fed to the attitude PID: estimator (Mahony) or truth (simulator)"),
};
#undef P

const cfs_param_table controller_param_table = {"controller", controller_defs,
                                                sizeof controller_defs / sizeof controller_defs[0],
                                                sizeof(controller_params)};

void controller_params_default(controller_params *p) {
  memset(p, 0, sizeof *p);
  cfs_params_default(&controller_param_table, p);
}
