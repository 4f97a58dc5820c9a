#include "common/ga.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "common/genes.h"
#include "common/rng.h"

namespace ercs {
namespace {

Individual Ind(std::vector<double> genes, double fitness, bool valid = true) {
  return Individual{std::move(genes), fitness, valid};
}

// A previous generation of `n` random 8-gene chromosomes with fitness = index.
std::vector<Individual> RankedPopulation(int n, uint64_t seed) {
  Rng rng(seed);
  GaSettings s;
  s.population = n;
  std::vector<Individual> out;
  for (Offspring& o : InitialPopulation(8, s, rng)) {
    out.push_back(Ind(std::move(o.genes), static_cast<double>(out.size())));
  }
  return out;
}

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(InitialPopulation, DrawsEveryGeneInsideItsDomain) {
  Rng rng(1);
  GaSettings s;
  const std::vector<Offspring> pop = InitialPopulation(12, s, rng);
  ASSERT_EQ(pop.size(), 50u);
  for (const Offspring& o : pop) {
    ASSERT_EQ(o.genes.size(), 12u);
    EXPECT_EQ(o.origin, Origin::kInitial);
    EXPECT_EQ(o.parent_a, -1);
    EXPECT_EQ(o.parent_b, -1);
    EXPECT_TRUE(ValidateGenes(o.genes, 3).ok());
    for (double g : o.genes) EXPECT_LT(g, 1.0);
  }
}

TEST(InitialPopulation, MatchesPinnedFirstGenesForSweepSeed) {
  // Uniform(0, 1) of the first two draws of Rng(MixSeed({2009, 0, 0})),
  // computed once with the reference implementation (see rng_test.cc)
  Rng rng(MixSeed({2009, 0, 0}));
  const std::vector<Offspring> pop = InitialPopulation(8, GaSettings{}, rng);
  EXPECT_EQ(pop[0].genes[0], 0x1.63218e5199ce0p-5);
  EXPECT_EQ(pop[0].genes[1], 0x1.9521bef1c52aap-2);
}

TEST(SelectionWeights, RaisesNonNegativeFitnessToThePower) {
  const std::vector<Individual> pop = {Ind({}, 2), Ind({}, 1), Ind({}, 0), Ind({}, 3, false)};
  EXPECT_EQ(SelectionWeights(pop, 5), (std::vector<double>{32, 1, 0, 0}));
  EXPECT_EQ(SelectionWeights(pop, 1), (std::vector<double>{2, 1, 0, 0}));
}

TEST(SelectionWeights, ShiftsNegativeFitnessSoTheWorstValidWeighsZero) {
  // the invalid -10 must not move the shift
  const std::vector<Individual> pop = {Ind({}, -2), Ind({}, -1), Ind({}, 1), Ind({}, -10, false)};
  EXPECT_EQ(SelectionWeights(pop, 5), (std::vector<double>{0, 1, 243, 0}));
}

TEST(SelectionWeights, TreatsNonFiniteFitnessAsInvalid) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<Individual> pop = {Ind({}, 2), Ind({}, nan), Ind({}, inf), Ind({}, 1)};
  EXPECT_EQ(SelectionWeights(pop, 2), (std::vector<double>{4, 0, 0, 1}));
}

TEST(SelectionWeights, IsUniformOverValidWhenAllWeightsAreZero) {
  const std::vector<Individual> equal_negative = {Ind({}, -1), Ind({}, -1), Ind({}, 5, false)};
  EXPECT_EQ(SelectionWeights(equal_negative, 5), (std::vector<double>{1, 1, 0}));
  const std::vector<Individual> zeros = {Ind({}, 0), Ind({}, 7, false), Ind({}, 0)};
  EXPECT_EQ(SelectionWeights(zeros, 5), (std::vector<double>{1, 0, 1}));
}

TEST(SelectionWeights, IsUniformOverAllWhenNoneIsValid) {
  const std::vector<Individual> pop = {Ind({}, 1, false), Ind({}, 2, false)};
  EXPECT_EQ(SelectionWeights(pop, 5), (std::vector<double>{1, 1}));
}

TEST(SelectionWeights, RescalesInsteadOfOverflowing) {
  const std::vector<Individual> pop = {Ind({}, 1e200), Ind({}, 5e199)};
  const std::vector<double> w = SelectionWeights(pop, 5);
  EXPECT_DOUBLE_EQ(w[0], 1.0);
  EXPECT_DOUBLE_EQ(w[1], 1.0 / 32);
}

TEST(SpinRoulette, FrequenciesFollowWeights) {
  // fixed seed, so deterministic; 0.01 is more than 6 standard deviations
  Rng rng(12345);
  const std::vector<double> weights = {1, 2, 3, 4, 0};
  std::vector<int> counts(weights.size(), 0);
  const int spins = 100000;
  for (int i = 0; i < spins; ++i) ++counts[SpinRoulette(weights, rng)];
  for (size_t i = 0; i < 4; ++i) EXPECT_NEAR(counts[i] / double(spins), weights[i] / 10, 0.01) << i;
  EXPECT_EQ(counts[4], 0);
}

TEST(SpinRoulette, NeverPicksZeroWeight) {
  Rng rng(7);
  const std::vector<double> weights = {0, 1, 0, 0};
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(SpinRoulette(weights, rng), 1);
}

TEST(SpinRoulette, PowerFiveConcentratesOnTheFittest) {
  // the report's pressure: fitness 2 against 1 is picked 32 times as often
  const std::vector<Individual> pop = {Ind({}, 1), Ind({}, 2)};
  const std::vector<double> w = SelectionWeights(pop, 5);
  Rng rng(99);
  int fittest = 0;
  const int spins = 33000;
  for (int i = 0; i < spins; ++i) fittest += SpinRoulette(w, rng) == 1;
  EXPECT_NEAR(fittest / double(spins), 32.0 / 33, 0.01);
}

TEST(Mutate, MovesAboutHalfTheGenesWithinTenPercentInsideDomain) {
  Rng rng(2024);
  GaSettings s;
  s.population = 1000;
  const std::vector<Offspring> pop = InitialPopulation(8, s, rng);
  int mutated = 0;
  int total = 0;
  for (const Offspring& o : pop) {
    std::vector<double> g = o.genes;
    Mutate(g, 0.5, 0.1, rng);
    for (size_t i = 0; i < g.size(); ++i) {
      ++total;
      mutated += g[i] != o.genes[i];
      EXPECT_LE(std::abs(g[i] - o.genes[i]), 0.1 * o.genes[i] * (1 + 1e-12)) << i;
      EXPECT_GE(g[i], 0.0);
      EXPECT_LE(g[i], 1.0);
    }
  }
  // 8000 genes, standard deviation about 0.0056
  EXPECT_NEAR(mutated / double(total), 0.5, 0.03);
}

TEST(Mutate, ClampsIntoDomain) {
  Rng rng(3);
  for (int i = 0; i < 1000; ++i) {
    std::vector<double> g = {0.99, 0.999, 1.0, 0.995};
    Mutate(g, 1.0, 0.1, rng);
    for (double x : g) {
      ASSERT_LE(x, 1.0);
      ASSERT_GE(x, 0.891 * (1 - 1e-12));
    }
  }
}

TEST(Mutate, RateZeroChangesNothingAndZeroGenesStayZero) {
  Rng rng(4);
  std::vector<double> g = {0.3, 0.4, 0.5, 0.6};
  const std::vector<double> before = g;
  Mutate(g, 0.0, 0.1, rng);
  EXPECT_TRUE(SameBits(g, before));
  // the step is relative to the value, so a zero gene cannot move
  std::vector<double> zeros(4, 0.0);
  Mutate(zeros, 1.0, 0.1, rng);
  EXPECT_EQ(zeros, std::vector<double>(4, 0.0));
}

TEST(Crossover, ChildrenArePrefixSuffixRecombinations) {
  Rng rng(11);
  const std::vector<double> a = {1, 2, 3, 4, 5, 6, 7, 8};
  const std::vector<double> b = {-1, -2, -3, -4, -5, -6, -7, -8};
  std::vector<int> cut_seen(a.size(), 0);
  for (int t = 0; t < 2000; ++t) {
    const auto [c1, c2] = Crossover(a, b, rng);
    ASSERT_EQ(c1.size(), a.size());
    ASSERT_EQ(c2.size(), a.size());
    size_t cut = 0;
    while (cut < a.size() && c1[cut] == a[cut]) ++cut;
    ASSERT_GE(cut, 1u);
    ASSERT_LE(cut, a.size() - 1);
    ++cut_seen[cut];
    for (size_t i = 0; i < a.size(); ++i) {
      // position-wise the gene multiset is preserved
      EXPECT_EQ(c1[i], i < cut ? a[i] : b[i]);
      EXPECT_EQ(c2[i], i < cut ? b[i] : a[i]);
    }
  }
  for (size_t cut = 1; cut < a.size(); ++cut) EXPECT_GT(cut_seen[cut], 0) << cut;
}

TEST(Crossover, ShortChromosomesAreCopied) {
  Rng rng(1);
  const auto [c1, c2] = Crossover({0.5}, {0.25}, rng);
  EXPECT_EQ(c1, std::vector<double>{0.5});
  EXPECT_EQ(c2, std::vector<double>{0.25});
}

TEST(NextGeneration, StartsWithUnmutatedElitesOfTheFittest) {
  const std::vector<Individual> prev = RankedPopulation(50, 1);
  Rng rng(2);
  const std::vector<Offspring> next = NextGeneration(prev, GaSettings{}, rng);
  ASSERT_EQ(next.size(), 50u);
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(next[i].origin, Origin::kElite);
    EXPECT_EQ(next[i].parent_a, 49);
    EXPECT_EQ(next[i].parent_b, -1);
    EXPECT_TRUE(SameBits(next[i].genes, prev[49].genes));
  }
  for (int i = 20; i < 50; ++i) {
    EXPECT_EQ(next[i].origin, Origin::kBred);
    EXPECT_GE(next[i].parent_a, 0);
    EXPECT_LT(next[i].parent_a, 50);
    EXPECT_GE(next[i].parent_b, 0);  // crossover_rate 1: always crossed
    EXPECT_LT(next[i].parent_b, 50);
    EXPECT_TRUE(ValidateGenes(next[i].genes, 2).ok());
  }
}

