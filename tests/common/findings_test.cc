#include "common/findings.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

// Reference values: closed forms where there are any, otherwise computed with
// mpmath 1.3 at 30 digits (betainc / gammainc / loggamma, regularised) or
// textbook tables (t, F and chi-square critical values).
namespace ercs {
namespace {

TEST(LogGamma, MatchesFactorialsAndKnownValues) {
  EXPECT_NEAR(LogGamma(1), 0, 1e-14);
  EXPECT_NEAR(LogGamma(2), 0, 1e-14);
  EXPECT_NEAR(LogGamma(10), std::log(362880.0), 1e-12);
  EXPECT_NEAR(LogGamma(0.5), 0.5 * std::log(M_PI), 1e-14);
  EXPECT_NEAR(LogGamma(0.1), 2.2527126517342059, 1e-13);
  EXPECT_NEAR(LogGamma(123.4), 469.33609744219059, 1e-10);
}

TEST(IncompleteBeta, MatchesClosedFormsAndReferenceValues) {
  EXPECT_NEAR(RegularizedIncompleteBeta(1, 1, 0.3), 0.3, 1e-14);
  EXPECT_NEAR(RegularizedIncompleteBeta(3, 1, 0.6), std::pow(0.6, 3), 1e-14);
  EXPECT_NEAR(RegularizedIncompleteBeta(1, 4, 0.2), 1 - std::pow(0.8, 4), 1e-14);
  EXPECT_NEAR(RegularizedIncompleteBeta(7.5, 7.5, 0.5), 0.5, 1e-14);
  EXPECT_NEAR(RegularizedIncompleteBeta(2.5, 3.5, 0.3), 0.29675298929566638, 1e-13);
  EXPECT_NEAR(RegularizedIncompleteBeta(50, 60, 0.45), 0.46423529143060363, 1e-12);
  EXPECT_NEAR(RegularizedIncompleteBeta(0.5, 0.5, 0.9), 0.79516723530086657, 1e-13);
  EXPECT_EQ(RegularizedIncompleteBeta(2, 3, 0), 0);
  EXPECT_EQ(RegularizedIncompleteBeta(2, 3, 1), 1);
}

TEST(IncompleteGamma, MatchesClosedFormsAndReferenceValues) {
  EXPECT_NEAR(RegularizedGammaP(1, 2), 1 - std::exp(-2.0), 1e-14);
  EXPECT_NEAR(RegularizedGammaP(3, 2.5), 0.45618688411667048, 1e-13);
  EXPECT_NEAR(RegularizedGammaQ(0.5, 4), 0.0046777349810472658, 1e-15);
  EXPECT_NEAR(RegularizedGammaQ(10, 15), 0.069853660699409768, 1e-13);
  EXPECT_NEAR(RegularizedGammaP(10, 15) + RegularizedGammaQ(10, 15), 1, 1e-14);
}

TEST(StudentT, CdfMatchesTablesAndClosedForms) {
  // the textbook two-sided 5% critical value for 10 df is 2.228
  EXPECT_NEAR(StudentTCdf(2.228, 10), 0.975, 1e-5);
  EXPECT_NEAR(StudentTCdf(2.228, 10), 0.97499411409144432, 1e-12);
  EXPECT_NEAR(StudentTCdf(1, 1), 0.75, 1e-14);  // Cauchy
  for (double t : {-3.0, -0.4, 0.0, 0.9, 5.0}) {
    EXPECT_NEAR(StudentTCdf(t, 2), 0.5 + t / (2 * std::sqrt(2 + t * t)), 1e-14) << t;
  }
  EXPECT_NEAR(StudentTCdf(-1.5, 3), 0.11529193262241151, 1e-13);
  EXPECT_NEAR(StudentTCdf(0.7, 25.5), 0.75486760307694189, 1e-12);
  EXPECT_NEAR(StudentTTwoSided(2.228, 10), 2 * (1 - 0.97499411409144432), 1e-12);
}

TEST(StudentT, QuantileInvertsTheCdf) {
  EXPECT_NEAR(StudentTQuantile(0.975, 10), 2.2281388519862742, 1e-10);
  EXPECT_NEAR(StudentTQuantile(0.975, 4), 2.7764451051977935, 1e-10);
  EXPECT_NEAR(StudentTQuantile(0.975, 1), 12.706204736174693, 1e-8);
  EXPECT_NEAR(StudentTQuantile(0.995, 30), 2.7499956535672250, 1e-10);
  EXPECT_NEAR(StudentTQuantile(0.025, 10), -2.2281388519862742, 1e-10);
  EXPECT_EQ(StudentTQuantile(0.5, 7), 0);
}

TEST(FDistribution, SurvivalMatchesClosedFormAndTables) {
  // d1 = 2: P(F >= f) = (d2 / (d2 + 2 f))^(d2 / 2)
  EXPECT_NEAR(FSurvival(27, 2, 6), std::pow(6.0 / 60.0, 3), 1e-15);
  EXPECT_NEAR(FSurvival(3.885294, 2, 12), 0.05, 1e-8);  // table F(0.95; 2, 12)
  EXPECT_NEAR(FSurvival(2.5, 3, 20), 0.088843751937689234, 1e-12);
  // F(1, d) is t(d) squared
  EXPECT_NEAR(FSurvival(2.228 * 2.228, 1, 10), StudentTTwoSided(2.228, 10), 1e-13);
  EXPECT_EQ(FSurvival(0, 3, 4), 1);
}

TEST(ChiSquare, SurvivalMatchesClosedFormsAndTables) {
  EXPECT_NEAR(ChiSquareSurvival(7.2, 2), std::exp(-3.6), 1e-15);
  EXPECT_NEAR(ChiSquareSurvival(3.841459, 1), 0.05, 1e-8);
  EXPECT_NEAR(ChiSquareSurvival(2.0, 1), std::erfc(1.0), 1e-14);
  EXPECT_NEAR(ChiSquareSurvival(10, 4), 0.040427681994512803, 1e-14);
}

TEST(Descriptive, SampleAndPopulationVariance) {
  const std::vector<double> v = {2, 4, 4, 4, 5, 5, 7, 9};
  EXPECT_DOUBLE_EQ(Mean(v), 5);
  EXPECT_DOUBLE_EQ(*PopulationVariance(v), 4);
  EXPECT_DOUBLE_EQ(*SampleVariance(v), 32.0 / 7);
  EXPECT_FALSE(SampleVariance(std::vector<double>{1}).has_value());
  EXPECT_FALSE(PopulationVariance(std::vector<double>{}).has_value());
}

// Table 4.1 from Tables A.1-A.3's normalised scores (tasks 0..5). The sample
// variance (n - 1) reproduces it to 4 digits; the population variance does not
// (snake-0 would be 0.0309).
TEST(Descriptive, SampleVarianceReproducesTable4_1) {
  const std::map<std::string, std::vector<double>> normalised = {
      {"snake-0", {0.0017288, 0.31649, 0.00095507, 0.012986, 0.20254, 0.45596}},
      {"snake-1", {0, 0.41671, 0.032364, 0.011828, 0.29931, 0.49246}},
      {"snake-2", {0.55513, 0.56938, 0.24528, 0.24597, 0.2044, 0.59443}},
      {"snake-3", {0.53198, 0.18626, 0.59534, 0.011761, 0.63534, 0.48608}},
      {"starfish-0", {0.57072, 0.73559, 0.36955, 0.41709, 0.75436, 0.53046}},
      {"starfish-1", {0.84497, 0.95038, 1, 0.56782, 0, 0}},
      {"starfish-2", {1, 0.86138, 0.75755, 1, 0.22548, 1}},
      {"starfish-3", {0.78292, 1, 0.88324, 0.50402, 0.38696, 0.53954}},
      {"insect-0", {0.10758, 0.9063, 0, 0.027761, 0.28085, 0.50984}},
      {"insect-1", {0.84541, 0.23507, 0.66348, 0.32516, 1, 0.889}},
      {"insect-2", {0.0013119, 0, 2.6971e-5, 0, 0.19913, 0.51615}},
      {"insect-3", {0.1578, 0.67435, 0.33572, 0.020756, 0.21806, 0.61974}},
  };
  const std::map<std::string, double> table_4_1 = {
      {"snake-0", 0.0371},    {"snake-1", 0.0491},    {"snake-2", 0.0353},    {"snake-3", 0.0629},
      {"starfish-0", 0.0252}, {"starfish-1", 0.2109}, {"starfish-2", 0.0911}, {"starfish-3", 0.0582},
      {"insect-0", 0.1226},   {"insect-1", 0.0990},   {"insect-2", 0.0441},   {"insect-3", 0.0680}};
  std::map<std::string, std::vector<double>> by_type;
  for (const auto& [name, values] : normalised) {
    const double v = *SampleVariance(values);
    EXPECT_NEAR(v, table_4_1.at(name), 0.00005) << name;
    by_type[MorphologyType(name)].push_back(v);
  }
  EXPECT_NEAR(*PopulationVariance(normalised.at("snake-0")), 0.0309, 0.00005);
  // §4.3: "The average variance for type 0 instances is 0.0461, for type 1
  // instances is 0.09635 and for type 2 instances is 0.083425"
  EXPECT_NEAR(Mean(by_type["snake"]), 0.0461, 0.00005);
  EXPECT_NEAR(Mean(by_type["starfish"]), 0.09635, 0.00005);
  EXPECT_NEAR(Mean(by_type["insect"]), 0.083425, 0.00005);
}

TEST(Normalise, MapsMinToZeroMaxToOneAndKeepsMissing) {
  const auto n = NormaliseScores({2.0, std::nullopt, 6.0, 4.0});
  ASSERT_EQ(n.size(), 4u);
  EXPECT_EQ(*n[0], 0);
  EXPECT_FALSE(n[1].has_value());
  EXPECT_EQ(*n[2], 1);
  EXPECT_EQ(*n[3], 0.5);
}

TEST(Normalise, TiedScoresBecomeOneHalf) {
  const auto n = NormaliseScores({3.0, 3.0});
  EXPECT_EQ(*n[0], kTiedNormalisedScore);
  EXPECT_EQ(*n[1], 0.5);
  EXPECT_EQ(*NormaliseScores({-7.0})[0], 0.5);
  EXPECT_TRUE(NormaliseScores({}).empty());
}

// Eq. 4.1 on the report's task 0 scores (Tables A.1-A.3) gives its normalised
// column to within what the tables' rounding allows (raw scores are printed
// with 4-5 digits: snake-2's 5.364 is 5.3654 by its normalised 0.55513).
TEST(Normalise, ReproducesTableANormalisedScoresForTask0) {
  const std::vector<std::optional<double>> raw = {0.47172, 0.45643, 5.364,  5.1608, 5.5033,  7.9285,
                                                  9.2994,  7.3797,  1.4077, 7.9324, 0.46803, 1.8519};
  const std::vector<double> table = {0.0017288, 0,       0.55513, 0.53198, 0.57072,   0.84497,
                                     1,         0.78292, 0.10758, 0.84541, 0.0013119, 0.1578};
  const auto n = NormaliseScores(raw);
  for (size_t i = 0; i < raw.size(); ++i) EXPECT_NEAR(*n[i], table[i], 2e-4) << i;
}

TEST(Correlation, PearsonWithTwoSidedP) {
  const std::vector<double> x = {1, 2, 3, 4, 5}, y = {2, 4, 5, 4, 5};
  auto c = Pearson(x, y);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->n, 5);
  EXPECT_NEAR(c->r, std::sqrt(0.6), 1e-14);
  ASSERT_TRUE(c->p.has_value());
  EXPECT_NEAR(*c->p, 0.12402706265755463, 1e-12);
  // perfect and anti-correlation
  const std::vector<double> neg = {10, 8, 6, 4, 2};
  EXPECT_NEAR(Pearson(x, neg)->r, -1, 1e-15);
  EXPECT_EQ(*Pearson(x, neg)->p, 0);
}

TEST(Correlation, UndefinedForConstantOrTooFewValues) {
  const std::vector<double> x = {1, 2, 3}, flat = {4, 4, 4};
  EXPECT_FALSE(Pearson(x, flat).has_value());
  EXPECT_FALSE(Pearson(std::vector<double>{1}, std::vector<double>{2}).has_value());
  const std::vector<double> two_x = {1, 2}, two_y = {3, 5};
  auto two = Pearson(two_x, two_y);
  ASSERT_TRUE(two.has_value());
  EXPECT_NEAR(two->r, 1, 1e-15);
  EXPECT_FALSE(two->p.has_value());
}

TEST(Correlation, SpearmanUsesMeanRanksForTies) {
  const std::vector<double> y = {2, 4, 5, 4, 5};
  EXPECT_EQ(Ranks(y), (std::vector<double>{1, 2.5, 4.5, 2.5, 4.5}));
  const std::vector<double> x = {1, 2, 3, 4, 5};
  auto s = Spearman(x, y);
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->r, 0.73786478737262184, 1e-14);
  EXPECT_NEAR(*s->p, 0.15461852312844922, 1e-12);
  // monotone but not linear: rho is 1
  const std::vector<double> cubes = {1, 8, 27, 64, 125};
  EXPECT_NEAR(Spearman(x, cubes)->r, 1, 1e-15);
}

