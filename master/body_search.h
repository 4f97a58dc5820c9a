// `ercs-master run` of a sweep file with [body_search] (issue 30): the outer
// GA over bodies (common/body_search.h), each outer generation run as an
// ordinary sweep of the ledger named "<name>.g<k>" whose morphologies are
// that generation's bodies. So leases, resume, verification, quarantine and
// cross-sweep reuse apply unchanged (an elite carried to the next generation
// keeps its seeds, experiment_seeds = "identity", and so takes its results
// from the earlier sweep instead of running again), and a resumed search
// reads its finished generations back and breeds the same bodies.
//
// A body's fitness (the stated rule): per task, the mean over replicates of
// its experiments' best fitness, divided by the largest such mean among the
// generation's bodies (when it is positive); then the mean over the tasks.
// A body with no valid result on a task has none (it is never selected).
#pragma once

#include <atomic>
#include <ostream>
#include <string>
#include <vector>

#include "common/body_search.h"
#include "common/status.h"
#include "master/sweep_board.h"
#include "master/sweep_runner.h"

namespace ercs {

// The fitness of each body from its experiments' best results: `best[e]` and
// the body and task of experiment e (the stated rule above); NaN for a body
// without a valid result on some task.
struct BodyResult {
  int body = 0;
  int task = 0;
  double best = 0;
  bool valid = false;
  std::vector<double> genes;  // the best's chromosome
};
std::vector<double> BodyFitness(int bodies, int tasks, const std::vector<BodyResult>& results);

// The seed genes of the next generation's children (inherit_genes): for
// each body that is not an elite and has a first parent, per task (index
// into `tasks`), the parent's best chromosome at that task over its
// replicates, mapped onto the child's spines by traversal order (child gene j
// takes parent gene j mod the parent's gene count). `results` are the
// parents' generation's.
std::vector<SeedGenes> InheritedGenes(const std::vector<BodyIndividual>& children,
                                      const std::vector<BodyResult>& results, const std::vector<Task>& tasks);

// Generation 0's given bodies: `base`'s morphologies as resolved, each named
// as the file writes it (what a refusal names).
std::vector<MorphologyGraph> GivenBodies(const ResolvedSweep& base);

// Runs (or resumes) the body search `base` (a resolved file with
// [body_search]) to its last outer generation.
StatusOr<RunEnd> RunBodySearch(const RunOptions& options, const ResolvedSweep& base, const std::atomic<bool>& stop,
                               std::ostream& out);

}  // namespace ercs
