// The seed key of a stored experiment: what its random streams (its jobs'
// seeds, its training scenarios' draws) derive from. One function so that the
// master, the panel, replay and the benchmarks cannot key a stored
// experiment differently (replay --panel once used the index where the panel
// used the key).
#pragma once

#include <cstdint>

#include "common/sweep_config.h"
#include "db/ledger.h"

namespace ercs {

inline uint64_t StoredSeedKey(ExperimentSeeds seeds, const ExperimentRecord& e) {
  return ExperimentSeedKey(seeds, e.index, e.morphology, e.task, e.optimizer, e.replicate);
}

}  // namespace ercs
