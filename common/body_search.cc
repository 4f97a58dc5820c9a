#include "common/body_search.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>

#include "common/ga.h"

namespace ercs {
namespace {

// Adds `body` unless its text is taken; true if added.
bool AddUnique(std::vector<BodyIndividual>& out, std::set<std::string>& texts, BodyIndividual body) {
  if (!texts.insert(FormatMorphology(body.graph)).second) return false;
  out.push_back(std::move(body));
  return true;
}

}  // namespace

Rng BodyGenerationRng(uint64_t seed, int generation) {
  constexpr uint64_t kSalt = 0x626f6479ULL;  // "body"
  return Rng(MixSeed({seed, kSalt, static_cast<uint64_t>(generation)}));
}

StatusOr<std::vector<BodyIndividual>> InitialBodies(const BodySearchSettings& settings,
                                                    const std::vector<MorphologyGraph>& given, Rng& rng) {
  std::vector<BodyIndividual> out;
  std::set<std::string> texts;
  if (settings.origin == BodyOrigin::kRandom) {
    for (int tries = 0; static_cast<int>(out.size()) < settings.population && tries < 16 * settings.population;
         ++tries) {
      StatusOr<MorphologyGraph> body = RandomBody(settings.random_nodes, settings.rules, rng);
      if (!body.ok()) return body.status();
      AddUnique(out, texts, BodyIndividual{*body, {"random"}, -1, -1});
    }
    return out;
  }
  for (size_t i = 0; i < given.size() && static_cast<int>(out.size()) < settings.population; ++i) {
    const MorphologyGraph body = CanonicalBody(given[i]);
    if (Status s = CheckBody(body, settings.rules, given[i].name); !s.ok()) return s;
    AddUnique(out, texts, BodyIndividual{body, {"given " + given[i].name}, -1, -1});
  }
  if (out.empty()) return Status::InvalidArgument("body search: no morphology to start from");
  // fewer than the population: mutants of the given ones, in turn
  const size_t given_count = out.size();
  for (int tries = 0; static_cast<int>(out.size()) < settings.population && tries < 16 * settings.population;
       ++tries) {
    const int parent = tries % static_cast<int>(given_count);
    BodyChild child = MutateBody(out[static_cast<size_t>(parent)].graph, settings.rules, rng);
    AddUnique(out, texts, BodyIndividual{child.graph, child.operators, parent, -1});
  }
  return out;
}

std::vector<BodyIndividual> BreedBodies(const std::vector<BodyIndividual>& previous,
                                        const std::vector<double>& fitness, const BodySearchSettings& settings,
                                        Rng& rng) {
  std::vector<Individual> scored;
  for (size_t i = 0; i < previous.size(); ++i) {
    const double f = i < fitness.size() ? fitness[i] : NAN;
    scored.push_back(Individual{{}, std::isfinite(f) ? f : 0.0, std::isfinite(f)});
  }
  std::vector<int> order(previous.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (scored[a].valid != scored[b].valid) return scored[a].valid;
    return scored[a].fitness > scored[b].fitness;
  });
  std::vector<BodyIndividual> out;
  std::set<std::string> texts;
  for (int k = 0; k < settings.elitism && k < static_cast<int>(order.size()); ++k) {
    const int i = order[static_cast<size_t>(k)];
    if (!scored[i].valid) break;
    AddUnique(out, texts, BodyIndividual{previous[static_cast<size_t>(i)].graph, {"elite"}, i, -1});
  }
  const std::vector<double> weights = SelectionWeights(scored, settings.selection_power);
  for (int tries = 0; static_cast<int>(out.size()) < settings.population && tries < 16 * settings.population;
       ++tries) {
    const int a = SpinRoulette(weights, rng);
    BodyChild child;
    if (rng.Uniform() < settings.crossover_rate) {
      const int b = SpinRoulette(weights, rng);
      child = CrossBodies(previous[static_cast<size_t>(a)].graph, previous[static_cast<size_t>(b)].graph,
                          settings.rules, rng);
      child.parent_a = a;
      child.parent_b = child.parent_b < 0 ? -1 : b;
    } else {
      child = MutateBody(previous[static_cast<size_t>(a)].graph, settings.rules, rng);
      child.parent_a = a;
    }
    // a child that is already there is mutated again
    for (int again = 0; again < kMaxBodyTries && texts.count(FormatMorphology(child.graph)) != 0; ++again) {
      BodyChild more = MutateBody(child.graph, settings.rules, rng);
      child.graph = std::move(more.graph);
      child.operators.insert(child.operators.end(), more.operators.begin(), more.operators.end());
    }
    AddUnique(out, texts, BodyIndividual{child.graph, child.operators, child.parent_a, child.parent_b});
  }
  return out;
}

}  // namespace ercs