TEST(Correlation, KendallTauBCountsTiesInTheDenominator) {
  // 7 concordant, 1 discordant, 2 pairs tied in y: 6 / sqrt(10 * 8)
  const std::vector<double> x = {1, 2, 3, 4, 5}, y = {2, 4, 5, 4, 5};
  ASSERT_TRUE(KendallTau(x, y).has_value());
  EXPECT_NEAR(*KendallTau(x, y), 6 / std::sqrt(80.0), 1e-15);
  // three types: the same order is 1, one swap 1/3, reversed -1
  const std::vector<double> a = {0.7, 0.2, 0.1}, same = {0.9, 0.5, 0.4}, swap = {0.5, 0.9, 0.4}, rev = {0.1, 0.2, 0.3};
  EXPECT_DOUBLE_EQ(*KendallTau(a, same), 1);
  EXPECT_NEAR(*KendallTau(a, swap), 1.0 / 3, 1e-15);
  EXPECT_DOUBLE_EQ(*KendallTau(a, rev), -1);
  EXPECT_FALSE(KendallTau(a, std::vector<double>{1, 1, 1}).has_value());
  EXPECT_FALSE(KendallTau(a, std::vector<double>{1, 2}).has_value());
}

TEST(ConfidenceInterval, TBasedNinetyFivePercent) {
  const std::vector<double> v = {1, 2, 3, 4, 5};
  auto ci = ConfidenceInterval(v);
  ASSERT_TRUE(ci.has_value());
  EXPECT_EQ(ci->n, 5);
  EXPECT_DOUBLE_EQ(ci->mean, 3);
  EXPECT_NEAR(ci->sd, std::sqrt(2.5), 1e-15);
  const double half = 2.7764451051977935 * std::sqrt(2.5) / std::sqrt(5.0);
  EXPECT_NEAR(ci->low, 3 - half, 1e-9);
  EXPECT_NEAR(ci->high, 3 + half, 1e-9);
  EXPECT_FALSE(ConfidenceInterval(std::vector<double>{1}).has_value());
}

