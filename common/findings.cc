#include "common/findings.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <boost/math/distributions/students_t.hpp>
#include <boost/math/special_functions/beta.hpp>
#include <boost/math/special_functions/erf.hpp>
#include <boost/math/special_functions/gamma.hpp>

#include "common/rng.h"

namespace ercs {
namespace {

// Boost.Math's errors become values: an argument outside a function's domain
// gives NaN (a statistic a sweep's size cannot support is reported missing
// by the callers), an overflow gives infinity; nothing throws.
using Policy = boost::math::policies::policy<
    boost::math::policies::domain_error<boost::math::policies::ignore_error>,
    boost::math::policies::pole_error<boost::math::policies::ignore_error>,
    boost::math::policies::overflow_error<boost::math::policies::ignore_error>,
    boost::math::policies::evaluation_error<boost::math::policies::ignore_error>>;

// Non-empty groups only.
std::vector<std::vector<double>> NonEmpty(const std::vector<std::vector<double>>& groups) {
  std::vector<std::vector<double>> out;
  for (const auto& g : groups) {
    if (!g.empty()) out.push_back(g);
  }
  return out;
}

}  // namespace

double LogGamma(double x) { return boost::math::lgamma(x, Policy()); }

double RegularizedIncompleteBeta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  return boost::math::ibeta(a, b, x, Policy());
}

double RegularizedGammaP(double a, double x) {
  if (x <= 0) return 0;
  return boost::math::gamma_p(a, x, Policy());
}

double RegularizedGammaQ(double a, double x) {
  if (x <= 0) return 1;
  return boost::math::gamma_q(a, x, Policy());
}

double StudentTTwoSided(double t, double df) {
  if (std::isinf(t)) return 0;
  // I_{df / (df + t^2)}(df / 2, 1 / 2): both tails at once, exact for large |t|
  return RegularizedIncompleteBeta(df / 2, 0.5, df / (df + t * t));
}

double StudentTCdf(double t, double df) {
  const double tail = 0.5 * StudentTTwoSided(t, df);
  return t > 0 ? 1 - tail : tail;
}

double StudentTQuantile(double p, double df) {
  if (p <= 0) return -std::numeric_limits<double>::infinity();
  if (p >= 1) return std::numeric_limits<double>::infinity();
  if (p == 0.5) return 0;
  return boost::math::quantile(boost::math::students_t_distribution<double, Policy>(df), p);
}

double FSurvival(double f, double d1, double d2) {
  if (f <= 0) return 1;
  if (std::isinf(f)) return 0;
  return RegularizedIncompleteBeta(d2 / 2, d1 / 2, d2 / (d2 + d1 * f));
}

double ChiSquareSurvival(double x, double df) { return RegularizedGammaQ(df / 2, x / 2); }

double Mean(std::span<const double> values) {
  if (values.empty()) return 0;
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

namespace {
double SumSquaredDeviations(std::span<const double> values) {
  const double m = Mean(values);
  double ss = 0;
  for (double v : values) ss += (v - m) * (v - m);
  return ss;
}
}  // namespace

std::optional<double> SampleVariance(std::span<const double> values) {
  if (values.size() < 2) return std::nullopt;
  return SumSquaredDeviations(values) / static_cast<double>(values.size() - 1);
}

std::optional<double> PopulationVariance(std::span<const double> values) {
  if (values.empty()) return std::nullopt;
  return SumSquaredDeviations(values) / static_cast<double>(values.size());
}

std::optional<MeanInterval> ConfidenceInterval(std::span<const double> values, double level) {
  if (values.size() < 2) return std::nullopt;
  MeanInterval ci;
  ci.n = static_cast<int>(values.size());
  ci.mean = Mean(values);
  ci.sd = std::sqrt(*SampleVariance(values));
  const double half = StudentTQuantile(0.5 + level / 2, ci.n - 1) * ci.sd / std::sqrt(static_cast<double>(ci.n));
  ci.low = ci.mean - half;
  ci.high = ci.mean + half;
  return ci;
}

std::vector<std::optional<double>> NormaliseScores(const std::vector<std::optional<double>>& scores) {
  std::optional<double> lo, hi;
  for (const auto& s : scores) {
    if (!s) continue;
    lo = lo ? std::min(*lo, *s) : *s;
    hi = hi ? std::max(*hi, *s) : *s;
  }
  std::vector<std::optional<double>> out(scores.size());
  for (size_t i = 0; i < scores.size(); ++i) {
    if (!scores[i]) continue;
    out[i] = *hi == *lo ? kTiedNormalisedScore : (*scores[i] - *lo) / (*hi - *lo);
  }
  return out;
}

std::optional<Correlation> Pearson(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size() || x.size() < 2) return std::nullopt;
  const double mx = Mean(x), my = Mean(y);
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  if (sxx == 0 || syy == 0) return std::nullopt;
  Correlation c;
  c.n = static_cast<int>(x.size());
  c.r = std::clamp(sxy / std::sqrt(sxx * syy), -1.0, 1.0);
  if (c.n >= 3) {
    const double df = c.n - 2;
    const double one_minus = 1 - c.r * c.r;
    c.p = one_minus <= 0 ? 0.0 : StudentTTwoSided(c.r * std::sqrt(df / one_minus), df);
  }
  return c;
}

