#include "master/body_search.h"

#include <cmath>
#include <iomanip>
#include <limits>
#include <map>

#include <spdlog/spdlog.h>

#include "common/body_plan.h"
#include "db/ledger.h"

namespace ercs {
namespace {

// Each experiment's best of the finished sweep `name`, as BodyResults.
StatusOr<std::vector<BodyResult>> ReadResults(const std::string& db_path, const std::string& name,
                                              const std::vector<BodyIndividual>& bodies, const SweepConfig& config) {
  auto ledger = Ledger::Open(db_path, OpenMode::kReadOnly);
  if (!ledger.ok()) return ledger.status();
  auto sweep = (*ledger)->FindSweep(name);
  if (!sweep.ok()) return sweep.status();
  if (!sweep->has_value()) return Status::Internal("body search: sweep '" + name + "' is not in the ledger");
  auto experiments = (*ledger)->Experiments((**sweep).id);
  if (!experiments.ok()) return experiments.status();
  auto best = (*ledger)->BestPerExperiment((**sweep).id);
  if (!best.ok()) return best.status();
  std::map<std::string, int> body_of;
  for (size_t i = 0; i < bodies.size(); ++i) body_of[bodies[i].graph.name] = static_cast<int>(i);
  std::map<int, int> task_of;
  for (size_t t = 0; t < config.tasks.size(); ++t) task_of[static_cast<int>(config.tasks[t])] = static_cast<int>(t);
  std::vector<BodyResult> out;
  for (const ExperimentRecord& e : *experiments) {
    BodyResult r;
    r.body = body_of.at(e.morphology);
    r.task = task_of.at(e.task);
    r.valid = false;
    for (const BestRecord& b : *best) {
      if (b.experiment == e.index) {
        r.best = b.fitness;
        r.valid = b.valid;
        r.genes = b.genes;
      }
    }
    out.push_back(r);
  }
  return out;
}

// The defaults version the stored sweep `name` was created with.
StatusOr<int> StoredDefaults(const std::string& db_path, const std::string& name) {
  auto ledger = Ledger::Open(db_path, OpenMode::kReadOnly);
  if (!ledger.ok()) return ledger.status();
  auto sweep = (*ledger)->FindSweep(name);
  if (!sweep.ok()) return sweep.status();
  if (!sweep->has_value()) return Status::Internal("body search: sweep '" + name + "' is not in the ledger");
  auto config = ParseStoredSweepConfig((**sweep).config_text, name + ".toml (stored in the ledger)");
  if (!config.ok()) return config.status();
  return config->defaults;
}

// The generation's lineage into the ledger's bodies table (replacing what a
// previous run stored for it: the same rows).
Status RecordGeneration(const std::string& db_path, const std::string& sweep_name, const std::string& search,
                        int generation, const std::vector<BodyIndividual>& bodies, const std::vector<double>& fitness) {
  auto ledger = Ledger::Open(db_path, OpenMode::kMaster);
  if (!ledger.ok()) return ledger.status();
  auto sweep = (*ledger)->FindSweep(sweep_name);
  if (!sweep.ok()) return sweep.status();
  if (!sweep->has_value()) return Status::Internal("body search: sweep '" + sweep_name + "' is not in the ledger");
  std::vector<BodyRecord> rows;
  for (size_t i = 0; i < bodies.size(); ++i) {
    BodyRecord r;
    r.search = search;
    r.generation = generation;
    r.index = static_cast<int>(i);
    r.body = bodies[i].graph.name;
    r.text = FormatMorphology(bodies[i].graph);
    r.parent_a = bodies[i].parent_a;
    r.parent_b = bodies[i].parent_b;
    for (const std::string& o : bodies[i].operators) r.operators += (r.operators.empty() ? "" : "; ") + o;
    if (std::isfinite(fitness[i])) r.fitness = fitness[i];
    rows.push_back(std::move(r));
  }
  return (*ledger)->RecordBodies((**sweep).id, rows);
}

}  // namespace

std::vector<MorphologyGraph> GivenBodies(const ResolvedSweep& base) {
  std::vector<MorphologyGraph> given;
  for (size_t i = 0; i < base.morphology_texts.size(); ++i) {
    auto g = ParseMorphology(base.morphology_texts[i], base.config.morphologies[i]);
    if (!g.ok()) continue;  // resolved already: it parses
    g->name = base.config.morphologies[i];
    given.push_back(*g);
  }
  return given;
}

std::vector<SeedGenes> InheritedGenes(const std::vector<BodyIndividual>& children,
                                      const std::vector<BodyResult>& results, const std::vector<Task>& tasks) {
  std::vector<SeedGenes> out;
  for (const BodyIndividual& child : children) {
    if (child.parent_a < 0 || (!child.operators.empty() && child.operators[0] == "elite")) continue;
    auto plan = BuildBodyPlan(child.graph);
    if (!plan.ok()) continue;  // a bred body passed the rules: it builds
    const size_t n = static_cast<size_t>(plan->GeneCount());
    for (size_t t = 0; t < tasks.size(); ++t) {
      const BodyResult* best = nullptr;  // the parent's best replicate at this task
      for (const BodyResult& r : results) {
        if (r.body == child.parent_a && r.task == static_cast<int>(t) && r.valid && !r.genes.empty() &&
            (best == nullptr || r.best > best->best)) {
          best = &r;
        }
      }
      if (best == nullptr) continue;
      SeedGenes seed{child.graph.name, tasks[t], std::vector<double>(n)};
      for (size_t j = 0; j < n; ++j) seed.genes[j] = best->genes[j % best->genes.size()];
      out.push_back(std::move(seed));
    }
  }
  return out;
}

std::vector<double> BodyFitness(int bodies, int tasks, const std::vector<BodyResult>& results) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::vector<double>> sum(static_cast<size_t>(bodies), std::vector<double>(static_cast<size_t>(tasks), 0));
  std::vector<std::vector<int>> n(static_cast<size_t>(bodies), std::vector<int>(static_cast<size_t>(tasks), 0));
  std::vector<std::vector<bool>> bad(static_cast<size_t>(bodies), std::vector<bool>(static_cast<size_t>(tasks), false));
  for (const BodyResult& r : results) {
    if (!r.valid) {
      bad[r.body][r.task] = true;
      continue;
    }
    sum[r.body][r.task] += r.best;
    ++n[r.body][r.task];
  }
  std::vector<double> fitness(static_cast<size_t>(bodies), 0);
  for (int t = 0; t < tasks; ++t) {
    double top = -std::numeric_limits<double>::infinity();
    for (int b = 0; b < bodies; ++b) {
      if (n[b][t] > 0 && !bad[b][t]) top = std::max(top, sum[b][t] / n[b][t]);
    }
    for (int b = 0; b < bodies; ++b) {
      if (n[b][t] == 0 || bad[b][t]) {
        fitness[b] = nan;
        continue;
      }
      const double mean = sum[b][t] / n[b][t];
      fitness[b] += (top > 0 ? mean / top : mean) / tasks;
    }
  }
  return fitness;
}

