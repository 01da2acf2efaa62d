#include "fw_rng.h"

#include <math.h>

#define FW_RNG_GOLDEN 0x9e3779b97f4a7c15ull
#define FW_TWO_PI 6.28318530717958647692
#define FW_TWO_POW_M53 (1.0 / 9007199254740992.0)

/* SplitMix64's output function (Steele, Lea, Flood 2014): bijective, full avalanche. */
static uint64_t splitmix64_mix(uint64_t x) {
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

static uint64_t absorb(uint64_t h, uint64_t field) {
  return splitmix64_mix(h + field + FW_RNG_GOLDEN);
}

uint64_t fw_rng_bits(const fw_rng_key *key, uint32_t index) {
  uint64_t h = absorb(0, key->seed);
  h = absorb(h, ((uint64_t)key->vehicle << 32) | key->stream);
  h = absorb(h, key->tick);
  return absorb(h, index);
}

double fw_rng_uniform(const fw_rng_key *key, uint32_t index) {
  return (double)(fw_rng_bits(key, index) >> 11) * FW_TWO_POW_M53;
}

double fw_rng_gaussian(const fw_rng_key *key, uint32_t index) {
  /* u1 in (0, 1] so the logarithm is finite */
  const double u1 = (double)((fw_rng_bits(key, 2u * index) >> 11) + 1u) * FW_TWO_POW_M53;
  const double u2 = fw_rng_uniform(key, 2u * index + 1u);
  return sqrt(-2.0 * log(u1)) * cos(FW_TWO_PI * u2);
}
