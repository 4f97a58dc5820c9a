// The report's findings with replicates (issue 16): per (morphology, task)
// the mean over replicates with a bootstrap interval, the interquartile mean
// and the spread; comparisons of types with the instances as units and of
// instances with the replicates as units, effect sizes beside p-values, Holm
// across the tasks; a verdict on each of the report's claims; all of it at
// several generation budgets (generation g never depends on the total), plus
// convergence curves and each experiment's budget.
#include <algorithm>
#include <climits>
#include <cmath>
#include <functional>
#include <set>

#include "common/findings.h"
#include "common/rng.h"
#include "db/report_internal.h"

namespace ercs::report {
namespace {

using Scores = std::vector<std::vector<std::vector<double>>>;  // [instance][task position] -> replicates

// --- what the report claims (Chapter 4), by task index 0..5 ---

// The instance with the highest score F at each task (Tables A.1-A.3,
// docs/results/report/tables-A1-A3.csv); §4.2 reads the best type from them:
// "in 5 out of 6 tasks the instance with the highest score was a starfish".
constexpr std::array<const char*, 6> kReportBestInstance = {"starfish-2", "starfish-3", "starfish-1",
                                                            "starfish-2", "insect-1",   "starfish-2"};
// §4.2: "type 1 (starfish) instances obtain the highest scores over the
// range of tasks, with type 2 (insect) and type 0 (snake) second and third".
constexpr std::array<const char*, 3> kReportRanking = {"starfish", "insect", "snake"};
// §4.3, Table 4.1: mean variance starfish 0.09635 (specialist), snake 0.0461 (generalist).
constexpr const char* kReportSpecialist = "starfish";
constexpr const char* kReportGeneralist = "snake";

// --- one budget's numbers ---

// Each experiment's best valid fitness in its generations < `generations`.
Scores ScoresAt(const Model& m, int generations) {
  std::map<std::string, size_t> instance_of;
  for (size_t i = 0; i < m.instances.size(); ++i) instance_of[m.instances[i].name] = i;
  std::map<int, size_t> task_pos;
  for (size_t t = 0; t < m.tasks.size(); ++t) task_pos[m.tasks[t]] = t;
  Scores s(m.instances.size(), std::vector<std::vector<double>>(m.tasks.size()));
  for (const ExperimentRecord& e : m.experiments) {
    std::optional<double> best;
    for (const GenerationStatsRecord& g : m.generations.at(e.index)) {
      // an invalid individual is stored at kInvalidFitness, below every valid one
      if (g.generation >= generations || g.valid == 0 || !g.best) continue;
      best = best ? std::max(*best, *g.best) : *g.best;
    }
    if (best) s[instance_of.at(e.morphology)][task_pos.at(e.task)].push_back(*best);
  }
  return s;
}

struct Numbers {
  Scores scores;
  std::vector<std::vector<std::optional<double>>> mean, normalised;  // instance means [instance][task]
  std::vector<std::optional<double>> variance;                       // across tasks, Table 4.1
  int min_replicates = INT_MAX;
};

Numbers Arrange(const Model& m, Scores scores) {
  Numbers n;
  n.scores = std::move(scores);
  const size_t ni = m.instances.size(), nt = m.tasks.size();
  n.mean.assign(ni, std::vector<std::optional<double>>(nt));
  n.normalised = n.mean;
  for (size_t i = 0; i < ni; ++i) {
    for (size_t t = 0; t < nt; ++t) {
      const auto& r = n.scores[i][t];
      n.min_replicates = std::min(n.min_replicates, static_cast<int>(r.size()));
      if (!r.empty()) n.mean[i][t] = Mean(r);
    }
  }
  if (n.min_replicates == INT_MAX) n.min_replicates = 0;
  for (size_t t = 0; t < nt; ++t) {
    std::vector<std::optional<double>> column;
    for (size_t i = 0; i < ni; ++i) column.push_back(n.mean[i][t]);
    const auto norm = NormaliseScores(column);
    for (size_t i = 0; i < ni; ++i) n.normalised[i][t] = norm[i];
  }
  for (size_t i = 0; i < ni; ++i) {
    std::vector<double> v;
    for (size_t t = 0; t < nt; ++t) {
      if (n.normalised[i][t]) v.push_back(*n.normalised[i][t]);
    }
    n.variance.push_back(v.size() == nt ? SampleVariance(v) : std::nullopt);
  }
  return n;
}

std::optional<size_t> TypeIndex(const Model& m, const std::string& name) {
  for (size_t ty = 0; ty < m.types.size(); ++ty) {
    if (m.types[ty] == name) return ty;
  }
  return std::nullopt;
}

std::optional<size_t> InstanceIndex(const Model& m, const std::string& name) {
  for (size_t i = 0; i < m.instances.size(); ++i) {
    if (m.instances[i].name == name) return i;
  }
  return std::nullopt;
}

// Per type, the values `of(i)` of its instances that have one.
template <typename F>
std::vector<std::vector<double>> ByType(const Model& m, F of) {
  std::vector<std::vector<double>> g(m.types.size());
  for (size_t i = 0; i < m.instances.size(); ++i) {
    if (std::optional<double> v = of(i)) g[m.instances[i].type].push_back(*v);
  }
  return g;
}

// The groups ranked by mean, best first (empty groups left out).
std::vector<size_t> RankGroups(const std::vector<std::vector<double>>& groups) {
  std::vector<size_t> order;
  for (size_t g = 0; g < groups.size(); ++g) {
    if (!groups[g].empty()) order.push_back(g);
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t x, size_t y) { return Mean(groups[x]) > Mean(groups[y]); });
  return order;
}

std::string Test(const std::optional<TwoSampleTest>& w, const std::optional<double>& holm, const std::string& family) {
  if (!w) return "no test (fewer than 2 values a side, or no variation)";
  std::string out = "Welch t = " + PageNumber(w->t) + ", df = " + Format("%.3g", w->df) + ", p = " +
                    Format("%.3g", w->p);
  if (holm) out += ", Holm p = " + Format("%.3g", *holm) + " (" + family + ")";
  if (w->hedges_g) out += ", Hedges g = " + Format("%.3g", *w->hedges_g);
  return out;
}

bool Decided(const std::optional<double>& holm) { return holm && *holm < kSignificance; }

std::string Verdict(bool holds, bool fails) { return holds ? "holds" : fails ? "fails" : "undecided"; }

struct Claim {
  std::string claim, report, finding, verdict, evidence;
};

// --- comparisons at one task ---

// The best of `groups` against the runner-up, or against `claimed` when that
// is not the best: the deciding test of the claim "`claimed` is best".
struct BestAt {
  std::optional<size_t> best, runner_up;
  std::optional<TwoSampleTest> best_vs_runner, deciding;
  std::optional<double> holm_runner, holm_deciding;
  bool claimed_present = false;  // the claimed group is in the sweep, with values
};

BestAt CompareBest(const std::vector<std::vector<double>>& groups, std::optional<size_t> claimed) {
  BestAt b;
  const std::vector<size_t> order = RankGroups(groups);
  b.claimed_present = claimed && !groups[*claimed].empty();
  if (order.empty()) return b;
  b.best = order[0];
  if (order.size() > 1) {
    b.runner_up = order[1];
    b.best_vs_runner = WelchTest(groups[order[0]], groups[order[1]]);
  }
  if (claimed && *claimed != order[0] && !groups[*claimed].empty()) {
    b.deciding = WelchTest(groups[order[0]], groups[*claimed]);
  } else {
    b.deciding = b.best_vs_runner;
  }
  return b;
}

void AdjustAcrossTasks(std::vector<BestAt>& at) {
  std::vector<std::optional<double>> pr, pd;
  for (const BestAt& b : at) {
    pr.push_back(b.best_vs_runner ? std::optional(b.best_vs_runner->p) : std::nullopt);
    pd.push_back(b.deciding ? std::optional(b.deciding->p) : std::nullopt);
  }
  const auto hr = HolmAdjust(pr), hd = HolmAdjust(pd);
  for (size_t t = 0; t < at.size(); ++t) {
    at[t].holm_runner = hr[t];
    at[t].holm_deciding = hd[t];
  }
}

std::string ReportType(int task) {
  return task >= 0 && task < 6 ? MorphologyType(kReportBestInstance[static_cast<size_t>(task)]) : "";
}

// --- the tables of one budget ---

void ReplicateStats(const Model& m, const Numbers& n, BudgetFindings& f) {
  f.replicate_stats = {"",
                       {"generations", "morphology", "type", "task", "task_name", "replicates", "mean", "ci95_low",
                        "ci95_high", "iqm", "sd", "min", "max", "t95_low", "t95_high"},
                       {}};
  for (size_t i = 0; i < m.instances.size(); ++i) {
    for (size_t t = 0; t < m.tasks.size(); ++t) {
      const auto& r = n.scores[i][t];
      const bool enough = static_cast<int>(r.size()) >= kMinReplicates;
      std::optional<BootstrapInterval> ci;
      if (enough) ci = BootstrapMeanInterval(r, kConfidenceLevel, kBootstrapResamples, MixSeed({kBootstrapSeed, i, t}));
      // Beside the bootstrap, the t interval: with few replicates the
      // percentile bootstrap under-covers (with 3 its bounds are the minimum
      // and the maximum), the t interval does not under normality.
      std::optional<MeanInterval> t_ci;
      if (enough) t_ci = ConfidenceInterval(r, kConfidenceLevel);
      std::optional<double> sd;
      if (auto v = SampleVariance(r)) sd = std::sqrt(*v);
      const bool any = !r.empty();
      f.replicate_stats.rows.push_back(
          {Value::Int(f.generations), Value::Text(m.instances[i].name), Value::Text(m.types[m.instances[i].type]),
           Value::Int(m.tasks[t]), Value::Text(TaskLabel(m.tasks[t])), Value::Int(static_cast<int64_t>(r.size())),
           Value::Num(n.mean[i][t]), Value::Num(ci ? std::optional(ci->low) : std::nullopt),
           Value::Num(ci ? std::optional(ci->high) : std::nullopt),
           Value::Num(enough ? InterquartileMean(r) : std::nullopt), Value::Num(sd),
           Value::Num(any ? std::optional(*std::min_element(r.begin(), r.end())) : std::nullopt),
           Value::Num(any ? std::optional(*std::max_element(r.begin(), r.end())) : std::nullopt),
           Value::Num(t_ci ? std::optional(t_ci->low) : std::nullopt),
           Value::Num(t_ci ? std::optional(t_ci->high) : std::nullopt)});
    }
  }
}

std::vector<BestAt> TypeComparisons(const Model& m, const Numbers& n, BudgetFindings& f) {
  f.type_comparisons = {"",
                        {"generations", "task", "task_name", "instances", "best_type", "best_mean", "runner_up",
                         "runner_up_mean", "welch_t", "welch_df", "welch_p", "welch_p_holm", "hedges_g", "decided",
                         "report_type", "claim_p_holm"},
                        {}};
  std::vector<BestAt> at;
  std::vector<std::vector<std::vector<double>>> groups;
  for (size_t t = 0; t < m.tasks.size(); ++t) {
    groups.push_back(ByType(m, [&](size_t i) { return n.mean[i][t]; }));
    at.push_back(CompareBest(groups.back(), TypeIndex(m, ReportType(m.tasks[t]))));
  }
  AdjustAcrossTasks(at);
  for (size_t t = 0; t < m.tasks.size(); ++t) {
    const BestAt& b = at[t];
    int64_t k = 0;
    for (const auto& g : groups[t]) k += static_cast<int64_t>(g.size());
    auto name = [&](std::optional<size_t> ty) { return Value::Text(ty ? m.types[*ty] : ""); };
    auto mean = [&](std::optional<size_t> ty) {
      return Value::Num(ty ? std::optional(Mean(groups[t][*ty])) : std::nullopt);
    };
    const auto& w = b.best_vs_runner;
    f.type_comparisons.rows.push_back(
        {Value::Int(f.generations), Value::Int(m.tasks[t]), Value::Text(TaskLabel(m.tasks[t])), Value::Int(k),
         name(b.best), mean(b.best), name(b.runner_up), mean(b.runner_up),
         Value::Num(w ? std::optional(w->t) : std::nullopt), Value::Num(w ? std::optional(w->df) : std::nullopt),
         Value::Num(w ? std::optional(w->p) : std::nullopt, "%.3g"), Value::Num(b.holm_runner, "%.3g"),
         Value::Num(w ? w->hedges_g : std::nullopt, "%.3g"), Value::Int(Decided(b.holm_runner) ? 1 : 0),
         Value::Text(ReportType(m.tasks[t])), Value::Num(b.holm_deciding, "%.3g")});
  }
  return at;
}

// Instances at each task, their replicates as samples; only with enough replicates.
std::vector<BestAt> InstanceComparisons(const Model& m, const Numbers& n, BudgetFindings& f) {
  f.instance_comparisons = {"",
                            {"generations", "task", "task_name", "best", "best_mean", "runner_up", "runner_up_mean",
                             "welch_p", "welch_p_holm", "hedges_g", "decided", "report_best", "claim_p_holm"},
                            {}};
  std::vector<BestAt> at;
  if (n.min_replicates < kMinReplicates) return at;
  for (size_t t = 0; t < m.tasks.size(); ++t) {
    std::vector<std::vector<double>> groups;
    for (size_t i = 0; i < m.instances.size(); ++i) groups.push_back(n.scores[i][t]);
    const int task = m.tasks[t];
    const std::string report = task >= 0 && task < 6 ? kReportBestInstance[static_cast<size_t>(task)] : "";
    at.push_back(CompareBest(groups, InstanceIndex(m, report)));
  }
  AdjustAcrossTasks(at);
  for (size_t t = 0; t < m.tasks.size(); ++t) {
    const BestAt& b = at[t];
    auto name = [&](std::optional<size_t> i) { return Value::Text(i ? m.instances[*i].name : ""); };
    auto mean = [&](std::optional<size_t> i) { return Value::Num(i ? n.mean[*i][t] : std::nullopt); };
    const auto& w = b.best_vs_runner;
    const int task = m.tasks[t];
    f.instance_comparisons.rows.push_back(
        {Value::Int(f.generations), Value::Int(task), Value::Text(TaskLabel(task)), name(b.best), mean(b.best),
         name(b.runner_up), mean(b.runner_up), Value::Num(w ? std::optional(w->p) : std::nullopt, "%.3g"),
         Value::Num(b.holm_runner, "%.3g"), Value::Num(w ? w->hedges_g : std::nullopt, "%.3g"),
         Value::Int(Decided(b.holm_runner) ? 1 : 0),
         Value::Text(task >= 0 && task < 6 ? kReportBestInstance[static_cast<size_t>(task)] : ""),
         Value::Num(b.holm_deciding, "%.3g")});
  }
  return at;
}

// --- verdicts on the report's claims ---

// "`report` is best at each task": per task, holds when our best is the
// claimed one and beats the runner-up, fails when our best beats the claimed
// one (Holm across tasks of the deciding test), else undecided.
template <typename Name>
void BestClaims(const Model& m, const std::vector<BestAt>& at, const std::string& what, const std::string& units,
                Name claimed_name, const std::function<std::string(size_t)>& label, std::vector<Claim>& out) {
  for (size_t t = 0; t < at.size(); ++t) {
    const BestAt& b = at[t];
    const int task = m.tasks[t];
    const std::string claimed = claimed_name(task);
    Claim c{"best " + what + " at " + TaskLabel(task), claimed, b.best ? label(*b.best) : "-", "undecided", ""};
    if (claimed.empty()) {
      c.evidence = "the report has no claim for this task";
    } else if (!b.best) {
      c.evidence = "no scores at this task";
    } else if (!b.claimed_present) {
      c.evidence = "the sweep has no scores of " + claimed + " at this task";
    } else {
      const bool same = label(*b.best) == claimed;
      const std::string vs = same ? (b.runner_up ? label(*b.runner_up) : "-") : claimed;
      c.verdict = Verdict(same && Decided(b.holm_deciding), !same && Decided(b.holm_deciding));
      c.evidence = label(*b.best) + " against " + vs + " (" + units + "): " +
                   Test(b.deciding, b.holm_deciding, std::to_string(at.size()) + " tasks");
    }
    out.push_back(std::move(c));
  }
}

// §4.2's ranking over all tasks: each instance's mean normalised score.
Claim RankingClaim(const Model& m, const Numbers& n) {
  const auto groups = ByType(m, [&](size_t i) -> std::optional<double> {
    std::vector<double> v;
    for (const auto& x : n.normalised[i]) {
      if (x) v.push_back(*x);
    }
    return v.size() == m.tasks.size() && !v.empty() ? std::optional(Mean(v)) : std::nullopt;
  });
  Claim c{"type ranking over all tasks (mean normalised score)", "starfish > insect > snake", "", "undecided", ""};
  const std::vector<size_t> order = RankGroups(groups);
  for (size_t r = 0; r < order.size(); ++r) {
    c.finding += (r ? " > " : "") + m.types[order[r]] + " " + PageNumber(Mean(groups[order[r]]));
  }
  std::vector<std::optional<TwoSampleTest>> tests;
  std::vector<std::optional<double>> p;
  for (size_t k = 0; k + 1 < kReportRanking.size(); ++k) {
    auto a = TypeIndex(m, kReportRanking[k]), b = TypeIndex(m, kReportRanking[k + 1]);
    tests.push_back(a && b ? WelchTest(groups[*a], groups[*b]) : std::nullopt);
    p.push_back(tests.back() ? std::optional(tests.back()->p) : std::nullopt);
  }
  const auto holm = HolmAdjust(p);
  bool all = true, reversed = false;
  for (size_t k = 0; k < tests.size(); ++k) {
    const bool decided = Decided(holm[k]);
    all = all && decided && tests[k]->difference > 0;
    reversed = reversed || (decided && tests[k]->difference < 0);
    c.evidence += std::string(k ? "; " : "") + kReportRanking[k] + " - " + kReportRanking[k + 1] + ": " +
                  (tests[k] ? "difference " + PageNumber(tests[k]->difference) + ", " : "") +
                  Test(tests[k], holm[k], "2 pairs");
  }
  c.verdict = Verdict(all, reversed);
  c.evidence = "instances as units; " + c.evidence;
  return c;
}

// Table 4.1's roles, and H2 (some types specialists, others generalists).
void RoleClaims(const Model& m, const Numbers& n, std::vector<Claim>& out) {
  const auto groups = ByType(m, [&](size_t i) { return n.variance[i]; });
  const std::vector<size_t> order = RankGroups(groups);
  Claim roles{"Table 4.1: specialist and generalist type", std::string(kReportSpecialist) + " specialist, " +
                                                               kReportGeneralist + " generalist",
              "", "undecided", ""};
  if (order.size() >= 2) {
    roles.finding = m.types[order.front()] + " specialist (mean variance " + PageNumber(Mean(groups[order.front()])) +
                    "), " + m.types[order.back()] + " generalist (" + PageNumber(Mean(groups[order.back()])) + ")";
  }
  const auto s = TypeIndex(m, kReportSpecialist), g = TypeIndex(m, kReportGeneralist);
  if (!s || !g || order.size() < 2) {
    roles.evidence = "needs both types and a variance across all tasks for their instances";
  } else {
    // the report's pair, then every other type against each of them
    std::vector<std::pair<std::string, std::optional<TwoSampleTest>>> tests = {
        {m.types[*s] + " - " + m.types[*g], WelchTest(groups[*s], groups[*g])}};
    for (size_t x : order) {
      if (x == *s || x == *g) continue;
      tests.emplace_back(m.types[x] + " - " + m.types[*s], WelchTest(groups[x], groups[*s]));
      tests.emplace_back(m.types[x] + " - " + m.types[*g], WelchTest(groups[x], groups[*g]));
    }
    std::vector<std::optional<double>> p;
    for (const auto& [_, t] : tests) p.push_back(t ? std::optional(t->p) : std::nullopt);
    const auto holm = HolmAdjust(p);
    const bool pair = Decided(holm[0]) && tests[0].second->difference > 0;
    bool against = Decided(holm[0]) && tests[0].second->difference < 0;
    for (size_t k = 1; k < tests.size(); ++k) {
      // another type decidedly above the specialist (odd k) or below the generalist (even k)
      const bool above = k % 2 == 1;
      if (Decided(holm[k]) && (above ? tests[k].second->difference > 0 : tests[k].second->difference < 0)) {
        against = true;
      }
    }
    const bool same = order.front() == *s && order.back() == *g;
    roles.verdict = Verdict(same && pair && !against, against);
    for (size_t k = 0; k < tests.size(); ++k) {
      roles.evidence += (k ? "; " : "") + tests[k].first + ": " +
                        Test(tests[k].second, holm[k], std::to_string(tests.size()) + " pairs");
    }
    roles.evidence = "each instance's sample variance of its normalised scores across tasks; " + roles.evidence;
  }
  out.push_back(std::move(roles));

  Claim h2{"H2: some types are specialists, others generalists", "holds (§4.3)", "", "undecided", ""};
  const std::optional<GroupTest> f = OneWayAnova(groups);
  if (f) {
    h2.finding = Decided(f->p) ? "the types' variances differ" : "no difference shown";
    h2.verdict = Decided(f->p) ? "holds" : "undecided";
    h2.evidence = "one-way ANOVA of the instances' variances across types: F = " + PageNumber(f->statistic) +
                  ", p = " + Format("%.3g", f->p) + ", eta^2 = " + Format("%.3g", f->effect) +
                  "; no equivalence margin is set, so H2 is never called failed";
  } else {
    h2.evidence = "too few instances with a variance across all tasks";
  }
  out.push_back(std::move(h2));
}

// H1: the type that excels differs from task to task.
Claim H1Claim(const Model& m, const std::vector<BestAt>& types) {
  Claim c{"H1: the morphologies that excel differ from task to task", "holds (§4.2, §4.5)", "", "undecided", ""};
  std::set<size_t> decided_best;
  int decided_tasks = 0;
  for (size_t t = 0; t < types.size(); ++t) {
    const BestAt& b = types[t];
    if (!b.best) continue;
    const bool d = Decided(b.holm_runner);
    c.finding += (c.finding.empty() ? "" : ", ") + TaskLabel(m.tasks[t]) + " " + m.types[*b.best] + (d ? "" : "?");
    if (d) {
      decided_best.insert(*b.best);
      ++decided_tasks;
    }
  }
  // one task cannot show a difference between tasks either way
  const bool everywhere =
      types.size() >= 2 && decided_tasks == static_cast<int>(types.size()) && decided_best.size() == 1;
  c.verdict = Verdict(decided_best.size() >= 2, everywhere);
  c.evidence = "best type per task, '?' where it does not beat the runner-up (Welch over instance means, Holm "
               "across " + std::to_string(types.size()) + " tasks); " + std::to_string(decided_tasks) +
               " tasks decided, " + std::to_string(decided_best.size()) + " distinct decided best types";
  return c;
}

// H3: some feature correlates with the scores of some task.
Claim H3Claim(const Model& m, const Numbers& n) {
  Claim c{"H3: the features correlate with the tasks the morphologies excel at", "fails (§4.4)", "", "undecided",
          ""};
  std::vector<std::optional<double>> p;
  std::vector<std::string> label;
  bool all_small = true;
  size_t most = 0;  // instances with a score, at the task with the most
  for (const auto& [fname, field] : FeatureList()) {
    for (size_t t = 0; t < m.tasks.size(); ++t) {
      std::vector<double> x, y;
      for (size_t i = 0; i < m.instances.size(); ++i) {
        if (!m.instances[i].features || !n.mean[i][t]) continue;
        x.push_back((*m.instances[i].features).*field);
        y.push_back(*n.mean[i][t]);
      }
      most = std::max(most, x.size());
      if (x.size() < static_cast<size_t>(kMinCorrelationInstances)) {
        p.push_back(std::nullopt);
        label.push_back("");
        all_small = false;
        continue;
      }
      const std::optional<Correlation> r = Pearson(x, y);
      p.push_back(r ? r->p : std::nullopt);
      label.push_back(fname + "/" + TaskLabel(m.tasks[t]) + (r ? " r = " + PageNumber(r->r) : ""));
      const auto ci = r ? FisherInterval(r->r, r->n, kConfidenceLevel) : std::nullopt;
      all_small = all_small && ci && ci->low > -kCorrelationMargin && ci->high < kCorrelationMargin;
    }
  }
  const auto holm = HolmAdjust(p);
  int significant = 0, tested = 0;
  for (size_t k = 0; k < holm.size(); ++k) {
    if (!holm[k]) continue;
    ++tested;
    if (Decided(holm[k])) {
      ++significant;
      c.evidence += label[k] + " (Holm p = " + Format("%.3g", *holm[k]) + "); ";
    }
  }
  if (most < static_cast<size_t>(kMinCorrelationInstances)) {
    c.finding = "not tested";
    c.evidence = "a feature-task correlation is tested over at least " + std::to_string(kMinCorrelationInstances) +
                 " instances; this sweep has " + std::to_string(most) + " with scores at a task";
    return c;
  }
  c.finding = std::to_string(significant) + " of " + std::to_string(tested) + " feature-task correlations significant";
  c.verdict = Verdict(significant > 0, tested > 0 && significant == 0 && all_small);
  c.evidence += "Pearson r of parts, spines, length with the instance means, Holm across " + std::to_string(tested) +
                " tests; fails only if every 95% Fisher interval of r lies inside (-" + PageNumber(kCorrelationMargin) +
                ", " + PageNumber(kCorrelationMargin) + ")" + (all_small ? " (they do)" : " (they do not)");
  return c;
}

void Verdicts(const Model& m, const Numbers& n, const std::vector<BestAt>& types,
              const std::vector<BestAt>& instances, BudgetFindings& f) {
  std::vector<Claim> claims;
  BestClaims(m, types, "type", "instance means as units", ReportType,
             [&](size_t ty) { return m.types[ty]; }, claims);
  if (!instances.empty()) {
    BestClaims(
        m, instances, "instance", "replicates as units",
        [](int task) { return task >= 0 && task < 6 ? std::string(kReportBestInstance[static_cast<size_t>(task)]) : ""; },
        [&](size_t i) { return m.instances[i].name; }, claims);
  }
  claims.push_back(RankingClaim(m, n));
  RoleClaims(m, n, claims);
  claims.push_back(H1Claim(m, types));
  claims.push_back(H3Claim(m, n));
  f.verdicts = {"", {"generations", "claim", "report", "finding", "verdict", "evidence"}, {}};
  for (Claim& c : claims) {
    f.holds += c.verdict == "holds";
    f.fails += c.verdict == "fails";
    f.undecided += c.verdict == "undecided";
    Value v = Value::Text(c.verdict);
    v.alarm = c.verdict == "fails";
    f.verdicts.rows.push_back({Value::Int(f.generations), Value::Text(c.claim), Value::Text(c.report),
                               Value::Text(c.finding), v, Value::Text(c.evidence)});
  }
}

BudgetFindings FindingsAt(const Model& m, int generations, bool everything) {
  BudgetFindings f;
  f.generations = generations;
  f.everything = everything;
  f.fewest = generations;
  const Numbers n = Arrange(m, ScoresAt(m, generations));
  f.min_replicates = n.min_replicates;
  ReplicateStats(m, n, f);
  const std::vector<BestAt> types = TypeComparisons(m, n, f);
  const std::vector<BestAt> instances = InstanceComparisons(m, n, f);
  if (n.min_replicates < kMinReplicates) {
    const std::string have = "; some (morphology, task) has " + std::to_string(n.min_replicates) + ", " +
                             std::to_string(kMinReplicates) + " are needed";
    f.cannot_state = {
        "a 95% bootstrap interval and the interquartile mean of each (morphology, task) over its replicates" + have,
        "which instance is best at each task, and whether the report's best instance (Tables A.1-A.3) is" + have,
        "that a type difference is morphology rather than GA luck: each instance mean rests on " +
            std::to_string(n.min_replicates) + " GA run(s), so the type comparisons below mix the two"};
  }
  Verdicts(m, n, types, instances, f);
  return f;
}

// --- convergence and budgets over the whole sweep ---

// One experiment's running totals through each stored generation.
struct SoFar {
  std::vector<std::optional<double>> best;  // valid best so far
  std::vector<int64_t> bred, run;           // chromosomes bred, evaluations run, cumulative
};

SoFar RunningTotals(const Model& m, const ExperimentRecord& e) {
  SoFar s;
  std::optional<double> best;
  int64_t bred = 0, run = 0;
  const auto ev = m.evaluations.find(e.index);
  for (const GenerationStatsRecord& g : m.generations.at(e.index)) {
    bred += g.individuals;
    if (ev != m.evaluations.end()) {
      auto c = ev->second.find(g.generation);
      run += c == ev->second.end() ? 0 : c->second;
    }
    if (g.valid > 0 && g.best) best = best ? std::max(*best, *g.best) : *g.best;
    s.best.push_back(best);
    s.bred.push_back(bred);
    s.run.push_back(run);
  }
  return s;
}

// Ours: the fewest instance means a convergence band is drawn from.
constexpr size_t kMinBandInstances = 3;

// Per task and type and generation: each instance's mean best-so-far over
// its replicates that have reached it, then the mean and a 95% t interval
// over the instances; x is the mean evaluations run by those replicates.
Table Convergence(const Model& m, int stored) {
  Table c{"convergence.csv",
          {"task", "task_name", "type", "generation", "instances", "chromosomes", "evaluations", "mean_best",
           "ci95_low", "ci95_high"},
          {}};
  // [task position][instance] -> its experiments' running totals
  std::map<std::string, size_t> instance_of;
  for (size_t i = 0; i < m.instances.size(); ++i) instance_of[m.instances[i].name] = i;
  std::map<int, size_t> task_pos;
  for (size_t t = 0; t < m.tasks.size(); ++t) task_pos[m.tasks[t]] = t;
  std::vector<std::vector<std::vector<SoFar>>> runs(m.tasks.size(), std::vector<std::vector<SoFar>>(m.instances.size()));
  for (const ExperimentRecord& e : m.experiments) {
    runs[task_pos.at(e.task)][instance_of.at(e.morphology)].push_back(RunningTotals(m, e));
  }
  for (size_t t = 0; t < m.tasks.size(); ++t) {
    for (size_t ty = 0; ty < m.types.size(); ++ty) {
      for (int g = 0; g < stored; ++g) {
        const size_t k = static_cast<size_t>(g);
        std::vector<double> means;
        double chromosomes = 0, evaluations = 0;
        int replicates = 0;
        for (size_t i = 0; i < m.instances.size(); ++i) {
          if (m.instances[i].type != static_cast<int>(ty)) continue;
          std::vector<double> reps;
          for (const SoFar& r : runs[t][i]) {
            if (r.best.size() <= k || !r.best[k]) continue;  // not there yet, or nothing valid
            reps.push_back(*r.best[k]);
            chromosomes += static_cast<double>(r.bred[k]);
            evaluations += static_cast<double>(r.run[k]);
            ++replicates;
          }
          if (!reps.empty()) means.push_back(Mean(reps));
        }
        if (means.empty()) continue;
        // a band from fewer than kMinBandInstances means is not shown (from 2,
        // t(0.975, 1) = 12.7 stretches it far past what the task can score)
        const std::optional<MeanInterval> ci = means.size() >= kMinBandInstances
                                                   ? ConfidenceInterval(means, kConfidenceLevel)
                                                   : std::nullopt;
        c.rows.push_back({Value::Int(m.tasks[t]), Value::Text(TaskLabel(m.tasks[t])), Value::Text(m.types[ty]),
                          Value::Int(g), Value::Int(static_cast<int64_t>(means.size())),
                          Value::Num(chromosomes / replicates), Value::Num(evaluations / replicates),
                          Value::Num(Mean(means)), Value::Num(ci ? std::optional(ci->low) : std::nullopt),
                          Value::Num(ci ? std::optional(ci->high) : std::nullopt)});
      }
    }
  }
  return c;
}

// What each experiment was given: generations, chromosomes bred, evaluations run.
Table Budgets(const Model& m, ReplicateAnalysis& r) {
  Table b{"budgets.csv",
          {"experiment", "morphology", "type", "task", "task_name", "replicate", "generations", "chromosomes",
           "evaluations"},
          {}};
  for (const ExperimentRecord& e : m.experiments) {
    int64_t bred = 0, run = 0;
    const auto& gens = m.generations.at(e.index);
    for (const GenerationStatsRecord& g : gens) bred += g.individuals;
    if (auto ev = m.evaluations.find(e.index); ev != m.evaluations.end()) {
      for (const auto& [_, count] : ev->second) run += count;
    }
    r.chromosomes += bred;
    r.evaluations += run;
    b.rows.push_back({Value::Int(e.index), Value::Text(e.morphology), Value::Text(MorphologyType(e.morphology)),
                      Value::Int(e.task), Value::Text(TaskLabel(e.task)), Value::Int(e.replicate),
                      Value::Int(static_cast<int64_t>(gens.size())), Value::Int(bred), Value::Int(run)});
  }
  return b;
}

// Appends `part`'s rows to `all`, taking its header the first time.
void Append(Table& all, const Table& part) {
  if (all.header.empty()) all.header = part.header;
  all.rows.insert(all.rows.end(), part.rows.begin(), part.rows.end());
}

}  // namespace

