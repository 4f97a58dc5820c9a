// The report's Robustness section (issue 15): the newest held-out panel of
// the sweep (db/robustness.h, the numbers of `ercs-query robustness`) as
// tables, transfer-matrix heat maps per type, a nominal / held-out scatter
// plot, robustness per type, and each champion's worst held-out scenario.
#include <algorithm>
#include <cmath>

#include "common/findings.h"
#include "common/rng.h"
#include "db/report_internal.h"

namespace ercs::report {
namespace {

// Ours: salt of the type ratios' bootstrap seeds (mixed with type, task and
// statistic), so a report is bit-identical.
constexpr uint64_t kRatioSalt = 0x726f62;  // "rob"

bool OwnTask(const RobustnessRow& r) { return r.task == r.trained_task; }

// The task as `ercs-worker replay --task` takes it.
std::string TaskWord(int task) { return task >= 0 && task < kNumTasks ? TaskLabel(task) : std::to_string(task); }

std::optional<double> Stat(const RobustnessRow& r, double ScenarioSummary::*field) {
  if (r.summary.scenarios == 0) return std::nullopt;
  return r.summary.*field;
}

// Morphology name -> type index.
std::map<std::string, int> TypeOfMorphology(const Model& m) {
  std::map<std::string, int> out;
  for (const Instance& i : m.instances) out[i.name] = i.type;
  return out;
}

// The tasks the panel scored, ascending.
std::vector<int> ScoredTasks(const Model& m) {
  std::set<int> tasks(m.tasks.begin(), m.tasks.end());
  for (const RobustnessRow& r : m.robustness.rows) tasks.insert(r.task);
  return {tasks.begin(), tasks.end()};
}

std::string ReplayCommand(const std::string& db, const PanelRecord& p, const RobustnessRow& r) {
  return "ercs-worker replay --db " + ShellWord(db) + " --experiment " + std::to_string(r.experiment) + " --panel " +
         std::to_string(p.id) + " --task " + TaskWord(r.task) + " --scenario " + std::to_string(r.worst_scenario) +
         " --out worst-" + std::to_string(r.experiment) + "-" + FileToken(TaskWord(r.task));
}

// The one line the page prints when there is nothing to show.
std::string Statement(const Model& m, const std::string& db) {
  const SweepRobustness& s = m.robustness;
  if (s.panel) {
    return "Panel " + std::to_string(s.panel->id) + " of this sweep has no results yet (run the same `ercs-master "
           "panel --db " + db + "` again to complete it).";
  }
  if (s.training_results > 0) {
    return "No held-out panel yet: the sweep was trained on perturbed scenarios (" +
           std::to_string(s.training_results) + " per-scenario results, in `ercs-query export`), but robustness is "
           "measured on held-out ones: run `ercs-master panel --db " + db + " --tasks all` (docs/robustness.md).";
  }
  return "No robustness results: the sweep was evaluated nominally and has no held-out panel (run `ercs-master panel "
         "--db " + db + " --perturbation SWEEPFILE --tasks all`, docs/robustness.md).";
}

// robustness.csv: every (experiment, task) of the panel, with the worst
// scenario's replay command and, when rendered, its gait.
void RowsTable(const Model& m, const std::string& db, const std::map<int, const Gait*>& worst_gaits,
               RobustnessAnalysis& r) {
  r.rows = {"robustness.csv",
            {"experiment", "morphology", "type", "trained_task", "task", "nominal", "mean", "iqm", "worst", "cvar10",
             "ci_low", "ci_high", "scenarios", "worst_scenario", "replay", "gait", "gltf", "replay_check"},
            {}};
  const PanelRecord& panel = *m.robustness.panel;
  for (const RobustnessRow& row : m.robustness.rows) {
    Value page = Value::Text(""), model = Value::Text(""), check = Value::Text("");
    auto gait = worst_gaits.find(row.experiment);
    if (OwnTask(row) && gait != worst_gaits.end()) {
      if (!gait->second->page.empty()) page = Value::Link(gait->second->page, "watch worst");
      if (!gait->second->model.empty()) model = Value::Link(gait->second->model, "glTF");
      check = Value::Text(gait->second->check == GaitCheck::kReproduced      ? "reproduced"
                          : gait->second->check == GaitCheck::kNotReproduced ? "NOT REPRODUCED"
                                                                             : "replay failed");
      check.alarm = gait->second->check != GaitCheck::kReproduced;
    }
    const ScenarioSummary& s = row.summary;
    r.rows.rows.push_back({Value::Int(row.experiment), Value::Text(row.morphology),
                           Value::Text(MorphologyType(row.morphology)), Value::Text(TaskLabel(row.trained_task)),
                           Value::Text(TaskLabel(row.task)), Value::Num(row.nominal),
                           Value::Num(Stat(row, &ScenarioSummary::mean)), Value::Num(Stat(row, &ScenarioSummary::iqm)),
                           Value::Num(Stat(row, &ScenarioSummary::worst)),
                           Value::Num(Stat(row, &ScenarioSummary::cvar10)),
                           Value::Num(Stat(row, &ScenarioSummary::ci_low)),
                           Value::Num(Stat(row, &ScenarioSummary::ci_high)), Value::Int(s.scenarios),
                           row.worst_scenario < 0 ? Value::Text("") : Value::Int(row.worst_scenario),
                           Value::Text(row.worst_scenario < 0 ? "" : ReplayCommand(db, panel, row)), page, model,
                           check});
  }
}

std::optional<double> MeanOf(const std::vector<double>& v) {
  if (v.empty()) return std::nullopt;
  return Mean(v);
}

// transfer_matrix.csv: per type, task trained on and task scored, the mean
// over the type's champions of their nominal, held-out mean and CVaR10.
void TransferTable(const Model& m, RobustnessAnalysis& r) {
  r.transfer = {"transfer_matrix.csv", {"type", "trained_task", "task", "champions", "nominal", "mean", "cvar10"}, {}};
  const std::map<std::string, int> type_of = TypeOfMorphology(m);
  for (size_t ty = 0; ty < m.types.size(); ++ty) {
    for (int trained : m.tasks) {
      for (int task : ScoredTasks(m)) {
        std::vector<double> nominal, mean, cvar;
        for (const RobustnessRow& row : m.robustness.rows) {
          auto t = type_of.find(row.morphology);
          if (t == type_of.end() || t->second != static_cast<int>(ty) || row.trained_task != trained ||
              row.task != task) {
            continue;
          }
          if (row.nominal) nominal.push_back(*row.nominal);
          if (row.summary.scenarios > 0) {
            mean.push_back(row.summary.mean);
            cvar.push_back(row.summary.cvar10);
          }
        }
        if (nominal.empty() && mean.empty()) continue;
        r.transfer.rows.push_back({Value::Text(m.types[ty]), Value::Text(TaskLabel(trained)), Value::Text(TaskLabel(task)),
                                   Value::Int(static_cast<int64_t>(std::max(nominal.size(), mean.size()))),
                                   Value::Num(MeanOf(nominal)), Value::Num(MeanOf(mean)), Value::Num(MeanOf(cvar))});
      }
    }
  }
}

// One statistic's ratio to the nominal score over a type's instances: the
// mean and, with enough instances, its bootstrap interval.
std::vector<Value> RatioCells(const std::vector<double>& per_instance, uint64_t seed) {
  std::optional<BootstrapInterval> ci;
  if (static_cast<int>(per_instance.size()) >= kMinReplicates) {
    ci = BootstrapMeanInterval(per_instance, kConfidenceLevel, kBootstrapResamples, seed);
  }
  return {Value::Num(MeanOf(per_instance)), Value::Num(ci ? std::optional(ci->low) : std::nullopt),
          Value::Num(ci ? std::optional(ci->high) : std::nullopt)};
}

// robustness_types.csv: per type and task, each champion on the task it was
// trained on: held-out mean / nominal and CVaR10 / nominal, averaged over
// the champions of an instance, then over the type's instances.
void TypesTable(const Model& m, RobustnessAnalysis& r) {
  r.types = {"robustness_types.csv",
             {"type", "task", "champions", "instances", "left_out", "nominal", "mean", "mean_ratio",
              "mean_ratio_ci_low", "mean_ratio_ci_high", "cvar10_ratio", "cvar10_ratio_ci_low", "cvar10_ratio_ci_high"},
             {}};
  const std::map<std::string, int> type_of = TypeOfMorphology(m);
  for (size_t ty = 0; ty < m.types.size(); ++ty) {
    for (int task : m.tasks) {
      std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> ratios;  // instance -> mean, cvar
      std::vector<double> nominal, mean;
      int champions = 0, left_out = 0;
      for (const RobustnessRow& row : m.robustness.rows) {
        auto t = type_of.find(row.morphology);
        if (t == type_of.end() || t->second != static_cast<int>(ty) || !OwnTask(row) || row.task != task) continue;
        if (!row.nominal || row.summary.scenarios == 0) continue;
        ++champions;
        nominal.push_back(*row.nominal);
        mean.push_back(row.summary.mean);
        // a ratio to a score <= 0 is undefined or flips sign
        if (*row.nominal <= 0) {
          ++left_out;
          continue;
        }
        ratios[row.morphology].first.push_back(row.summary.mean / *row.nominal);
        ratios[row.morphology].second.push_back(row.summary.cvar10 / *row.nominal);
      }
      if (champions == 0) continue;
      std::vector<double> mean_ratio, cvar_ratio;
      for (const auto& [name, v] : ratios) {
        mean_ratio.push_back(Mean(v.first));
        cvar_ratio.push_back(Mean(v.second));
      }
      std::vector<Value> row = {Value::Text(m.types[ty]), Value::Text(TaskLabel(task)), Value::Int(champions),
                                Value::Int(static_cast<int64_t>(ratios.size())), Value::Int(left_out),
                                Value::Num(MeanOf(nominal)), Value::Num(MeanOf(mean))};
      const uint64_t t = static_cast<uint64_t>(task);
      for (Value& v : RatioCells(mean_ratio, MixSeed({kBootstrapSeed, kRatioSalt, ty, t, 0}))) row.push_back(v);
      for (Value& v : RatioCells(cvar_ratio, MixSeed({kBootstrapSeed, kRatioSalt, ty, t, 1}))) row.push_back(v);
      r.types.rows.push_back(std::move(row));
    }
  }
}

}  // namespace

std::vector<GaitRequest> WorstScenarioGaitRequests(const Model& m) {
  std::vector<GaitRequest> out;
  if (!m.robustness.panel) return out;
  for (const RobustnessRow& r : m.robustness.rows) {
    if (!OwnTask(r) || r.worst_scenario < 0) continue;
    GaitRequest g;
    g.experiment = r.experiment;
    g.label = r.morphology + ", " + TaskLabel(r.task) + ", worst held-out scenario " + std::to_string(r.worst_scenario);
    g.panel = PanelScenario{m.robustness.panel->id, r.task, r.worst_scenario};
    out.push_back(std::move(g));
  }
  return out;
}

RobustnessAnalysis AnalyseRobustness(const Model& m, const std::string& replay_db,
                                     const std::map<int, const Gait*>& worst_gaits) {
  RobustnessAnalysis r;
  r.db_name = replay_db;
  if (!m.robustness.panel || m.robustness.rows.empty()) {
    r.statement = Statement(m, replay_db);
    return r;
  }
  r.present = true;
  RowsTable(m, replay_db, worst_gaits, r);
  TransferTable(m, r);
  TypesTable(m, r);
  return r;
}

// --- plots ---

namespace {

// Per scored task, the range of the transfer matrix's held-out means over
// every type: the heat maps' colours are positions in it.
std::map<std::string, std::pair<double, double>> ColumnRanges(const Table& transfer) {
  std::map<std::string, std::pair<double, double>> out;
  for (const auto& row : transfer.rows) {
    if (!row[5].number) continue;
    const double v = *row[5].number;
    auto [it, fresh] = out.try_emplace(row[2].text, v, v);
    it->second = {std::min(it->second.first, v), std::max(it->second.second, v)};
  }
  return out;
}

std::string Tics(const std::vector<int>& tasks) {
  std::string out = "(";
  for (size_t i = 0; i < tasks.size(); ++i) out += (i ? ", " : "") + GnuplotString(TaskLabel(tasks[i])) + " " + std::to_string(i);
  return out + ")";
}

// The transfer matrix of type `ty`: rows the task trained on, columns the
// task scored, cells labelled with the held-out mean; empty cells grey.
std::optional<Plot> TransferPlot(const Model& m, const RobustnessAnalysis& r, size_t ty) {
  const std::vector<int> scored = ScoredTasks(m);
  const auto ranges = ColumnRanges(r.transfer);
  Plot p;
  p.name = "transfer_" + std::to_string(ty) + "_" + FileToken(m.types[ty]);
  p.caption = m.types[ty] + ": transfer matrix, the mean over the type's champions trained on the row's task of "
              "their held-out mean on the column's task. Colour: the cell's position between the lowest (0) and "
              "highest (1) such value of any type on the column's task; grey: not scored.";
  std::string missing;
  int cells = 0;
  for (size_t i = 0; i < m.tasks.size(); ++i) {
    for (size_t j = 0; j < scored.size(); ++j) {
      const std::string at = std::to_string(j) + "\t" + std::to_string(i);
      auto row = std::find_if(r.transfer.rows.begin(), r.transfer.rows.end(), [&](const std::vector<Value>& v) {
        return v[0].text == m.types[ty] && v[1].text == TaskLabel(m.tasks[i]) && v[2].text == TaskLabel(scored[j]);
      });
      if (row == r.transfer.rows.end() || !(*row)[5].number) {
        missing += at + "\n";
        continue;
      }
      const double v = *(*row)[5].number;
      const auto [lo, hi] = ranges.at((*row)[2].text);
      const double colour = hi > lo ? (v - lo) / (hi - lo) : 0.5;
      p.data += at + "\t" + CsvNumber(colour) + "\t" + Format("%.3g", v) + "\n";
      ++cells;
    }
  }
  if (cells == 0) return std::nullopt;
  if (!missing.empty()) p.data += "\n\n" + missing;
  const std::string file = "\"" + p.name + ".dat\"";
  p.script = Terminal(p.name, 260 + 90 * static_cast<int>(scored.size()), 140 + 50 * static_cast<int>(m.tasks.size())) +
             "set title " + GnuplotString(m.types[ty] + ": held-out mean") +
             "\nset xrange [-0.5:" + Format("%g", static_cast<double>(scored.size()) - 0.5) + "]\nset yrange [" +
             Format("%g", static_cast<double>(m.tasks.size()) - 0.5) + ":-0.5]\nset xtics " + Tics(scored) +
             " out nomirror\nset ytics " + Tics(m.tasks) + " out nomirror\nset xlabel \"task scored\"\n"
             "set ylabel \"task trained on\"\nset cbrange [0:1]\nset cbtics (\"lowest\" 0, \"highest\" 1)\n"
             "set palette defined (0 \"#f7fbff\", 0.5 \"#9ecae1\", 1 \"#3182bd\")\nset style fill solid 1.0 border "
             "lc rgb \"#ffffff\"\nunset key\nplot " + file +
             " index 0 using 1:2:(0.5):(0.5):3 with boxxyerror lc palette, " + file + " index 0 using 1:2:4 with labels";
  if (!missing.empty()) {
    p.script += ", " + file + " index 1 using 1:2:(0.5):(0.5) with boxxyerror lc rgb \"#dddddd\", " + file +
                " index 1 using 1:2:(\"not scored\") with labels font \",8\" tc rgb \"#777777\"";
  }
  p.script += "\n";
  return p;
}

// Each champion's held-out mean (with its 95% interval) against its nominal
// score on the task it was trained on, one panel per task, and y = x.
std::optional<Plot> ScatterPlot(const Model& m) {
  Plot p;
  p.name = "robustness_scatter";
  p.caption = "Each champion on the task it was trained on: held-out mean (with its 95% bootstrap interval) against "
              "the nominal score; below the dashed line y = x it does worse on held-out scenarios. Colours are types.";
  const std::map<std::string, int> type_of = TypeOfMorphology(m);
  std::vector<std::string> panels;
  int block = 0;
  for (int task : m.tasks) {
    std::string data;
    double lo = INFINITY, hi = -INFINITY;
    for (const RobustnessRow& r : m.robustness.rows) {
      if (!OwnTask(r) || r.task != task || !r.nominal || r.summary.scenarios == 0) continue;
      const ScenarioSummary& s = r.summary;
      data += CsvNumber(*r.nominal) + "\t" + CsvNumber(s.mean) + "\t" + CsvNumber(s.ci_low) + "\t" +
              CsvNumber(s.ci_high) + "\t" + std::to_string(type_of.count(r.morphology) ? type_of.at(r.morphology) + 1 : 1) +
              "\n";
      lo = std::min({lo, *r.nominal, s.ci_low});
      hi = std::max({hi, *r.nominal, s.ci_high});
    }
    if (data.empty() || !std::isfinite(lo) || !std::isfinite(hi)) continue;
    const double pad = hi > lo ? 0.05 * (hi - lo) : std::max(0.5, 0.05 * std::fabs(hi));
    p.data += (block ? "\n\n" : "") + data;
    panels.push_back("set title " + GnuplotString(TaskLabel(task)) + "\nset xrange [" + CsvNumber(lo - pad) + ":" +
                     CsvNumber(hi + pad) + "]\nset yrange [" + CsvNumber(lo - pad) + ":" + CsvNumber(hi + pad) +
                     "]\nplot x with lines dt 2 lc rgb \"#777777\" title \"y = x\", \"" + p.name + ".dat\" index " +
                     std::to_string(block) + " using 1:2:3:4:5 with yerrorbars pt 7 ps 0.6 lc variable notitle" +
                     (block == 0 ? TypeKeys(m, "points pt 7") : "") + "\n");
    ++block;
  }
  if (panels.empty()) return std::nullopt;
  const auto [rows, cols] = Layout(panels.size());
  p.script = Terminal(p.name, 340 * cols, 300 * rows) + "set multiplot layout " + std::to_string(rows) + "," +
             std::to_string(cols) + " title \"held-out mean against nominal score\"\nset xlabel \"nominal\"\n"
             "set ylabel \"held-out mean\"\nset key top left font \",8\"\nset size ratio -1\n";
  for (const std::string& panel : panels) p.script += panel;
  p.script += "unset multiplot\n";
  return p;
}

}  // namespace

void AddRobustnessPlots(const Model& m, const Analysis& a, std::vector<Plot>& plots) {
  if (!a.robustness.present) return;
  for (size_t ty = 0; ty < m.types.size(); ++ty) {
    if (std::optional<Plot> p = TransferPlot(m, a.robustness, ty)) plots.push_back(std::move(*p));
  }
  if (std::optional<Plot> p = ScatterPlot(m)) plots.push_back(std::move(*p));
}

// --- the page ---

std::string RobustnessSection(const Model& m, const RobustnessAnalysis& r, const std::vector<Plot>& plots,
                              const std::set<std::string>& drawn) {
  std::string out = "<h2 id=\"robustness\">Robustness: the champions on held-out scenarios</h2>\n";
  if (!r.present) return out + "<p>" + Html(r.statement) + "</p>\n";
  const PanelRecord& panel = *m.robustness.panel;
  auto p = [&](const std::string& html) { out += "<p>" + html + "</p>\n"; };
  p("Panel " + std::to_string(panel.id) + " (<code>ercs-master panel</code>, docs/robustness.md): every finished "
    "experiment's champion evaluated once unperturbed (<i>nominal</i>) and on " + std::to_string(panel.scenarios) +
    " held-out scenarios (perturbation draws disjoint from any used in training; seed " + std::to_string(panel.seed) +
    ", ranges <code>" + Html(panel.perturbation) + "</code>), on " +
    (panel.tasks == "all" ? "every task of the sweep" : "its own task") + "." +
    (panel.finished ? "" : " <b>The panel is unfinished</b>: the numbers are from the evaluations committed so far.") +
    " The numbers are those of <code>ercs-query robustness</code>: <i>mean</i>, <i>iqm</i> (the middle half after "
    "dropping a quarter at each end), <i>worst</i>, <i>cvar10</i> (mean of the worst tenth, rounded up) over the "
    "held-out scenarios, and the 95% percentile-bootstrap interval of the mean.");
  out += "<h3>Transfer matrix</h3>\n";
  if (panel.tasks != "all") {
    p("This panel scored each champion on its own task only (<code>--tasks own</code>): only the diagonal of the "
      "transfer matrix exists. The rest (a champion trained on one task, scored on another) needs a panel with "
      "<code>--tasks all</code>: <code>ercs-master panel --db " + Html(ShellWord(r.db_name)) + " --tasks all</code>.");
  }
  out += FiguresHtml(plots, drawn, "transfer_");
  out += TableHtml(r.transfer, "Per type, task trained on and task scored: mean over the type's champions.");
  out += "<h3>Nominal against held-out</h3>\n";
  out += FiguresHtml(plots, drawn, "robustness_scatter");
  Table own{r.rows.file, r.rows.header, {}};
  for (size_t i = 0; i < r.rows.rows.size(); ++i) {
    if (OwnTask(m.robustness.rows[i])) own.rows.push_back(r.rows.rows[i]);
  }
  out += TableHtml(own, "Each champion on the task it was trained on (every scored task in the CSV). worst_scenario "
                        "is its worst held-out scenario: replay is the command that re-runs it (in the ledger's "
                        "directory); gait its rendered replay, when gaits were rendered.");
  out += "<h3>Robustness per morphology type</h3>\n";
  p("For each champion on the task it was trained on: <b>mean_ratio</b> = held-out mean / nominal and "
    "<b>cvar10_ratio</b> = CVaR10 / nominal (1: as good as unperturbed; below 1: it loses on held-out scenarios). "
    "An instance's ratio is the mean over its replicates' champions, a type's the mean over its instances; the 95% "
    "interval is a percentile bootstrap over the instances (" + std::to_string(kBootstrapResamples) +
    " resamples, fixed seed), given with at least " + std::to_string(kMinReplicates) + " instances. A champion "
    "whose nominal score is &le; 0 has no ratio (it would be undefined or flip sign): <i>left_out</i> counts them.");
  out += TableHtml(r.types, "Robustness per type and task.");
  return out;
}

}  // namespace ercs::report
