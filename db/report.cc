#include "db/report.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <system_error>

#include "common/body_plan.h"
#include "common/findings.h"
#include "common/morphology.h"
#include "common/task.h"
#include "db/csv.h"
#include "db/report_gaits.h"
#include "db/subprocess.h"

namespace ercs {
namespace {

namespace fs = std::filesystem;

constexpr double kConfidenceLevel = 0.95;
constexpr double kSignificance = 0.05;
constexpr const char* kPlotDir = "plots";
constexpr size_t kParallelPlots = 2;  // gnuplot processes at a time

// --- formatting ---

std::string Format(const char* format, double v) {
  if (std::isnan(v)) return "";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[48];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}
// CSV: enough digits for analysis; the page: short.
std::string CsvNumber(double v) { return Format("%.12g", v); }
std::string PageNumber(double v) { return Format("%.4g", v); }

std::string TaskLabel(int task) {
  if (task >= 0 && task < kNumTasks) return std::string(TaskName(static_cast<Task>(task)));
  return "task " + std::to_string(task);
}

std::string Html(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// A string safe inside a double-quoted gnuplot string.
std::string GnuplotString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n' || c == '\t') c = ' ';
    out += c;
  }
  return out + "\"";
}

// A token for file names: letters, digits, '-' and '_'.
std::string FileToken(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  return out.empty() ? "_" : out;
}

// Single quotes for the shell when needed.
std::string ShellWord(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_./=+:,") ==
                        std::string::npos) {
    return s;
  }
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// --- tables: one definition, written as CSV and rendered as HTML ---

struct Value {
  std::string text;
  std::optional<double> number;
  const char* page_format = "%.4g";
  std::string href = {};       // the page shows a link (to a file in the report)
  std::string page_text = {};  // the page shows this instead of `text`, if set
  bool alarm = false;          // the page shows the cell in red

  // `text` in the CSV, a link reading `page_text` on the page
  static Value Link(std::string text, std::string page_text) {
    Value v{text, std::nullopt};
    v.href = std::move(text);
    v.page_text = std::move(page_text);
    return v;
  }
  static Value Text(std::string t) { return Value{std::move(t), std::nullopt}; }
  static Value Int(int64_t v) { return Value{std::to_string(v), std::nullopt}; }
  static Value Num(std::optional<double> v, const char* page_format = "%.4g") {
    Value x;
    x.number = v;
    x.page_format = page_format;
    return x;
  }
  std::string Csv() const { return number ? CsvNumber(*number) : text; }
  std::string Page() const {
    if (number) return Format(page_format, *number);
    return page_text.empty() ? text : page_text;
  }
  // right-aligned in the page
  bool IsNumeric() const {
    return number.has_value() || (!text.empty() && text.find_first_not_of("-0123456789") == std::string::npos);
  }
};

struct Table {
  std::string file;  // CSV name in the output directory
  std::vector<std::string> header;
  std::vector<std::vector<Value>> rows;

  std::string Csv() const {
    std::string out;
    for (size_t c = 0; c < header.size(); ++c) out += (c ? "," : "") + CsvField(header[c]);
    out += '\n';
    for (const auto& row : rows) {
      for (size_t c = 0; c < row.size(); ++c) out += (c ? "," : "") + CsvField(row[c].Csv());
      out += '\n';
    }
    return out;
  }

  std::string PageHtml(const std::string& caption) const {
    std::string out = "<table>\n<caption>" + Html(caption) + " <a href=\"" + Html(file) + "\">(" + Html(file) +
                      ")</a></caption>\n<tr>";
    for (const auto& h : header) out += "<th>" + Html(h) + "</th>";
    out += "</tr>\n";
    for (const auto& row : rows) {
      out += "<tr>";
      for (const auto& v : row) {
        const std::string text = v.Page();
        std::string cell = text.empty() ? "&ndash;" : Html(text);
        if (!v.href.empty() && !text.empty()) cell = "<a href=\"" + Html(v.href) + "\">" + cell + "</a>";
        out += std::string(v.alarm ? "<td class=\"alarm\">" : v.IsNumeric() ? "<td class=\"n\">" : "<td>") + cell +
               "</td>";
      }
      out += "</tr>\n";
    }
    return out + "</table>\n";
  }
};

// --- the sweep's results, arranged by morphology and task ---

struct Features {
  int parts = 0, spines = 0, length = 0;
};

struct Instance {
  std::string name;
  int type = 0;  // index into Model::types
  std::optional<Features> features;
  std::string feature_error;
};

struct Cell {
  std::vector<double> replicate_scores;  // valid best fitness of each replicate with a result
  std::vector<int> experiments;
  int unfinished = 0;  // of the experiments with a score, still running
  int invalid = 0;     // experiments whose best is invalid (left out)
  std::optional<double> score, normalised;
};

struct Model {
  SweepRecord sweep;
  std::vector<ExperimentRecord> experiments;
  std::map<int, BestRecord> best;
  std::map<int, std::vector<GenerationStatsRecord>> generations;

