// Findings: the statistics of report Chapter 4, pure and without I/O.
//
// Normalisation (eq. 4.1), variances (Table 4.1), correlation with p-values
// (§4.4), simplex projections (§4.5), confidence intervals and tests of
// differences between morphology types, plus the special functions they need
// (log-gamma, regularised incomplete beta and gamma, the t, F and chi-square
// distributions). Every function is a pure computation on its arguments: safe
// to call from any thread. "Undefined" results (too few values, zero variance)
// are empty optionals, never NaN.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace ercs {

// --- special functions ---

// Boost.Math's (common/findings.cc); outside a function's domain, NaN.
// ln Γ(x) for x > 0.
double LogGamma(double x);
// I_x(a, b), a, b > 0, x clamped to [0, 1].
double RegularizedIncompleteBeta(double a, double b, double x);
// P(a, x) and Q(a, x) = 1 - P(a, x), a > 0, x >= 0.
double RegularizedGammaP(double a, double x);
double RegularizedGammaQ(double a, double x);

// Student's t with `df` > 0 degrees of freedom: P(T <= t).
double StudentTCdf(double t, double df);
// P(|T| >= |t|).
double StudentTTwoSided(double t, double df);
// The t with P(T <= t) = p, p in (0, 1).
double StudentTQuantile(double p, double df);
// F distribution with (d1, d2) degrees of freedom: P(F >= f).
double FSurvival(double f, double d1, double d2);
// Chi-square with `df` degrees of freedom: P(X >= x).
double ChiSquareSurvival(double x, double df);

// --- descriptive statistics ---

double Mean(std::span<const double> values);  // empty -> 0
// Sample variance, sum (x - mean)^2 / (n - 1): the one that reproduces the
// report's Table 4.1 from its Tables A.1-A.3. Empty when n < 2.
std::optional<double> SampleVariance(std::span<const double> values);
// sum (x - mean)^2 / n. Empty when n < 1.
std::optional<double> PopulationVariance(std::span<const double> values);

// A two-sided t-based confidence interval for the mean.
struct MeanInterval {
  int n = 0;
  double mean = 0;
  double sd = 0;  // sample standard deviation
  double low = 0;
  double high = 0;
};
// Empty when n < 2. `level` in (0, 1), e.g. 0.95.
std::optional<MeanInterval> ConfidenceInterval(std::span<const double> values, double level = 0.95);

// --- normalisation (eq. 4.1) ---

// What a score becomes when every score of its task is the same (max == min):
// the midpoint, neither best nor worst.
inline constexpr double kTiedNormalisedScore = 0.5;

// (F - min) / (max - min) over the present scores of one task; missing scores
// stay missing.
std::vector<std::optional<double>> NormaliseScores(const std::vector<std::optional<double>>& scores);

// --- correlation (§4.4) ---

struct Correlation {
  int n = 0;
  double r = 0;
  std::optional<double> p;  // two-sided, t with n - 2 df; empty when n < 3
};
// Empty when the lengths differ, n < 2, or either variable is constant.
std::optional<Correlation> Pearson(std::span<const double> x, std::span<const double> y);
// Pearson on the ranks (ties share their mean rank); p by the same t test.
std::optional<Correlation> Spearman(std::span<const double> x, std::span<const double> y);
// 1-based ranks, ties given their mean rank.
std::vector<double> Ranks(std::span<const double> values);
// Kendall's tau-b: (concordant - discordant) pairs over sqrt((n0 - tx)(n0 - ty)),
// n0 = n(n-1)/2, tx and ty the pairs tied in x and in y. Empty when the
// lengths differ, n < 2, or either variable is constant. No p (used on
// rankings of three types, where a test means nothing).
std::optional<double> KendallTau(std::span<const double> x, std::span<const double> y);

// --- differences between groups ---

struct GroupTest {
  double statistic = 0;  // F or H
  double df1 = 0;        // between groups (k - 1)
  double df2 = 0;        // within groups (N - k); 0 for Kruskal-Wallis
  double p = 0;
  // Effect size: eta^2 = SS_between / SS_total for the ANOVA; epsilon^2 =
  // H / (N - 1) for Kruskal-Wallis (Tomczak & Tomczak 2014). Both in [0, 1].
  double effect = 0;
};
// One-way ANOVA: F = MS_between / MS_within, p from F(k - 1, N - k). Empty
// groups are dropped; empty result with fewer than 2 groups, N <= k, or no
// variation at all. No variation within groups but some between: F = inf, p = 0.
std::optional<GroupTest> OneWayAnova(const std::vector<std::vector<double>>& groups);
// Kruskal-Wallis H with the tie correction, p from chi-square(k - 1). Empty
// groups are dropped; empty result with fewer than 2 groups or all values tied.
std::optional<GroupTest> KruskalWallis(const std::vector<std::vector<double>>& groups);