TEST(GroupTests, AnovaOnSeparatedGroups) {
  // means 2, 5, 8: SSB = 54 (df 2), SSW = 6 (df 6), F = 27, p = 0.1^3
  auto t = OneWayAnova({{1, 2, 3}, {4, 5, 6}, {7, 8, 9}});
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR(t->statistic, 27, 1e-12);
  EXPECT_EQ(t->df1, 2);
  EXPECT_EQ(t->df2, 6);
  EXPECT_NEAR(t->p, 0.001, 1e-14);
}

TEST(GroupTests, AnovaEdgeCases) {
  EXPECT_FALSE(OneWayAnova({{1, 2, 3}}).has_value());       // one group
  EXPECT_FALSE(OneWayAnova({{1}, {2}}).has_value());        // N == k
  EXPECT_FALSE(OneWayAnova({{1, 1}, {1, 1}}).has_value());  // no variation
  auto inf = OneWayAnova({{1, 1}, {2, 2}, {}});             // empty group dropped
  ASSERT_TRUE(inf.has_value());
  EXPECT_TRUE(std::isinf(inf->statistic));
  EXPECT_EQ(inf->p, 0);
  EXPECT_EQ(inf->df1, 1);
}

TEST(GroupTests, KruskalWallisWithoutAndWithTies) {
  // ranks 1..9, rank sums 6, 15, 24: H = 12/90 * 279 - 30 = 7.2, p = e^-3.6
  auto t = KruskalWallis({{1, 2, 3}, {4, 5, 6}, {7, 8, 9}});
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR(t->statistic, 7.2, 1e-12);
  EXPECT_EQ(t->df1, 2);
  EXPECT_NEAR(t->p, std::exp(-3.6), 1e-14);
  // ranks 1.5 1.5 3.5 | 3.5 5.5 5.5: H = 3.047619 / (1 - 18/210) = 10/3
  auto tied = KruskalWallis({{1, 1, 2}, {2, 3, 3}});
  ASSERT_TRUE(tied.has_value());
  EXPECT_NEAR(tied->statistic, 10.0 / 3, 1e-12);
  EXPECT_NEAR(tied->p, 0.067889154861829031, 1e-12);
  EXPECT_FALSE(KruskalWallis({{2, 2}, {2}}).has_value());
  EXPECT_FALSE(KruskalWallis({{1, 2}, {}}).has_value());
}

