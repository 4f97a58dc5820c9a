// The report's data: the sweep read from the ledger and arranged by
// morphology and task (LoadModel), and every analysis of Chapter 4 as a
// table (Analyse).
#include <algorithm>

#include "common/body_plan.h"
#include "common/findings.h"
#include "common/morphology.h"
#include "db/report_internal.h"

namespace ercs::report {
namespace {

// --- reading ---

Status ReadSweep(Ledger& ledger, Model& m) {
  StatusOr<std::vector<ExperimentRecord>> exps = ledger.Experiments(m.sweep.id);
  if (!exps.ok()) return exps.status();
  m.experiments = std::move(*exps);
  StatusOr<std::vector<BestRecord>> best = ledger.BestPerExperiment(m.sweep.id);
  if (!best.ok()) return best.status();
  for (const BestRecord& b : *best) m.best[b.experiment] = b;
  for (const ExperimentRecord& e : m.experiments) {
    StatusOr<std::vector<GenerationStatsRecord>> g = ledger.GenerationStats(m.sweep.id, e.index);
    if (!g.ok()) return g.status();
    m.generations[e.index] = std::move(*g);
  }
  StatusOr<std::vector<EvaluationCountRecord>> counts = ledger.EvaluationCounts(m.sweep.id);
  if (!counts.ok()) return counts.status();
  for (const EvaluationCountRecord& c : *counts) m.evaluations[c.experiment][c.generation] = c.evaluations;
  return OkStatus();
}

// An instance's features from the canonical text the jobs used.
void CountFeatures(const ExperimentRecord& e, Instance& inst) {
  StatusOr<MorphologyGraph> graph = ParseMorphology(e.morphology_text, e.morphology);
  if (!graph.ok()) {
    inst.feature_error = graph.status().message();
    return;
  }
  StatusOr<BodyPlan> plan = BuildBodyPlan(*graph);
  if (!plan.ok()) {
    inst.feature_error = plan.status().message();
    return;
  }
  inst.features = Features{static_cast<int>(plan->parts.size()), static_cast<int>(plan->spines.size()), plan->Length()};
}

// Instances and types in order of first appearance, tasks ascending; counts
// experiment states. Returns each morphology's instance index.
std::map<std::string, int> ArrangeInstances(Model& m) {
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
    CountFeatures(e, inst);
    instance_of[e.morphology] = static_cast<int>(m.instances.size());
    m.instances.push_back(std::move(inst));
  }
  m.tasks.assign(tasks.begin(), tasks.end());
  return instance_of;
}

// Each (instance, task) cell: the replicates' valid best fitnesses, their
// mean as the score, and the score normalised per task (eq. 4.1).
void FillCells(Model& m, const std::map<std::string, int>& instance_of) {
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
  for (size_t t = 0; t < m.tasks.size(); ++t) {
    std::vector<std::optional<double>> column;
    for (auto& row : m.cells) column.push_back(row[t].score);
    std::vector<std::optional<double>> normalised = NormaliseScores(column);
    for (size_t i = 0; i < m.cells.size(); ++i) m.cells[i][t].normalised = normalised[i];
  }
}

// --- the analyses ---

// Tables A.1-A.3: the long form and the two matrices.
void AnalyseScores(const Model& m, Analysis& a) {
  a.scores = {
      "scores.csv", {"morphology", "type", "task", "task_name", "replicates", "unfinished", "score", "normalised"}, {}};
  a.score_matrix = {"score_matrix.csv", {"morphology", "type"}, {}};
  a.normalised_matrix = {"normalised_matrix.csv", {"morphology", "type"}, {}};
  for (int task : m.tasks) {
    a.score_matrix.header.push_back(TaskLabel(task));
    a.normalised_matrix.header.push_back(TaskLabel(task));
  }
  for (size_t i = 0; i < m.instances.size(); ++i) {
    const Instance& inst = m.instances[i];
    std::vector<Value> srow = {Value::Text(inst.name), Value::Text(m.types[inst.type])}, nrow = srow;
    for (size_t t = 0; t < m.tasks.size(); ++t) {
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
}

// Means per type and task.
void AnalyseTypeMeans(const Model& m, Analysis& a) {
  a.type_means = {"type_means.csv", {"type", "task", "task_name", "instances", "mean_score", "mean_normalised"}, {}};
  for (size_t ty = 0; ty < m.types.size(); ++ty) {
    for (size_t t = 0; t < m.tasks.size(); ++t) {
      std::vector<double> s, n;
      for (size_t i = 0; i < m.instances.size(); ++i) {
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
}

// Table 4.1: each instance's variance across tasks.
void AnalyseVariance(const Model& m, Analysis& a) {
  a.variance = {"variance.csv", {"morphology", "type", "tasks", "variance"}, {}};
  for (size_t i = 0; i < m.instances.size(); ++i) {
    std::vector<double> n;
    for (size_t t = 0; t < m.tasks.size(); ++t) {
      if (m.cells[i][t].normalised) n.push_back(*m.cells[i][t].normalised);
    }
    a.instance_variance.push_back(SampleVariance(n));
    a.variance.rows.push_back({Value::Text(m.instances[i].name), Value::Text(m.types[m.instances[i].type]),
                               Value::Int(static_cast<int64_t>(n.size())), Value::Num(a.instance_variance.back())});
  }
}

// The mean variance per type; the highest is the specialist, the lowest the
// generalist (when they differ).
void AnalyseTypeVariance(const Model& m, Analysis& a) {
  a.type_variance = {"type_variance.csv", {"type", "instances", "mean_variance", "role"}, {}};
  std::optional<size_t> hi, lo;
  std::vector<int> counted(m.types.size(), 0);
  for (size_t ty = 0; ty < m.types.size(); ++ty) {
    std::vector<double> v;
    for (size_t i = 0; i < m.instances.size(); ++i) {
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
}

// §4.4: features, and each feature's correlation with each task's scores.
void AnalyseFeatures(const Model& m, Analysis& a) {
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
  for (const auto& [fname, field] : FeatureList()) {
    for (size_t t = 0; t < m.tasks.size(); ++t) {
      std::vector<double> x, y;
      for (size_t i = 0; i < m.instances.size(); ++i) {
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
}

// §4.5: every instance's projection for every triple of tasks.
void AnalyseSimplex(const Model& m, Analysis& a) {
  a.simplex = {
      "simplex.csv", {"task_a", "task_b", "task_c", "morphology", "type", "a", "b", "c", "x", "y", "radius"}, {}};
  a.triples = Triples(static_cast<int>(m.tasks.size()));
  for (const auto& tr : a.triples) {
    for (size_t i = 0; i < m.instances.size(); ++i) {
      const Cell &ca = m.cells[i][tr[0]], &cb = m.cells[i][tr[1]], &cc = m.cells[i][tr[2]];
      if (!ca.normalised || !cb.normalised || !cc.normalised) continue;
      SimplexPoint p = ProjectToSimplex(*ca.normalised, *cb.normalised, *cc.normalised);
      a.simplex.rows.push_back({Value::Int(m.tasks[tr[0]]), Value::Int(m.tasks[tr[1]]), Value::Int(m.tasks[tr[2]]),
                                Value::Text(m.instances[i].name), Value::Text(m.types[m.instances[i].type]),
                                Value::Num(*ca.normalised), Value::Num(*cb.normalised), Value::Num(*cc.normalised),
                                Value::Num(p.x), Value::Num(p.y), Value::Num(p.radius)});
    }
  }
}

// Confidence intervals over replicates.
void AnalyseIntervals(const Model& m, Analysis& a) {
  a.intervals = {"confidence_intervals.csv",
                 {"morphology", "type", "task", "task_name", "n", "mean", "sd", "ci95_low", "ci95_high"},
                 {}};
  for (size_t i = 0; i < m.instances.size(); ++i) {
    for (size_t t = 0; t < m.tasks.size(); ++t) {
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
}

// Differences between types per task. The units are the instances (each
// instance's mean over its replicates): replicates of one morphology are not
// independent observations of its type, so pooling them would mix GA luck
// with morphology design and inflate n (issue 16). Holm across the tasks.
void AnalyseTypeTests(const Model& m, Analysis& a) {
  a.test_unit = "instances";
  a.type_tests = {"type_tests.csv",
                  {"task", "task_name", "unit", "groups", "n", "anova_f", "anova_df1", "anova_df2", "anova_p",
                   "kruskal_h", "kruskal_df", "kruskal_p", "anova_eta2", "anova_p_holm", "kruskal_epsilon2",
                   "kruskal_p_holm"},
                  {}};
  std::vector<std::optional<GroupTest>> anova, kruskal;
  std::vector<std::pair<int64_t, int64_t>> sizes;
  for (size_t t = 0; t < m.tasks.size(); ++t) {
    std::vector<std::vector<double>> groups(m.types.size());
    for (size_t i = 0; i < m.instances.size(); ++i) {
      if (m.cells[i][t].score) groups[m.instances[i].type].push_back(*m.cells[i][t].score);
    }
    int64_t n = 0, k = 0;
    for (const auto& g : groups) {
      n += static_cast<int64_t>(g.size());
      k += g.empty() ? 0 : 1;
    }
    sizes.emplace_back(k, n);
    // a type with one instance has no spread of its own: the tests would
    // lean on the other types' alone (a 1-instance type gave F = 4.2e5 on
    // df2 = 1), so they are not computed and the page says why
    std::string singletons;
    for (size_t ty = 0; ty < groups.size(); ++ty) {
      if (groups[ty].size() == 1) singletons += (singletons.empty() ? "" : ", ") + m.types[ty];
    }
    if (!singletons.empty()) {
      if (a.type_tests_missing.empty()) {
        a.type_tests_missing = "not computed: a type with a single instance has no spread to test against (" +
                               singletons + "); a sweep needs at least 2 instances of every type";
      }
      anova.push_back(std::nullopt);
      kruskal.push_back(std::nullopt);
      continue;
    }
    anova.push_back(OneWayAnova(groups));
    kruskal.push_back(KruskalWallis(groups));
  }
  auto opt = [](const std::optional<GroupTest>& g, double GroupTest::*field) {
    return g ? std::optional(*g.*field) : std::nullopt;
  };
  std::vector<std::optional<double>> pa, pk;
  for (size_t t = 0; t < m.tasks.size(); ++t) {
    pa.push_back(opt(anova[t], &GroupTest::p));
    pk.push_back(opt(kruskal[t], &GroupTest::p));
  }
  const std::vector<std::optional<double>> ha = HolmAdjust(pa), hk = HolmAdjust(pk);
  for (size_t t = 0; t < m.tasks.size(); ++t) {
    const auto& f = anova[t];
    const auto& h = kruskal[t];
    a.type_tests.rows.push_back({Value::Int(m.tasks[t]), Value::Text(TaskLabel(m.tasks[t])), Value::Text(a.test_unit),
                                 Value::Int(sizes[t].first), Value::Int(sizes[t].second),
                                 Value::Num(opt(f, &GroupTest::statistic)), Value::Num(opt(f, &GroupTest::df1)),
                                 Value::Num(opt(f, &GroupTest::df2)), Value::Num(pa[t], "%.3g"),
                                 Value::Num(opt(h, &GroupTest::statistic)), Value::Num(opt(h, &GroupTest::df1)),
                                 Value::Num(pk[t], "%.3g"), Value::Num(opt(f, &GroupTest::effect), "%.3g"),
                                 Value::Num(ha[t], "%.3g"), Value::Num(opt(h, &GroupTest::effect), "%.3g"),
                                 Value::Num(hk[t], "%.3g")});
  }
}

// Best and mean per generation of every experiment.
void AnalyseGenerations(const Model& m, Analysis& a) {
  a.generations = {"generations.csv",
                   {"experiment", "morphology", "task", "task_name", "replicate", "generation", "individuals",
                    "evaluated", "valid", "best", "mean", "complete"},
                   {}};
  for (const ExperimentRecord& e : m.experiments) {
    for (const GenerationStatsRecord& g : m.generations.at(e.index)) {
      a.generations.rows.push_back({Value::Int(e.index), Value::Text(e.morphology), Value::Int(e.task),
                                    Value::Text(TaskLabel(e.task)), Value::Int(e.replicate), Value::Int(g.generation),
                                    Value::Int(g.individuals), Value::Int(g.evaluated), Value::Int(g.valid),
                                    Value::Num(g.best), Value::Num(g.mean), Value::Int(g.complete ? 1 : 0)});
    }
  }
}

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

// Every experiment: state, best, the command that replays it, its gait.
void AnalyseExperiments(const Model& m, const std::string& replay_db, const std::map<int, const Gait*>& gaits,
                        Analysis& a) {
  a.experiments = {"experiments.csv",
                   {"experiment", "morphology", "type", "task", "task_name", "replicate", "state", "generation",
                    "best_fitness", "valid", "replay", "gait", "gltf", "replay_check"},
                   {}};
  for (const ExperimentRecord& e : m.experiments) {
    const std::string state = e.finished ? "finished" : e.generation < 0 ? "not started" : "running";
    auto b = m.best.find(e.index);
    const bool has_best = b != m.best.end();
    const std::string replay = has_best ? "ercs-worker replay --db " + ShellWord(replay_db) + " --experiment " +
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
}

}  // namespace

const std::vector<std::pair<std::string, int Features::*>>& FeatureList() {
  static const std::vector<std::pair<std::string, int Features::*>> list = {
      {"parts", &Features::parts}, {"spines", &Features::spines}, {"length", &Features::length}};
  return list;
}

// Keeps the experiments of one optimizer (see LoadModel); notes every
// optimizer of the sweep in order of first appearance, which is the order of
// its `optimizers` list (experiments nest optimizer inside morphology and task).
Status SelectOptimizer(Model& m, const std::string& optimizer) {
  for (const ExperimentRecord& e : m.experiments) {
    if (std::find(m.optimizers.begin(), m.optimizers.end(), e.optimizer) == m.optimizers.end()) {
      m.optimizers.push_back(e.optimizer);
    }
  }
  std::string list;
  for (const std::string& o : m.optimizers) list += (list.empty() ? "" : ", ") + o;
  m.optimizer_chosen = !optimizer.empty();
  if (optimizer.empty()) {
    if (m.optimizers.empty()) return OkStatus();
    const bool ga = std::find(m.optimizers.begin(), m.optimizers.end(), "ga") != m.optimizers.end();
    m.optimizer = ga ? "ga" : m.optimizers.front();
  } else if (std::find(m.optimizers.begin(), m.optimizers.end(), optimizer) == m.optimizers.end()) {
    return Status::InvalidArgument("sweep '" + m.sweep.name + "' has no experiment of optimizer '" + optimizer +
                                   "' (it has " + list + ")");
  } else {
    m.optimizer = optimizer;
  }
  std::erase_if(m.experiments, [&](const ExperimentRecord& e) { return e.optimizer != m.optimizer; });
  return OkStatus();
}

// With several optimizers, the comparison reads every experiment's curve
// before the study sections narrow the sweep to one.
Status ReadOptimizerRuns(Ledger& ledger, Model& m) {
  std::set<std::string> present;
  for (const ExperimentRecord& e : m.experiments) present.insert(e.optimizer);
  if (present.size() < 2) return OkStatus();
  StatusOr<std::vector<OptimizerRun>> runs = LoadOptimizerRuns(ledger, m);
  if (!runs.ok()) return runs.status();
  m.optimizer_runs = std::move(*runs);
  return OkStatus();
}

StatusOr<Model> LoadModel(Ledger& ledger, const SweepRecord& sweep, const std::string& optimizer) {
  Model m;
  m.sweep = sweep;
  if (Status s = ReadSweep(ledger, m); !s.ok()) return s;
  StatusOr<LedgerStats> stats = ledger.Stats(sweep.id);
  if (!stats.ok()) return stats.status();
  m.stats = *stats;
  if (Status s = ReadOptimizerRuns(ledger, m); !s.ok()) return s;
  if (Status s = SelectOptimizer(m, optimizer); !s.ok()) return s;
  StatusOr<SweepRobustness> robustness = LoadRobustness(ledger, sweep);
  if (!robustness.ok()) return robustness.status();
  m.robustness = std::move(*robustness);
  std::set<int> kept;
  for (const ExperimentRecord& e : m.experiments) kept.insert(e.index);
  std::erase_if(m.robustness.rows, [&](const RobustnessRow& r) { return !kept.count(r.experiment); });
  if (Status s = LoadBodySearch(ledger, m); !s.ok()) return s;
  const std::map<std::string, int> instance_of = ArrangeInstances(m);
  FillCells(m, instance_of);
  return m;
}

Analysis Analyse(const Model& m, const std::string& replay_db, const std::map<int, const Gait*>& gaits,
                 const std::map<int, const Gait*>& worst_gaits) {
  Analysis a;
  AnalyseScores(m, a);
  AnalyseTypeMeans(m, a);
  AnalyseVariance(m, a);
  AnalyseTypeVariance(m, a);
  AnalyseFeatures(m, a);
  AnalyseSimplex(m, a);
  AnalyseIntervals(m, a);
  AnalyseTypeTests(m, a);
  AnalyseGenerations(m, a);
  AnalyseExperiments(m, replay_db, gaits, a);
  a.replicates = AnalyseReplicates(m);
  a.robustness = AnalyseRobustness(m, replay_db, worst_gaits);
  a.optimizers = AnalyseOptimizers(m);
  a.body_search = AnalyseBodySearch(m);
  return a;
}

std::vector<const Table*> AllTables(const Analysis& a) {
  std::vector<const Table*> all = {&a.scores,   &a.score_matrix, &a.normalised_matrix, &a.type_means, &a.variance,
          &a.type_variance, &a.features, &a.correlations, &a.simplex, &a.intervals,
          &a.type_tests, &a.generations, &a.experiments, &a.replicates.replicate_stats,
          &a.replicates.type_comparisons, &a.replicates.instance_comparisons, &a.replicates.verdicts,
          &a.replicates.convergence, &a.replicates.budget};
  if (a.robustness.present) all.insert(all.end(), {&a.robustness.rows, &a.robustness.transfer, &a.robustness.types});
  if (a.optimizers.present) all.insert(all.end(), {&a.optimizers.curves, &a.optimizers.summary});
  if (a.body_search.present) all.insert(all.end(), {&a.body_search.generations, &a.body_search.bodies});
  return all;
}

}  // namespace ercs::report
