// Growing a stored sweep: which changes of a sweep file continue it, and
// where its stored experiments go (docs/usage.md, "Extending a sweep").
//
// A file continues a stored sweep of the same name when it differs only by
// larger `ga.generations` or `replicates`, or by morphologies or tasks
// appended to the ends of their lists. Generation g never depends on how many
// generations follow, so the stored generations are those a fresh run of the
// larger file would make, provided each stored experiment keeps its seeds:
// with experiment_seeds = "index" a stored experiment must keep its position
// (only generations and appended morphologies qualify); with "identity" its
// seeds follow it to its new position. Pure: no I/O; thread-compatible.
#pragma once

#include <string>
#include <vector>

#include "common/status.h"
#include "common/sweep_config.h"
#include "master/sweep_board.h"

namespace ercs {

struct SweepExtension {
  std::vector<int> new_index;         // per stored experiment (the stored file's ExpandExperiments order)
  std::vector<ExperimentSpec> added;  // the file's experiments that are not stored, in its order
  bool more_generations = false;
  std::string summary;                // "generations 3 -> 5, replicates 1 -> 2"
};

// `stored` is the stored sweep's file as parsed and `stored_texts` the
// canonical text of each of its morphology entries, as stored. Errors:
// InvalidArgument naming the first difference that is not growth, or why
// this growth cannot continue the sweep.
StatusOr<SweepExtension> PlanExtension(const SweepConfig& stored, const std::vector<std::string>& stored_texts,
                                       const ResolvedSweep& now);

}  // namespace ercs
