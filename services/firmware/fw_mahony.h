/* fw_mahony: the firmware's default attitude estimator, sensfusion6's Mahony filter, as the
 * complementary estimator runs it at 250 Hz on the latest IMU sample
 * (docs/model/cf2-firmware.md 3.1-3.4).
 *
 * Per update with gyro w (deg/s, converted to rad/s here), accelerometer a (g) and dt:
 *   if a != 0:  e = a/|a| x h, h = half the estimated up vector in body (third row of R / 2)
 *               integral += two_ki e dt (zeroed when two_ki <= 0);  w += integral + two_kp e
 *   q += (dt/2) q (x) (0, w), from the old q;  q /= |q|
 * Euler output in deg: yaw = atan2 (ZYX yaw), LEGACY pitch = asin(g_x) (+ = nose up),
 * roll = atan2(g_y, g_z), with g = the up vector in body. Normalisation is exact by default; with
 * fast_invsqrt it is the firmware's: sensfusion6's Mahony update (the firmware's only build of it)
 * normalises a and q with the one-Newton-step "0x5f3759df" inverse square root in float, whose
 * bias leaves |q| at about 0.9983 (up to 0.14 deg of pitch). Off by default so existing runs keep
 * their logs. */
#ifndef FW_MAHONY_H
#define FW_MAHONY_H

typedef struct {
  double two_kp;    /* 2 x proportional gain, 1/s per unit error */
  double two_ki;    /* 2 x integral gain, 1/s^2 per unit error; <= 0 disables the integral */
  int fast_invsqrt; /* 1: normalise with the firmware's fast inverse square root (float) */
} fw_mahony_params;

/* The firmware's invSqrt: the bit trick and one Newton step, in float. */
float fw_mahony_fast_invsqrt(float x);

typedef struct {
  double q_wxyz[4];        /* body to world, (1, 0, 0, 0) at start */
  double integral_rads[3]; /* integral feedback, rad/s */
  double up_body[3];       /* estimated up (gravity reaction) direction in body, unit */
} fw_mahony_state;

void fw_mahony_reset(fw_mahony_state *s);

void fw_mahony_update(const fw_mahony_params *p, fw_mahony_state *s, const double gyro_dps[3],
                      const double acc_g[3], double dt_s);

/* roll, legacy pitch, yaw in deg (sensfusion6GetEulerRPY). */
void fw_mahony_attitude_deg(const fw_mahony_state *s, double rpy_deg[3]);

/* The estimate as (x, y, z, w), body to world, not pitch-inverted. */
void fw_mahony_quat_xyzw(const fw_mahony_state *s, double quat_xyzw[4]);

#endif