  std::vector<std::string> types;
  std::vector<Instance> instances;
  std::vector<int> tasks;
  std::vector<std::vector<Cell>> cells;  // [instance][task position]
  int max_replicates = 0;                // per (morphology, task) in the sweep
  int finished = 0, running = 0, not_started = 0;
  bool Unfinished() const { return !sweep.finished || finished < static_cast<int>(experiments.size()); }
};

StatusOr<Model> LoadModel(Ledger& ledger, const SweepRecord& sweep) {
  Model m;
  m.sweep = sweep;
  StatusOr<std::vector<ExperimentRecord>> exps = ledger.Experiments(sweep.id);
  if (!exps.ok()) return exps.status();
  m.experiments = std::move(*exps);
  StatusOr<std::vector<BestRecord>> best = ledger.BestPerExperiment(sweep.id);
  if (!best.ok()) return best.status();
  for (const BestRecord& b : *best) m.best[b.experiment] = b;
  for (const ExperimentRecord& e : m.experiments) {
    StatusOr<std::vector<GenerationStatsRecord>> g = ledger.GenerationStats(sweep.id, e.index);
    if (!g.ok()) return g.status();
    m.generations[e.index] = std::move(*g);
  }

  // instances and types in order of first appearance, tasks ascending
  std::map<std::string, int> instance_of, type_of;
  std::set<int> tasks;
  for (const ExperimentRecord& e : m.experiments) {
    tasks.insert(e.task);
    if (e.finished) {
      ++m.finished;
    } else if (e.generation < 0) {
      ++m.not_started;
    } else {
      ++m.running;
    }
    if (instance_of.count(e.morphology)) continue;
    const std::string type = MorphologyType(e.morphology);
    if (!type_of.count(type)) {
      type_of[type] = static_cast<int>(m.types.size());
      m.types.push_back(type);
    }
    Instance inst;
    inst.name = e.morphology;
    inst.type = type_of[type];
    // features from the canonical text the jobs used
    StatusOr<MorphologyGraph> graph = ParseMorphology(e.morphology_text, e.morphology);
    if (graph.ok()) {
      StatusOr<BodyPlan> plan = BuildBodyPlan(*graph);
      if (plan.ok()) {
        inst.features =
            Features{static_cast<int>(plan->parts.size()), static_cast<int>(plan->spines.size()), plan->Length()};
      } else {
        inst.feature_error = plan.status().message();
      }
    } else {
      inst.feature_error = graph.status().message();
    }
    instance_of[e.morphology] = static_cast<int>(m.instances.size());
    m.instances.push_back(std::move(inst));
  }
  m.tasks.assign(tasks.begin(), tasks.end());
  std::map<int, int> task_pos;
  for (size_t t = 0; t < m.tasks.size(); ++t) task_pos[m.tasks[t]] = static_cast<int>(t);

  m.cells.assign(m.instances.size(), std::vector<Cell>(m.tasks.size()));
  std::map<std::pair<int, int>, int> replicates;
  for (const ExperimentRecord& e : m.experiments) {
    const int i = instance_of.at(e.morphology), t = task_pos.at(e.task);
    m.max_replicates = std::max(m.max_replicates, ++replicates[{i, t}]);
    Cell& cell = m.cells[i][t];
    auto b = m.best.find(e.index);
    if (b == m.best.end()) continue;
    if (!b->second.valid) {
      ++cell.invalid;
      continue;
    }
    cell.replicate_scores.push_back(b->second.fitness);
    cell.experiments.push_back(e.index);
    if (!e.finished) ++cell.unfinished;
  }
  for (auto& row : m.cells) {
    for (Cell& c : row) {
      if (!c.replicate_scores.empty()) c.score = Mean(c.replicate_scores);
    }
  }
  // eq. 4.1 per task over all instances
  for (size_t t = 0; t < m.tasks.size(); ++t) {
    std::vector<std::optional<double>> column;
    for (auto& row : m.cells) column.push_back(row[t].score);
    std::vector<std::optional<double>> normalised = NormaliseScores(column);
    for (size_t i = 0; i < m.cells.size(); ++i) m.cells[i][t].normalised = normalised[i];
  }
  return m;
}

// --- the analyses, each as tables ---

struct Analysis {
  Table scores, score_matrix, normalised_matrix, type_means, variance, type_variance, features, correlations, simplex,
      intervals, type_tests, generations, experiments;
  std::vector<std::optional<double>> instance_variance;
  std::vector<std::optional<double>> type_mean_variance;
  std::vector<std::string> type_role;
  int significant_correlations = 0, tested_correlations = 0;
  std::vector<std::array<int, 3>> triples;  // task positions
  std::string test_unit;                    // "replicates" or "instances"
};

std::string CheckName(GaitCheck check) {
  switch (check) {
    case GaitCheck::kReproduced:
      return "reproduced";
    case GaitCheck::kNotReproduced:
      return "NOT REPRODUCED";
    case GaitCheck::kFailed:
      return "replay failed";
  }
  return "";
}

Analysis Analyse(const Model& m, const std::string& db_path, const std::map<int, const Gait*>& gaits) {
  Analysis a;
  const size_t n_inst = m.instances.size(), n_task = m.tasks.size();

  a.scores = {
      "scores.csv", {"morphology", "type", "task", "task_name", "replicates", "unfinished", "score", "normalised"}, {}};
  a.score_matrix = {"score_matrix.csv", {"morphology", "type"}, {}};
  a.normalised_matrix = {"normalised_matrix.csv", {"morphology", "type"}, {}};
  for (int task : m.tasks) {
    a.score_matrix.header.push_back(TaskLabel(task));
    a.normalised_matrix.header.push_back(TaskLabel(task));
  }
  for (size_t i = 0; i < n_inst; ++i) {
    const Instance& inst = m.instances[i];
    std::vector<Value> srow = {Value::Text(inst.name), Value::Text(m.types[inst.type])}, nrow = srow;
    for (size_t t = 0; t < n_task; ++t) {
      const Cell& c = m.cells[i][t];
      a.scores.rows.push_back({Value::Text(inst.name), Value::Text(m.types[inst.type]), Value::Int(m.tasks[t]),
                               Value::Text(TaskLabel(m.tasks[t])),
                               Value::Int(static_cast<int64_t>(c.replicate_scores.size())), Value::Int(c.unfinished),
                               Value::Num(c.score), Value::Num(c.normalised)});
      srow.push_back(Value::Num(c.score));
      nrow.push_back(Value::Num(c.normalised));
    }
    a.score_matrix.rows.push_back(srow);
    a.normalised_matrix.rows.push_back(nrow);
  }

  // means per type and task
  a.type_means = {"type_means.csv", {"type", "task", "task_name", "instances", "mean_score", "mean_normalised"}, {}};
  for (size_t ty = 0; ty < m.types.size(); ++ty) {
    for (size_t t = 0; t < n_task; ++t) {
      std::vector<double> s, n;
      for (size_t i = 0; i < n_inst; ++i) {
        if (m.instances[i].type != static_cast<int>(ty) || !m.cells[i][t].score) continue;
        s.push_back(*m.cells[i][t].score);
        n.push_back(*m.cells[i][t].normalised);
      }
      a.type_means.rows.push_back({Value::Text(m.types[ty]), Value::Int(m.tasks[t]), Value::Text(TaskLabel(m.tasks[t])),
                                   Value::Int(static_cast<int64_t>(s.size())),
                                   Value::Num(s.empty() ? std::nullopt : std::optional(Mean(s))),
                                   Value::Num(n.empty() ? std::nullopt : std::optional(Mean(n)))});
    }
  }

  // Table 4.1 and the specialists
  a.variance = {"variance.csv", {"morphology", "type", "tasks", "variance"}, {}};
  for (size_t i = 0; i < n_inst; ++i) {
    std::vector<double> n;
    for (size_t t = 0; t < n_task; ++t) {
      if (m.cells[i][t].normalised) n.push_back(*m.cells[i][t].normalised);
    }
    a.instance_variance.push_back(SampleVariance(n));
    a.variance.rows.push_back({Value::Text(m.instances[i].name), Value::Text(m.types[m.instances[i].type]),
                               Value::Int(static_cast<int64_t>(n.size())), Value::Num(a.instance_variance.back())});
  }
  a.type_variance = {"type_variance.csv", {"type", "instances", "mean_variance", "role"}, {}};
  std::optional<size_t> hi, lo;
  std::vector<int> counted(m.types.size(), 0);
  for (size_t ty = 0; ty < m.types.size(); ++ty) {
    std::vector<double> v;
    for (size_t i = 0; i < n_inst; ++i) {
      if (m.instances[i].type == static_cast<int>(ty) && a.instance_variance[i]) v.push_back(*a.instance_variance[i]);
    }
    counted[ty] = static_cast<int>(v.size());
    a.type_mean_variance.push_back(v.empty() ? std::nullopt : std::optional(Mean(v)));
    if (!a.type_mean_variance.back()) continue;
    if (!hi || *a.type_mean_variance.back() > *a.type_mean_variance[*hi]) hi = ty;
    if (!lo || *a.type_mean_variance.back() < *a.type_mean_variance[*lo]) lo = ty;
  }
  a.type_role.assign(m.types.size(), "");
  if (hi && lo && *a.type_mean_variance[*hi] > *a.type_mean_variance[*lo]) {
    a.type_role[*hi] = "specialist";
    a.type_role[*lo] = "generalist";
  }
  for (size_t ty = 0; ty < m.types.size(); ++ty) {
    a.type_variance.rows.push_back({Value::Text(m.types[ty]), Value::Int(counted[ty]),
                                    Value::Num(a.type_mean_variance[ty]), Value::Text(a.type_role[ty])});
  }

  // §4.4 features against scores
  a.features = {"features.csv", {"morphology", "type", "parts", "spines", "length"}, {}};
  for (const Instance& inst : m.instances) {
    if (inst.features) {
      a.features.rows.push_back({Value::Text(inst.name), Value::Text(m.types[inst.type]),
                                 Value::Int(inst.features->parts), Value::Int(inst.features->spines),
                                 Value::Int(inst.features->length)});
    } else {
      a.features.rows.push_back(
          {Value::Text(inst.name), Value::Text(m.types[inst.type]), Value::Text(""), Value::Text(""), Value::Text("")});
    }
  }
  a.correlations = {"feature_correlations.csv",
                    {"feature", "task", "task_name", "n", "pearson_r", "pearson_p", "spearman_rho", "spearman_p"},
                    {}};
  const std::vector<std::pair<std::string, int Features::*>> feature_list = {
      {"parts", &Features::parts}, {"spines", &Features::spines}, {"length", &Features::length}};
  for (const auto& [fname, field] : feature_list) {
    for (size_t t = 0; t < n_task; ++t) {
      std::vector<double> x, y;
      for (size_t i = 0; i < n_inst; ++i) {
        if (!m.instances[i].features || !m.cells[i][t].score) continue;
        x.push_back((*m.instances[i].features).*field);
        y.push_back(*m.cells[i][t].score);
      }
      std::optional<Correlation> p = Pearson(x, y), s = Spearman(x, y);
      if (p && p->p) {
        ++a.tested_correlations;
        if (*p->p < kSignificance) ++a.significant_correlations;
      }
      a.correlations.rows.push_back(
          {Value::Text(fname), Value::Int(m.tasks[t]), Value::Text(TaskLabel(m.tasks[t])),
           Value::Int(static_cast<int64_t>(x.size())), Value::Num(p ? std::optional(p->r) : std::nullopt),
           Value::Num(p ? p->p : std::nullopt, "%.3g"), Value::Num(s ? std::optional(s->r) : std::nullopt),
           Value::Num(s ? s->p : std::nullopt, "%.3g")});
    }
  }

  // §4.5 simplex projections
  a.simplex = {
      "simplex.csv", {"task_a", "task_b", "task_c", "morphology", "type", "a", "b", "c", "x", "y", "radius"}, {}};
  a.triples = Triples(static_cast<int>(n_task));
  for (const auto& tr : a.triples) {
    for (size_t i = 0; i < n_inst; ++i) {
      const Cell &ca = m.cells[i][tr[0]], &cb = m.cells[i][tr[1]], &cc = m.cells[i][tr[2]];
      if (!ca.normalised || !cb.normalised || !cc.normalised) continue;
      SimplexPoint p = ProjectToSimplex(*ca.normalised, *cb.normalised, *cc.normalised);
      a.simplex.rows.push_back({Value::Int(m.tasks[tr[0]]), Value::Int(m.tasks[tr[1]]), Value::Int(m.tasks[tr[2]]),
                                Value::Text(m.instances[i].name), Value::Text(m.types[m.instances[i].type]),
                                Value::Num(*ca.normalised), Value::Num(*cb.normalised), Value::Num(*cc.normalised),
                                Value::Num(p.x), Value::Num(p.y), Value::Num(p.radius)});
    }
  }

  // confidence intervals over replicates
  a.intervals = {"confidence_intervals.csv",
                 {"morphology", "type", "task", "task_name", "n", "mean", "sd", "ci95_low", "ci95_high"},
                 {}};
  for (size_t i = 0; i < n_inst; ++i) {
    for (size_t t = 0; t < n_task; ++t) {
      const Cell& c = m.cells[i][t];
      std::optional<MeanInterval> ci = ConfidenceInterval(c.replicate_scores, kConfidenceLevel);
      a.intervals.rows.push_back({Value::Text(m.instances[i].name), Value::Text(m.types[m.instances[i].type]),
                                  Value::Int(m.tasks[t]), Value::Text(TaskLabel(m.tasks[t])),
                                  Value::Int(static_cast<int64_t>(c.replicate_scores.size())), Value::Num(c.score),
                                  Value::Num(ci ? std::optional(ci->sd) : std::nullopt),
                                  Value::Num(ci ? std::optional(ci->low) : std::nullopt),
                                  Value::Num(ci ? std::optional(ci->high) : std::nullopt)});
    }
  }

  // differences between types per task: replicates as observations when there
  // are any, else each instance's score
  a.test_unit = m.max_replicates > 1 ? "replicates" : "instances";
  a.type_tests = {"type_tests.csv",
                  {"task", "task_name", "unit", "groups", "n", "anova_f", "anova_df1", "anova_df2", "anova_p",
                   "kruskal_h", "kruskal_df", "kruskal_p"},
                  {}};
  for (size_t t = 0; t < n_task; ++t) {
    std::vector<std::vector<double>> groups(m.types.size());
    for (size_t i = 0; i < n_inst; ++i) {
      const Cell& c = m.cells[i][t];
      auto& g = groups[m.instances[i].type];
      if (m.max_replicates > 1) {
        g.insert(g.end(), c.replicate_scores.begin(), c.replicate_scores.end());
      } else if (c.score) {
        g.push_back(*c.score);
      }
    }
    int64_t n = 0, k = 0;
    for (const auto& g : groups) {
      n += static_cast<int64_t>(g.size());
      k += g.empty() ? 0 : 1;
    }
    std::optional<GroupTest> f = OneWayAnova(groups), h = KruskalWallis(groups);
    auto opt = [](const std::optional<GroupTest>& g, double GroupTest::*field) {
      return g ? std::optional(*g.*field) : std::nullopt;
    };
    a.type_tests.rows.push_back({Value::Int(m.tasks[t]), Value::Text(TaskLabel(m.tasks[t])), Value::Text(a.test_unit),
                                 Value::Int(k), Value::Int(n), Value::Num(opt(f, &GroupTest::statistic)),
                                 Value::Num(opt(f, &GroupTest::df1)), Value::Num(opt(f, &GroupTest::df2)),
                                 Value::Num(opt(f, &GroupTest::p), "%.3g"), Value::Num(opt(h, &GroupTest::statistic)),
                                 Value::Num(opt(h, &GroupTest::df1)), Value::Num(opt(h, &GroupTest::p), "%.3g")});
  }

  // per generation, and per experiment
  a.generations = {"generations.csv",
                   {"experiment", "morphology", "task", "task_name", "replicate", "generation", "individuals",
                    "evaluated", "valid", "best", "mean", "complete"},
                   {}};
  a.experiments = {"experiments.csv",
                   {"experiment", "morphology", "type", "task", "task_name", "replicate", "state", "generation",
                    "best_fitness", "valid", "replay", "gait", "gltf", "replay_check"},
                   {}};
  for (const ExperimentRecord& e : m.experiments) {
    for (const GenerationStatsRecord& g : m.generations.at(e.index)) {
      a.generations.rows.push_back({Value::Int(e.index), Value::Text(e.morphology), Value::Int(e.task),
                                    Value::Text(TaskLabel(e.task)), Value::Int(e.replicate), Value::Int(g.generation),
                                    Value::Int(g.individuals), Value::Int(g.evaluated), Value::Int(g.valid),
                                    Value::Num(g.best), Value::Num(g.mean), Value::Int(g.complete ? 1 : 0)});
    }
    const std::string state = e.finished ? "finished" : e.generation < 0 ? "not started" : "running";
    auto b = m.best.find(e.index);
    const bool has_best = b != m.best.end();
    const std::string replay = has_best ? "ercs-worker replay --db " + ShellWord(db_path) + " --experiment " +
                                              std::to_string(e.index) + " --out gait-" + std::to_string(e.index)
                                        : "";
    auto gait = gaits.find(e.index);
    Value page = Value::Text(""), model = Value::Text(""), check = Value::Text("");
    if (gait != gaits.end()) {
      if (!gait->second->page.empty()) page = Value::Link(gait->second->page, "watch");
      if (!gait->second->model.empty()) model = Value::Link(gait->second->model, "glTF");
      check = Value::Text(CheckName(gait->second->check));
      check.alarm = gait->second->check != GaitCheck::kReproduced;
    }
    a.experiments.rows.push_back(
        {Value::Int(e.index), Value::Text(e.morphology), Value::Text(MorphologyType(e.morphology)), Value::Int(e.task),
         Value::Text(TaskLabel(e.task)), Value::Int(e.replicate), Value::Text(state), Value::Int(e.generation),
         Value::Num(has_best ? std::optional(b->second.fitness) : std::nullopt),
         has_best ? Value::Int(b->second.valid ? 1 : 0) : Value::Text(""), Value::Text(replay), page, model, check});
  }
  return a;
}

// --- files ---

Status WriteFile(const fs::path& path, const std::string& content) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (f) f << content;
  if (f) f.close();
  if (!f) return Status::InvalidArgument("cannot write report: cannot write " + path.string() + ": " + std::strerror(errno));
  return OkStatus();
}

