/* The motion-capture sensor (services/mocap/mocap.c): the truth with no noise or offset, the
 * offset, noise that is a pure function of (seed, vehicle, frame) with the set spread, a unit
 * quaternion, and the frame datagram. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "mocap.h"

static const double pos[3] = {1.0, -0.5, 0.75};
static const double quat[4] = {0.0, 0.0, 0.38268343236508978, 0.92387953251128674}; /* yaw 45 */

static void test_truth_and_offset(void **state) {
  (void)state;
  mocap_params p;
  mocap_params_default(&p);
  assert_true(p.rate_hz == 100 && p.noise_m == 0 && p.udp_port == 0);
  double op[3], oq[4];
  mocap_measure(&p, 7, 0, 3, pos, quat, op, oq);
  for (int k = 0; k < 3; k++)
    assert_true(op[k] == pos[k]);
  for (int k = 0; k < 4; k++)
    assert_true(fabs(oq[k] - quat[k]) < 1e-15);
  p.offset_m[0] = 0.3;
  p.offset_m[2] = -0.1;
  mocap_measure(&p, 7, 0, 3, pos, quat, op, oq);
  assert_true(fabs(op[0] - 1.3) < 1e-12 && op[1] == -0.5 && fabs(op[2] - 0.65) < 1e-12);
}

static void test_noise(void **state) {
  (void)state;
  mocap_params p;
  mocap_params_default(&p);
  p.noise_m = 0.01;
  p.noise_deg = 1.0;
  enum { N = 4000 };
  double sum = 0, sum2 = 0, angle2 = 0, a[3], b[3], qa[4], qb[4];
  for (int i = 0; i < N; i++) {
    mocap_measure(&p, 42, 1, (uint64_t)i, pos, quat, a, qa);
    mocap_measure(&p, 42, 1, (uint64_t)i, pos, quat, b, qb); /* the same key, the same frame */
    assert_memory_equal(a, b, sizeof a);
    assert_memory_equal(qa, qb, sizeof qa);
    const double e = a[0] - pos[0];
    sum += e;
    sum2 += e * e;
    const double n = qa[0] * qa[0] + qa[1] * qa[1] + qa[2] * qa[2] + qa[3] * qa[3];
    assert_true(fabs(n - 1.0) < 1e-12);
    const double dot = fabs(qa[0] * quat[0] + qa[1] * quat[1] + qa[2] * quat[2] + qa[3] * quat[3]);
    const double turn = 2.0 * acos(dot > 1 ? 1 : dot);
    angle2 += turn * turn;
  }
  const double mean = sum / N, sd = sqrt(sum2 / N - mean * mean);
  assert_true(fabs(mean) < 0.001);         /* 4 sigma of the mean's spread is 0.0006 */
  assert_true(sd > 0.0095 && sd < 0.0105); /* 0.01, within 5 % */
  /* the turn of a rotation vector with 1 deg per axis: RMS sqrt(3) deg */
  const double rms_deg = sqrt(angle2 / N) * 180.0 / 3.14159265358979323846;
  assert_true(rms_deg > 1.65 && rms_deg < 1.81);
  /* another seed, another vehicle: other noise */
  mocap_measure(&p, 43, 1, 0, pos, quat, a, qa);
  mocap_measure(&p, 42, 1, 0, pos, quat, b, qb);
  assert_true(a[0] != b[0]);
  mocap_measure(&p, 42, 2, 0, pos, quat, a, qa);
  assert_true(a[0] != b[0]);
}

static void test_frame_datagram(void **state) {
  (void)state;
  uint8_t b[MOCAP_FRAME_BYTES];
  mocap_frame_encode(0x01020304u, pos, quat, b);
  const uint8_t head[8] = {4, 3, 2, 1, 0, 0, 0x80, 0x3F}; /* frame, then x = 1.0f */
  assert_memory_equal(b, head, sizeof head);
  uint32_t frame;
  double p[3], q[4];
  assert_int_equal(mocap_frame_decode(b, sizeof b, &frame, p, q), 0);
  assert_int_equal(frame, 0x01020304u);
  assert_true(p[1] == -0.5 && q[3] == (double)(float)quat[3]);
  assert_int_equal(mocap_frame_decode(b, sizeof b - 1, &frame, p, q), -1);
  const uint8_t nan_x[4] = {0, 0, 0xC0, 0x7F};
  memcpy(b + 4, nan_x, 4);
  assert_int_equal(mocap_frame_decode(b, sizeof b, &frame, p, q), -1);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_truth_and_offset),
      cmocka_unit_test(test_noise),
      cmocka_unit_test(test_frame_datagram),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