TEST(NextGeneration, BredChildrenComeFromTheirRecordedParents) {
  const std::vector<Individual> prev = RankedPopulation(30, 5);
  GaSettings s;
  s.population = 30;
  s.elitism = 0;
  s.mutation_rate = 0;
  Rng rng(6);
  const std::vector<Offspring> next = NextGeneration(prev, s, rng);
  ASSERT_EQ(next.size(), 30u);  // an empty or short generation must not pass
  for (const Offspring& o : next) {
    EXPECT_EQ(o.origin, Origin::kBred);
    ASSERT_GE(o.parent_a, 0);
    ASSERT_LT(o.parent_a, 30);
    ASSERT_GE(o.parent_b, 0);  // crossover_rate 1: always crossed
    ASSERT_LT(o.parent_b, 30);
    const std::vector<double>& a = prev[o.parent_a].genes;
    const std::vector<double>& b = prev[o.parent_b].genes;
    ASSERT_EQ(o.genes.size(), a.size());
    // one-point crossover, no mutation: a prefix of a, then the rest of b
    size_t cut = 0;
    while (cut < a.size() && o.genes[cut] == a[cut]) ++cut;
    for (size_t i = cut; i < a.size(); ++i) EXPECT_EQ(o.genes[i], b[i]);
  }
}

