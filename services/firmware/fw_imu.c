#include "fw_imu.h"
#include "cfs_units.h"

#include <math.h>

#include "attitude_math.h"
#include "fw_rng.h"

#define FW_INT16_MIN_LSB -32768.0
#define FW_INT16_MAX_LSB 32767.0

int fw_imu_init(const fw_imu_params *p, fw_imu_state *s) {
  if (!(p->sample_rate_hz > 0.0)) return -1;
  if (fw_lpf2p_design(p->sample_rate_hz, p->gyro_lpf_cutoff_hz, &s->gyro_coeffs) != 0) return -1;
  if (fw_lpf2p_design(p->sample_rate_hz, p->acc_lpf_cutoff_hz, &s->acc_coeffs) != 0) return -1;
  for (int i = 0; i < 3; i++) {
    s->gyro_bias_dps[i] = p->gyro_bias_initial_dps[i];
    s->acc_bias_g[i] = p->acc_bias_initial_g[i];
    fw_lpf2p_clear(&s->gyro_filter[i]);
    fw_lpf2p_clear(&s->acc_filter[i]);
  }
  return 0;
}

/* The sensor's int16 register: nearest LSB, saturated at the range. */
static double quantise(double value, double lsb) {
  if (!(lsb > 0.0)) return value;
  double counts = floor(value / lsb + 0.5);
  if (counts < FW_INT16_MIN_LSB) counts = FW_INT16_MIN_LSB;
  if (counts > FW_INT16_MAX_LSB) counts = FW_INT16_MAX_LSB;
  return counts * lsb;
}

/* Draw indices within one (sensor, tick): white noise of axis i is 0..2, bias steps 3..5. */
enum { DRAW_WHITE = 0, DRAW_BIAS = 3 };

static void sensor_axes(const fw_imu_params *p, const fw_rng_key *key, double density,
                        double bias_rw, double lsb, const double truth[3], double bias[3],
                        double raw[3]) {
  const double dt = 1.0 / p->sample_rate_hz;
  const double white_sigma = density / sqrt(dt), bias_step_sigma = bias_rw * sqrt(dt);
  for (int i = 0; i < 3; i++) {
    double noise = 0.0;
    if (p->noise_enable) {
      bias[i] += bias_step_sigma * fw_rng_gaussian(key, DRAW_BIAS + (uint32_t)i);
      noise = white_sigma * fw_rng_gaussian(key, DRAW_WHITE + (uint32_t)i);
    }
    raw[i] = quantise(truth[i] + bias[i] + noise, lsb);
  }
}

void fw_imu_step(const fw_imu_params *p, fw_imu_state *s, uint32_t vehicle, uint64_t tick,
                 const fw_imu_truth *truth, fw_imu_sample *out) {
  const uint64_t seed = (uint64_t)p->seed;
  const fw_rng_key gyro_key = {seed, vehicle, FW_RNG_STREAM_GYRO, tick};
  const fw_rng_key acc_key = {seed, vehicle, FW_RNG_STREAM_ACCEL, tick};
  double gyro_true_dps[3], acc_true_g[3];
  for (int i = 0; i < 3; i++) {
    gyro_true_dps[i] = truth->omega_body_rads[i] * CFS_RAD_TO_DEG;
    acc_true_g[i] = truth->specific_force_body_ms2[i] / p->gravity_ms2;
  }
  sensor_axes(p, &gyro_key, p->gyro_noise_density_dps_rthz, p->gyro_bias_rw_dps_rts,
              p->gyro_lsb_dps, gyro_true_dps, s->gyro_bias_dps, out->gyro_raw_dps);
  sensor_axes(p, &acc_key, p->acc_noise_density_g_rthz, p->acc_bias_rw_g_rts, p->acc_lsb_g,
              acc_true_g, s->acc_bias_g, out->acc_raw_g);
  for (int i = 0; i < 3; i++) {
    out->filtered.gyro_dps[i] =
        fw_lpf2p_apply(&s->gyro_coeffs, &s->gyro_filter[i], out->gyro_raw_dps[i]);
    out->filtered.acc_g[i] = fw_lpf2p_apply(&s->acc_coeffs, &s->acc_filter[i], out->acc_raw_g[i]);
  }
}

/* v_b = R^T v_w for the body-to-world rotation R of a unit quaternion. */
static void rotate_world_to_body(const double quat_xyzw[4], const double v[3], double out[3]) {
  double r[3][3];
  quat_to_matrix(quat_xyzw, r);
  for (int i = 0; i < 3; i++)
    out[i] = r[0][i] * v[0] + r[1][i] * v[1] + r[2][i] * v[2];
}

void fw_imu_truth_from_world(const double quat_xyzw[4], const double omega_world_rads[3],
                             const double accel_world_ms2[3], double gravity_ms2,
                             fw_imu_truth *out) {
  const double specific_world[3] = {accel_world_ms2[0], accel_world_ms2[1],
                                    accel_world_ms2[2] + gravity_ms2};
  rotate_world_to_body(quat_xyzw, omega_world_rads, out->omega_body_rads);
  rotate_world_to_body(quat_xyzw, specific_world, out->specific_force_body_ms2);
}
