// search_strategy: the GA, ga-spine and CMA-ES behind one interface, and the
// replay that rebuilds a strategy's state on resume.
#include "common/search_strategy.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <string>

#include "common/check.h"
#include "common/cmaes.h"

namespace ercs {
namespace {

// The report's GA (ga) or the GA with spine operators (ga-spine); stateless.
class GaStrategy final : public SearchStrategy {
 public:
  GaStrategy(const GaSettings& ga, const GaSpineSettings* spine, int gene_count)
      : ga_(ga), spine_(spine != nullptr ? std::optional<GaSpineSettings>(*spine) : std::nullopt),
        gene_count_(gene_count) {}

  std::vector<Offspring> Propose(int generation, std::span<const Individual> previous, Rng& rng) override {
    if (generation >= ga_.generations) return {};
    if (generation == 0) return InitialPopulation(gene_count_, ga_, rng);
    if (spine_) return NextGenerationSpine(previous, ga_, *spine_, generation, rng);
    return NextGeneration(previous, ga_, rng);
  }
  bool stateful() const override { return false; }

 private:
  GaSettings ga_;
  std::optional<GaSpineSettings> spine_;
  int gene_count_;
};

// Indices best first: valid finite fitnesses descending (ties: lower index),
// then the invalid ones in index order.
std::vector<int> RankBestFirst(std::span<const Individual> generation) {
  std::vector<int> order(generation.size());
  std::iota(order.begin(), order.end(), 0);
  auto usable = [&](int i) { return generation[i].valid && std::isfinite(generation[i].fitness); };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (usable(a) != usable(b)) return usable(a);
    return usable(a) && generation[a].fitness > generation[b].fitness;
  });
  return order;
}

// CMA-ES on the genes' box [0, 1]^n: candidates are sampled in R^n and
// mirrored into the box for evaluation (ReflectIntoUnit); the update uses the
// unmirrored steps, so the search optimises the mirrored (periodic) fitness
// without a penalty. Optional IPOP restarts (Auger & Hansen 2005).
class CmaesStrategy final : public SearchStrategy {
 public:
  CmaesStrategy(const CmaesSettings& settings, bool separable, int gene_count, int64_t budget)
      : settings_(settings), n_(gene_count), budget_(budget), cma_(gene_count, settings.sigma0, separable) {}

  std::vector<Offspring> Propose(int generation, std::span<const Individual> previous, Rng& rng) override {
    if (generation == 0) {
      used_ = 0;
      lambda_ = settings_.lambda > 0 ? settings_.lambda : DefaultCmaesLambda(n_);
      cma_.Start(RandomMean(rng), lambda_);
    } else {
      ERCS_CHECK_MSG(previous.size() == steps_.size(), "CMA-ES told a generation it did not propose");
      // a generation cut short by the budget is the last one: never told
      if (static_cast<int>(previous.size()) == lambda_) Tell(previous);
      if (settings_.ipop && cma_.ShouldStop(settings_.tol_fun, settings_.tol_x)) {
        // IPOP: a fresh start with twice the population (Auger & Hansen 2005),
        // never more than the whole budget
        lambda_ = static_cast<int>(std::min<int64_t>(2 * static_cast<int64_t>(lambda_), std::max<int64_t>(budget_, 2)));
        cma_.Start(RandomMean(rng), lambda_);
      }
    }
    const int64_t left = budget_ - used_;
    if (left <= 0) return {};
    const int count = static_cast<int>(std::min<int64_t>(lambda_, left));
    steps_ = cma_.Sample(count, rng);
    used_ += count;
    std::vector<Offspring> out(static_cast<size_t>(count));
    for (int k = 0; k < count; ++k) {
      out[k].genes.resize(static_cast<size_t>(n_));
      for (int i = 0; i < n_; ++i) {
        const double x = cma_.mean()[i] + cma_.sigma() * steps_[k][i];
        out[k].genes[i] = ReflectIntoUnit(x);
      }
      out[k].origin = Origin::kSampled;
    }
    return out;
  }
  bool stateful() const override { return true; }

 private:
  // Hansen (2016), App. A: the initial mean uniformly at random in the box.
  Eigen::VectorXd RandomMean(Rng& rng) const {
    Eigen::VectorXd m(n_);
    for (int i = 0; i < n_; ++i) m[i] = rng.Uniform();
    return m;
  }

  void Tell(std::span<const Individual> previous) {
    const std::vector<int> order = RankBestFirst(previous);
    // the fitness range of the valid ones, for TolFun
    double best = 0, worst = 0;
    bool any = false;
    for (int i : order) {
      const Individual& ind = previous[i];
      if (!ind.valid || !std::isfinite(ind.fitness)) continue;
      if (!any) best = ind.fitness;
      worst = ind.fitness;
      any = true;
    }
    cma_.Tell(steps_, order, best, worst);
  }