TEST(NextGeneration, FittestTieGoesToLowestIndexAndSkipsInvalid) {
  std::vector<Individual> prev = {Ind({0.1, 0.1, 0.1, 0.1}, 3), Ind({0.2, 0.2, 0.2, 0.2}, 9, false),
                                  Ind({0.3, 0.3, 0.3, 0.3}, 3), Ind({0.4, 0.4, 0.4, 0.4}, 1)};
  GaSettings s;
  s.population = 6;
  s.elitism = 2;
  Rng rng(8);
  const std::vector<Offspring> next = NextGeneration(prev, s, rng);
  ASSERT_EQ(next.size(), 6u);
  EXPECT_EQ(next[0].parent_a, 0);
  EXPECT_EQ(next[1].parent_a, 0);
  for (size_t i = 2; i < next.size(); ++i) {
    EXPECT_NE(next[i].parent_a, 1);
    EXPECT_NE(next[i].parent_b, 1);
  }
}

TEST(NextGeneration, NegativeFitnessesPickLeastNegativeAndNeverTheWorst) {
  // the report's unlevel scores are negative (Table A.1)
  std::vector<Individual> prev = {Ind({0.1, 0.1, 0.1, 0.1}, -1.44), Ind({0.2, 0.2, 0.2, 0.2}, -1.0963),
                                  Ind({0.3, 0.3, 0.3, 0.3}, 0.09736), Ind({0.4, 0.4, 0.4, 0.4}, -1.4334)};
  GaSettings s;
  s.population = 40;
  s.elitism = 3;
  Rng rng(10);
  const std::vector<Offspring> next = NextGeneration(prev, s, rng);
  EXPECT_EQ(next[0].parent_a, 2);
  for (size_t i = 3; i < next.size(); ++i) {
    EXPECT_NE(next[i].parent_a, 0);
    EXPECT_NE(next[i].parent_b, 0);
  }
}