TEST(Simplex, CornersCentreAndRadius) {
  const double h = std::sqrt(3.0) / 2;
  SimplexPoint a = ProjectToSimplex(1, 0, 0), b = ProjectToSimplex(0, 1, 0), c = ProjectToSimplex(0, 0, 1);
  EXPECT_DOUBLE_EQ(a.x, 0);
  EXPECT_DOUBLE_EQ(a.y, 0);
  EXPECT_DOUBLE_EQ(b.x, 1);
  EXPECT_DOUBLE_EQ(b.y, 0);
  EXPECT_DOUBLE_EQ(c.x, 0.5);
  EXPECT_DOUBLE_EQ(c.y, h);
  EXPECT_NEAR(a.radius, 1 / std::sqrt(3.0), 1e-15);
  SimplexPoint centre = ProjectToSimplex(1, 1, 1);
  EXPECT_NEAR(centre.x, 0.5, 1e-15);
  EXPECT_NEAR(centre.y, h / 3, 1e-15);
  EXPECT_NEAR(centre.radius, 1, 1e-15);
  SimplexPoint p = ProjectToSimplex(0.2, 0.2, 0.6);
  EXPECT_NEAR(p.weights[2], 0.6, 1e-15);
  EXPECT_NEAR(p.x, 0.5, 1e-15);
  EXPECT_NEAR(p.y, 0.6 * h, 1e-15);
  EXPECT_NEAR(p.radius, std::sqrt(0.44 / 3), 1e-15);
  SimplexPoint origin = ProjectToSimplex(0, 0, 0);
  EXPECT_NEAR(origin.x, 0.5, 1e-15);
  EXPECT_EQ(origin.radius, 0);
}

