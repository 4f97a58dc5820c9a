// The report's Optimizers compared section (issue 17): on a sweep with an
// `optimizers` axis, every optimizer's best-so-far against distinct
// evaluations per (morphology, task) over the replicates, the final best, and
// the evaluations each needs to reach the GA's final best, as tables, one
// figure per task and the page's section. tests/bench/optimizer_curves.py
// computes the same numbers from the ledger with python (the report is the
// canonical one; tests/e2e/report_optimizers_test.sh checks they agree).
#include <algorithm>
#include <cmath>

#include "common/findings.h"
#include "db/report_internal.h"

namespace ercs::report {

// --- reading ---

StatusOr<std::vector<OptimizerRun>> LoadOptimizerRuns(Ledger& ledger, const Model& m) {
  std::map<int, OptimizerRun> runs;
  for (const ExperimentRecord& e : m.experiments) {
    OptimizerRun r;
    r.experiment = e.index;
    r.morphology = e.morphology;
    r.optimizer = e.optimizer;
    r.task = e.task;
    r.replicate = e.replicate;
    if (auto g = m.generations.find(e.index); g != m.generations.end()) {
      for (const GenerationStatsRecord& s : g->second) r.individuals += s.individuals;
    }
    runs.emplace(e.index, std::move(r));
  }
  std::map<int, std::set<int64_t>> seen;  // per experiment, the jobs counted
  Status s = ledger.ForEachEvaluatedIndividual(m.sweep.id, [&](const EvaluatedIndividualRecord& i) -> Status {
    auto r = runs.find(i.experiment);
    if (r == runs.end() || !seen[i.experiment].insert(i.job_id).second) return OkStatus();  // a repeat costs nothing
    std::vector<std::optional<double>>& curve = r->second.best_so_far;
    std::optional<double> best = curve.empty() ? std::nullopt : curve.back();
    if (i.valid) best = best ? std::max(*best, i.fitness) : i.fitness;
    curve.push_back(best);
    return OkStatus();
  });
  if (!s.ok()) return s;
  std::vector<OptimizerRun> out;
  for (auto& [index, r] : runs) out.push_back(std::move(r));
  return out;
}

namespace {

// --- the analysis (pure) ---

// The GA, the baseline of the figure of merit.
constexpr const char* kBaseline = "ga";
// Issue 17's hypothesis: an optimizer needs at most this fraction of the
// GA's evaluations to reach the GA's final best.
constexpr double kHypothesisRatio = 0.5;

// The runs of one (morphology, task), by optimizer; runs without any
// evaluation are left out.
struct Pair {
  std::string morphology;
  int task = 0;
  std::map<std::string, std::vector<const OptimizerRun*>> runs;
};

std::vector<Pair> Pairs(const OptimizerAnalysis& o, const Model& m) {
  std::vector<Pair> out;
  for (const std::string& morph : o.morphologies) {
    for (int task : o.tasks) {
      Pair p{morph, task, {}};
      for (const OptimizerRun& r : m.optimizer_runs) {
        if (r.morphology == morph && r.task == task && !r.best_so_far.empty()) p.runs[r.optimizer].push_back(&r);
      }
      if (!p.runs.empty()) out.push_back(std::move(p));
    }
  }
  return out;
}

// Best so far after `n` >= 1 evaluations; a run that used fewer keeps its final best.
std::optional<double> BestAt(const OptimizerRun& r, size_t n) {
  return r.best_so_far[std::min(n, r.best_so_far.size()) - 1];
}

// The first evaluation count whose best so far reaches `target`.
std::optional<double> EvaluationsToReach(const OptimizerRun& r, double target) {
  for (size_t k = 0; k < r.best_so_far.size(); ++k) {
    if (r.best_so_far[k] && *r.best_so_far[k] >= target) return static_cast<double>(k + 1);
  }
  return std::nullopt;
}

std::optional<double> MeanOf(const std::vector<double>& v) {
  return v.empty() ? std::nullopt : std::optional(Mean(v));
}

std::vector<double> Finals(const std::vector<const OptimizerRun*>& runs) {
  std::vector<double> out;
  for (const OptimizerRun* r : runs) {
    if (r->best_so_far.back()) out.push_back(*r->best_so_far.back());
  }
  return out;
}

// How `runs` reach `target`: how many do; the median over those of the
// evaluations it took; and the average runtime (COCO's aRT, Hansen et al.
// 2016, "COCO: Performance Assessment", arXiv:1605.03560): the evaluations
// of every run, up to its hit for a run that reaches it and all it used for
// one that does not, over the number that reach it. Unlike the median, aRT
// charges the misses. Median and aRT are empty when none reaches it.
struct Reach {
  int reached = 0;
  std::optional<double> median, art;
};
Reach ReachOf(const std::vector<const OptimizerRun*>& runs, double target) {
  std::vector<double> hits;
  double spent = 0;
  for (const OptimizerRun* r : runs) {
    const std::optional<double> n = EvaluationsToReach(*r, target);
    if (n) hits.push_back(*n);
    spent += n ? *n : static_cast<double>(r->best_so_far.size());
  }
  Reach out;
  if (hits.empty()) return out;
  out.reached = static_cast<int>(hits.size());
  out.median = Quantile(hits, 0.5);
  out.art = spent / out.reached;
  return out;
}

std::vector<Value> Key(const Pair& p, const std::string& optimizer) {
  return {Value::Text(p.morphology), Value::Text(MorphologyType(p.morphology)), Value::Int(p.task),
          Value::Text(TaskLabel(p.task)), Value::Text(optimizer)};
}

// optimizer_curves.csv: the mean best-so-far and its 95% t interval over the
// replicates with a valid best, at every evaluation count.
void CurveRows(const Pair& p, const std::string& optimizer, const std::vector<const OptimizerRun*>& runs,
               Table& curves) {
  size_t longest = 0;
  for (const OptimizerRun* r : runs) longest = std::max(longest, r->best_so_far.size());
  for (size_t n = 1; n <= longest; ++n) {
    std::vector<double> at;
    for (const OptimizerRun* r : runs) {
      if (std::optional<double> b = BestAt(*r, n)) at.push_back(*b);
    }
    if (at.empty()) continue;
    const std::optional<MeanInterval> ci = ConfidenceInterval(at, kConfidenceLevel);
    std::vector<Value> row = Key(p, optimizer);
    row.insert(row.end(), {Value::Int(static_cast<int64_t>(n)), Value::Int(static_cast<int64_t>(at.size())),
                           Value::Num(Mean(at)), Value::Num(ci ? std::optional(ci->low) : std::nullopt),
                           Value::Num(ci ? std::optional(ci->high) : std::nullopt)});
    curves.rows.push_back(std::move(row));
  }
}

// optimizer_summary.csv's row of one optimizer at one pair. `target` is the
// GA's final best there, `ga_median` and `ga_art` the GA's median
// evaluations and average runtime to reach it; `ratio` and `art_ratio` are
// this optimizer's over the GA's.
std::vector<Value> SummaryRow(const Pair& p, const std::string& optimizer, const std::vector<const OptimizerRun*>& runs,
                              std::optional<double> target, std::optional<double> ga_median,
                              std::optional<double> ga_art, std::optional<double>& ratio,
                              std::optional<double>& art_ratio) {
  double bred = 0, evaluations = 0;
  for (const OptimizerRun* r : runs) {
    bred += static_cast<double>(r->individuals);
    evaluations += static_cast<double>(r->best_so_far.size());
  }
  const double n = static_cast<double>(runs.size());
  const std::vector<double> finals = Finals(runs);
  const std::optional<MeanInterval> ci = ConfidenceInterval(finals, kConfidenceLevel);
  const Reach reach = target ? ReachOf(runs, *target) : Reach{};
  const std::optional<double>& median = reach.median;
  const std::optional<double>& art = reach.art;
  ratio = median && ga_median && *ga_median > 0 ? std::optional(*median / *ga_median) : std::nullopt;
  art_ratio = art && ga_art && *ga_art > 0 ? std::optional(*art / *ga_art) : std::nullopt;
  std::vector<Value> row = Key(p, optimizer);
  row.insert(row.end(), {Value::Int(static_cast<int64_t>(runs.size())), Value::Num(bred / n, "%.0f"),
                         Value::Num(evaluations / n, "%.1f"), Value::Num(MeanOf(finals)),
                         Value::Num(ci ? std::optional(ci->low) : std::nullopt),
                         Value::Num(ci ? std::optional(ci->high) : std::nullopt), Value::Num(target),
                         target ? Value::Int(reach.reached) : Value::Text(""), Value::Num(median, "%g"),
                         Value::Num(ga_median, "%g"), Value::Num(ratio, "%.2f"), Value::Num(art, "%.1f"),
                         Value::Num(ga_art, "%.1f"), Value::Num(art_ratio, "%.2f")});
  return row;
}

void OptimizerTables(const Model& m, OptimizerAnalysis& o) {
  o.curves = {"optimizer_curves.csv",
              {"morphology", "type", "task", "task_name", "optimizer", "evaluations", "replicates", "mean_best",
               "ci95_low", "ci95_high"},
              {}};
  o.summary = {"optimizer_summary.csv",
               {"morphology", "type", "task", "task_name", "optimizer", "replicates", "budget", "evaluations",
                "final_best", "final_best_ci95_low", "final_best_ci95_high", "ga_final_best", "reached",
                "evaluations_to_reach", "ga_evaluations_to_reach", "ratio_to_ga", "art", "ga_art",
                "art_ratio_to_ga"},
               {}};
  std::map<std::string, OptimizerAnalysis::Tally> tally;
  for (const Pair& p : Pairs(o, m)) {
    std::optional<double> target, ga_median, ga_art;
    if (auto ga = p.runs.find(kBaseline); ga != p.runs.end()) {
      target = MeanOf(Finals(ga->second));
      if (target) {
        const Reach ga_reach = ReachOf(ga->second, *target);
        ga_median = ga_reach.median;
        ga_art = ga_reach.art;
      }
    }
    for (const std::string& opt : o.optimizers) {
      auto runs = p.runs.find(opt);
      if (runs == p.runs.end()) continue;
      CurveRows(p, opt, runs->second, o.curves);
      std::optional<double> ratio, art_ratio;
      o.summary.rows.push_back(SummaryRow(p, opt, runs->second, target, ga_median, ga_art, ratio, art_ratio));
      if (opt == kBaseline || !target) continue;
      OptimizerAnalysis::Tally& t = tally[opt];
      ++t.pairs;
      t.reached += ratio.has_value();
      t.at_most_half += ratio && *ratio <= kHypothesisRatio;
      t.art_at_most_half += art_ratio && *art_ratio <= kHypothesisRatio;
    }
  }
  for (const std::string& opt : o.optimizers) {
    if (opt == kBaseline || !o.has_ga) continue;
    o.tallies.push_back(tally[opt]);
    o.tallies.back().optimizer = opt;
  }
}

}  // namespace

OptimizerAnalysis AnalyseOptimizers(const Model& m) {
  OptimizerAnalysis o;
  if (m.optimizers.size() < 2) {
    const std::string which = m.optimizers.empty() ? "" : " (" + m.optimizers[0] + ")";
    o.statement = "This sweep runs one optimizer" + which +
                  ": comparing optimizers needs an optimizers = [...] axis in the sweep file (docs/optimizers.md).";
    return o;
  }
  o.present = true;
  o.optimizers = m.optimizers;
  o.has_ga = std::find(o.optimizers.begin(), o.optimizers.end(), kBaseline) != o.optimizers.end();
  std::set<int> tasks;
  for (const OptimizerRun& r : m.optimizer_runs) {
    if (std::find(o.morphologies.begin(), o.morphologies.end(), r.morphology) == o.morphologies.end()) {
      o.morphologies.push_back(r.morphology);
    }
    tasks.insert(r.task);
  }
  o.tasks.assign(tasks.begin(), tasks.end());
  OptimizerTables(m, o);
  return o;
}

// --- plots ---

namespace {

// The panel of `morphology` in task `task`'s figure: a data block per
// optimizer (numbered from `block`) and the plot command; empty without data.
std::string CurvePanel(const OptimizerAnalysis& o, const std::string& morphology, int task, const std::string& name,
                       std::string& data, int& block) {
  std::string series;
  for (size_t k = 0; k < o.optimizers.size(); ++k) {
    std::string lines;
    for (const auto& row : o.curves.rows) {
      if (row[0].text != morphology || row[2].text != std::to_string(task) || row[4].text != o.optimizers[k]) continue;
      // without an interval (one replicate) the band collapses onto the line
      lines += row[5].text + "\t" + DataNumber(row[7].number) + "\t" +
               DataNumber(row[8].number ? row[8].number : row[7].number) + "\t" +
               DataNumber(row[9].number ? row[9].number : row[7].number) + "\n";
    }
    if (lines.empty()) continue;
    data += (block ? "\n\n" : "") + lines;
    const std::string idx = "\"" + name + ".dat\" index " + std::to_string(block++);
    const std::string lc = " lc " + std::to_string(k + 1);
    series += std::string(series.empty() ? "" : ", ") + idx + " using 1:3:4 with filledcurves" + lc +
              " fs transparent solid 0.2 notitle, " + idx + " using 1:2 with lines lw 2" + lc + " title " +
              GnuplotString(o.optimizers[k]);
  }
  if (series.empty()) return "";
  return "set title " + GnuplotString(morphology) + "\nplot " + series + "\n";
}

}  // namespace

void AddOptimizerPlots(const OptimizerAnalysis& o, std::vector<Plot>& plots) {
  if (!o.present) return;
  for (int task : o.tasks) {
    Plot p;
    p.name = "optimizers_" + std::to_string(task) + "_" + FileToken(TaskLabel(task));
    p.caption = TaskLabel(task) + ": best fitness so far against distinct evaluations, per morphology; the line is "
                "the mean over an optimizer's replicates, the band its 95% t interval.";
    std::vector<std::string> panels;
    int block = 0;
    for (const std::string& morph : o.morphologies) {
      std::string panel = CurvePanel(o, morph, task, p.name, p.data, block);
      if (!panel.empty()) panels.push_back(std::move(panel));
    }
    if (panels.empty()) continue;
    const auto [rows, cols] = Layout(panels.size());
    p.script = Terminal(p.name, 400 * cols, 300 * rows) + "set multiplot layout " + std::to_string(rows) + "," +
               std::to_string(cols) + " title " + GnuplotString(TaskLabel(task) + ": optimizers compared") +
               "\nset xlabel \"distinct evaluations\"\nset ylabel \"best fitness so far\"\n"
               "set key bottom right font \",8\"\nset grid\n";
    for (const std::string& panel : panels) p.script += panel;
    p.script += "unset multiplot\n";
    plots.push_back(std::move(p));
  }
}

// --- the page ---

std::string StudyOptimizerNote(const Model& m) {
  if (m.optimizers.size() < 2) return "";
  std::string list;
  for (const std::string& o : m.optimizers) list += (list.empty() ? "" : ", ") + o;
  const std::string why = m.optimizer_chosen ? "chosen with <code>--optimizer</code>"
                          : m.optimizer == kBaseline
                              ? "the default: <code>ga</code> when the sweep runs it"
                              : "the default: the first of the sweep's optimizers, as it runs no <code>ga</code>";
  return "<p><b>Optimizer:</b> this sweep compares " + Html(list) + ". The sections of this page "
         "cover the experiments of <b>" + Html(m.optimizer) + "</b> only (" + why + "), so that no set of replicates "
         "mixes optimizers, except <a href=\"#optimizers\">Optimizers compared</a>, which covers them all; pick "
         "another with <code>ercs-query report --optimizer NAME</code>.</p>\n";
}

std::string OptimizersSection(const Model& m, const OptimizerAnalysis& o, const std::vector<Plot>& plots,
                              const std::set<std::string>& drawn) {
  std::string out = "<h2 id=\"optimizers\">Optimizers compared</h2>\n";
  if (!o.present) return out + "<p>" + Html(o.statement) + "</p>\n";
  auto p = [&](const std::string& html) { out += "<p>" + html + "</p>\n"; };
  std::string list;
  for (const std::string& opt : o.optimizers) list += (list.empty() ? "" : ", ") + Html(opt);
  p("Every optimizer of the sweep (" + list + "), whichever one the sections above cover, at the same budget: " +
    "<code>ga.population &times; ga.generations</code> individuals bred per experiment (docs/optimizers.md). The x "
    "axis counts <i>distinct evaluations</i>: chromosomes the experiment had not evaluated before, in the order the "
    "master proposed them (an elite or a repeated chromosome shares its job and costs nothing). The line is the mean "
    "over an optimizer's replicates of the best valid fitness so far, the band its 95% Student t interval (none "
    "with one replicate); a replicate that used fewer evaluations keeps its final best. Sweep " +
    Html(m.sweep.name) + ": " + std::to_string(m.optimizer_runs.size()) + " experiments.");
  out += FiguresHtml(plots, drawn, "optimizers_");
  out += "<h3>Evaluations to reach the GA's final best</h3>\n";
  p("The figure of merit (issue 17): per (morphology, task), the <i>target</i> is the GA's final best (the mean over "
    "the <code>ga</code> replicates of their best at the end of the budget, column <code>ga_final_best</code>); "
    "<code>reached</code> counts an optimizer's replicates whose best so far reaches it within their budget, "
    "<code>evaluations_to_reach</code> is the median over those of the distinct evaluations it took, and "
    "<code>ratio_to_ga</code> that median over the GA's own (over the GA replicates that reach their mean). The "
    "median ignores the replicates that miss, so one lucky replicate of five gives a ratio; <code>art</code>, the "
    "average runtime (COCO's aRT, Hansen et al. 2016), charges them: every replicate's evaluations, to its hit or "
    "all it used, over the number that reach the target; <code>art_ratio_to_ga</code> is it over the GA's.");
  if (!o.has_ga) {
    p("No <code>ga</code> in this sweep: no target, so no evaluations to reach it and no ratios (add "
      "<code>\"ga\"</code> to the sweep's <code>optimizers</code>).");
  } else {
    std::string items;
    for (const OptimizerAnalysis::Tally& t : o.tallies) {
      items += "<li><b>" + Html(t.optimizer) + "</b>: at most half of the GA's evaluations on " +
               std::to_string(t.at_most_half) + " of " + std::to_string(t.pairs) +
               " (morphology, task) pairs; it reached the GA's final best on " + std::to_string(t.reached) + " of " +
               std::to_string(t.pairs) + "; by average runtime, at most half on " +
               std::to_string(t.art_at_most_half) + ".</li>\n";
    }
    p("Issue 17's hypothesis, to test rather than assume: another optimizer needs at most half of the GA's "
      "evaluations (<code>ratio_to_ga</code> &le; " + PageNumber(kHypothesisRatio) + ") on most pairs.");
    out += "<ul>\n" + items + "</ul>\n";
  }
  out += TableHtml(o.summary, "Per (morphology, task, optimizer): replicates, budget (individuals bred, mean per "
                              "replicate), distinct evaluations (mean), final best (mean and 95% t interval), and "
                              "the evaluations to reach the GA's final best.");
  p("Every point of the curves: <a href=\"optimizer_curves.csv\">optimizer_curves.csv</a>.");
  return out;
}

}  // namespace ercs::report
