#include "common/verification.h"

#include <bit>
#include <cmath>

#include "common/rng.h"

namespace ercs {

bool SelectedForVerification(uint64_t seed, int experiment, int generation, std::span<const double> genes,
                             double fraction) {
  if (!(fraction > 0)) return false;
  if (fraction >= 1) return true;
  // a salt of its own, so that the choice is independent of the job's seed
  constexpr uint64_t kSalt = 0x7665726966790000ULL;  // "verify"
  uint64_t h = MixSeed({seed, static_cast<uint64_t>(experiment), static_cast<uint64_t>(generation), kSalt});
  for (double g : genes) h = MixSeed({h, std::bit_cast<uint64_t>(g)});
  // fraction * 2^64, compared in the top 53 bits (exact in a double)
  const double threshold = std::ldexp(fraction, 53);
  return static_cast<double>(h >> 11) < threshold;
}

}  // namespace ercs
