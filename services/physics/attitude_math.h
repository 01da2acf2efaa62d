/* attitude_math: quaternion helpers shared by physics, sensors and the ODE export.
 *
 * Quaternions are PyBullet's (x, y, z, w), rotating body vectors into the world frame.
 * Euler angles follow PyBullet's getEulerFromQuaternion: R = Rz(yaw) Ry(pitch) Rx(roll).
 * The "Crazyflie" attitude the paper's controllers use and log is [roll, -pitch, yaw] in degrees
 * (only pitch inverted: positive pitch = nose up). */
#ifndef ATTITUDE_MATH_H
#define ATTITUDE_MATH_H

/* Body-to-world rotation matrix R (row-major, R[row][col]) of a unit quaternion. */
void quat_to_matrix(const double quat_xyzw[4], double rot[3][3]);

/* out = R v (body to world). */
void quat_rotate(const double quat_xyzw[4], const double v[3], double out[3]);

/* PyBullet Euler angles [roll, pitch, yaw] in rad. */
void quat_to_euler_rad(const double quat_xyzw[4], double rpy_rad[3]);

/* Crazyflie attitude [roll, -pitch, yaw] in deg. */
void quat_to_crazyflie_deg(const double quat_xyzw[4], double rpy_deg[3]);

/* Conjugate (the inverse of a unit quaternion). */
void quat_conjugate(const double quat_xyzw[4], double out_xyzw[4]);

#endif
