// SearchStrategy: the GA strategy is today's GA draw for draw; a stateful
// strategy's replay rebuilds it bit for bit and refuses a ledger it cannot
// reproduce.
#include "common/search_strategy.h"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

namespace ercs {
namespace {

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// A cheap deterministic fitness: higher for genes near 0.7.
double Score(const std::vector<double>& genes) {
  double s = 0;
  for (double g : genes) s -= (g - 0.7) * (g - 0.7);
  return s;
}

// Generations 0..count-1 of `s`, scored by Score, as the master stores them.
std::vector<std::vector<Individual>> RunGenerations(SearchStrategy& s, int count, uint64_t seed, int experiment) {
  std::vector<std::vector<Individual>> out;
  for (int g = 0; g < count; ++g) {
    Rng rng = GenerationRng(seed, experiment, g);
    const std::vector<Individual> none;
    std::vector<Offspring> next = s.Propose(g, g == 0 ? none : out.back(), rng);
    if (next.empty()) break;
    std::vector<Individual> scored;
    for (Offspring& o : next) {
      const double f = Score(o.genes);
      scored.push_back(Individual{std::move(o.genes), f, true});
    }
    out.push_back(std::move(scored));
  }
  return out;
}

TEST(GaStrategy, IsTodaysGaDrawForDraw) {
  GaSettings ga;
  ga.population = 12;
  ga.generations = 4;
  ga.elitism = 2;
  std::unique_ptr<SearchStrategy> s = MakeStrategy(OptimizerSpec{}, ga, 8);
  EXPECT_FALSE(s->stateful());
  const std::vector<std::vector<Individual>> run = RunGenerations(*s, 10, 42, 3);
  ASSERT_EQ(run.size(), 4u);  // then the budget is spent
  // the master's recipe before strategies existed (docs/ga.md, "Seeding")
  std::vector<Individual> previous;
  for (int g = 0; g < 4; ++g) {
    Rng rng(MixSeed({42, 3, static_cast<uint64_t>(g)}));
    const std::vector<Offspring> want = g == 0 ? InitialPopulation(8, ga, rng) : NextGeneration(previous, ga, rng);
    ASSERT_EQ(want.size(), run[g].size());
    for (size_t i = 0; i < want.size(); ++i) EXPECT_TRUE(SameBits(want[i].genes, run[g][i].genes));
    previous = run[g];
  }
}

TEST(GaStrategy, SeedGenesReplaceOnlyTheFirstChromosomeOfGenerationZero) {
  GaSettings ga;
  ga.population = 6;
  ga.generations = 3;
  ga.elitism = 1;
  const std::vector<double> seed = {0.7, 0.7, 0.7, 0.7};  // Score's best: the elite
  std::unique_ptr<SearchStrategy> plain = MakeStrategy(OptimizerSpec{}, ga, 4);
  std::unique_ptr<SearchStrategy> seeded = MakeStrategy(OptimizerSpec{}, ga, 4, &seed);
  const auto a = RunGenerations(*plain, 3, 9, 1);
  const auto b = RunGenerations(*seeded, 3, 9, 1);
  ASSERT_EQ(b.size(), 3u);
  EXPECT_TRUE(SameBits(b[0][0].genes, seed));
  for (size_t i = 1; i < a[0].size(); ++i) EXPECT_TRUE(SameBits(a[0][i].genes, b[0][i].genes)) << i;
  // the seed is the elite and is bred from: later generations differ
  bool differs = false;
  for (size_t i = 0; i < a[2].size(); ++i) differs = differs || !SameBits(a[2][i].genes, b[2][i].genes);
  EXPECT_TRUE(differs);
  // a resume replays a seeded experiment as it ran
  std::unique_ptr<SearchStrategy> again = MakeStrategy(OptimizerSpec{}, ga, 4, &seed);
  EXPECT_TRUE(ReplayStrategy(*again, b, [](int g) { return GenerationRng(9, 1, g); }).ok());
}

TEST(GaSpineStrategy, IsStatelessAndSpendsTheGenerations) {
  GaSettings ga;
  ga.population = 10;
  ga.generations = 3;
  ga.elitism = 1;
  std::unique_ptr<SearchStrategy> s = MakeStrategy(OptimizerSpec{OptimizerKind::kGaSpine, {}, {}}, ga, 12);
  EXPECT_FALSE(s->stateful());
  EXPECT_EQ(RunGenerations(*s, 10, 1, 0).size(), 3u);
}

class ReplayTest : public ::testing::TestWithParam<OptimizerKind> {};

TEST_P(ReplayTest, RebuildsTheStateSoTheNextGenerationIsIdentical) {
  GaSettings ga;
  ga.population = 10;
  ga.generations = 12;
  ga.elitism = 2;
  const OptimizerSpec spec{GetParam(), {}, {}};
  std::unique_ptr<SearchStrategy> first = MakeStrategy(spec, ga, 8);
  const std::vector<std::vector<Individual>> run = RunGenerations(*first, 8, 11, 2);
  ASSERT_EQ(run.size(), 8u);

  // a resumed master: a fresh object replays generations 0..5, then proposes 6
  std::unique_ptr<SearchStrategy> resumed = MakeStrategy(spec, ga, 8);
  const std::vector<std::vector<Individual>> stored(run.begin(), run.begin() + 6);
  ASSERT_TRUE(ReplayStrategy(*resumed, stored, [](int k) { return GenerationRng(11, 2, k); }).ok());
  Rng rng = GenerationRng(11, 2, 6);
  const std::vector<Offspring> next = resumed->Propose(6, run[5], rng);
  ASSERT_EQ(next.size(), run[6].size());
  for (size_t i = 0; i < next.size(); ++i) EXPECT_TRUE(SameBits(next[i].genes, run[6][i].genes)) << i;
}

TEST_P(ReplayTest, RefusesALedgerItCannotReproduce) {
  GaSettings ga;
  ga.population = 10;
  ga.generations = 12;
  const OptimizerSpec spec{GetParam(), {}, {}};
  std::unique_ptr<SearchStrategy> first = MakeStrategy(spec, ga, 8);
  std::vector<std::vector<Individual>> run = RunGenerations(*first, 4, 11, 2);
  run[2][3].genes[1] = 0.123;  // e.g. written with another seed or build
  std::unique_ptr<SearchStrategy> resumed = MakeStrategy(spec, ga, 8);
  const Status s = ReplayStrategy(*resumed, run, [](int k) { return GenerationRng(11, 2, k); });
  EXPECT_TRUE(s.IsCorruption());
  EXPECT_EQ(s.message(),
            "replaying generation 2 does not reproduce individual 3 of the ledger (written by another build or other "
            "settings?)");
}

INSTANTIATE_TEST_SUITE_P(EveryOptimizer, ReplayTest,
                         ::testing::Values(OptimizerKind::kGa, OptimizerKind::kGaSpine, OptimizerKind::kCmaes,
                                           OptimizerKind::kSepCmaes),
                         [](const auto& info) {
                           return std::string(info.param == OptimizerKind::kGa        ? "Ga"
                                              : info.param == OptimizerKind::kGaSpine ? "GaSpine"
                                              : info.param == OptimizerKind::kCmaes   ? "Cmaes"
                                                                                      : "SepCmaes");
                         });

TEST(CmaesStrategy, TwoObjectsGiveTheSameBits) {
  GaSettings ga;
  ga.population = 10;
  ga.generations = 30;
  const OptimizerSpec spec{OptimizerKind::kCmaes, {}, {}};
  std::unique_ptr<SearchStrategy> a = MakeStrategy(spec, ga, 20);
  std::unique_ptr<SearchStrategy> b = MakeStrategy(spec, ga, 20);
  const auto ra = RunGenerations(*a, 30, 4, 0), rb = RunGenerations(*b, 30, 4, 0);
  ASSERT_EQ(ra.size(), rb.size());
  for (size_t g = 0; g < ra.size(); ++g)
    for (size_t i = 0; i < ra[g].size(); ++i) EXPECT_TRUE(SameBits(ra[g][i].genes, rb[g][i].genes));
}

TEST(CmaesStrategy, SamplesAreMarkedSampledWithoutParents) {
  GaSettings ga;
  std::unique_ptr<SearchStrategy> s = MakeStrategy(OptimizerSpec{OptimizerKind::kCmaes, {}, {}}, ga, 4);
  EXPECT_TRUE(s->stateful());
  Rng rng = GenerationRng(1, 0, 0);
  for (const Offspring& o : s->Propose(0, {}, rng)) {
    EXPECT_EQ(o.origin, Origin::kSampled);
    EXPECT_EQ(o.parent_a, -1);
    EXPECT_EQ(o.parent_b, -1);
  }
}

}  // namespace
}  // namespace ercs
