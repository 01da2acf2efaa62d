/* fw_lpf2p: the firmware's second-order low-pass biquad (docs/model/cf2-firmware.md 2.3).
 *
 * Butterworth (Q = 1/sqrt 2) designed by the bilinear transform with prewarping:
 *   W = tan(pi fc / fs), c = 1 + 2 cos(pi/4) W + W^2
 *   b0 = W^2 / c, b1 = 2 b0, b2 = b0, a1 = 2 (W^2 - 1) / c, a2 = (1 - 2 cos(pi/4) W + W^2) / c
 * run in Direct Form II with two delay states (d1, d2), both 0 at start:
 *   w = x - a1 d1 - a2 d2 (w = x when that is not finite); y = b0 w + b1 d1 + b2 d2. */
#ifndef FW_LPF2P_H
#define FW_LPF2P_H

typedef struct {
  double b0, b1, b2; /* numerator */
  double a1, a2;     /* denominator (a0 = 1) */
} fw_lpf2p_coeffs;

typedef struct {
  double d1, d2; /* Direct Form II delay line */
} fw_lpf2p_state;

/* Designs the filter for sample_hz and cutoff_hz. Returns 0, or -1 and leaves c untouched when
 * cutoff_hz <= 0 (the firmware then keeps the old coefficients) or the cutoff is not below the
 * Nyquist frequency. */
int fw_lpf2p_design(double sample_hz, double cutoff_hz, fw_lpf2p_coeffs *c);

/* Zeroes the delay line (the IMU filters start like this). */
void fw_lpf2p_clear(fw_lpf2p_state *s);

/* Preloads the delay line so that a constant input x is passed at once (lpf2pReset). */
void fw_lpf2p_preload(const fw_lpf2p_coeffs *c, fw_lpf2p_state *s, double x);

/* One sample in, one sample out. */
double fw_lpf2p_apply(const fw_lpf2p_coeffs *c, fw_lpf2p_state *s, double x);

#endif