TEST(Simplex, CentralKeepsRatiosOrthogonalKeepsDifferences) {
  SimplexPoint central = ProjectToSimplex(0.5, 0, 0, SimplexProjection::kCentral);
  EXPECT_DOUBLE_EQ(central.weights[0], 1);
  SimplexPoint ortho = ProjectToSimplex(0.5, 0, 0, SimplexProjection::kOrthogonal);
  EXPECT_NEAR(ortho.weights[0], 2.0 / 3, 1e-15);
  EXPECT_NEAR(ortho.weights[1], 1.0 / 6, 1e-15);
  EXPECT_NEAR(ortho.weights[2], 1.0 / 6, 1e-15);
}

TEST(Simplex, TriplesOfSixTasksAreTwenty) {
  auto t = Triples(6);
  ASSERT_EQ(t.size(), 20u);
  EXPECT_EQ(t.front(), (std::array<int, 3>{0, 1, 2}));
  EXPECT_EQ(t.back(), (std::array<int, 3>{3, 4, 5}));
  EXPECT_EQ(Triples(3).size(), 1u);
  EXPECT_TRUE(Triples(2).empty());
}

TEST(GroupTests, EffectSizesAreEtaSquaredAndEpsilonSquared) {
  // SSB = 3 (9 + 0 + 9) = 54, SSW = 6: eta^2 = 54 / 60; H = 7.2, N = 9: epsilon^2 = 7.2 / 8
  EXPECT_NEAR(OneWayAnova({{1, 2, 3}, {4, 5, 6}, {7, 8, 9}})->effect, 0.9, 1e-12);
  EXPECT_NEAR(KruskalWallis({{1, 2, 3}, {4, 5, 6}, {7, 8, 9}})->effect, 0.9, 1e-12);
  EXPECT_DOUBLE_EQ(OneWayAnova({{1, 1}, {2, 2}})->effect, 1.0);  // all variation between groups
}

