// rng: splitmix64 seeding and xoshiro256** (Blackman and Vigna), written out
// with fixed-width unsigned arithmetic only, so every platform gives the same
// bits.
#include "common/check.h"
#include "common/rng.h"

#include <cmath>
#include <cstdlib>

namespace ercs {
namespace {

// One splitmix64 step: advances `state` and returns its mixed output.
uint64_t SplitMix64(uint64_t& state) {
  state += 0x9e3779b97f4a7c15ULL;
  uint64_t z = state;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

uint64_t RotateLeft(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

}  // namespace

uint64_t MixSeed(std::initializer_list<uint64_t> words) {
  // chain the words through splitmix64 so order and length both matter
  uint64_t h = 0;
  for (uint64_t w : words) {
    uint64_t state = h ^ w;
    h = SplitMix64(state);
  }
  return h;
}

Rng::Rng(uint64_t seed) {
  // the seeding recommended by the xoshiro authors: four splitmix64 outputs,
  // which are never all zero
  uint64_t state = seed;
  for (uint64_t& s : s_) s = SplitMix64(state);
}

uint64_t Rng::Next() {
  const uint64_t result = RotateLeft(s_[1] * 5, 7) * 9;
  const uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = RotateLeft(s_[3], 45);
  return result;
}

double Rng::Uniform() { return static_cast<double>(Next() >> 11) * 0x1p-53; }

double Rng::Uniform(double lo, double hi) {
  // separate statements, so no compiler fuses them into one rounding (FMA)
  const double offset = (hi - lo) * Uniform();
  const double x = lo + offset;
  // rounding can land exactly on hi; keep the interval half-open
  return (x < hi || !(lo < hi)) ? x : std::nextafter(hi, lo);
}

int Rng::UniformInt(int n) {
  ERCS_CHECK_MSG(n > 0, "UniformInt needs a positive bound");
  // reject the lowest 2^64 mod n values so every residue is equally likely
  const uint64_t range = static_cast<uint64_t>(n);
  const uint64_t reject_below = (0 - range) % range;
  uint64_t x = Next();
  while (x < reject_below) x = Next();
  return static_cast<int>(x % range);
}

}  // namespace ercs
