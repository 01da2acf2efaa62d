/* trajectory: the paper's agnostic trajectory node
 * (docs/model/paper-2022.md 5.1 and 7), run at 48 Hz.
 *
 * Each call generates the next set point of the chosen shape (the index advances by one per
 * call; there is no time input) and runs a 2-D force PID on the x-z position error:
 *   Fz    = mass_ff g + PID_z(z, sp_z)          (feed-forward for 27 g, whatever the vehicle)
 *   Fx    = PID_x(x, sp_x)
 *   pitch = clip(-atan(Fx / Fz), +-pitch_max)   (single-argument atan: flips sign when Fz < 0)
 *   T     = cos(pitch) Fz                       (cos times Fz, as in the code)
 *   pwm   = clip(force_to_pwm(T), pwm_min, pwm_max), or pwm_fz_nonpositive when Fz <= 0
 *   out   = attitude [0, pitch_sign * pitch, 0] deg, thrust pwm
 * pitch_sign is +1 for the white-box object and -1 for the ODE object. */
#ifndef TRAJECTORY_H
#define TRAJECTORY_H

#include "cfs_param.h"
#include "paper_pid.h"

typedef enum {
  TRAJECTORY_LEMNISCATE = 0,
  TRAJECTORY_LINE = 1,
  TRAJECTORY_TRIANGLE = 2,
  TRAJECTORY_RECTANGLE = 3
} trajectory_shape;

/* Which agnostic client flies under profile cf2firmware: the profile's own (the firmware's
 * position PIDs on an fw_trajectory shape) or the paper's (this x-z force PID on
 * trajectory.shape, feeding the firmware's attitude and rate loops). Under paper2022 both are
 * the paper's. */
typedef enum { TRAJECTORY_CLIENT_PROFILE = 0, TRAJECTORY_CLIENT_PAPER = 1 } trajectory_client;

typedef struct {
  int shape;               /* trajectory_shape */
  long rows;               /* run length in 240 Hz output rows (max_steps + 1) */
  double rate_hz;          /* trajectory node rate */
  double x_kp, x_ki, x_kd; /* N/m, N/(m s), N s/m */
  double z_kp, z_ki, z_kd;
  double i_clip;                 /* limit on each PID's integral term, N */
  double mass_ff_kg;             /* feed-forward mass, kg */
  double gravity;                /* m/s^2 */
  double pitch_max_deg;          /* commanded pitch limit, deg */
  double pwm_min, pwm_max;       /* thrust command clip, PWM counts */
  double pwm_fz_nonpositive;     /* thrust command when Fz <= 0, PWM counts */
  double ftp_c2, ftp_c1, ftp_c0; /* force_to_pwm fit: F = 4 (c2 p^2 + c1 p) + c0 (c0 not x4) */
  long pitch_sign;               /* +1 white-box, -1 ODE */
  int client;                    /* trajectory_client */
} trajectory_params;

extern const cfs_param_table trajectory_param_table;

void trajectory_params_default(trajectory_params *p);

typedef struct {
  long index; /* calls so far */
  paper_pid_state pid_x, pid_z;
} trajectory_state;

typedef struct {
  double setpoint[3];     /* m, world */
  double force_x_n;       /* Fx */
  double force_z_n;       /* Fz, feed-forward included */
  double pitch_deg;       /* clipped pitch, white-box sign */
  double attitude_deg[3]; /* output [roll, pitch, yaw], deg */
  double thrust_pwm;      /* output thrust command, PWM counts */
} trajectory_command;

void trajectory_reset(trajectory_state *s);

/* Where the paper starts each shape: (0, 0, 2) for lemniscate and line, (-1, 0, 1) otherwise. */
void trajectory_start_position(int shape, double pos[3]);

/* Set point number `index` of a shape, m. */
void trajectory_setpoint(int shape, long index, double setpoint[3]);

/* The positive root p of 4 (c2 p^2 + c1 p) + c0 = force_n. NaN when there is none. */
double trajectory_force_to_pwm(const trajectory_params *p, double force_n);

/* One 48 Hz call: next set point, PIDs on pos (m, world), command. */
void trajectory_step(const trajectory_params *p, trajectory_state *s, const double pos[3],
                     trajectory_command *out);

#endif