// --- gnuplot ---

// Runs gnuplot on script files in `dir`, output appended to dir/gnuplot.log.
class Gnuplot {
 public:
  Gnuplot(std::string exe, fs::path dir) : exe_(std::move(exe)), dir_(std::move(dir)) {}

  // Checks that gnuplot runs and has the svg terminal; `why` says what failed.
  bool Probe(std::string& why) {
    if (exe_.empty()) {
      why = "plots were skipped: no gnuplot configured";
      return false;
    }
    std::string error;
    std::optional<pid_t> pid = Start({exe_, "-e", "set terminal svg"}, error);
    const int code = pid ? Wait(*pid) : -1;
    if (!pid || code == 127) {
      why = "plots were skipped: cannot run gnuplot '" + exe_ + "' (" + (pid ? "not found" : error) +
            "); install it with `apt-get install gnuplot-nox`";
      return false;
    }
    if (code != 0) {
      why = "plots were skipped: gnuplot '" + exe_ + "' exited with status " + std::to_string(code) +
            " for `set terminal svg` (see plots/gnuplot.log)";
      return false;
    }
    return true;
  }

  // Runs every script; returns each one's success. One gnuplot process for
  // all is fast (its start-up dominates) but stops at the first error, so on
  // an error each script runs alone, at most `parallel` at a time.
  std::vector<bool> RunAll(const std::vector<std::string>& scripts, size_t parallel) {
    std::vector<std::string> argv = {exe_};
    argv.insert(argv.end(), scripts.begin(), scripts.end());
    std::string error;
    std::optional<pid_t> all = Start(argv, error);
    if (all && Wait(*all) == 0) return std::vector<bool>(scripts.size(), true);

    std::vector<bool> ok(scripts.size(), false);
    std::vector<std::pair<pid_t, size_t>> running;
    auto reap_oldest = [&] {
      ok[running.front().second] = Wait(running.front().first) == 0;
      running.erase(running.begin());
    };
    for (size_t i = 0; i < scripts.size(); ++i) {
      if (running.size() >= parallel) reap_oldest();
      std::string error;
      std::optional<pid_t> pid = Start({exe_, scripts[i]}, error);
      if (pid) running.emplace_back(*pid, i);
    }
    while (!running.empty()) reap_oldest();
    return ok;
  }

