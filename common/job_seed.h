// The seed of an evaluation job, as the master hands it to workers and as a
// replay recomputes it from the ledger. Pure and header-only.
#pragma once

#include <cstdint>

#include "common/rng.h"

namespace ercs {

// `generation` is the generation that first needed the job (JobRecord::
// generation): elites re-use their first job, and with it its seed.
inline uint64_t JobSeed(uint64_t sweep_seed, uint64_t experiment_key, int generation) {
  constexpr uint64_t kSalt = 0x6a6f62ULL;  // "job"
  return MixSeed({sweep_seed, experiment_key, static_cast<uint64_t>(generation), kSalt});
}

}  // namespace ercs
