/* fw_trajectory: built-in 3-D setpoint generators with yaw for the cf2-firmware profile. Each
 * gives, at time t, an absolute position and yaw setpoint (mode x/y/z/yaw ABS, as the
 * firmware's generic "position" setpoint) plus the analytic velocity and yaw rate for logs:
 *   hover:        p = c, yaw = yaw0
 *   helix:        p = c + (R cos wt, R sin wt, climb t), yaw = yaw0 + yaw_rate t,  w = 2 pi / T
 *   figure_eight: p = c + (Ax sin wt, Ay sin 2wt, Az (1 - cos 2wt)), yaw = yaw0 + Ayaw sin wt
 *                 (a lemniscate of Gerono rising at the lobes: not planar)
 *   yaw_step:     p = c, yaw = yaw0 for t < t_step, yaw0 + step after
 *   roll_step:    an attitude step, as a host's legacy or z-distance setpoint: x and y
 *                 DISABLE, roll and pitch ABS (roll 0 before t_step, step_roll after, pitch 0),
 *                 yaw ABS yaw0; z ABS at c when step_thrust = 0, else z DISABLE at that thrust
 * Yaw is wrapped to [-180, 180). The vehicle starts at the t = 0 setpoint. */
#ifndef FW_TRAJECTORY_H
#define FW_TRAJECTORY_H

#include "fw_types.h"

typedef enum {
  FW_TRAJECTORY_HOVER = 0,
  FW_TRAJECTORY_HELIX = 1,
  FW_TRAJECTORY_FIGURE_EIGHT = 2,
  FW_TRAJECTORY_YAW_STEP = 3,
  FW_TRAJECTORY_ROLL_STEP = 4
} fw_trajectory_shape;

typedef struct {
  int shape;                      /* fw_trajectory_shape */
  double center_m[3];             /* hover point, helix axis at t = 0, figure-eight centre; m */
  double yaw_deg;                 /* initial yaw, deg */
  double period_s;                /* helix lap and figure-eight period, s */
  double helix_radius_m;          /* m */
  double helix_climb_ms;          /* helix climb rate, m/s */
  double helix_yaw_rate_dps;      /* constant yaw rate along the helix, deg/s */
  double eight_amplitude_m[3];    /* figure eight x, y, z amplitudes, m */
  double eight_yaw_amplitude_deg; /* yaw swing along the figure eight, deg */
  double step_time_s;             /* when the yaw step happens, s */
  double step_yaw_deg;            /* its size, deg */
  double step_roll_deg;           /* roll_step: the roll after step_time, deg */
  double step_thrust;             /* roll_step: 0 = z held at c, else this thrust (0..65535) */
} fw_trajectory_params;

typedef struct {
  fw_setpoint setpoint; /* position and yaw ABS; velocity filled but unused by ABS modes */
  double yaw_rate_dps;  /* analytic yaw rate */
} fw_trajectory_point;

void fw_trajectory_at(const fw_trajectory_params *p, double t_s, fw_trajectory_point *out);

/* Names of the shapes as scenario choices ("hover", "helix", "figure_eight", "yaw_step",
 * "roll_step"). */
extern const char *const fw_trajectory_shape_names[];

#endif
