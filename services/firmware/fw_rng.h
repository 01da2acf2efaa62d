/* fw_rng: counter-based random numbers, a pure function of the key (no state, no globals).
 *
 * A draw is identified by (seed, vehicle, stream, tick, index): the same key always gives the
 * same number, whatever else ran before, in whichever process or order. That keeps noisy runs
 * reproducible per seed and independent of scheduling (fused or distributed, any vehicle count).
 *
 * Bits: the key's fields are absorbed one by one, each through the SplitMix64 finaliser
 * (x = mix(x + field + golden)), which is a bijection of 64-bit words with full avalanche; the
 * golden-ratio increment keeps an all-zero key away from the finaliser's fixed point 0.
 * Uniform: the top 53 bits scaled to [0, 1). Gaussian: Box-Muller on two uniforms drawn with
 * indices 2i and 2i + 1. */
#ifndef FW_RNG_H
#define FW_RNG_H

#include <stdint.h>

/* Independent noise streams of one vehicle. */
typedef enum {
  FW_RNG_STREAM_GYRO = 1,
  FW_RNG_STREAM_ACCEL = 2,
  FW_RNG_STREAM_MOCAP = 3 /* the motion-capture sensor (services/mocap) */
} fw_rng_stream;

typedef struct {
  uint64_t seed;    /* the run's seed */
  uint32_t vehicle; /* vehicle index */
  uint32_t stream;  /* fw_rng_stream: which sensor */
  uint64_t tick;    /* sample counter of that sensor */
} fw_rng_key;

/* 64 random bits for draw number index under key. */
uint64_t fw_rng_bits(const fw_rng_key *key, uint32_t index);

/* Uniform in [0, 1). */
double fw_rng_uniform(const fw_rng_key *key, uint32_t index);

/* Standard normal (mean 0, standard deviation 1); uses draws 2 index and 2 index + 1. */
double fw_rng_gaussian(const fw_rng_key *key, uint32_t index);

#endif
