#include "mahony.h"
#include "cfs_units.h"

#include <math.h>
#include <string.h>

/* M_PI is not part of strict C11 */

static const cfs_param_def estimator_defs[] = {
    CFS_PARAM_D(estimator_params, two_kp, "estimator.two_kp", 0.8, (0, 100),
                "Mahony 2*kp (paper Table II kp 0.4), 1/s"),
    CFS_PARAM_D(estimator_params, two_ki, "estimator.two_ki", 0.001, (0, 100),
                "Mahony 2*ki (paper Table II ki 0.0005; the repo's HEAD uses 0.00096), 1/s^2"),
    CFS_PARAM_D(estimator_params, rate_hz, "estimator.rate_hz", 240.0, (1, 10000),
                "estimator rate, Hz"),
};

const cfs_param_table estimator_param_table = {"estimator", estimator_defs,
                                               sizeof estimator_defs / sizeof estimator_defs[0],
                                               sizeof(estimator_params)};

void estimator_params_default(estimator_params *p) {
  memset(p, 0, sizeof *p);
  cfs_params_default(&estimator_param_table, p);
}

void mahony_reset(mahony_state *s) {
  s->q[0] = 1.0;
  s->q[1] = s->q[2] = s->q[3] = 0.0;
  s->integral[0] = s->integral[1] = s->integral[2] = 0.0;
}

void mahony_update(const estimator_params *p, mahony_state *s, const double gyro_rads[3],
                   const double acc[3]) {
  const double dt = 1.0 / p->rate_hz;
  double *q = s->q;
  double gx = gyro_rads[0], gy = gyro_rads[1], gz = gyro_rads[2];
  const double acc_norm = sqrt(acc[0] * acc[0] + acc[1] * acc[1] + acc[2] * acc[2]);

  if (acc_norm > 0.0) {
    const double ax = acc[0] / acc_norm, ay = acc[1] / acc_norm, az = acc[2] / acc_norm;
    /* half the gravity direction the current estimate predicts, body frame */
    const double half_vx = q[1] * q[3] - q[0] * q[2];
    const double half_vy = q[0] * q[1] + q[2] * q[3];
    const double half_vz = q[0] * q[0] - 0.5 + q[3] * q[3];
    /* error = measured x predicted */
    const double half_ex = ay * half_vz - az * half_vy;
    const double half_ey = az * half_vx - ax * half_vz;
    const double half_ez = ax * half_vy - ay * half_vx;
    if (p->two_ki > 0.0) {
      s->integral[0] += p->two_ki * half_ex * dt;
      s->integral[1] += p->two_ki * half_ey * dt;
      s->integral[2] += p->two_ki * half_ez * dt;
      gx += s->integral[0];
      gy += s->integral[1];
      gz += s->integral[2];
    } else {
      s->integral[0] = s->integral[1] = s->integral[2] = 0.0;
    }
    gx += p->two_kp * half_ex;
    gy += p->two_kp * half_ey;
    gz += p->two_kp * half_ez;
  }

  /* q += 1/2 dt q (x) (0, g) */
  gx *= 0.5 * dt;
  gy *= 0.5 * dt;
  gz *= 0.5 * dt;
  const double qw = q[0], qx = q[1], qy = q[2], qz = q[3];
  q[0] = qw - qx * gx - qy * gy - qz * gz;
  q[1] = qx + qw * gx + qy * gz - qz * gy;
  q[2] = qy + qw * gy - qx * gz + qz * gx;
  q[3] = qz + qw * gz + qx * gy - qy * gx;
  const double norm = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int i = 0; i < 4; i++)
    q[i] /= norm;
}

void mahony_attitude_deg(const mahony_state *s, double rpy_deg[3]) {
  const double qw = s->q[0], qx = s->q[1], qy = s->q[2], qz = s->q[3];
  double grav_x = 2.0 * (qx * qz - qw * qy);
  const double grav_y = 2.0 * (qw * qx + qy * qz);
  const double grav_z = qw * qw - qx * qx - qy * qy + qz * qz;
  if (grav_x > 1.0) grav_x = 1.0;
  if (grav_x < -1.0) grav_x = -1.0;
  /* single-argument atan as in the paper's code (the firmware uses atan2f for roll) */
  rpy_deg[0] = atan(grav_y / grav_z) * CFS_RAD_TO_DEG;
  rpy_deg[1] = asin(grav_x) * CFS_RAD_TO_DEG;
  rpy_deg[2] =
      atan(2.0 * (qw * qz + qx * qy) / (qw * qw + qx * qx - qy * qy - qz * qz)) * CFS_RAD_TO_DEG;
}
