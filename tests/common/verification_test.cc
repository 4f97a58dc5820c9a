#include "common/verification.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/rng.h"

namespace ercs {
namespace {

std::vector<double> Genes(uint64_t k) {
  Rng rng(MixSeed({k, 99}));
  std::vector<double> g(12);
  for (double& x : g) x = rng.Uniform();
  return g;
}

TEST(SelectedForVerification, FractionZeroSelectsNothingAndOneEverything) {
  for (uint64_t k = 0; k < 200; ++k) {
    EXPECT_FALSE(SelectedForVerification(1, 0, 0, Genes(k), 0));
    EXPECT_TRUE(SelectedForVerification(1, 0, 0, Genes(k), 1));
  }
}

TEST(SelectedForVerification, IsAPureFunctionOfItsInputs) {
  for (uint64_t k = 0; k < 200; ++k) {
    const std::vector<double> g = Genes(k);
    EXPECT_EQ(SelectedForVerification(42, 3, 5, g, 0.3), SelectedForVerification(42, 3, 5, Genes(k), 0.3));
  }
}

TEST(SelectedForVerification, SelectsAboutTheFraction) {
  for (double fraction : {0.02, 0.1, 0.5}) {
    int selected = 0;
    const int n = 20000;
    for (int k = 0; k < n; ++k) selected += SelectedForVerification(7, k % 12, k % 50, Genes(k), fraction);
    // binomial: within 5 standard deviations
    const double sd = std::sqrt(n * fraction * (1 - fraction));
    EXPECT_NEAR(selected, n * fraction, 5 * sd) << "fraction " << fraction;
  }
}

TEST(SelectedForVerification, DependsOnSeedExperimentGenerationAndGenes) {
  // each input alone changes the choice of some jobs
  int seed = 0, experiment = 0, generation = 0, genes = 0;
  for (uint64_t k = 0; k < 400; ++k) {
    const std::vector<double> g = Genes(k);
    const bool base = SelectedForVerification(1, 2, 3, g, 0.5);
    seed += base != SelectedForVerification(2, 2, 3, g, 0.5);
    experiment += base != SelectedForVerification(1, 4, 3, g, 0.5);
    generation += base != SelectedForVerification(1, 2, 6, g, 0.5);
    std::vector<double> h = g;
    h[0] = std::nextafter(h[0], 2.0);  // one bit of one gene
    genes += base != SelectedForVerification(1, 2, 3, h, 0.5);
  }
  EXPECT_GT(seed, 100);
  EXPECT_GT(experiment, 100);
  EXPECT_GT(generation, 100);
  EXPECT_GT(genes, 100);
}

TEST(SelectedForVerification, SmallerFractionSelectsASubset) {
  // a threshold: raising the fraction only adds jobs
  for (uint64_t k = 0; k < 2000; ++k) {
    const std::vector<double> g = Genes(k);
    if (SelectedForVerification(5, 1, 1, g, 0.05)) {
      EXPECT_TRUE(SelectedForVerification(5, 1, 1, g, 0.2));
    }
  }
}

}  // namespace
}  // namespace ercs
