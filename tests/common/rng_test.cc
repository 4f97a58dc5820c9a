#include "common/rng.h"

#include <gtest/gtest.h>

#include <climits>
#include <cstdint>
#include <vector>

namespace ercs {
namespace {

// The pinned values below were computed once with an independent Python
// implementation that reproduces the published splitmix64 outputs from state
// 0 (0xe220a8397b1dcdaf, 0x6e789e6aa1b965f4, 0x06c45d188009454f) and the
// reference xoshiro256** outputs from state {1, 2, 3, 4} (11520, 0,
// 1509978240, 1215971899390074240). A change here changes every sweep.

TEST(MixSeed, SingleZeroWordIsFirstSplitMix64OutputFromZero) {
  EXPECT_EQ(MixSeed({0}), 0xe220a8397b1dcdafULL);
}

TEST(MixSeed, MatchesPinnedValuesForSweepSeedExperimentGeneration) {
  EXPECT_EQ(MixSeed({2009, 0, 0}), 0x8fd050177f1950e1ULL);
  EXPECT_EQ(MixSeed({2009, 1, 0}), 0x2e778b79f1931794ULL);
}

TEST(MixSeed, OrderAndLengthMatter) {
  EXPECT_NE(MixSeed({1, 2}), MixSeed({2, 1}));
  EXPECT_NE(MixSeed({0}), MixSeed({0, 0}));
  EXPECT_NE(MixSeed({7, 0, 1}), MixSeed({7, 1, 0}));
}

TEST(Rng, SeedZeroMatchesPinnedXoshiro256StarStarOutputs) {
  Rng rng(0);
  EXPECT_EQ(rng.Next(), 0x99ec5f36cb75f2b4ULL);
  EXPECT_EQ(rng.Next(), 0xbf6e1f784956452aULL);
  EXPECT_EQ(rng.Next(), 0x1a5f849d4933e6e0ULL);
  EXPECT_EQ(rng.Next(), 0x6aa594f1262d2d2cULL);
}

TEST(Rng, Seed2009MatchesPinnedOutputs) {
  Rng rng(2009);
  EXPECT_EQ(rng.Next(), 0x415eb6c89fc46df3ULL);
  EXPECT_EQ(rng.Next(), 0x43b1d2a2dff15447ULL);
  EXPECT_EQ(rng.Next(), 0x4eab17e7fa40c471ULL);
  EXPECT_EQ(rng.Next(), 0xe20b2e70260c8f96ULL);
}

TEST(Rng, UniformUsesTopFiftyThreeBits) {
  Rng rng(2009);
  EXPECT_EQ(rng.Uniform(), 0x1.057adb227f11ap-2);
  EXPECT_EQ(rng.Uniform(), 0x1.0ec74a8b7fc54p-2);
  EXPECT_EQ(rng.Uniform(), 0x1.3aac5f9fe9030p-2);
}

TEST(Rng, UniformIntMatchesPinnedSequence) {
  Rng rng(2009);
  std::vector<int> got;
  for (int i = 0; i < 8; ++i) got.push_back(rng.UniformInt(10));
  EXPECT_EQ(got, (std::vector<int>{3, 5, 1, 8, 5, 6, 5, 7}));
}

TEST(Rng, CopiesContinueTheSameStream) {
  Rng a(42);
  a.Next();
  Rng b = a;
  for (int i = 0; i < 100; ++i) ASSERT_EQ(a.Next(), b.Next());
}

TEST(Rng, UniformStaysInHalfOpenInterval) {
  Rng rng(1);
  for (int i = 0; i < 100000; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    const double x = rng.Uniform(-2.5, 0.5);
    ASSERT_GE(x, -2.5);
    ASSERT_LT(x, 0.5);
  }
}

TEST(Rng, UniformOfEmptyIntervalReturnsItsBound) {
  Rng rng(1);
  EXPECT_EQ(rng.Uniform(0.25, 0.25), 0.25);
}

TEST(Rng, UniformIntCoversRangeEvenly) {
  // fixed seed: deterministic; the bound is > 8 standard deviations
  Rng rng(3);
  const int n = 7;
  const int spins = 700000;
  std::vector<int> counts(n, 0);
  for (int i = 0; i < spins; ++i) {
    const int k = rng.UniformInt(n);
    ASSERT_GE(k, 0);
    ASSERT_LT(k, n);
    ++counts[k];
  }
  for (int c : counts) EXPECT_NEAR(c, spins / n, 3000);
}

TEST(Rng, UniformIntHandlesOneAndLargeRanges) {
  Rng rng(5);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(rng.UniformInt(1), 0);
  for (int i = 0; i < 1000; ++i) {
    const int k = rng.UniformInt(INT_MAX);
    ASSERT_GE(k, 0);
    ASSERT_LT(k, INT_MAX);
  }
}

TEST(Rng, DifferentSeedsGiveDifferentStreams) {
  Rng a(MixSeed({2009, 0, 1}));
  Rng b(MixSeed({2009, 0, 2}));
  EXPECT_NE(a.Next(), b.Next());
}

}  // namespace
}  // namespace ercs