TEST(Replicates, QuantileInterpolatesLinearlyBetweenOrderStatistics) {
  const std::vector<double> v = {4, 1, 3, 2};
  EXPECT_DOUBLE_EQ(Quantile(v, 0.25), 1.75);  // h = 0.75
  EXPECT_DOUBLE_EQ(Quantile(v, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Quantile(v, 0), 1);
  EXPECT_DOUBLE_EQ(Quantile(v, 1), 4);
  EXPECT_DOUBLE_EQ(Quantile(std::vector<double>{7}, 0.3), 7);
}

TEST(Replicates, InterquartileMeanDropsAQuarterFromEachEnd) {
  EXPECT_DOUBLE_EQ(*InterquartileMean(std::vector<double>{100, 1, 2, 3, 4}), 3);           // drops 1 and 100
  EXPECT_DOUBLE_EQ(*InterquartileMean(std::vector<double>{1, 2, 3, 4, 5, 6, 7, 100}), 4.5);  // keeps 3..6
  EXPECT_DOUBLE_EQ(*InterquartileMean(std::vector<double>{1, 2, 9}), 4);                    // n < 4: the mean
  EXPECT_FALSE(InterquartileMean(std::vector<double>{}).has_value());
}

TEST(Replicates, BootstrapIntervalIsDeterministicAndBracketsTheMean) {
  const std::vector<double> v = {1, 4, 2, 8, 5};
  auto a = BootstrapMeanInterval(v, 0.95, 10000, 42), b = BootstrapMeanInterval(v, 0.95, 10000, 42);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->low, b->low);  // same seed, same bits
  EXPECT_EQ(a->high, b->high);
  EXPECT_DOUBLE_EQ(a->mean, 4);
  EXPECT_LT(a->low, 4);
  EXPECT_GT(a->high, 4);
  EXPECT_GE(a->low, 1);
  EXPECT_LE(a->high, 8);
  auto c = BootstrapMeanInterval(std::vector<double>{3, 3, 3}, 0.95, 1000, 1);
  EXPECT_EQ(c->low, 3);
  EXPECT_EQ(c->high, 3);
  EXPECT_FALSE(BootstrapMeanInterval(std::vector<double>{3}, 0.95, 1000, 1).has_value());
}

TEST(Replicates, BootstrapOfTwoValuesMatchesItsExactDistribution) {
  // resampled means of {0, 1}: 0, 0.5, 1 with probabilities 1/4, 1/2, 1/4,
  // so the 2.5% and 97.5% quantiles are 0 and 1
  auto b = BootstrapMeanInterval(std::vector<double>{0, 1}, 0.95, 20000, 7);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->low, 0);
  EXPECT_EQ(b->high, 1);
  // a 40% interval lies inside the middle mass at 0.5
  auto narrow = BootstrapMeanInterval(std::vector<double>{0, 1}, 0.4, 20000, 7);
  EXPECT_EQ(narrow->low, 0.5);
  EXPECT_EQ(narrow->high, 0.5);
}

