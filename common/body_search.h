// The body search (issue 30; the report's §5.2 "secondary GA"): an outer GA
// over body genomes (common/body_genome.h) whose fitness is the score of
// each body's inner controller search. This is its pure part: the settings,
// generation 0 and the breeding of the next generation, every draw from the
// caller's Rng. master/body_search.h runs each outer generation as an
// ordinary sweep of the ledger.
#pragma once

#include <string>
#include <vector>

#include "common/body_genome.h"
#include "common/rng.h"
#include "common/status.h"

namespace ercs {

enum class BodyOrigin { kMorphologies, kRandom };

// A sweep file's [body_search] section (docs/usage.md). Defaults are ours
// except the selection, which is the report's GA scheme (§2.3.3: roulette
// on fitness^power, elites carried unchanged).
struct BodySearchSettings {
  bool enabled = false;     // the section is present
  int population = 8;       // bodies per outer generation
  int generations = 3;      // outer generations, generation 0 included
  int elitism = 2;          // the fittest bodies carried unchanged
  double selection_power = 5;  // the report's GA
  double crossover_rate = 0.5;  // a child is a graft of two parents, else a mutant of one
  // Generation 0: the sweep's `morphologies` (padded with mutants of them
  // when fewer than `population`), or random bodies of `random_nodes` nodes.
  BodyOrigin origin = BodyOrigin::kMorphologies;
  int random_nodes = 3;
  BodyRules rules;
  // A child (not an elite) starts each task's inner search from its first
  // parent's best genes at that task (SeedGenes): its spine k, in traversal
  // order, takes the parent's spine k mod the parent's spine count. Off by
  // default (the report's §5.2 searches each body's controllers afresh).
  bool inherit_genes = false;
};

// One body of an outer generation and how it was made (its parents are
// indices into the previous generation; operators "given", "random", "elite",
// or those of MutateBody and CrossBodies, in order).
struct BodyIndividual {
  MorphologyGraph graph;  // canonical
  std::vector<std::string> operators;
  int parent_a = -1;
  int parent_b = -1;
};

// Generation 0. `given` are the sweep's morphologies (kMorphologies), each
// checked against the rules: a refusal names the body and the rule.
StatusOr<std::vector<BodyIndividual>> InitialBodies(const BodySearchSettings& settings,
                                                    const std::vector<MorphologyGraph>& given, Rng& rng);

// The next generation from `previous` and each body's fitness (higher is
// better; NaN: the body has none, it is never selected): the `elitism`
// fittest (ties: the lower index) carried, then children bred by roulette
// selection, a graft with probability crossover_rate, else a mutation. No
// body appears twice: a child equal to one already in the generation is
// mutated again (at most kMaxBodyTries times; then the generation is smaller).
std::vector<BodyIndividual> BreedBodies(const std::vector<BodyIndividual>& previous,
                                        const std::vector<double>& fitness, const BodySearchSettings& settings,
                                        Rng& rng);

// The Rng of outer generation `generation` of a search seeded `seed`.
Rng BodyGenerationRng(uint64_t seed, int generation);

}  // namespace ercs
