/* fw_imu: the CF2.1 IMU (BMI088) as the stabilizer sees it (docs/model/cf2-firmware.md 2.1-2.3).
 *
 * Per 1 kHz sample and axis:
 *   bias  += bias_rw sqrt(dt) n1                          (random walk)
 *   raw    = truth + bias + density / sqrt(dt) n2        (white noise, discrete sigma)
 *   raw    = lsb round(raw / lsb), clamped to int16 LSBs  (quantisation and range)
 *   out    = lpf2p(raw)                                    (80 Hz gyro, 30 Hz acc, from zero)
 * with n1, n2 standard normal draws of fw_rng keyed by (seed, vehicle, sensor, tick), so every
 * sample is reproducible and independent of the order things run in. The bias here is what is
 * left after the firmware's start-up gyro-bias calibration; the calibration phase itself and
 * the accelerometer scale calibration are not modelled (the truth has no scale error). */
#ifndef FW_IMU_H
#define FW_IMU_H

#include <stdint.h>

#include "fw_lpf2p.h"
#include "fw_types.h"

typedef struct {
  double sample_rate_hz;              /* IMU sample rate (gyro data-ready clocks the system), Hz */
  double gravity_ms2;                 /* one g, m/s^2: converts specific force to g */
  long noise_enable;                  /* 1: white noise and bias random walk on; 0: off */
  long seed;                          /* the noise streams' seed */
  double gyro_noise_density_dps_rthz; /* white rate noise, deg/s/sqrt(Hz) */
  double gyro_bias_rw_dps_rts;        /* bias random walk, deg/s per sqrt(s) */
  double gyro_bias_initial_dps[3];    /* residual bias at start, deg/s */
  double gyro_lsb_dps;                /* quantisation step, deg/s per LSB (0 = none) */
  double gyro_lpf_cutoff_hz;          /* software low-pass, Hz */
  double acc_noise_density_g_rthz;    /* white noise, g/sqrt(Hz) */
  double acc_bias_rw_g_rts;           /* bias random walk, g per sqrt(s) */
  double acc_bias_initial_g[3];       /* residual bias at start, g */
  double acc_lsb_g;                   /* quantisation step, g per LSB (0 = none) */
  double acc_lpf_cutoff_hz;           /* software low-pass, Hz */
} fw_imu_params;

typedef struct {
  double gyro_bias_dps[3];
  double acc_bias_g[3];
  fw_lpf2p_coeffs gyro_coeffs, acc_coeffs;
  fw_lpf2p_state gyro_filter[3], acc_filter[3];
} fw_imu_state;

/* What the vehicle really does, in the body frame. */
typedef struct {
  double omega_body_rads[3];         /* angular velocity, rad/s */
  double specific_force_body_ms2[3]; /* non-gravitational acceleration, m/s^2 */
} fw_imu_truth;

typedef struct {
  double gyro_raw_dps[3]; /* quantised sensor output before the low-pass */
  double acc_raw_g[3];
  fw_sensor_data filtered; /* what sensorsAcquire hands the stabilizer */
} fw_imu_sample;

/* Designs the filters, zeroes them, sets the initial biases. 0, or -1 on a bad cutoff/rate. */
int fw_imu_init(const fw_imu_params *p, fw_imu_state *s);

/* One sample number tick of vehicle. */
void fw_imu_step(const fw_imu_params *p, fw_imu_state *s, uint32_t vehicle, uint64_t tick,
                 const fw_imu_truth *truth, fw_imu_sample *out);

/* Body-frame truth from world-frame quantities: omega_b = R^T omega_w and
 * f_b = R^T (a_w + (0, 0, gravity)), R the body-to-world rotation of quat_xyzw. */
void fw_imu_truth_from_world(const double quat_xyzw[4], const double omega_world_rads[3],
                             const double accel_world_ms2[3], double gravity_ms2,
                             fw_imu_truth *out);

#endif