StatusOr<RunEnd> RunBodySearch(const RunOptions& options, const ResolvedSweep& base, const std::atomic<bool>& stop,
                               std::ostream& out) {
  const SweepConfig& c = base.config;
  const BodySearchSettings& settings = c.body_search;
  Rng rng0 = BodyGenerationRng(c.seed, 0);
  auto initial = InitialBodies(settings, GivenBodies(base), rng0);
  if (!initial.ok()) return Status::InvalidArgument(options.sweep_path + ": " + initial.status().message());
  std::vector<BodyIndividual> bodies = std::move(initial).value();
  std::vector<SeedGenes> seeds;  // this generation's inherited genes (inherit_genes)
  int defaults = 0;              // the defaults version of generation 0, once it ran
  RunEnd end = RunEnd::kFinished;
  for (int g = 0; g < settings.generations; ++g) {
    std::vector<std::string> names;
    std::map<std::string, std::string> texts;
    for (const BodyIndividual& b : bodies) {
      names.push_back(b.graph.name);
      texts[b.graph.name] = FormatMorphology(b.graph);
    }
    const std::string name = c.name + ".g" + std::to_string(g);
    // generation 0 takes the file's defaults version (or, resumed, the one it was created with); the later
    // generations take generation 0's
    auto text = BodyGenerationSweepText(base.file_text, options.sweep_path, name, names, seeds, defaults);
    if (!text.ok()) return text.status();
    auto sweep = ResolveSweep(*text, options.sweep_path + " (outer generation " + std::to_string(g) + ")",
                              [&](const std::string& body) -> StatusOr<std::string> {
                                auto it = texts.find(body);
                                if (it == texts.end()) return Status::NotFound("no body " + body);
                                return it->second;
                              });
    if (!sweep.ok()) return sweep.status();
    spdlog::info("body search '{}': outer generation {} of {} ({} bodies), sweep '{}'", c.name, g,
                 settings.generations, bodies.size(), name);
    // --resume asks that the search exist: its first generation; the later
    // ones are created as the search reaches them
    RunOptions run = options;
    run.resume_only = options.resume_only && g == 0;
    auto ran = RunResolvedSweep(run, *sweep, stop, out);
    if (!ran.ok()) return ran.status();
    if (*ran == RunEnd::kInterrupted) return RunEnd::kInterrupted;
    if (*ran == RunEnd::kQuarantined) end = RunEnd::kQuarantined;
    if (*ran == RunEnd::kUnverified && end == RunEnd::kFinished) end = RunEnd::kUnverified;
    auto results = ReadResults(options.db_path, name, bodies, c);
    if (!results.ok()) return results.status();
    if (g == 0) {
      auto d = StoredDefaults(options.db_path, name);
      if (!d.ok()) return d.status();
      defaults = *d;
    }
    const std::vector<double> fitness =
        BodyFitness(static_cast<int>(bodies.size()), static_cast<int>(c.tasks.size()), *results);
    out << "body search '" << c.name << "' outer generation " << g << ":\n";
    for (size_t i = 0; i < bodies.size(); ++i) {
      std::string ops;
      for (const std::string& o : bodies[i].operators) ops += (ops.empty() ? "" : ", ") + o;
      out << "  " << std::left << std::setw(18) << bodies[i].graph.name << " fitness " << std::setw(12)
          << std::setprecision(6) << fitness[i] << " parents " << bodies[i].parent_a << "," << bodies[i].parent_b
          << "  " << ops << "\n";
    }
    if (Status s = RecordGeneration(options.db_path, name, c.name, g, bodies, fitness); !s.ok()) return s;
    if (g + 1 < settings.generations) {
      Rng rng = BodyGenerationRng(c.seed, g + 1);
      bodies = BreedBodies(bodies, fitness, settings, rng);
      if (settings.inherit_genes) seeds = InheritedGenes(bodies, *results, c.tasks);
    }
  }
  return end;
}

}  // namespace ercs
