// A small, portable random generator (splitmix64 seeding, xoshiro256**),
// identical on every platform and standard library, so that the same seeds
// give the same sweep anywhere. Never global: each user owns one.
#pragma once

#include <cstdint>
#include <initializer_list>

namespace ercs {

// Mixes a list of 64-bit words (sweep seed, experiment, generation, ...) into
// one seed; different lists give unrelated streams.
uint64_t MixSeed(std::initializer_list<uint64_t> words);

class Rng {
 public:
  explicit Rng(uint64_t seed);
  uint64_t Next();
  double Uniform();                    // [0, 1), 53 random bits
  double Uniform(double lo, double hi);  // [lo, hi)
  int UniformInt(int n);               // [0, n), n > 0, unbiased

 private:
  uint64_t s_[4];
};

}  // namespace ercs
