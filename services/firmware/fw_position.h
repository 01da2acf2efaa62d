/* fw_position: the firmware's position and velocity PIDs at 100 Hz
 * (docs/model/cf2-firmware.md 6.4).
 *
 * Position step, psi = the estimated yaw:
 *   setpoint and state positions rotated into the body-yaw frame (x_b = x cos psi + y sin psi,
 *   y_b = -x sin psi + y cos psi); per axis x/y: ABS -> v_sp = PID_pos(x_b,sp; x_b), otherwise
 *   the world velocity setpoint rotated into that frame (unless velocity_body); z: ABS ->
 *   PID_z(z_sp; z), otherwise the setpoint's vz. Output limits: x/y vel_max overhead, z
 *   max(vel_max_z, z_vel_floor) overhead, refreshed every call.
 * Velocity step, state velocity rotated into the body-yaw frame:
 *   pitch_d = -PID_vx(vx_sp; vx_b), roll_d = -PID_vy(vy_sp; vy_b), output limit limit overhead,
 *   then clamped to +-limit (legacy pitch: a +x demand noses down);
 *   thrust = max(thrust_scale PID_vz(vz_sp; vz) + thrust_base, thrust_min), clamped to 0..65535,
 *   with the vz output limit floor(65535 / 2) / thrust_scale. */
#ifndef FW_POSITION_H
#define FW_POSITION_H

#include "fw_pid.h"
#include "fw_types.h"

enum { FW_X = 0, FW_Y = 1, FW_Z = 2 };

typedef struct {
  double rate_hz;            /* position/velocity loop rate, Hz; dt = 1 / rate_hz */
  fw_pid_gains pos[3];       /* x, y, z position PIDs, m -> m/s (output_limit is derived) */
  fw_pid_gains vel[3];       /* vx, vy -> deg; vz -> thrust / thrust_scale (output_limit derived) */
  double thrust_base;        /* hover feed-forward, 0..65535 command */
  double thrust_min;         /* lowest thrust command the velocity loop gives, 0..65535 */
  double thrust_scale;       /* vz PID output to thrust command, command per output unit */
  double roll_limit_deg;     /* clamp of the roll demand, deg */
  double pitch_limit_deg;    /* clamp of the pitch demand, deg */
  double rp_limit_overhead;  /* vx/vy PID output limit = overhead x limit, 1 */
  double vel_max_ms[3];      /* position PID output limits before overhead, m/s */
  double vel_max_overhead;   /* position PID output limit factor, 1 */
  double z_vel_max_floor_ms; /* the z limit is at least this before overhead, m/s */
} fw_position_params;

typedef struct {
  fw_pid_state pos[3], vel[3];
} fw_position_state;

typedef struct {
  double velocity_sp_ms[3]; /* velocity setpoint of this call, body-yaw frame (z world) */
  double roll_deg;          /* roll demand */
  double pitch_deg;         /* legacy pitch demand */
  double thrust;            /* thrust command, 0..65535 */
} fw_position_output;

/* pidInit of all six PIDs at dt = 1 / rate_hz. */
void fw_position_init(const fw_position_params *p, fw_position_state *s);

/* positionControllerResetAllPID(x, y, z) and ResetAllfilters: position PIDs to the world
 * position, velocity PIDs to 0, D filters redesigned and zeroed. */
void fw_position_reset(const fw_position_params *p, fw_position_state *s,
                       const double position_m[3]);

/* The controller's state_t from an attitude (roll, legacy pitch, yaw), quaternion, position and
 * velocity. */
fw_state fw_state_of(const double attitude_deg[3], const double quat_xyzw[4],
                     const double position_m[3], const double velocity_ms[3]);

/* One 100 Hz call: position step then velocity step. */
void fw_position_update(const fw_position_params *p, fw_position_state *s, const fw_setpoint *sp,
                        const fw_state *state, fw_position_output *out);

#endif