// --- replicates: intervals, robust means, comparisons (issue 16) ---

// The standard normal: P(Z <= z), and the z with P(Z <= z) = p, p in (0, 1).
double NormalCdf(double z);
double NormalQuantile(double p);

// The p-quantile of `values` (non-empty), linear between order statistics:
// h = (n - 1) p, the default of R (type 7) and numpy.
double Quantile(std::span<const double> values, double p);

// Interquartile mean: the mean of what is left after dropping floor(n / 4)
// values from each end of the sorted list (scipy.stats.trim_mean(x, 0.25),
// the IQM of Agarwal et al. 2021, "Deep RL at the edge of the statistical
// precipice"). Equals the mean for n < 4. Empty when n == 0.
std::optional<double> InterquartileMean(std::span<const double> values);

// A percentile-bootstrap interval of the mean (Efron & Tibshirani 1993,
// §13.3): `resamples` resamples of the n values with replacement, drawn from
// Rng(seed); the interval is the (1 - level) / 2 and (1 + level) / 2
// quantiles (Quantile above) of the resampled means. Deterministic: the same
// values and seed give the same bits. Empty when n < 2 or resamples < 2.
struct BootstrapInterval {
  int n = 0;
  double mean = 0;
  double low = 0;
  double high = 0;
};
std::optional<BootstrapInterval> BootstrapMeanInterval(std::span<const double> values, double level, int resamples,
                                                       uint64_t seed);

// Welch's two-sample t test (unequal variances): t = (mean_a - mean_b) / se,
// Welch-Satterthwaite df, two-sided p; Hedges' g = (mean_a - mean_b) /
// pooled sd times the small-sample correction 1 - 3 / (4 (n_a + n_b) - 9).
// Empty when either sample has fewer than 2 values, or neither varies and
// the means are equal. Neither varies but the means differ: t = +-inf, p = 0,
// no g.
struct TwoSampleTest {
  double difference = 0;  // mean_a - mean_b
  double t = 0;
  double df = 0;
  double p = 0;
  std::optional<double> hedges_g;
};
std::optional<TwoSampleTest> WelchTest(std::span<const double> a, std::span<const double> b);

// Holm's step-down adjustment (Holm 1979) of a family of p-values: the i-th
// smallest of m becomes min(1, max over j <= i of (m - j + 1) p_(j)). Empty
// entries stay empty and are not counted in m.
std::vector<std::optional<double>> HolmAdjust(const std::vector<std::optional<double>>& p);

// The two-sided `level` interval of a correlation r over n pairs by Fisher's
// z: tanh(atanh(r) -+ z_{(1+level)/2} / sqrt(n - 3)). Empty when n < 4;
// |r| = 1 gives [r, r].
struct CorrelationInterval {
  double low = 0;
  double high = 0;
};
std::optional<CorrelationInterval> FisherInterval(double r, int n, double level);

// --- simplex projections (§4.5) ---

enum class SimplexProjection {
  kCentral,     // along the ray from the origin: weights (a, b, c) / (a + b + c)
  kOrthogonal,  // perpendicular onto a + b + c = 1 (may leave the triangle)
};

struct SimplexPoint {
  std::array<double, 3> weights{};  // barycentric, summing to 1
  double x = 0, y = 0;              // corners a (0, 0), b (1, 0), c (1/2, sqrt(3)/2)
  double radius = 0;                // |(a, b, c)| / sqrt(3): 1 for (1, 1, 1)
};
// The origin projects (centrally) to the centre with radius 0.
SimplexPoint ProjectToSimplex(double a, double b, double c, SimplexProjection mode = SimplexProjection::kCentral);

// All C(n, 3) index triples i < j < k in lexicographic order.
std::vector<std::array<int, 3>> Triples(int n);

// --- morphology types ---

// "snake", "starfish" or "insect" for names starting with them; otherwise the
// name before its last '-', or the whole name when it has none (a directory
// part and a ".ercs" suffix are dropped first).
std::string MorphologyType(std::string_view name);

}  // namespace ercs
