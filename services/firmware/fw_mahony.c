#include "fw_mahony.h"
#include "cfs_units.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

float fw_mahony_fast_invsqrt(float x) {
  const float halfx = 0.5f * x;
  float y = x;
  int32_t i;
  memcpy(&i, &y, sizeof i);
  i = 0x5f3759df - (i >> 1);
  memcpy(&y, &i, sizeof y);
  return y * (1.5f - halfx * y * y);
}

/* v /= |v| (n components): exactly (divided by the square root, as before the option) or times
 * the firmware's fast inverse square root. */
static void normalise(const fw_mahony_params *p, double *v, int n) {
  double sum_sq = 0.0;
  for (int i = 0; i < n; i++)
    sum_sq += v[i] * v[i];
  if (p->fast_invsqrt) {
    const double r = (double)fw_mahony_fast_invsqrt((float)sum_sq);
    for (int i = 0; i < n; i++)
      v[i] *= r;
  } else {
    const double norm = sqrt(sum_sq);
    for (int i = 0; i < n; i++)
      v[i] /= norm;
  }
}

static void update_up_vector(fw_mahony_state *s) {
  const double w = s->q_wxyz[0], x = s->q_wxyz[1], y = s->q_wxyz[2], z = s->q_wxyz[3];
  s->up_body[0] = 2.0 * (x * z - w * y);
  s->up_body[1] = 2.0 * (w * x + y * z);
  s->up_body[2] = w * w - x * x - y * y + z * z;
}

void fw_mahony_reset(fw_mahony_state *s) {
  s->q_wxyz[0] = 1.0;
  s->q_wxyz[1] = s->q_wxyz[2] = s->q_wxyz[3] = 0.0;
  s->integral_rads[0] = s->integral_rads[1] = s->integral_rads[2] = 0.0;
  update_up_vector(s);
}

void fw_mahony_update(const fw_mahony_params *p, fw_mahony_state *s, const double gyro_dps[3],
                      const double acc_g[3], double dt_s) {
  double gx = gyro_dps[0] * CFS_DEG_TO_RAD, gy = gyro_dps[1] * CFS_DEG_TO_RAD,
         gz = gyro_dps[2] * CFS_DEG_TO_RAD;
  const double qw = s->q_wxyz[0], qx = s->q_wxyz[1], qy = s->q_wxyz[2], qz = s->q_wxyz[3];

  const double ax = acc_g[0], ay = acc_g[1], az = acc_g[2];
  if (!(ax == 0.0 && ay == 0.0 && az == 0.0)) {
    double a[3] = {ax, ay, az};
    normalise(p, a, 3);
    const double nx = a[0], ny = a[1], nz = a[2];
    /* half the estimated up direction in body */
    const double hx = qx * qz - qw * qy, hy = qw * qx + qy * qz, hz = qw * qw - 0.5 + qz * qz;
    const double ex = ny * hz - nz * hy, ey = nz * hx - nx * hz, ez = nx * hy - ny * hx;
    if (p->two_ki > 0.0) {
      s->integral_rads[0] += p->two_ki * ex * dt_s;
      s->integral_rads[1] += p->two_ki * ey * dt_s;
      s->integral_rads[2] += p->two_ki * ez * dt_s;
      gx += s->integral_rads[0];
      gy += s->integral_rads[1];
      gz += s->integral_rads[2];
    } else {
      s->integral_rads[0] = s->integral_rads[1] = s->integral_rads[2] = 0.0;
    }
    gx += p->two_kp * ex;
    gy += p->two_kp * ey;
    gz += p->two_kp * ez;
  }

  const double hdt = 0.5 * dt_s;
  gx *= hdt;
  gy *= hdt;
  gz *= hdt;
  double w = qw + (-qx * gx - qy * gy - qz * gz);
  double x = qx + (qw * gx + qy * gz - qz * gy);
  double y = qy + (qw * gy - qx * gz + qz * gx);
  double z = qz + (qw * gz + qx * gy - qy * gx);
  s->q_wxyz[0] = w;
  s->q_wxyz[1] = x;
  s->q_wxyz[2] = y;
  s->q_wxyz[3] = z;
  normalise(p, s->q_wxyz, 4);
  update_up_vector(s);
}

void fw_mahony_attitude_deg(const fw_mahony_state *s, double rpy_deg[3]) {
  const double w = s->q_wxyz[0], x = s->q_wxyz[1], y = s->q_wxyz[2], z = s->q_wxyz[3];
  double gx = s->up_body[0];
  if (gx > 1.0) gx = 1.0;
  if (gx < -1.0) gx = -1.0;
  rpy_deg[0] = atan2(s->up_body[1], s->up_body[2]) * CFS_RAD_TO_DEG;
  rpy_deg[1] = asin(gx) * CFS_RAD_TO_DEG;
  rpy_deg[2] = atan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z) * CFS_RAD_TO_DEG;
}

void fw_mahony_quat_xyzw(const fw_mahony_state *s, double quat_xyzw[4]) {
  quat_xyzw[0] = s->q_wxyz[1];
  quat_xyzw[1] = s->q_wxyz[2];
  quat_xyzw[2] = s->q_wxyz[3];
  quat_xyzw[3] = s->q_wxyz[0];
}