std::string BudgetFindings::Label() const {
  std::string label = std::to_string(generations) + " generations";
  if (!everything) return label;
  if (fewest >= generations) return label + " (everything stored)";
  return "up to " + label + " (everything stored; the sweep is unfinished, some experiment has only " +
         std::to_string(fewest) + " complete)";
}

ReplicateAnalysis AnalyseReplicates(const Model& m) {
  ReplicateAnalysis r;
  // the budgets every experiment has reached: a finished one has its final
  // best at any larger budget; an unfinished one its complete generations
  int stored = 0, reached = INT_MAX;
  for (const ExperimentRecord& e : m.experiments) {
    const auto& gens = m.generations.at(e.index);
    stored = std::max(stored, static_cast<int>(gens.size()));
    int complete = 0;
    while (complete < static_cast<int>(gens.size()) && gens[static_cast<size_t>(complete)].complete) ++complete;
    if (!e.finished) reached = std::min(reached, complete);
  }
  for (int g : kBudgets) {
    if (g < stored && g <= reached) r.budgets.push_back(FindingsAt(m, g, false));
  }
  r.budgets.push_back(FindingsAt(m, stored, true));
  r.budgets.back().fewest = std::min(stored, reached);
  r.replicate_stats.file = "replicate_stats.csv";
  r.type_comparisons.file = "type_comparisons.csv";
  r.instance_comparisons.file = "instance_comparisons.csv";
  r.verdicts.file = "verdicts.csv";
  for (const BudgetFindings& f : r.budgets) {
    Append(r.replicate_stats, f.replicate_stats);
    Append(r.type_comparisons, f.type_comparisons);
    Append(r.instance_comparisons, f.instance_comparisons);
    Append(r.verdicts, f.verdicts);
  }
  r.convergence = Convergence(m, stored);
  r.budget = Budgets(m, r);
  return r;
}

}  // namespace ercs::report