TEST(Replicates, WelchTestMatchesAHandComputedCase) {
  // a: mean 2, var 1; b: mean 5.5, var 5/3. se^2 = 1/3 + 5/12 = 0.75,
  // t = -3.5 / sqrt(0.75), df = 0.5625 / ((1/3)^2 / 2 + (5/12)^2 / 3);
  // p = I_{df / (df + t^2)}(df / 2, 1/2) (mpmath); g = -3.5 / sqrt(8/5) (1 - 3/19)
  auto t = WelchTest(std::vector<double>{1, 2, 3}, std::vector<double>{4, 5, 6, 7});
  ASSERT_TRUE(t);
  EXPECT_DOUBLE_EQ(t->difference, -3.5);
  EXPECT_NEAR(t->t, -4.041451884327381, 1e-12);
  EXPECT_NEAR(t->df, 4.959183673469387, 1e-12);
  EXPECT_NEAR(t->p, 0.0100769433479888636, 1e-10);
  EXPECT_NEAR(*t->hedges_g, -2.4909809613051015, 1e-12);
  auto flat = WelchTest(std::vector<double>{1, 1}, std::vector<double>{2, 2});
  EXPECT_EQ(flat->p, 0);
  EXPECT_FALSE(flat->hedges_g.has_value());
  EXPECT_FALSE(WelchTest(std::vector<double>{1, 1}, std::vector<double>{1, 1}).has_value());
  EXPECT_FALSE(WelchTest(std::vector<double>{1}, std::vector<double>{1, 2}).has_value());
}

TEST(Replicates, HolmAdjustsStepDownAndSkipsEmpties) {
  // m = 4: 0.01 * 4, 0.03 * 3, max(0.09, 0.04 * 2), 0.5 * 1
  auto h = HolmAdjust({0.01, 0.04, 0.03, std::nullopt, 0.5});
  ASSERT_EQ(h.size(), 5u);
  EXPECT_DOUBLE_EQ(*h[0], 0.04);
  EXPECT_DOUBLE_EQ(*h[1], 0.09);
  EXPECT_DOUBLE_EQ(*h[2], 0.09);
  EXPECT_FALSE(h[3].has_value());
  EXPECT_DOUBLE_EQ(*h[4], 0.5);
  EXPECT_DOUBLE_EQ(*HolmAdjust({0.6, 0.7})[1], 1.0);  // capped
}

TEST(Replicates, FisherIntervalOfACorrelation) {
  // r = 0.5, n = 12: tanh(atanh 0.5 -+ 1.959964 / 3) (mpmath)
  auto ci = FisherInterval(0.5, 12, 0.95);
  ASSERT_TRUE(ci);
  EXPECT_NEAR(ci->low, -0.103641681237169442, 1e-9);
  EXPECT_NEAR(ci->high, 0.834454285209436267, 1e-9);
  EXPECT_FALSE(FisherInterval(0.5, 3, 0.95).has_value());
  EXPECT_NEAR(NormalQuantile(0.975), 1.95996398454005386, 1e-12);
  EXPECT_NEAR(NormalCdf(0), 0.5, 1e-15);
}

TEST(MorphologyType, FamilyPrefixOrNameBeforeLastDash) {
  EXPECT_EQ(MorphologyType("snake-0"), "snake");
  EXPECT_EQ(MorphologyType("starfish-3"), "starfish");
  EXPECT_EQ(MorphologyType("insect-12"), "insect");
  EXPECT_EQ(MorphologyType("snakelike"), "snake");
  EXPECT_EQ(MorphologyType("long-worm-2"), "long-worm");
  EXPECT_EQ(MorphologyType("blob"), "blob");
  EXPECT_EQ(MorphologyType("my/own-1.ercs"), "own");
  EXPECT_EQ(MorphologyType("-x"), "-x");
}

}  // namespace
}  // namespace ercs