 private:
  // Starts `argv` in dir_ with stdout and stderr appended to the log.
  std::optional<pid_t> Start(std::vector<std::string> argv, std::string& error) {
    ChildOptions child;
    child.argv = std::move(argv);
    child.search_path = true;
    child.log = (dir_ / "gnuplot.log").string();
    child.append_log = true;
    child.cwd = dir_.string();
    StatusOr<pid_t> pid = StartChild(child);
    if (!pid.ok()) {
      error = pid.status().message();
      return std::nullopt;
    }
    return *pid;
  }

  static int Wait(pid_t pid) { return WaitChild(pid); }

  std::string exe_;
  fs::path dir_;
};

struct Plot {
  std::string name;  // file stem in plots/
  std::string caption;
  std::string data;    // plots/<name>.dat
  std::string script;  // plots/<name>.gp
};

std::string Terminal(const std::string& name, int width, int height) {
  return "reset session\nset terminal svg size " + std::to_string(width) + "," + std::to_string(height) +
         " noenhanced font \"sans,10\" background \"#ffffff\"\nset output \"" + name +
         ".svg\"\nset datafile separator \"\\t\"\nset datafile missing \"?\"\n";
}

std::string DataNumber(const std::optional<double>& v) { return v && std::isfinite(*v) ? CsvNumber(*v) : "?"; }

// One legend entry per type: invisible points in the type's colour.
std::string TypeKeys(const Model& m, const std::string& style) {
  std::string out;
  for (size_t ty = 0; ty < m.types.size(); ++ty) {
    out += ", NaN with " + style + " lc " + std::to_string(ty + 1) + " title " + GnuplotString(m.types[ty]);
  }
  return out;
}

std::pair<int, int> Layout(size_t panels) {
  const int cols = static_cast<int>(std::min<size_t>(3, std::max<size_t>(1, panels)));
  const int rows = static_cast<int>((std::max<size_t>(1, panels) + cols - 1) / cols);
  return {rows, cols};
}

