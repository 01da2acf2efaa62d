/* chain_model: the arithmetic of the synthetic multi-rate test chain, shared by the test
 * participants (one process each, over DDS) and the single-process reference.
 *
 *   chain_a 240 Hz: a(t+P) = g*a + (1-g)*d + bias     (state-like: output one period ahead)
 *   chain_b 100 Hz: b = 2*a + (index mod 7)
 *   chain_c  48 Hz: c = b - a/2
 *   chain_d  50 Hz: d = c/10 + 1                        (feeds back into chain_a)
 */
#ifndef CHAIN_MODEL_H
#define CHAIN_MODEL_H

#include <stdint.h>

static inline double chain_a_next(double a, double d, double gain, double bias) {
  return gain * a + (1.0 - gain) * d + bias;
}
static inline double chain_b(double a, int64_t index) {
  return 2.0 * a + (double)(index % 7);
}
static inline double chain_c(double b, double a) {
  return b - 0.5 * a;
}
static inline double chain_d(double c) {
  return c / 10.0 + 1.0;
}

#endif