std::vector<double> Ranks(std::span<const double> values) {
  std::vector<size_t> order(values.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return values[a] < values[b]; });
  std::vector<double> ranks(values.size());
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j + 1 < order.size() && values[order[j + 1]] == values[order[i]]) ++j;
    // positions i..j (0-based) share the mean of ranks i+1..j+1
    const double rank = 0.5 * static_cast<double>(i + j) + 1;
    for (size_t k = i; k <= j; ++k) ranks[order[k]] = rank;
    i = j + 1;
  }
  return ranks;
}

std::optional<Correlation> Spearman(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size()) return std::nullopt;
  const std::vector<double> rx = Ranks(x), ry = Ranks(y);
  return Pearson(rx, ry);
}

std::optional<double> KendallTau(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size() || x.size() < 2) return std::nullopt;
  double s = 0, pairs_x = 0, pairs_y = 0;  // pairs not tied in x, in y
  for (size_t i = 0; i < x.size(); ++i) {
    for (size_t j = i + 1; j < x.size(); ++j) {
      const double dx = x[i] - x[j], dy = y[i] - y[j];
      if (dx != 0) ++pairs_x;
      if (dy != 0) ++pairs_y;
      if (dx != 0 && dy != 0) s += (dx > 0) == (dy > 0) ? 1 : -1;
    }
  }
  if (pairs_x == 0 || pairs_y == 0) return std::nullopt;
  return std::clamp(s / std::sqrt(pairs_x * pairs_y), -1.0, 1.0);
}

std::optional<GroupTest> OneWayAnova(const std::vector<std::vector<double>>& input) {
  const std::vector<std::vector<double>> groups = NonEmpty(input);
  const size_t k = groups.size();
  size_t n = 0;
  double total = 0;
  for (const auto& g : groups) {
    n += g.size();
    total += std::accumulate(g.begin(), g.end(), 0.0);
  }
  if (k < 2 || n <= k) return std::nullopt;
  const double grand = total / static_cast<double>(n);
  double ssb = 0, ssw = 0;
  for (const auto& g : groups) {
    const double m = Mean(g);
    ssb += static_cast<double>(g.size()) * (m - grand) * (m - grand);
    ssw += SumSquaredDeviations(g);
  }
  GroupTest t;
  t.df1 = static_cast<double>(k - 1);
  t.df2 = static_cast<double>(n - k);
  t.effect = ssb / (ssb + ssw);
  if (ssw == 0) {
    if (ssb == 0) return std::nullopt;
    t.statistic = std::numeric_limits<double>::infinity();
    t.p = 0;
    return t;
  }
  t.statistic = (ssb / t.df1) / (ssw / t.df2);
  t.p = FSurvival(t.statistic, t.df1, t.df2);
  return t;
}

std::optional<GroupTest> KruskalWallis(const std::vector<std::vector<double>>& input) {
  const std::vector<std::vector<double>> groups = NonEmpty(input);
  const size_t k = groups.size();
  if (k < 2) return std::nullopt;
  std::vector<double> all;
  for (const auto& g : groups) all.insert(all.end(), g.begin(), g.end());
  const double n = static_cast<double>(all.size());
  const std::vector<double> ranks = Ranks(all);

  // tie correction 1 - sum(t^3 - t) / (N^3 - N)
  std::vector<double> sorted = all;
  std::sort(sorted.begin(), sorted.end());
  double ties = 0;
  for (size_t i = 0; i < sorted.size();) {
    size_t j = i;
    while (j < sorted.size() && sorted[j] == sorted[i]) ++j;
    const double t = static_cast<double>(j - i);
    ties += t * t * t - t;
    i = j;
  }
  const double correction = 1 - ties / (n * n * n - n);
  if (correction <= 0) return std::nullopt;

  double sum = 0;
  size_t at = 0;
  for (const auto& g : groups) {
    double r = 0;
    for (size_t i = 0; i < g.size(); ++i) r += ranks[at++];
    sum += r * r / static_cast<double>(g.size());
  }
  GroupTest t;
  t.statistic = (12 / (n * (n + 1)) * sum - 3 * (n + 1)) / correction;
  t.df1 = static_cast<double>(k - 1);
  t.p = ChiSquareSurvival(t.statistic, t.df1);
  t.effect = n > 1 ? std::clamp(t.statistic / (n - 1), 0.0, 1.0) : 0;
  return t;
}

double NormalCdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

double NormalQuantile(double p) {
  if (p <= 0) return -std::numeric_limits<double>::infinity();
  if (p >= 1) return std::numeric_limits<double>::infinity();
  return -std::sqrt(2.0) * boost::math::erfc_inv(2 * p, Policy());
}

