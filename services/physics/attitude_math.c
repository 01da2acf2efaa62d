#include "attitude_math.h"
#include "cfs_units.h"

#include <math.h>

/* M_PI is not part of strict C11 */

void quat_to_matrix(const double q[4], double r[3][3]) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  r[0][0] = 1.0 - 2.0 * (y * y + z * z);
  r[0][1] = 2.0 * (x * y - w * z);
  r[0][2] = 2.0 * (x * z + w * y);
  r[1][0] = 2.0 * (x * y + w * z);
  r[1][1] = 1.0 - 2.0 * (x * x + z * z);
  r[1][2] = 2.0 * (y * z - w * x);
  r[2][0] = 2.0 * (x * z - w * y);
  r[2][1] = 2.0 * (y * z + w * x);
  r[2][2] = 1.0 - 2.0 * (x * x + y * y);
}

void quat_rotate(const double q[4], const double v[3], double out[3]) {
  double r[3][3];
  quat_to_matrix(q, r);
  for (int i = 0; i < 3; i++)
    out[i] = r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2];
}

void quat_to_euler_rad(const double q[4], double rpy[3]) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  double sin_pitch = 2.0 * (w * y - x * z);
  /* rounding can push a unit quaternion's value just past +-1 near the poles */
  if (sin_pitch > 1.0) sin_pitch = 1.0;
  if (sin_pitch < -1.0) sin_pitch = -1.0;
  rpy[0] = atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
  rpy[1] = asin(sin_pitch);
  rpy[2] = atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}

void quat_to_crazyflie_deg(const double q[4], double rpy_deg[3]) {
  double rpy[3];
  quat_to_euler_rad(q, rpy);
  rpy_deg[0] = rpy[0] * CFS_RAD_TO_DEG;
  rpy_deg[1] = -rpy[1] * CFS_RAD_TO_DEG;
  rpy_deg[2] = rpy[2] * CFS_RAD_TO_DEG;
}

void quat_conjugate(const double q[4], double out[4]) {
  out[0] = -q[0];
  out[1] = -q[1];
  out[2] = -q[2];
  out[3] = q[3];
}