  CmaesSettings settings_;
  int n_;
  int64_t budget_;
  Cmaes cma_;
  int lambda_ = 0;
  int64_t used_ = 0;                   // individuals proposed so far
  std::vector<Eigen::VectorXd> steps_;  // the last generation's unmirrored steps
};

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

// Generation 0's first chromosome replaced by given genes (SeedGenes).
class SeededStrategy final : public SearchStrategy {
 public:
  SeededStrategy(std::unique_ptr<SearchStrategy> inner, std::vector<double> seed)
      : inner_(std::move(inner)), seed_(std::move(seed)) {}
  std::vector<Offspring> Propose(int generation, std::span<const Individual> previous, Rng& rng) override {
    std::vector<Offspring> out = inner_->Propose(generation, previous, rng);
    if (generation == 0 && !out.empty()) out[0].genes = seed_;
    return out;
  }
  bool stateful() const override { return inner_->stateful(); }

 private:
  std::unique_ptr<SearchStrategy> inner_;
  std::vector<double> seed_;
};

}  // namespace

std::unique_ptr<SearchStrategy> MakeStrategy(const OptimizerSpec& spec, const GaSettings& ga, int gene_count,
                                             const std::vector<double>* seed) {
  if (seed != nullptr) {
    ERCS_CHECK_MSG(UsesGaOperators(spec.kind) && seed->size() == static_cast<size_t>(gene_count),
                   "seed genes need the GA and one gene per gene of the body (the sweep parser checks both)");
    return std::make_unique<SeededStrategy>(MakeStrategy(spec, ga, gene_count), *seed);
  }
  const int64_t budget = static_cast<int64_t>(ga.population) * ga.generations;
  switch (spec.kind) {
    case OptimizerKind::kGa:
      return std::make_unique<GaStrategy>(ga, nullptr, gene_count);
    case OptimizerKind::kGaSpine:
      return std::make_unique<GaStrategy>(ga, &spec.spine, gene_count);
    case OptimizerKind::kCmaes:
      return std::make_unique<CmaesStrategy>(spec.cmaes, false, gene_count, budget);
    case OptimizerKind::kSepCmaes:
      return std::make_unique<CmaesStrategy>(spec.cmaes, true, gene_count, budget);
  }
  ERCS_CHECK_MSG(false, "unknown optimizer kind");
  return nullptr;
}

Rng GenerationRng(uint64_t sweep_seed, uint64_t experiment_key, int generation) {
  return Rng(MixSeed({sweep_seed, experiment_key, static_cast<uint64_t>(generation)}));
}

Status ReplayStrategy(SearchStrategy& strategy, std::span<const std::vector<Individual>> stored,
                      const std::function<Rng(int)>& rng_of) {
  for (size_t k = 0; k < stored.size(); ++k) {
    Rng rng = rng_of(static_cast<int>(k));
    const std::span<const Individual> previous =
        k == 0 ? std::span<const Individual>() : std::span<const Individual>(stored[k - 1]);
    const std::vector<Offspring> proposed = strategy.Propose(static_cast<int>(k), previous, rng);
    const std::vector<Individual>& want = stored[k];
    if (proposed.size() != want.size()) {
      return Status::Corruption("replaying generation " + std::to_string(k) + " proposes " +
                                std::to_string(proposed.size()) + " chromosomes, the ledger holds " +
                                std::to_string(want.size()));
    }
    for (size_t i = 0; i < want.size(); ++i) {
      if (!SameBits(proposed[i].genes, want[i].genes)) {
        return Status::Corruption("replaying generation " + std::to_string(k) + " does not reproduce individual " +
                                  std::to_string(i) + " of the ledger (written by another build or other settings?)");
      }
    }
  }
  return OkStatus();
}

std::optional<int> FirstDivergentGeneration(SearchStrategy& strategy,
                                            std::span<const std::vector<Individual>> scored,
                                            std::span<const std::vector<Offspring>> proposed,
                                            const std::function<Rng(int)>& rng_of) {
  ERCS_CHECK(scored.size() == proposed.size());
  for (size_t k = 0; k < proposed.size(); ++k) {
    Rng rng = rng_of(static_cast<int>(k));
    const std::span<const Individual> previous =
        k == 0 ? std::span<const Individual>() : std::span<const Individual>(scored[k - 1]);
    const std::vector<Offspring> now = strategy.Propose(static_cast<int>(k), previous, rng);
    const std::vector<Offspring>& want = proposed[k];
    bool same = now.size() == want.size();
    for (size_t i = 0; same && i < want.size(); ++i) {
      same = SameBits(now[i].genes, want[i].genes) && now[i].origin == want[i].origin &&
             now[i].parent_a == want[i].parent_a && now[i].parent_b == want[i].parent_b;
    }
    if (!same) return static_cast<int>(k);
  }
  return std::nullopt;
}

}  // namespace ercs