double Quantile(std::span<const double> values, double p) {
  std::vector<double> v(values.begin(), values.end());
  std::sort(v.begin(), v.end());
  const double h = (static_cast<double>(v.size()) - 1) * std::clamp(p, 0.0, 1.0);
  const size_t lo = static_cast<size_t>(std::floor(h));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

std::optional<double> InterquartileMean(std::span<const double> values) {
  if (values.empty()) return std::nullopt;
  std::vector<double> v(values.begin(), values.end());
  std::sort(v.begin(), v.end());
  const size_t cut = v.size() / 4;
  return Mean(std::span<const double>(v).subspan(cut, v.size() - 2 * cut));
}

std::optional<BootstrapInterval> BootstrapMeanInterval(std::span<const double> values, double level, int resamples,
                                                       uint64_t seed) {
  if (values.size() < 2 || resamples < 2) return std::nullopt;
  const int n = static_cast<int>(values.size());
  Rng rng(seed);
  std::vector<double> means(static_cast<size_t>(resamples));
  for (double& m : means) {
    double sum = 0;
    for (int i = 0; i < n; ++i) sum += values[static_cast<size_t>(rng.UniformInt(n))];
    m = sum / n;
  }
  BootstrapInterval b;
  b.n = n;
  b.mean = Mean(values);
  b.low = Quantile(means, (1 - level) / 2);
  b.high = Quantile(means, (1 + level) / 2);
  return b;
}

std::optional<TwoSampleTest> WelchTest(std::span<const double> a, std::span<const double> b) {
  if (a.size() < 2 || b.size() < 2) return std::nullopt;
  const double na = static_cast<double>(a.size()), nb = static_cast<double>(b.size());
  const double va = *SampleVariance(a), vb = *SampleVariance(b);
  TwoSampleTest t;
  t.difference = Mean(a) - Mean(b);
  const double se2 = va / na + vb / nb;
  if (se2 == 0) {
    if (t.difference == 0) return std::nullopt;
    t.t = t.difference > 0 ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity();
    t.df = na + nb - 2;
    t.p = 0;
    return t;
  }
  t.t = t.difference / std::sqrt(se2);
  t.df = se2 * se2 / ((va / na) * (va / na) / (na - 1) + (vb / nb) * (vb / nb) / (nb - 1));
  t.p = StudentTTwoSided(t.t, t.df);
  const double pooled = std::sqrt(((na - 1) * va + (nb - 1) * vb) / (na + nb - 2));
  if (pooled > 0) t.hedges_g = t.difference / pooled * (1 - 3 / (4 * (na + nb) - 9));
  return t;
}

std::vector<std::optional<double>> HolmAdjust(const std::vector<std::optional<double>>& p) {
  std::vector<size_t> order;
  for (size_t i = 0; i < p.size(); ++i) {
    if (p[i]) order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) { return *p[x] < *p[y]; });
  std::vector<std::optional<double>> out(p.size());
  const double m = static_cast<double>(order.size());
  double running = 0;
  for (size_t r = 0; r < order.size(); ++r) {
    running = std::max(running, std::min(1.0, (m - static_cast<double>(r)) * *p[order[r]]));
    out[order[r]] = running;
  }
  return out;
}

std::optional<CorrelationInterval> FisherInterval(double r, int n, double level) {
  if (n < 4) return std::nullopt;
  if (std::fabs(r) >= 1) return CorrelationInterval{r, r};
  const double z = std::atanh(r), half = NormalQuantile((1 + level) / 2) / std::sqrt(n - 3.0);
  return CorrelationInterval{std::tanh(z - half), std::tanh(z + half)};
}

SimplexPoint ProjectToSimplex(double a, double b, double c, SimplexProjection mode) {
  SimplexPoint p;
  const double sum = a + b + c;
  if (mode == SimplexProjection::kOrthogonal) {
    const double shift = (1 - sum) / 3;
    p.weights = {a + shift, b + shift, c + shift};
  } else if (sum == 0) {
    p.weights = {1.0 / 3, 1.0 / 3, 1.0 / 3};
  } else {
    p.weights = {a / sum, b / sum, c / sum};
  }
  p.x = p.weights[1] + 0.5 * p.weights[2];
  p.y = std::sqrt(3.0) / 2 * p.weights[2];
  p.radius = std::sqrt(a * a + b * b + c * c) / std::sqrt(3.0);
  return p;
}

std::vector<std::array<int, 3>> Triples(int n) {
  std::vector<std::array<int, 3>> out;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      for (int k = j + 1; k < n; ++k) out.push_back({i, j, k});
    }
  }
  return out;
}

std::string MorphologyType(std::string_view name) {
  const size_t slash = name.find_last_of('/');
  if (slash != std::string_view::npos) name.remove_prefix(slash + 1);
  constexpr std::string_view kSuffix = ".ercs";
  if (name.size() > kSuffix.size() && name.substr(name.size() - kSuffix.size()) == kSuffix) {
    name.remove_suffix(kSuffix.size());
  }
  for (std::string_view family : {"starfish", "snake", "insect"}) {
    if (name.substr(0, family.size()) == family) return std::string(family);
  }
  const size_t dash = name.find_last_of('-');
  if (dash != std::string_view::npos && dash > 0) return std::string(name.substr(0, dash));
  return std::string(name);
}

}  // namespace ercs
