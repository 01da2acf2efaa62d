/* fw_types: the data the firmware's stabilizer passes around (docs/model/cf2-firmware.md 4.1, 8).
 *
 * Frames: body x forward, y left, z up (FLU); world z up, yaw counter-clockwise from above.
 * Angles are in degrees. The Euler pitch is the firmware's LEGACY pitch: positive = nose up,
 * the negative of the right-handed pitch about body y. Quaternions are (x, y, z, w), body to
 * world, as everywhere in cfsim, and are never pitch-inverted. */
#ifndef FW_TYPES_H
#define FW_TYPES_H

#include <stdint.h>

enum { FW_ROLL = 0, FW_PITCH = 1, FW_YAW = 2 };
enum { FW_MOTORS = 4 }; /* M1 front-right, M2 rear-right, M3 rear-left, M4 front-left */

/* Per-axis setpoint modes, numbered as the firmware's modeDisable/modeAbs/modeVelocity. */
typedef enum { FW_MODE_DISABLE = 0, FW_MODE_ABS = 1, FW_MODE_VELOCITY = 2 } fw_mode;

typedef struct {
  int x, y, z, roll, pitch, yaw, quat; /* fw_mode each */
} fw_setpoint_modes;

/* setpoint_t: what the commander hands the controller each tick (zero-order hold). */
typedef struct {
  double position_m[3];        /* world */
  double velocity_ms[3];       /* world, or body-yaw frame when velocity_body */
  double attitude_deg[3];      /* roll, legacy pitch, yaw */
  double attitude_rate_dps[3]; /* roll, pitch, yaw rates (yaw + = counter-clockwise) */
  double quat_xyzw[4];         /* attitude quaternion, used for yaw when mode.quat is ABS */
  double thrust;               /* per-motor base command, 0..65535, used when mode.z is DISABLE */
  int velocity_body;           /* 1: velocity_ms is already in the body-yaw frame */
  fw_setpoint_modes mode;
} fw_setpoint;

/* state_t: the estimate the controller uses. */
typedef struct {
  double attitude_deg[3]; /* roll, legacy pitch, yaw (wrapped to +-180) */
  double quat_xyzw[4];    /* body to world */
  double position_m[3];   /* world */
  double velocity_ms[3];  /* world */
} fw_state;

/* sensorData_t: filtered IMU data as the stabilizer reads it. */
typedef struct {
  double gyro_dps[3]; /* body rate, deg/s, right-handed about x, y, z */
  double acc_g[3];    /* specific force, g; (0, 0, 1) level at rest */
} fw_sensor_data;

/* control_t in legacy mode: int16 moments and a float per-motor base thrust. */
typedef struct {
  int16_t roll;  /* + = right side down */
  int16_t pitch; /* + = nose up (legacy) */
  int16_t yaw;   /* = -(yaw-rate PID output); + raises M1/M3 */
  double thrust; /* 0..65535 */
} fw_control;

#endif
