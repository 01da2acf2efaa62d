#include "fw_lpf2p.h"

#include <math.h>

#define FW_PI 3.14159265358979323846

int fw_lpf2p_design(double sample_hz, double cutoff_hz, fw_lpf2p_coeffs *c) {
  if (!(cutoff_hz > 0.0) || !(sample_hz > 2.0 * cutoff_hz)) return -1;
  const double omega = tan(FW_PI * cutoff_hz / sample_hz);
  const double two_cos = 2.0 * cos(FW_PI / 4.0); /* 1/Q = sqrt 2 */
  const double scale = 1.0 + two_cos * omega + omega * omega;
  c->b0 = omega * omega / scale;
  c->b1 = 2.0 * c->b0;
  c->b2 = c->b0;
  c->a1 = 2.0 * (omega * omega - 1.0) / scale;
  c->a2 = (1.0 - two_cos * omega + omega * omega) / scale;
  return 0;
}

void fw_lpf2p_clear(fw_lpf2p_state *s) {
  s->d1 = s->d2 = 0.0;
}

void fw_lpf2p_preload(const fw_lpf2p_coeffs *c, fw_lpf2p_state *s, double x) {
  /* in steady state w = x / (1 + a1 + a2) = x / (b0 + b1 + b2), since the DC gain is 1 */
  const double w = x / (c->b0 + c->b1 + c->b2);
  s->d1 = s->d2 = w;
}

double fw_lpf2p_apply(const fw_lpf2p_coeffs *c, fw_lpf2p_state *s, double x) {
  double w = x - c->a1 * s->d1 - c->a2 * s->d2;
  if (!isfinite(w)) w = x; /* the firmware's guard against a poisoned delay line */
  const double y = c->b0 * w + c->b1 * s->d1 + c->b2 * s->d2;
  s->d2 = s->d1;
  s->d1 = w;
  return y;
}
