#include "mocap.h"

#include <math.h>
#include <string.h>

#include "fw_rng.h"

#define P(field, key, def, range, help) CFS_PARAM_D(mocap_params, field, key, def, range, help)
static const cfs_param_def mocap_defs[] = {
    /* a typical motion-capture frame rate, and what ground stations stream to a Crazyflie */
    P(rate_hz, "mocap.rate_hz", 100, (1, 10000), "motion-capture frames per second, Hz"),
    P(noise_m, "mocap.noise_m", 0, (0, 1),
      "position noise of a frame, standard deviation per axis, m (0: none)"),
    P(noise_deg, "mocap.noise_deg", 0, (0, 30),
      "attitude noise of a frame, standard deviation per rotation axis, deg (0: none)"),
    P(offset_m[0], "mocap.offset_x_m", 0, (-100, 100),
      "the system's x reading of the world origin (its frame offset), m"),
    P(offset_m[1], "mocap.offset_y_m", 0, (-100, 100), "its y reading of the origin, m"),
    P(offset_m[2], "mocap.offset_z_m", 0, (-100, 100), "its z reading of the origin, m"),
    P(udp_port, "mocap.udp_port", 0, (0, 65535),
      "0: frames of the run's State (the truth); N: frames received on udp://127.0.0.1:N "
      "(a motion-capture system observing a real vehicle; needs run.realtime = 1)"),
    P(frame_timeout_s, "mocap.frame_timeout_s", 0.5, (0.01, 60),
      "UDP source: no frame for this long fails the step (lost system), s"),
};
#undef P

const cfs_param_table mocap_param_table = {
    "mocap", mocap_defs, sizeof mocap_defs / sizeof mocap_defs[0], sizeof(mocap_params)};

void mocap_params_default(mocap_params *p) {
  memset(p, 0, sizeof *p);
  cfs_params_default(&mocap_param_table, p);
}

/* Draw indices within one frame: position axes 0..2, rotation axes 3..5. */
enum { DRAW_POSITION = 0, DRAW_ROTATION = 3 };

static void quat_multiply(const double a[4], const double b[4], double out[4]) {
  out[0] = a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1];
  out[1] = a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0];
  out[2] = a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3];
  out[3] = a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2];
}

void mocap_measure(const mocap_params *p, uint64_t seed, uint32_t vehicle, uint64_t frame,
                   const double pos_m[3], const double quat_xyzw[4], double out_pos_m[3],
                   double out_quat_xyzw[4]) {
  const fw_rng_key key = {seed, vehicle, FW_RNG_STREAM_MOCAP, frame};
  double rot[3];
  for (int k = 0; k < 3; k++) {
    out_pos_m[k] = pos_m[k] + p->offset_m[k];
    if (p->noise_m > 0)
      out_pos_m[k] += p->noise_m * fw_rng_gaussian(&key, DRAW_POSITION + (uint32_t)k);
    rot[k] = p->noise_deg > 0 ? p->noise_deg * (3.14159265358979323846 / 180.0) *
                                    fw_rng_gaussian(&key, DRAW_ROTATION + (uint32_t)k)
                              : 0.0;
  }
  const double angle = sqrt(rot[0] * rot[0] + rot[1] * rot[1] + rot[2] * rot[2]);
  double turned[4];
  memcpy(turned, quat_xyzw, sizeof turned);
  if (angle > 0) {
    const double s = sin(angle / 2) / angle;
    const double dq[4] = {rot[0] * s, rot[1] * s, rot[2] * s, cos(angle / 2)};
    quat_multiply(dq, quat_xyzw, turned); /* a world-frame turn of the true attitude */
  }
  double norm = 0;
  for (int k = 0; k < 4; k++)
    norm += turned[k] * turned[k];
  norm = sqrt(norm);
  for (int k = 0; k < 4; k++)
    out_quat_xyzw[k] = norm > 0 ? turned[k] / norm : (k == 3);
}

static void put_f32(uint8_t *b, double v) {
  const float f = (float)v;
  uint32_t u;
  memcpy(&u, &f, 4);
  for (int k = 0; k < 4; k++)
    b[k] = (uint8_t)(u >> (8 * k));
}

static double get_f32(const uint8_t *b) {
  const uint32_t u =
      (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
  float f;
  memcpy(&f, &u, 4);
  return f;
}

void mocap_frame_encode(uint32_t frame, const double pos_m[3], const double quat_xyzw[4],
                        uint8_t out[MOCAP_FRAME_BYTES]) {
  for (int k = 0; k < 4; k++)
    out[k] = (uint8_t)(frame >> (8 * k));
  for (int k = 0; k < 3; k++)
    put_f32(out + 4 + 4 * k, pos_m[k]);
  for (int k = 0; k < 4; k++)
    put_f32(out + 16 + 4 * k, quat_xyzw[k]);
}

int mocap_frame_decode(const uint8_t *b, size_t len, uint32_t *frame, double pos_m[3],
                       double quat_xyzw[4]) {
  if (len != MOCAP_FRAME_BYTES) return -1;
  double v[7];
  for (int k = 0; k < 7; k++) {
    v[k] = get_f32(b + 4 + 4 * k);
    if (!isfinite(v[k])) return -1;
  }
  *frame = (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
  memcpy(pos_m, v, 3 * sizeof *v);
  memcpy(quat_xyzw, v + 3, 4 * sizeof *v);
  return 0;
}
