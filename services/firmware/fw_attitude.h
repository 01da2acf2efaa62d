/* fw_attitude: the firmware's attitude and rate PIDs at 500 Hz
 * (docs/model/cf2-firmware.md 6.1 step 3, 6.2).
 *
 *   rate_d.roll  = PID_roll(roll_d; roll)            rate_d.pitch = PID_pitch(pitch_d; pitch)
 *   rate_d.yaw   = PID_yaw(yaw_d; yaw), yaw-wrapped  (angles deg, legacy pitch sign)
 *   roll  = int16(PID_rr(rate_d.roll;  gyro.x))
 *   pitch = int16(PID_pr(rate_d.pitch; -gyro.y))     (legacy pitch: + = nose up)
 *   yaw   = -int16(PID_yr(rate_d.yaw;  gyro.z))      (negated for the mixer)
 * each rate output saturated to +-32767 and truncated toward zero. */
#ifndef FW_ATTITUDE_H
#define FW_ATTITUDE_H

#include "fw_params.h"
#include "fw_types.h"

typedef struct {
  fw_pid_state angle[3]; /* roll, pitch, yaw angle PIDs */
  fw_pid_state rate[3];  /* roll, pitch, yaw rate PIDs */
} fw_attitude_state;

/* pidInit of the six PIDs at dt = 1 / attitude_rate_hz. */
void fw_attitude_init(const fw_controller_params *p, fw_attitude_state *s);

/* attitudeControllerResetAllPID: angle PIDs to the current angles, rate PIDs to 0. */
void fw_attitude_reset(fw_attitude_state *s, const double attitude_deg[3]);

/* Angle PIDs: desired and estimated roll, legacy pitch, yaw (deg) -> desired rates (deg/s). */
void fw_attitude_angle_update(const fw_controller_params *p, fw_attitude_state *s,
                              const double desired_deg[3], const double attitude_deg[3],
                              double rate_desired_dps[3]);

/* Rate PIDs on the gyro (deg/s, body FLU) -> the control's roll, pitch and yaw. */
void fw_attitude_rate_update(const fw_controller_params *p, fw_attitude_state *s,
                             const double rate_desired_dps[3], const double gyro_dps[3],
                             fw_control *control);

/* saturateSignedInt16: clamp to +-32767, then truncate toward zero. */
int16_t fw_saturate_int16(double value);

#endif