std::vector<Plot> BuildPlots(const Model& m, const Analysis& a) {
  std::vector<Plot> plots;
  const size_t n_inst = m.instances.size(), n_task = m.tasks.size();

  // Figures 4.2-4.4: each type's normalised scores per task
  for (size_t ty = 0; ty < m.types.size() && n_task > 0; ++ty) {
    std::vector<size_t> members;
    for (size_t i = 0; i < n_inst; ++i) {
      if (m.instances[i].type == static_cast<int>(ty)) members.push_back(i);
    }
    Plot p;
    p.name = "scores_" + std::to_string(ty) + "_" + FileToken(m.types[ty]);
    p.caption = m.types[ty] + ": normalised score of each instance at each task (Figures 4.2-4.4).";
    p.data = "task";
    for (size_t i : members) p.data += "\t" + m.instances[i].name;
    p.data += "\n";
    for (size_t t = 0; t < n_task; ++t) {
      p.data += TaskLabel(m.tasks[t]);
      for (size_t i : members) p.data += "\t" + DataNumber(m.cells[i][t].normalised);
      p.data += "\n";
    }
    p.script = Terminal(p.name, 720, 360) + "set title " + GnuplotString(m.types[ty] + ": normalised scores") +
               "\nset style data histograms\nset style histogram clustered gap 1\n"
               "set style fill solid 0.85 border -1\nset yrange [0:1.05]\nset ylabel \"normalised score\"\n" +
               "set xrange [-0.5:" + Format("%g", static_cast<double>(n_task) - 0.5) + "]\n" +
               "set key outside right top\nset grid ytics\nplot for [i=2:" + std::to_string(members.size() + 1) +
               "] \"" + p.name + ".dat\" using i:xtic(1) title columnhead(i)\n";
    plots.push_back(std::move(p));
  }

  // §4.4: each feature against the normalised scores, one panel per task
  const std::vector<std::pair<std::string, int Features::*>> feature_list = {
      {"parts", &Features::parts}, {"spines", &Features::spines}, {"length", &Features::length}};
  for (size_t f = 0; f < feature_list.size() && n_task > 0; ++f) {
    const auto& [fname, field] = feature_list[f];
    int lo = 0, hi = 1;
    bool any = false;
    for (const Instance& inst : m.instances) {
      if (!inst.features) continue;
      const int v = (*inst.features).*field;
      lo = any ? std::min(lo, v) : v;
      hi = any ? std::max(hi, v) : v;
      any = true;
    }
    if (!any) continue;
    Plot p;
    p.name = "feature_" + fname;
    p.caption = "Normalised score against " + fname + ", one panel per task, coloured by type (§4.4); r is Pearson's.";
    const auto [rows, cols] = Layout(n_task);
    p.script = Terminal(p.name, 320 * cols, 260 * rows) + "set multiplot layout " + std::to_string(rows) + "," +
               std::to_string(cols) + " title " + GnuplotString("normalised score against " + fname) + "\n" +
               "set xrange [" + std::to_string(lo - 1) + ":" + std::to_string(hi + 1) +
               "]\nset yrange [-0.05:1.05]\nset xlabel " + GnuplotString(fname) +
               "\nset ylabel \"normalised score\"\nset key top right font \",8\"\n";
    for (size_t t = 0; t < n_task; ++t) {
      if (t) p.data += "\n\n";
      int points = 0;
      for (size_t i = 0; i < n_inst; ++i) {
        if (!m.instances[i].features || !m.cells[i][t].normalised) continue;
        p.data += std::to_string((*m.instances[i].features).*field) + "\t" + CsvNumber(*m.cells[i][t].normalised) +
                  "\t" + std::to_string(m.instances[i].type + 1) + "\t" + m.instances[i].name + "\n";
        ++points;
      }
      if (points == 0) p.data += "?\t?\t1\t-\n";  // keeps the block numbering
      const auto& row = a.correlations.rows[f * n_task + t];
      std::string title = TaskLabel(m.tasks[t]);
      if (row[4].number)
        title += "  (r = " + PageNumber(*row[4].number) +
                 (row[5].number ? ", p = " + Format("%.3g", *row[5].number) : "") + ")";
      p.script += "set title " + GnuplotString(title) + "\nplot \"" + p.name + ".dat\" index " + std::to_string(t) +
                  " using 1:2:3 with points pt 7 ps 0.8 lc variable notitle" +
                  (t == 0 ? TypeKeys(m, "points pt 7") : "") + "\n";
    }
    p.script += "unset multiplot\n";
    plots.push_back(std::move(p));
  }

  // §4.5: one simplex per triple of tasks
  for (const auto& tr : a.triples) {
    Plot p;
    p.name = "simplex_" + std::to_string(m.tasks[tr[0]]) + "_" + std::to_string(m.tasks[tr[1]]) + "_" +
             std::to_string(m.tasks[tr[2]]);
    const std::string la = TaskLabel(m.tasks[tr[0]]), lb = TaskLabel(m.tasks[tr[1]]), lc = TaskLabel(m.tasks[tr[2]]);
    p.caption = "Tasks " + la + ", " + lb + ", " + lc + ".";
    int points = 0;
    for (size_t i = 0; i < n_inst; ++i) {
      const Cell &ca = m.cells[i][tr[0]], &cb = m.cells[i][tr[1]], &cc = m.cells[i][tr[2]];
      if (!ca.normalised || !cb.normalised || !cc.normalised) continue;
      SimplexPoint s = ProjectToSimplex(*ca.normalised, *cb.normalised, *cc.normalised);
      p.data += CsvNumber(s.x) + "\t" + CsvNumber(s.y) + "\t" + CsvNumber(s.radius) + "\t" +
                std::to_string(m.instances[i].type + 1) + "\t" + m.instances[i].name + "\n";
      ++points;
    }
    if (points == 0) p.data = "?\t?\t?\t1\t-\n";
    p.script = Terminal(p.name, 420, 400) +
               "set size ratio -1\nunset border\nunset xtics\nunset ytics\n"
               "set xrange [-0.2:1.2]\nset yrange [-0.15:1.0]\nset key top left font \",8\"\n"
               "set object 1 polygon from 0,0 to 1,0 to 0.5,0.8660254 to 0,0 fillstyle empty border lc rgb "
               "\"#444444\"\n"
               "set label 1 " +
               GnuplotString(la) +
               " at 0,0 right offset -0.5,-0.8\n"
               "set label 2 " +
               GnuplotString(lb) +
               " at 1,0 left offset 0.5,-0.8\n"
               "set label 3 " +
               GnuplotString(lc) +
               " at 0.5,0.8660254 center offset 0,1\n"
               "set title " +
               GnuplotString(la + " / " + lb + " / " + lc) + "\nset style fill transparent solid 0.45 border\nplot \"" +
               p.name + ".dat\" using 1:2:(0.01+0.06*$3):4 with circles lc variable notitle" +
               TypeKeys(m, "points pt 7") + "\n";
    plots.push_back(std::move(p));
  }

  // best and mean per generation: one figure per morphology, a panel per task
  for (size_t i = 0; i < n_inst; ++i) {
    Plot p;
    p.name = "generations_" + std::to_string(i) + "_" + FileToken(m.instances[i].name);
    p.caption =
        m.instances[i].name + ": best (solid) and mean (dashed) fitness per generation, one line per replicate.";
    const auto [rows, cols] = Layout(n_task);
    p.script = Terminal(p.name, 320 * cols, 240 * rows) + "set multiplot layout " + std::to_string(rows) + "," +
               std::to_string(cols) + " title " + GnuplotString(m.instances[i].name) +
               "\nset xlabel \"generation\"\nset ylabel \"fitness\"\nset key bottom right font \",8\"\n";
    int last_generation = 0;
    for (const ExperimentRecord& e : m.experiments) {
      if (e.morphology == m.instances[i].name) last_generation = std::max(last_generation, e.generation);
    }
    p.script += "set xtics " + std::to_string(std::max(1, (last_generation + 5) / 6)) + "\n";
    int block = 0;
    for (size_t t = 0; t < n_task; ++t) {
      std::vector<std::string> series;
      for (const ExperimentRecord& e : m.experiments) {
        if (e.morphology != m.instances[i].name || e.task != m.tasks[t]) continue;
        const auto& gens = m.generations.at(e.index);
        // a series with nothing evaluated yet would leave gnuplot no range
        const bool any = std::any_of(gens.begin(), gens.end(), [](const GenerationStatsRecord& g) {
          return g.best && std::isfinite(*g.best) && g.mean && std::isfinite(*g.mean);
        });
        if (!any) continue;
        if (block) p.data += "\n\n";
        for (const GenerationStatsRecord& g : gens) {
          p.data += std::to_string(g.generation) + "\t" + DataNumber(g.best) + "\t" + DataNumber(g.mean) + "\n";
        }
        const std::string idx = " index " + std::to_string(block++);
        const bool first = series.empty();
        series.push_back("\"" + p.name + ".dat\"" + idx + " using 1:2 with linespoints pt 7 ps 0.4 lc 1 " +
                         (first ? "title \"best\"" : "notitle"));
        series.push_back("\"" + p.name + ".dat\"" + idx + " using 1:3 with lines dt 2 lc 2 " +
                         (first ? "title \"mean\"" : "notitle"));
      }
      p.script += "set title " + GnuplotString(TaskLabel(m.tasks[t])) + "\n";
      if (series.empty()) {
        p.script +=
            "set xrange [0:1]\nset yrange [0:1]\nset label 9 \"no generations yet\" at graph 0.5,0.5 center\n"
            "plot NaN notitle\nunset label 9\nset autoscale\n";
      } else {
        p.script += "plot ";
        for (size_t s = 0; s < series.size(); ++s) p.script += (s ? ", " : "") + series[s];
        p.script += "\n";
      }
    }
    p.script += "unset multiplot\n";
    if (block == 0) p.data = "?\t?\t?\n";
    plots.push_back(std::move(p));
  }
  return plots;
}

