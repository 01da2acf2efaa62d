/* attitude_controller: the paper's cascaded attitude PID -> attitude-rate PID
 * (docs/model/paper-2022.md 5.2-5.3), one update per 100 Hz tick. Axis order: roll, pitch, yaw.
 *
 * Quirks of the paper's code, reproduced on purpose:
 *  - the rate PID compares the desired rate in deg/s with the gyro in rad/s (world frame);
 *  - the pitch gyro is not negated (the firmware passes -gyro.y). */
#ifndef ATTITUDE_CONTROLLER_H
#define ATTITUDE_CONTROLLER_H

#include "controller_params.h"
#include "paper_pid.h"

typedef struct {
  paper_pid_state attitude[3];
  paper_pid_state rate[3];
} attitude_controller_state;

void attitude_controller_reset(attitude_controller_state *s);

/* The attitude the attitude PID is fed, per controller.attitude_source. */
const double *attitude_controller_feedback(const controller_params *p, const double estimate_deg[3],
                                           const double truth_deg[3]);

/* One 100 Hz update.
 *   attitude_des_deg, attitude_deg: Crazyflie convention [roll, -pitch, yaw], deg
 *   gyro_rads: world-frame angular velocity, rad/s
 *   rate_des_dps (may be NULL): the attitude PID's output, deg/s
 *   delta_pwm: rate PID output [roll, pitch, yaw], PWM counts, not clipped */
void attitude_controller_update(const controller_params *p, attitude_controller_state *s,
                                const double attitude_des_deg[3], const double attitude_deg[3],
                                const double gyro_rads[3], double rate_des_dps[3],
                                double delta_pwm[3]);

/* One 100 Hz update of the rate PID alone (the rates action level: the client gives the rate
 * set point the attitude PID would have given); the attitude PIDs are left as they are.
 *   rate_des: desired [roll, pitch, yaw] rate in the rate PID's set-point unit (compared with
 *             gyro_rads as above) */
void attitude_controller_rate_update(const controller_params *p, attitude_controller_state *s,
                                     const double rate_des[3], const double gyro_rads[3],
                                     double delta_pwm[3]);

#endif