TEST(NextGeneration, OddRemainderKeepsOnlyTheFirstChild) {
  const std::vector<Individual> prev = RankedPopulation(5, 3);
  GaSettings s;
  s.population = 5;
  s.elitism = 2;
  Rng rng(4);
  EXPECT_EQ(NextGeneration(prev, s, rng).size(), 5u);
}

TEST(NextGeneration, ElitismAtLeastPopulationGivesOnlyElites) {
  const std::vector<Individual> prev = RankedPopulation(4, 3);
  GaSettings s;
  s.population = 4;
  s.elitism = 7;
  Rng rng(4);
  const std::vector<Offspring> next = NextGeneration(prev, s, rng);
  ASSERT_EQ(next.size(), 4u);
  for (const Offspring& o : next) {
    EXPECT_EQ(o.origin, Origin::kElite);
    EXPECT_TRUE(SameBits(o.genes, prev[3].genes));
  }
}

TEST(NextGeneration, AllInvalidBreedsUniformlyWithoutElites) {
  std::vector<Individual> prev = RankedPopulation(6, 3);
  for (Individual& ind : prev) ind.valid = false;
  GaSettings s;
  s.population = 6;
  s.elitism = 2;
  Rng rng(4);
  const std::vector<Offspring> next = NextGeneration(prev, s, rng);
  ASSERT_EQ(next.size(), 6u);
  for (const Offspring& o : next) EXPECT_EQ(o.origin, Origin::kBred);
}

TEST(NextGeneration, SameSeedGivesIdenticalBits) {
  const std::vector<Individual> prev = RankedPopulation(50, 1);
  Rng a(MixSeed({2009, 3, 4}));
  Rng b(MixSeed({2009, 3, 4}));
  const std::vector<Offspring> x = NextGeneration(prev, GaSettings{}, a);
  const std::vector<Offspring> y = NextGeneration(prev, GaSettings{}, b);
  ASSERT_EQ(x.size(), y.size());
  for (size_t i = 0; i < x.size(); ++i) {
    EXPECT_TRUE(SameBits(x[i].genes, y[i].genes)) << i;
    EXPECT_EQ(x[i].origin, y[i].origin);
    EXPECT_EQ(x[i].parent_a, y[i].parent_a);
    EXPECT_EQ(x[i].parent_b, y[i].parent_b);
  }
}

TEST(NextGeneration, DifferentExperimentOrGenerationGivesDifferentBreeding) {
  const std::vector<Individual> prev = RankedPopulation(50, 1);
  auto bred = [&](uint64_t seed) {
    Rng rng(seed);
    std::vector<Offspring> next = NextGeneration(prev, GaSettings{}, rng);
    return next.back().genes;
  };
  const std::vector<double> base = bred(MixSeed({2009, 3, 4}));
  EXPECT_FALSE(SameBits(base, bred(MixSeed({2009, 4, 4}))));
  EXPECT_FALSE(SameBits(base, bred(MixSeed({2009, 3, 5}))));
  EXPECT_FALSE(SameBits(base, bred(MixSeed({2010, 3, 4}))));
}

}  // namespace
}  // namespace ercs