// --- the page ---

const char* kStyle = R"(body{font-family:sans-serif;max-width:75em;margin:1em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:.5em 0 1.5em}caption{text-align:left;font-style:italic;padding:.3em 0}
th,td{border:1px solid #bbb;padding:.15em .5em}th{background:#eee}td.n{text-align:right;font-variant-numeric:tabular-nums}
.banner{padding:.6em 1em;border-radius:4px;margin:1em 0}.unfinished{background:#fff3cd;border:1px solid #e0b000}
.finished{background:#e6f4ea;border:1px solid #5a9}.note{color:#555}figure{display:inline-block;margin:.5em}
figcaption{font-size:.85em;color:#444;max-width:40em}img{max-width:100%}code{background:#f4f4f4;padding:0 .2em}
.grid figure img{width:26em}.failure{background:#fde8e8;border:2px solid #b00020;color:#6d0012}
td.alarm{background:#fde8e8;color:#b00020;font-weight:bold})";

struct Page {
  std::string body;
  void H(int level, const std::string& text) {
    body += "<h" + std::to_string(level) + ">" + Html(text) + "</h" + std::to_string(level) + ">\n";
  }
  void P(const std::string& html) { body += "<p>" + html + "</p>\n"; }
  void Raw(const std::string& html) { body += html; }
};

std::string Figure(const Plot& p, const std::set<std::string>& drawn) {
  if (!drawn.count(p.name)) return "";
  return "<figure><img src=\"plots/" + Html(p.name) + ".svg\" alt=\"" + Html(p.caption) + "\"><figcaption>" +
         Html(p.caption) + "</figcaption></figure>\n";
}

std::string TaskList(const Model& m) {
  std::string out;
  for (size_t t = 0; t < m.tasks.size(); ++t) {
    out += (t ? ", " : "") + std::to_string(m.tasks[t]) + " (" + TaskLabel(m.tasks[t]) + ")";
  }
  return out;
}

// §4.2's summary: types ranked by mean normalised score, the best instance per task.
std::string RankingSentence(const Model& m) {
  std::vector<std::pair<double, size_t>> ranking;
  for (size_t ty = 0; ty < m.types.size(); ++ty) {
    std::vector<double> v;
    for (size_t i = 0; i < m.instances.size(); ++i) {
      if (m.instances[i].type != static_cast<int>(ty)) continue;
      for (const Cell& c : m.cells[i]) {
        if (c.normalised) v.push_back(*c.normalised);
      }
    }
    if (!v.empty()) ranking.emplace_back(Mean(v), ty);
  }
  std::stable_sort(ranking.begin(), ranking.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
  std::string out = "Mean normalised score over all morphologies and tasks of a type: ";
  for (size_t r = 0; r < ranking.size(); ++r) {
    out += (r ? ", " : "") + Html(m.types[ranking[r].second]) + " " + PageNumber(ranking[r].first);
  }
  out += ". Best morphology at each task: ";
  std::map<int, int> wins;
  for (size_t t = 0; t < m.tasks.size(); ++t) {
    std::optional<size_t> best;
    for (size_t i = 0; i < m.instances.size(); ++i) {
      const auto& s = m.cells[i][t].score;
      if (s && (!best || *s > *m.cells[*best][t].score)) best = i;
    }
    out += (t ? "; " : "") + Html(TaskLabel(m.tasks[t])) + " ";
    if (best) {
      out += Html(m.instances[*best].name);
      ++wins[m.instances[*best].type];
    } else {
      out += "&ndash;";
    }
  }
  out += ".";
  for (const auto& [ty, n] : wins) {
    out += " A " + Html(m.types[ty]) + " is best at " + std::to_string(n) + " of " + std::to_string(m.tasks.size()) +
           (m.tasks.size() == 1 ? " task." : " tasks.");
  }
  return out;
}

// The replays that went wrong, one list item each, with links to what exists.
std::string GaitProblems(const Model& m, const ReportSummary& summary, GaitCheck check) {
  std::string out;
  for (const Gait& g : summary.gaits) {
    if (g.check != check) continue;
    std::string label = "experiment " + std::to_string(g.experiment);
    for (const ExperimentRecord& e : m.experiments) {
      if (e.index == g.experiment) label += " (" + e.morphology + ", " + TaskLabel(e.task) + ")";
    }
    out += "<li>" + (g.page.empty() ? Html(label) : "<a href=\"" + Html(g.page) + "\">" + Html(label) + "</a>") +
           ": " + Html(g.message) + " <a href=\"" + Html(g.log) + "\">(log)</a></li>\n";
  }
  return out.empty() ? out : "<ul>\n" + out + "</ul>\n";
}

std::string BuildPage(const Model& m, const Analysis& a, const std::vector<Plot>& plots,
                      const std::set<std::string>& drawn, const ReportSummary& summary, const std::string& db_path) {
  const std::string& plot_note = summary.plot_note;
  Page pg;
  const std::string title = "ERCS results: sweep " + m.sweep.name;
  pg.H(1, title);
  pg.P("Chapter 4 (Results and Evaluation) of the report, rebuilt from the ledger <code>" + Html(db_path) +
       "</code>. Sweep <b>" + Html(m.sweep.name) + "</b>, seed " + std::to_string(m.sweep.seed) + ", created " +
       Html(m.sweep.created_at) + "; ercs " + Html(m.sweep.ercs_version) + " (" + Html(m.sweep.git_revision) +
       "), Bullet " + Html(m.sweep.bullet_version) + ". " + std::to_string(m.experiments.size()) + " experiments: " +
       std::to_string(m.instances.size()) + " morphologies &times; " + std::to_string(m.tasks.size()) +
       " tasks &times; up to " + std::to_string(m.max_replicates) + " replicates. Tasks: " + Html(TaskList(m)) + ".");
  if (m.Unfinished()) {
    pg.Raw("<div class=\"banner unfinished\"><b>This sweep is unfinished.</b> " + std::to_string(m.finished) + " of " +
           std::to_string(m.experiments.size()) + " experiments finished, " + std::to_string(m.running) + " running, " +
           std::to_string(m.not_started) +
           " not started. Every table is computed from what is committed so far: a running experiment "
           "contributes its best fitness so far (column <code>unfinished</code> of scores.csv counts them), and "
           "experiments without results are left out.</div>\n");
  } else {
    pg.Raw("<div class=\"banner finished\">The sweep is finished: all " + std::to_string(m.experiments.size()) +
           " experiments completed.</div>\n");
  }
  if (summary.gaits_not_reproduced > 0) {
    pg.Raw("<div class=\"banner failure\"><b>DETERMINISM FAILURE: the replays of " +
           std::to_string(summary.gaits_not_reproduced) + " of " + std::to_string(summary.gaits.size()) +
           " experiments do not reproduce the stored fitness bit for bit.</b> Their gaits are shown as replayed "
           "now, which is not what the sweep evaluated. Likely causes: a different ercs-worker build or Bullet "
           "version than the one that ran the sweep, different compiler flags, or an edited database "
           "(docs/replay.md).\n" +
           GaitProblems(m, summary, GaitCheck::kNotReproduced) + "</div>\n");
  }
  if (summary.gaits_failed > 0) {
    pg.Raw("<div class=\"banner failure\"><b>" + std::to_string(summary.gaits_failed) + " of " +
           std::to_string(summary.gaits.size()) + " replays failed</b>; those experiments have no gait.\n" +
           GaitProblems(m, summary, GaitCheck::kFailed) + "</div>\n");
  }
  if (!summary.gait_note.empty()) pg.P("<b>Gaits:</b> " + Html(summary.gait_note));
  if (!plot_note.empty()) pg.P("<b>Plots:</b> " + Html(plot_note));

  pg.H(2, "How the numbers are computed");
  pg.Raw(
      "<ul>\n<li><b>Score</b> of a morphology at a task: the best fitness of its experiment; with replicates, the "
      "mean over the replicates' best fitnesses. An experiment whose best individual is invalid (every evaluation "
      "invalid) is left out.</li>\n"
      "<li><b>Normalised score</b> (eq. 4.1): per task, (F &minus; min) / (max &minus; min) over all morphologies "
      "with a score. When every score of a task is equal (max = min, e.g. a single morphology) the normalised score "
      "is defined as 0.5.</li>\n"
      "<li><b>Type</b>: the family prefix snake / starfish / insect; for other names the part before the last "
      "'-' (or the whole name).</li>\n"
      "<li><b>Variance</b> (Table 4.1): the <i>sample</i> variance (divisor n &minus; 1) of a morphology's "
      "normalised scores across tasks. This is the one that reproduces the report's Table 4.1 from its Tables "
      "A.1&ndash;A.3 (snake-0: 0.0371; the population variance would give 0.0309).</li>\n"
      "<li><b>Correlation</b> (&sect;4.4): Pearson's r between a feature and the scores of a task, two-sided p from "
      "Student's t with n &minus; 2 degrees of freedom; Spearman's &rho; (mean ranks for ties) with the same t "
      "approximation. r does not change under the normalisation.</li>\n"
      "<li><b>Simplex</b> (&sect;4.5): the normalised scores (a, b, c) at three tasks are projected along the ray "
      "from the origin onto the plane a + b + c = 1 (barycentric coordinates a/(a+b+c), ...); corner a is at "
      "(0, 0), b at (1, 0), c at (&frac12;, &radic;3/2). Dot radius = 0.01 + 0.06 &middot; |(a, b, c)|/&radic;3 "
      "(so a morphology best at all three tasks has the largest dot).</li>\n"
      "<li><b>Intervals</b>: 95% two-sided t intervals of the mean over replicates. <b>Type differences</b>: "
      "one-way ANOVA (F test) and the Kruskal&ndash;Wallis H test (tie-corrected, chi-square p) across morphology "
      "types, per task, at &alpha; = 0.05.</li>\n"
      "<li>CSV files print numbers with 12 significant digits; the page shows 4. An empty cell means undefined "
      "(too few values, or no variation).</li>\n</ul>\n");

  // 4.2
  pg.H(2, "4.2 Scores and normalisation (Tables A.1-A.3)");
  if (m.tasks.empty() || m.instances.empty()) {
    pg.P("No experiments in this sweep.");
  } else {
    pg.Raw(a.score_matrix.PageHtml("Score (best fitness; mean over replicates) per morphology and task."));
    pg.Raw(a.normalised_matrix.PageHtml("Normalised score (eq. 4.1) per morphology and task."));
    pg.Raw(a.type_means.PageHtml("Mean score and normalised score per morphology type and task."));
    pg.P(RankingSentence(m));
    for (const Plot& p : plots) {
      if (p.name.rfind("scores_", 0) == 0) pg.Raw(Figure(p, drawn));
    }
    pg.P("The long form of these tables, one row per (morphology, task), is <a href=\"scores.csv\">scores.csv</a>.");
  }

  // 4.3
  pg.H(2, "4.3 Specialisation or generalisation (Table 4.1)");
  if (m.tasks.size() < 2) {
    pg.P("Fewer than two tasks: the variance across tasks is undefined.");
  }
  pg.Raw(a.variance.PageHtml("Sample variance of each morphology's normalised scores across tasks (Table 4.1)."));
  pg.Raw(a.type_variance.PageHtml("Mean variance per type: highest = specialist, lowest = generalist."));
  {
    std::string spec, gen;
    for (size_t ty = 0; ty < m.types.size(); ++ty) {
      if (a.type_role[ty] == "specialist") spec = m.types[ty];
      if (a.type_role[ty] == "generalist") gen = m.types[ty];
    }
    if (!spec.empty()) {
      pg.P("By mean variance the <b>" + Html(spec) + "</b> type comes out the specialist and the <b>" + Html(gen) +
           "</b> type the generalist.");
    } else {
      pg.P(
          "No specialist or generalist can be named: fewer than two types with a defined mean variance, or equal "
          "variances.");
    }
  }

  // 4.4
  pg.H(2, "4.4 Feature-aptitude correlation (Tables B.1-B.3)");
  pg.Raw(
      a.features.PageHtml("Parts, spines and length (parts in the longest spine) of each morphology, counted "
                          "from the body plan of its stored morphology text."));
  for (const Instance& inst : m.instances) {
    if (!inst.features) pg.P("Features of " + Html(inst.name) + " unavailable: " + Html(inst.feature_error));
  }
  pg.Raw(a.correlations.PageHtml("Correlation of each feature with the scores of each task."));
  pg.P(std::to_string(a.significant_correlations) + " of " + std::to_string(a.tested_correlations) +
       " feature-task Pearson correlations with a p-value are significant at p &lt; 0.05 (uncorrected for multiple "
       "comparisons; at this many tests about " +
       PageNumber(kSignificance * a.tested_correlations) + " would be expected by chance).");
  for (const Plot& p : plots) {
    if (p.name.rfind("feature_", 0) == 0) pg.Raw(Figure(p, drawn));
  }

  // 4.5
  pg.H(2, "4.5 Morphology-task correlation (simplex projections)");
  if (m.tasks.size() < 3) {
    pg.P("This sweep has " + std::to_string(m.tasks.size()) + (m.tasks.size() == 1 ? " task" : " tasks") +
         ": simplex projections need at least 3 tasks, so there are none.");
  } else {
    pg.P(std::to_string(a.triples.size()) + " triples of tasks (C(" + std::to_string(m.tasks.size()) +
         ", 3)); coordinates in <a href=\"simplex.csv\">simplex.csv</a>. Colours are types.");
    pg.Raw("<div class=\"grid\">\n");
    for (const Plot& p : plots) {
      if (p.name.rfind("simplex_", 0) == 0) pg.Raw(Figure(p, drawn));
    }
    pg.Raw("</div>\n");
  }

  // replicates and tests
  pg.H(2, "Confidence intervals and significance of type differences");
  if (m.max_replicates > 1) {
    pg.Raw(a.intervals.PageHtml("95% t confidence interval of the mean score over replicates."));
    pg.P("The type tests below use every replicate's best fitness as one observation, grouped by type.");
  } else {
    pg.P(
        "One replicate per morphology and task: no confidence intervals (the table in "
        "<a href=\"confidence_intervals.csv\">confidence_intervals.csv</a> has them empty). The type tests below "
        "therefore treat the instances (morphologies) of a type as its observations.");
  }
  pg.Raw(a.type_tests.PageHtml("Do the types differ at each task? One-way ANOVA (F) and Kruskal-Wallis (H)."));
  {
    std::string sig;
    for (const auto& row : a.type_tests.rows) {
      if (row[8].number && *row[8].number < kSignificance) sig += (sig.empty() ? "" : ", ") + row[1].text;
    }
    pg.P(sig.empty() ? "At no task is the difference between types significant by ANOVA at p &lt; 0.05."
                     : "The difference between types is significant by ANOVA at p &lt; 0.05 at: " + Html(sig) + ".");
  }

  // evolution
  pg.H(2, "Best and mean fitness per generation");
  pg.P(
      "All values in <a href=\"generations.csv\">generations.csv</a> (from <code>v_generation_stats</code>; "
      "the mean counts invalid individuals at their stored fitness, as the GA ranked them).");
  for (const Plot& p : plots) {
    if (p.name.rfind("generations_", 0) == 0) pg.Raw(Figure(p, drawn));
  }

  // experiments
  pg.Raw("<h2 id=\"gaits\">Experiments and their best gaits</h2>\n");
  if (!summary.gaits.empty()) {
    const int good = static_cast<int>(summary.gaits.size()) - summary.gaits_not_reproduced - summary.gaits_failed;
    pg.P("Each experiment's best individual (the one in this report) was re-simulated by <code>ercs-worker "
         "replay</code> into <code>gaits/</code>: <i>watch</i> opens its viewer page (three.js, works offline; "
         "the pages share <code>gaits/viewer.js</code>), <i>glTF</i> is the animation for any glTF viewer. " +
         std::to_string(good) + " of " + std::to_string(summary.gaits.size()) +
         " replays reproduced the stored fitness bit for bit." +
         (m.Unfinished() ? " The sweep is unfinished: a running experiment shows its best so far." : ""));
  } else if (summary.gait_note.empty()) {
    pg.P("No experiment has an evaluated individual yet: no gaits.");
  } else {
    pg.P(Html(summary.gait_note) + ".");
  }
  pg.P("The <code>replay</code> column is the command that renders a gait by hand (add <code>--fps 0</code> for "
       "every control tick).");
  pg.Raw(a.experiments.PageHtml("Every experiment: state, best fitness, replay command, gait."));

  pg.H(2, "Files");
  std::string files = "<ul>\n";
  for (const Table* t :
       {&a.scores, &a.score_matrix, &a.normalised_matrix, &a.type_means, &a.variance, &a.type_variance, &a.features,
        &a.correlations, &a.simplex, &a.intervals, &a.type_tests, &a.generations, &a.experiments}) {
    files += "<li><a href=\"" + Html(t->file) + "\">" + Html(t->file) + "</a> (" + std::to_string(t->rows.size()) +
             " rows)</li>\n";
  }
  files += "<li><code>plots/</code>: each plot's gnuplot script (.gp), data (.dat) and SVG</li>\n";
  if (!summary.gaits.empty()) {
    files += "<li><code>gaits/</code>: per experiment a glTF (<code>experiment-ID.gltf</code>), its viewer page "
             "(<code>.html</code>) and the replay's output (<code>.log</code>); <code>viewer.js</code>, the viewer "
             "the pages share</li>\n";
  }
  files += "</ul>\n";
  pg.Raw(files);

  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + Html(title) +
         "</title>\n<style>\n" + kStyle + "\n</style>\n</head>\n<body>\n" + pg.body + "</body>\n</html>\n";
}

}  // namespace

StatusOr<ReportSummary> WriteReport(Ledger& ledger, const SweepRecord& sweep, const ReportOptions& options) {
  if (options.out_dir.empty()) return Status::InvalidArgument("cannot write report: no output directory given");
  const fs::path out = options.out_dir;
  const fs::path plot_dir = out / kPlotDir;
  std::error_code ec;
  fs::create_directories(plot_dir, ec);
  if (ec || !fs::is_directory(plot_dir)) {
    return Status::InvalidArgument("cannot write report: cannot create directory " + plot_dir.string() + ": " +
                         (ec ? ec.message() : "not a directory"));
  }

  StatusOr<Model> model = LoadModel(ledger, sweep);
  if (!model.ok()) return model.status();
  const Model& m = *model;

  ReportSummary summary;
  summary.unfinished = m.Unfinished();
  // the gaits first: the experiments table links them
  std::map<int, const Gait*> gait_of;
  if (options.gaits) {
    std::vector<GaitRequest> requests;
    for (const ExperimentRecord& e : m.experiments) {
      auto b = m.best.find(e.index);
      if (b == m.best.end()) continue;
      requests.push_back({e.index, b->second.generation, b->second.index, e.morphology + ", " + TaskLabel(e.task)});
    }
    GaitOptions go;
    go.worker_binary = options.worker_binary;
    go.db_path = options.db_path;
    go.sweep = m.sweep.name;
    go.jobs = options.jobs;
    go.progress = options.progress;
    GaitRun run = RenderGaits(options.out_dir, requests, go);
    summary.gaits = std::move(run.gaits);
    summary.gait_note = run.note;
    summary.gaits_not_reproduced = run.not_reproduced;
    summary.gaits_failed = run.failed;
    for (const Gait& g : summary.gaits) gait_of[g.experiment] = &g;
  } else {
    summary.gait_note = "gaits were not rendered (--no-gaits)";
  }
  const Analysis a = Analyse(m, options.db_path, gait_of);

  for (const Table* t :
       {&a.scores, &a.score_matrix, &a.normalised_matrix, &a.type_means, &a.variance, &a.type_variance, &a.features,
        &a.correlations, &a.simplex, &a.intervals, &a.type_tests, &a.generations, &a.experiments}) {
    Status s = WriteFile(out / t->file, t->Csv());
    if (!s.ok()) return s;
    summary.tables.push_back(t->file);
  }

  // plots: data and scripts always, SVGs when gnuplot runs
  const std::vector<Plot> plots = BuildPlots(m, a);
  for (const Plot& p : plots) {
    Status s = WriteFile(plot_dir / (p.name + ".dat"), p.data);
    if (!s.ok()) return s;
    // closing the output completes the SVG before the next script runs
    s = WriteFile(plot_dir / (p.name + ".gp"), p.script + "unset output\n");
    if (!s.ok()) return s;
  }
  std::set<std::string> drawn;
  {
    // a fresh log per report
    Status s = WriteFile(plot_dir / "gnuplot.log", "");
    if (!s.ok()) return s;
  }
  Gnuplot gnuplot(options.gnuplot, plot_dir);
  std::string why;
  if (plots.empty()) {
    // nothing to draw
  } else if (!gnuplot.Probe(why)) {
    summary.plot_note = why;
  } else {
    std::vector<std::string> scripts;
    for (const Plot& p : plots) {
      fs::remove(plot_dir / (p.name + ".svg"), ec);
      scripts.push_back(p.name + ".gp");
    }
    const std::vector<bool> ok = gnuplot.RunAll(scripts, kParallelPlots);
    std::vector<std::string> failed;
    for (size_t i = 0; i < plots.size(); ++i) {
      if (ok[i] && fs::exists(plot_dir / (plots[i].name + ".svg"))) {
        drawn.insert(plots[i].name);
        summary.plots.push_back(std::string(kPlotDir) + "/" + plots[i].name + ".svg");
      } else {
        failed.push_back(plots[i].name);
      }
    }
    if (!failed.empty()) {
      summary.plot_note = std::to_string(failed.size()) + " of " + std::to_string(plots.size()) +
                          " plots failed (see plots/gnuplot.log): ";
      for (size_t i = 0; i < failed.size(); ++i) summary.plot_note += (i ? ", " : "") + failed[i];
    }
  }

  Status s = WriteFile(out / "index.html", BuildPage(m, a, plots, drawn, summary, options.db_path));
  if (!s.ok()) return s;
  return summary;
}

}  // namespace ercs
