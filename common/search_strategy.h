// SearchStrategy: what proposes an experiment's chromosomes, generation by
// generation (the GA, ga-spine, CMA-ES; common/optimizer.h). Pure, no I/O.
//
// Propose(g, previous, rng) returns generation g from generation g-1's genes
// and fitnesses (as stored) and the generation's Rng
// (Rng(MixSeed({sweep seed, experiment, g})), docs/ga.md); a stateful
// strategy (CMA-ES: mean, step size, covariance, paths) also depends on its
// earlier calls. Nothing else enters, so a resumed master rebuilds the state
// by replaying generations 0..g from the ledger and the sweep seed
// (ReplayStrategy) and results stay independent of workers, arrival order,
// crashes and resumes. One object per experiment; not thread-safe.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "common/ga.h"
#include "common/optimizer.h"
#include "common/rng.h"
#include "common/status.h"

namespace ercs {

class SearchStrategy {
 public:
  virtual ~SearchStrategy() = default;

  // Generation `generation`'s chromosomes; `previous` is generation-1 in
  // index order with its fitnesses (empty for generation 0). On a stateful
  // strategy the calls must come for 0, 1, 2, ... in turn. An empty result
  // means the experiment's budget is spent: it is finished.
  virtual std::vector<Offspring> Propose(int generation, std::span<const Individual> previous, Rng& rng) = 0;

  // Whether Propose depends on earlier calls (then a resume must replay).
  virtual bool stateful() const = 0;
};

// The strategy of one experiment with `gene_count` genes. Every optimizer
// gets the same budget, ga.population x ga.generations individuals: the GA
// and ga-spine as ga.generations generations of ga.population; CMA-ES as
// generations of lambda, the last one cut short to end on the budget.
// With `seed` (SeedGenes, GA and ga-spine only), generation 0's first
// chromosome is `seed` instead of a random one (its origin stays initial);
// nothing else changes.
std::unique_ptr<SearchStrategy> MakeStrategy(const OptimizerSpec& spec, const GaSettings& ga, int gene_count,
                                             const std::vector<double>* seed = nullptr);

// The Rng of one generation of one experiment (docs/ga.md, "Seeding").
Rng GenerationRng(uint64_t sweep_seed, uint64_t experiment_key, int generation);

// Rebuilds a fresh strategy's state after the stored generations
// 0..stored.size()-1: calls Propose(k, stored[k-1], rng_of(k)) for each k and
// checks that it proposes stored[k]'s genes bit for bit, so that the next
// call is Propose(stored.size(), stored.back(), ...). A mismatch is
// Corruption naming the generation and index (the ledger was written by
// another build or other settings); nothing else can fail.
Status ReplayStrategy(SearchStrategy& strategy, std::span<const std::vector<Individual>> stored,
                      const std::function<Rng(int)>& rng_of);

// The first generation k that a fresh strategy, replayed as ReplayStrategy
// does from `scored` (generation k-1 with the fitnesses it has now), does not
// propose exactly as `proposed[k]` holds it (genes bit for bit, origin and
// parents); nullopt if it proposes every one so. What a corrected result
// changes: generations 0..k-1 stand, k and later must be bred again.
// `scored` and `proposed` have one entry per stored generation.
std::optional<int> FirstDivergentGeneration(SearchStrategy& strategy,
                                            std::span<const std::vector<Individual>> scored,
                                            std::span<const std::vector<Offspring>> proposed,
                                            const std::function<Rng(int)>& rng_of);

}  // namespace ercs
