/* mahony: the paper's state estimator, Madgwick's implementation of Mahony's complementary filter
 * as in the Crazyflie firmware's sensfusion6 (docs/model/paper-2022.md 5.7), one update per 240 Hz
 * tick.
 *
 * As in the paper's code the gyro input is the simulator's WORLD-frame angular velocity in rad/s,
 * and the attitude output uses single-argument atan for roll and yaw. */
#ifndef MAHONY_H
#define MAHONY_H

#include "cfs_param.h"

typedef struct {
  double two_kp;  /* 2 * proportional gain, 1/s */
  double two_ki;  /* 2 * integral gain, 1/s^2; 0 disables the integral */
  double rate_hz; /* update rate; dt = 1 / rate_hz */
} estimator_params;

extern const cfs_param_table estimator_param_table;

void estimator_params_default(estimator_params *p);

typedef struct {
  double q[4];        /* (w, x, y, z), starts at (1, 0, 0, 0) */
  double integral[3]; /* integral feedback, rad/s */
} mahony_state;

void mahony_reset(mahony_state *s);

/* gyro_rads: angular velocity, rad/s; acc: accelerometer, any unit (normalised here; an all-zero
 * vector skips the feedback). */
void mahony_update(const estimator_params *p, mahony_state *s, const double gyro_rads[3],
                   const double acc[3]);

/* Estimated attitude [roll, pitch, yaw] in deg, Crazyflie sign (positive pitch = nose up). */
void mahony_attitude_deg(const mahony_state *s, double rpy_deg[3]);

#endif
