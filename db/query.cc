#include "db/query.h"

#include <CLI/CLI.hpp>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>

#include <nlohmann/json.hpp>

#include "db/serve.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <tuple>

#include "common/body_genome.h"
#include "common/build_info.h"
#include "common/format.h"
#include "common/perturbation.h"
#include "common/task.h"
#include "db/csv.h"
#include "db/gene_blob.h"
#include "db/ledger.h"
#include "db/replay_job.h"
#include "db/report.h"
#include "db/robustness.h"

namespace ercs {
namespace {

using nlohmann::json;

constexpr int kExitError = 2;
constexpr int kExitReportGaitsWrong = 1;  // report written, but some gaits failed or did not reproduce

struct QueryOptions {
  std::string db;
  std::string sweep;
  bool json = false;
  int experiment = -1;  // history
  std::string report_dir;           // report
  std::string gnuplot = "gnuplot";  // report
  bool no_gaits = false;            // report
  std::string worker_binary;        // report
  int jobs = 0;                     // report
  std::string optimizer;            // report
  std::string search;               // bodies, lineage
  std::string body;                 // lineage, body
};

std::string TaskLabel(int task) {
  if (task >= 0 && task < kNumTasks) return std::string(TaskName(static_cast<Task>(task)));
  return std::to_string(task);
}

json GenesJson(const std::vector<double>& genes) {
  json a = json::array();
  for (double g : genes) a.push_back(g);
  return a;
}

// Left-aligned columns separated by two spaces.
void PrintTable(std::ostream& out, const std::vector<std::string>& header,
                const std::vector<std::vector<std::string>>& rows) {
  std::vector<size_t> width(header.size());
  for (size_t c = 0; c < header.size(); ++c) width[c] = header[c].size();
  for (const auto& row : rows) {
    for (size_t c = 0; c < row.size() && c < width.size(); ++c) width[c] = std::max(width[c], row[c].size());
  }
  auto line = [&](const std::vector<std::string>& cells) {
    std::string text;
    for (size_t c = 0; c < cells.size(); ++c) {
      text += cells[c];
      if (c + 1 < cells.size()) text += std::string(width[c] - cells[c].size() + 2, ' ');
    }
    while (!text.empty() && text.back() == ' ') text.pop_back();
    out << text << '\n';
  };
  line(header);
  for (const auto& row : rows) line(row);
}

class QueryRunner {
 public:
  QueryRunner(const QueryOptions& opts, std::ostream& out, std::ostream& err) : opts_(opts), out_(out), err_(err) {}

  // The exit status of a command that did not fail: 0, or 1 for a report
  // whose gaits went wrong.
  int status() const { return status_; }

  Status Open() {
    StatusOr<std::unique_ptr<Ledger>> ledger = Ledger::Open(opts_.db, OpenMode::kReadOnly);
    if (!ledger.ok()) return ledger.status();
    ledger_ = std::move(*ledger);
    return OkStatus();
  }

  Status CheckIntegrity() { return ledger_->CheckIntegrity(); }

  // The sweep named by --sweep, else the newest one.
  Status SelectSweep() {
    if (!opts_.sweep.empty()) {
      StatusOr<std::optional<SweepRecord>> found = ledger_->FindSweep(opts_.sweep);
      if (!found.ok()) return found.status();
      if (!found->has_value()) return Status::NotFound("no sweep named '" + opts_.sweep + "' in " + opts_.db);
      sweep_ = **found;
      return OkStatus();
    }
    StatusOr<std::vector<SweepRecord>> sweeps = ledger_->Sweeps();
    if (!sweeps.ok()) return sweeps.status();
    if (sweeps->empty()) return Status::NotFound("no sweeps in " + opts_.db);
    sweep_ = sweeps->back();
    return OkStatus();
  }

  // The bodies of a body search (master/body_search.h) with their traits.
  Status Bodies() {
    StatusOr<std::vector<BodyRecord>> bodies = ledger_->Bodies(opts_.search);
    if (!bodies.ok()) return bodies.status();
    if (bodies->empty()) {
      return Status::NotFound(opts_.search.empty() ? "the ledger holds no body search"
                                                   : "the ledger holds no body search named '" + opts_.search + "'");
    }
    json j = json::array();
    std::vector<std::vector<std::string>> rows;
    for (const BodyRecord& b : *bodies) {
      auto graph = ParseMorphology(b.text, b.body);
      if (!graph.ok()) return Status::Corruption("ledger: body " + b.body + ": " + graph.status().message());
      auto traits = MeasureBody(*graph);
      if (!traits.ok()) return Status::Corruption("ledger: body " + b.body + ": " + traits.status().message());
      const std::string fitness = b.fitness ? FormatExact(*b.fitness) : "";
      if (opts_.json) {
        j.push_back({{"search", b.search}, {"generation", b.generation}, {"index", b.index}, {"body", b.body},
                     {"parent_a", b.parent_a}, {"parent_b", b.parent_b}, {"operators", b.operators},
                     {"parts", traits->parts}, {"spines", traits->spines}, {"length", traits->length},
                     {"symmetry", traits->symmetry},
                     {"fitness", b.fitness ? json(*b.fitness) : json(nullptr)}, {"sweep", b.sweep}});
      } else {
        rows.push_back({b.search, std::to_string(b.generation), std::to_string(b.index), b.body,
                        std::to_string(b.parent_a) + "," + std::to_string(b.parent_b), std::to_string(traits->parts),
                        std::to_string(traits->spines), std::to_string(traits->length),
                        FormatExact(traits->symmetry), fitness, b.operators});
      }
    }
    if (opts_.json) {
      out_ << j.dump(2) << '\n';
    } else {
      PrintTable(out_, {"search", "gen", "idx", "body", "parents", "parts", "spines", "length", "symmetry", "fitness",
                        "operators"},
                 rows);
    }
    return OkStatus();
  }

  // One body's ancestors, generation by generation back to generation 0.
  Status Lineage() {
    StatusOr<std::vector<BodyRecord>> bodies = ledger_->Bodies(opts_.search);
    if (!bodies.ok()) return bodies.status();
    const BodyRecord* at = nullptr;
    for (const BodyRecord& b : *bodies) {
      if (b.body == opts_.body && (at == nullptr || b.generation > at->generation)) at = &b;
    }
    if (at == nullptr) return Status::NotFound("no body '" + opts_.body + "' in the ledger's body searches");
    auto find = [&](int generation, int index) -> const BodyRecord* {
      for (const BodyRecord& b : *bodies) {
        if (b.search == at->search && b.generation == generation && b.index == index) return &b;
      }
      return nullptr;
    };
    // breadth first over both parents, one line per ancestor
    std::vector<const BodyRecord*> frontier = {at};
    while (!frontier.empty()) {
      std::vector<const BodyRecord*> next;
      for (const BodyRecord* b : frontier) {
        out_ << "generation " << b->generation << " #" << b->index << " " << b->body << " (" << b->operators << ")"
             << (b->fitness ? " fitness " + FormatExact(*b->fitness) : std::string()) << "\n";
        for (int p : {b->parent_a, b->parent_b}) {
          if (p < 0 || b->generation == 0) continue;
          const BodyRecord* parent = find(b->generation - 1, p);
          if (parent != nullptr && std::find(next.begin(), next.end(), parent) == next.end()) next.push_back(parent);
        }
      }
      frontier = std::move(next);
    }
    return OkStatus();
  }

  // One body's .ercs file, for ercs-worker describe and eval and an ordinary sweep.
  Status Body() {
    StatusOr<std::vector<BodyRecord>> bodies = ledger_->Bodies("");
    if (!bodies.ok()) return bodies.status();
    for (const BodyRecord& b : *bodies) {
      if (b.body == opts_.body) {
        out_ << b.text;
        return OkStatus();
      }
    }
    return Status::NotFound("no body '" + opts_.body + "' in the ledger's body searches");
  }

  Status Sweeps() {
    StatusOr<std::vector<SweepRecord>> sweeps = ledger_->Sweeps();
    if (!sweeps.ok()) return sweeps.status();
    json j = json::array();
    std::vector<std::vector<std::string>> rows;
    for (const SweepRecord& s : *sweeps) {
      StatusOr<std::vector<ExperimentRecord>> exps = ledger_->Experiments(s.id);
      if (!exps.ok()) return exps.status();
      if (opts_.json) {
        j.push_back({{"id", s.id}, {"name", s.name}, {"seed", s.seed}, {"created_at", s.created_at},
                     {"finished", s.finished}, {"experiments", exps->size()},
                     {"ercs_version", s.ercs_version}, {"git_revision", s.git_revision},
                     {"bullet_version", s.bullet_version}, {"config_hash", s.config_hash}});
      } else {
        rows.push_back({std::to_string(s.id), s.name, s.created_at, s.finished ? "finished" : "running",
                        std::to_string(exps->size()), s.ercs_version, s.git_revision, s.bullet_version});
      }
    }
    if (opts_.json) {
      out_ << j.dump(2) << '\n';
    } else {
      PrintTable(out_, {"id", "name", "created_at", "state", "experiments", "ercs", "git", "bullet"}, rows);
    }
    return OkStatus();
  }

  Status Experiments() {
    StatusOr<std::vector<ExperimentRecord>> exps = ledger_->Experiments(sweep_.id);
    if (!exps.ok()) return exps.status();
    StatusOr<std::vector<BestRecord>> best = ledger_->BestPerExperiment(sweep_.id);
    if (!best.ok()) return best.status();
    std::map<int, BestRecord> best_of;
    for (const BestRecord& b : *best) best_of[b.experiment] = b;

    json j = json::array();
    std::vector<std::vector<std::string>> rows;
    for (const ExperimentRecord& e : *exps) {
      const std::string state = e.finished ? "finished" : e.generation < 0 ? "not started" : "running";
      auto b = best_of.find(e.index);
      if (opts_.json) {
        j.push_back({{"experiment", e.index}, {"morphology", e.morphology}, {"task", e.task},
                     {"task_name", TaskLabel(e.task)}, {"replicate", e.replicate}, {"state", state},
                     {"generation", e.generation},
                     {"best_fitness", b == best_of.end() ? json(nullptr) : json(b->second.fitness)},
                     {"best_found_in", b == best_of.end() ? json(nullptr) : json(b->second.generation)},
                     {"optimizer", e.optimizer}});
      } else {
        rows.push_back({std::to_string(e.index), e.morphology, TaskLabel(e.task), std::to_string(e.replicate),
                        state, e.generation < 0 ? "-" : std::to_string(e.generation),
                        b == best_of.end() ? "-" : FormatShort(b->second.fitness),
                        b == best_of.end() ? "-" : std::to_string(b->second.generation), e.optimizer});
      }
    }
    if (opts_.json) {
      out_ << j.dump(2) << '\n';
    } else {
      PrintTable(out_, {"experiment", "morphology", "task", "replicate", "state", "generation", "best", "best found in",
                       "optimizer"},
                 rows);
    }
    return OkStatus();
  }

  Status Best() {
    StatusOr<std::vector<ExperimentRecord>> exps = ledger_->Experiments(sweep_.id);
    if (!exps.ok()) return exps.status();
    StatusOr<std::vector<BestRecord>> best = ledger_->BestPerExperiment(sweep_.id);
    if (!best.ok()) return best.status();
    std::map<int, const ExperimentRecord*> exp_of;
    for (const ExperimentRecord& e : *exps) exp_of[e.index] = &e;

    json j = json::array();
    std::vector<std::vector<std::string>> rows;
    for (const BestRecord& b : *best) {
      const ExperimentRecord& e = *exp_of.at(b.experiment);
      if (opts_.json) {
        j.push_back({{"experiment", b.experiment}, {"morphology", e.morphology}, {"task", e.task},
                     {"task_name", TaskLabel(e.task)}, {"replicate", e.replicate}, {"fitness", b.fitness},
                     {"valid", b.valid}, {"best_found_in", b.generation}, {"index", b.index},
                     {"genes", GenesJson(b.genes)}, {"optimizer", e.optimizer}});
      } else {
        rows.push_back({std::to_string(b.experiment), e.morphology, TaskLabel(e.task), std::to_string(e.replicate),
                        FormatExact(b.fitness), std::to_string(b.generation), FormatGenes(b.genes)});
      }
    }
    if (opts_.json) {
      out_ << j.dump(2) << '\n';
    } else {
      PrintTable(out_, {"experiment", "morphology", "task", "replicate", "fitness", "best found in", "genes"}, rows);
    }
    return OkStatus();
  }

  Status History() {
    StatusOr<std::vector<ExperimentRecord>> exps = ledger_->Experiments(sweep_.id);
    if (!exps.ok()) return exps.status();
    const bool known = std::any_of(exps->begin(), exps->end(),
                                   [&](const ExperimentRecord& e) { return e.index == opts_.experiment; });
    if (!known) {
      std::string message = "unknown experiment " + std::to_string(opts_.experiment) + " in sweep '" +
                            sweep_.name + "'";
      if (!exps->empty()) {
        message += " (it has experiments " + std::to_string(exps->front().index) + " to " +
                   std::to_string(exps->back().index) + ")";
      }
      return Status::NotFound(message);
    }
    StatusOr<std::vector<GenerationStatsRecord>> gens = ledger_->GenerationStats(sweep_.id, opts_.experiment);
    if (!gens.ok()) return gens.status();

    auto opt = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
    json j = json::array();
    std::vector<std::vector<std::string>> rows;
    for (const GenerationStatsRecord& g : *gens) {
      if (opts_.json) {
        j.push_back({{"generation", g.generation}, {"individuals", g.individuals}, {"evaluated", g.evaluated},
                     {"valid", g.valid}, {"best", opt(g.best)}, {"mean", opt(g.mean)}, {"complete", g.complete}});
      } else {
        rows.push_back({std::to_string(g.generation), g.best ? FormatExact(*g.best) : "-", g.mean ? FormatExact(*g.mean) : "-",
                        std::to_string(g.evaluated) + "/" + std::to_string(g.individuals),
                        g.complete ? "yes" : "no"});
      }
    }
    if (opts_.json) {
      out_ << json{{"sweep", sweep_.name}, {"experiment", opts_.experiment}, {"generations", j}}.dump(2) << '\n';
    } else {
      PrintTable(out_, {"generation", "best", "mean", "evaluated", "complete"}, rows);
    }
    return OkStatus();
  }

  // Per-scenario results of a sweep trained on K > 0 scenarios: (experiment,
  // generation, genes) -> fitness per scenario ("" while not done; an invalid
  // one as stored, kInvalidFitness). Empty for a nominal sweep.
  using ScenarioKey = std::tuple<int, int, std::vector<double>>;
  StatusOr<std::map<ScenarioKey, std::vector<std::string>>> TrainingScenarios() {
    StatusOr<std::vector<ScenarioResultRecord>> results = ledger_->ScenarioResults(sweep_.id);
    if (!results.ok()) return results.status();
    std::map<ScenarioKey, std::vector<std::string>> out;
    for (const ScenarioResultRecord& r : *results) {
      if (r.panel_id != 0 || r.scenario < 0) continue;
      std::vector<std::string>& row = out[ScenarioKey{r.experiment, r.draw, r.genes}];
      if (static_cast<int>(row.size()) <= r.scenario) row.resize(static_cast<size_t>(r.scenario) + 1);
      row[static_cast<size_t>(r.scenario)] = r.fitness ? FormatExact(*r.fitness) : "";
    }
    return out;
  }

  Status Export() {
    json j = json::array();
    StatusOr<std::map<ScenarioKey, std::vector<std::string>>> scenarios = TrainingScenarios();
    if (!scenarios.ok()) return scenarios.status();
    // `optimizer` is the last column of a nominal sweep, so readers of the
    // older export keep working; a robust sweep appends `scenario_fitness`
    const bool robust = !scenarios->empty();
    if (!opts_.json) {
      out_ << "experiment,morphology,task,task_name,replicate,generation,index,genes,fitness,valid,optimizer"
           << (robust ? ",scenario_fitness" : "") << "\n";
    }
    Status s = ledger_->ForEachEvaluatedIndividual(sweep_.id, [&](const EvaluatedIndividualRecord& r) {
      std::vector<std::string> per_scenario;
      if (r.robust) {
        auto it = scenarios->find(ScenarioKey{r.experiment, r.generation, r.genes});
        if (it != scenarios->end()) per_scenario = it->second;
      }
      if (opts_.json) {
        json row = {{"experiment", r.experiment}, {"morphology", r.morphology}, {"task", r.task},
                     {"task_name", TaskLabel(r.task)}, {"replicate", r.replicate}, {"generation", r.generation}, {"index", r.index},
                     {"genes", GenesJson(r.genes)}, {"fitness", r.fitness}, {"valid", r.valid},
                     {"optimizer", r.optimizer}};
        if (robust) {
          json values = json::array();
          for (const std::string& v : per_scenario) values.push_back(v.empty() ? json(nullptr) : json(std::stod(v)));
          row["scenario_fitness"] = values;
        }
        j.push_back(std::move(row));
      } else {
        out_ << r.experiment << ',' << CsvField(r.morphology) << ',' << r.task << ',' << CsvField(TaskLabel(r.task))
             << ',' << r.replicate << ','
             << r.generation << ',' << r.index << ',' << FormatGenes(r.genes) << ',' << FormatExact(r.fitness) << ','
             << (r.valid ? 1 : 0) << ',' << CsvField(r.optimizer);
        if (robust) {
          out_ << ',';
          for (size_t k = 0; k < per_scenario.size(); ++k) out_ << (k ? ";" : "") << per_scenario[k];
        }
        out_ << '\n';
      }
      return OkStatus();
    });
    if (!s.ok()) return s;
    if (opts_.json) out_ << j.dump(2) << '\n';
    return OkStatus();
  }

  // The newest panel of the sweep (ercs-master panel): per (experiment,
  // task) the nominal score and the held-out scenarios' statistics.
  Status Robustness() {
    StatusOr<SweepRobustness> data = LoadRobustness(*ledger_, sweep_);
    if (!data.ok()) return data.status();
    if (!data->panel) {
      return Status::NotFound("sweep '" + sweep_.name + "' has no panel yet (run ercs-master panel --db " + opts_.db +
                              ")");
    }
    const PanelRecord& panel = *data->panel;
    json j = json::array();
    std::vector<std::vector<std::string>> rows;
    for (const RobustnessRow& r : data->rows) {
      const ScenarioSummary& sum = r.summary;
      if (opts_.json) {
        j.push_back({{"experiment", r.experiment}, {"morphology", r.morphology}, {"trained_task", TaskLabel(r.trained_task)},
                     {"task", TaskLabel(r.task)}, {"nominal", r.nominal ? json(*r.nominal) : json(nullptr)},
                     {"mean", sum.mean}, {"iqm", sum.iqm}, {"worst", sum.worst}, {"cvar10", sum.cvar10},
                     {"ci_low", sum.ci_low}, {"ci_high", sum.ci_high}, {"scenarios", sum.scenarios},
                     {"worst_scenario", r.worst_scenario}});
      } else {
        auto g = [](double x) { return FormatExact(x); };
        rows.push_back({std::to_string(r.experiment), r.morphology, TaskLabel(r.trained_task), TaskLabel(r.task),
                        r.nominal ? g(*r.nominal) : "", g(sum.mean), g(sum.iqm), g(sum.worst), g(sum.cvar10),
                        g(sum.ci_low), g(sum.ci_high), std::to_string(sum.scenarios),
                        std::to_string(r.worst_scenario)});
      }
    }
    if (opts_.json) {
      out_ << json{{"sweep", sweep_.name}, {"panel", panel.id}, {"seed", std::to_string(panel.seed)},
                   {"scenarios", panel.scenarios}, {"tasks", panel.tasks}, {"perturbation", panel.perturbation},
                   {"finished", panel.finished}, {"rows", j}}
                  .dump(2)
           << '\n';
    } else {
      out_ << "panel " << panel.id << " of sweep '" << sweep_.name << "': " << panel.scenarios
           << " held-out scenarios, tasks " << panel.tasks << (panel.finished ? "" : " (unfinished)") << '\n';
      PrintTable(out_, {"experiment", "morphology", "trained_task", "task", "nominal", "mean", "iqm", "worst",
                        "cvar10", "ci_low", "ci_high", "scenarios", "worst_scenario"},
                 rows);
    }
    return OkStatus();
  }

  // The sweep's worker connections as the master recorded them (schema 8).
  Status Workers() {
    StatusOr<std::vector<WorkerRecord>> workers = ledger_->Workers(sweep_.id);
    if (!workers.ok()) return workers.status();
    json j = json::array();
    std::vector<std::vector<std::string>> rows;
    for (const WorkerRecord& w : *workers) {
      if (opts_.json) {
        j.push_back(WorkerJson(w));
      } else {
        rows.push_back({w.worker, w.state + (w.quarantined ? " (quarantined)" : ""), w.own ? "yes" : "no",
                        std::to_string(w.threads), std::to_string(w.leases), std::to_string(w.results), w.joined_at,
                        w.left_at ? *w.left_at : w.seen_at});
      }
    }
    if (opts_.json) {
      out_ << j.dump(2) << '\n';
    } else if (rows.empty()) {
      out_ << "no worker has connected to sweep '" << sweep_.name << "'\n";
    } else {
      PrintTable(out_, {"worker", "state", "own", "threads", "leases", "results", "joined", "left or last seen"},
                 rows);
    }
    return OkStatus();
  }

  Status Stats() {
    StatusOr<LedgerStats> st = ledger_->Stats(sweep_.id);
    if (!st.ok()) return st.status();
    const std::vector<std::pair<std::string, int64_t>> items = {
        {"individuals", st->individuals},   {"evaluations", st->evaluations}, {"results_reused", st->results_reused},
        {"requeued", st->requeues},         {"duplicates", st->duplicates},   {"rejected", st->rejected},
        {"quarantined", st->quarantined},   {"pending", st->pending},         {"leased", st->leased},
        {"done", st->done},
        {"lease_expiries", st->lease_expiries}, {"timeouts", st->timeouts},
        {"workers_drained", st->workers_drained}, {"workers_barred", st->workers_barred},
        {"workers_refused", st->workers_refused},
        {"workers_seen", st->workers_seen}, {"workers_connected", st->workers_connected},
        {"result_workers", st->result_workers}, {"verified", st->verified}, {"verification_mismatches", st->verification_mismatches},
        {"unresolved", st->unresolved}, {"unverified", st->unverified}, {"reruns", st->reruns}, {"results_corrected", st->results_corrected},
        {"workers_quarantined", st->workers_quarantined},
        {"reused_across_sweeps", st->reused_across_sweeps}, {"rebreeds", st->rebreeds},
        {"rebred_generations", st->rebred_generations}, {"discarded_evaluations", st->discarded_evaluations}};
    if (opts_.json) {
      json j = {{"sweep", sweep_.name}};
      for (const auto& [k, v] : items) j[k] = v;
      out_ << j.dump(2) << '\n';
    } else {
      out_ << "sweep: " << sweep_.name << '\n';
      for (const auto& [k, v] : items) out_ << k << ": " << v << '\n';
    }
    return OkStatus();
  }

  Status Report() {
    ReportOptions ro;
    ro.out_dir = opts_.report_dir;
    ro.db_path = opts_.db;
    ro.gnuplot = opts_.gnuplot;
    ro.gaits = !opts_.no_gaits;
    ro.worker_binary = opts_.worker_binary;
    ro.jobs = opts_.jobs;
    ro.optimizer = opts_.optimizer;
    ro.progress = &err_;  // stdout stays clean for --json
    StatusOr<ReportSummary> r = WriteReport(*ledger_, sweep_, ro);
    if (!r.ok()) return r.status();
    const std::string index = (std::filesystem::path(opts_.report_dir) / "index.html").string();
    int rendered = 0;
    for (const Gait& g : r->gaits) rendered += g.check != GaitCheck::kFailed;
    if (opts_.json) {
      json gaits = json::array();
      for (const Gait& g : r->gaits) {
        const char* check = g.check == GaitCheck::kReproduced      ? "reproduced"
                            : g.check == GaitCheck::kNotReproduced ? "not_reproduced"
                                                                   : "failed";
        json gait = {{"experiment", g.experiment}, {"check", check}, {"page", g.page}, {"gltf", g.model},
                     {"log", g.log}, {"message", g.message}};
        if (g.panel) {
          gait["panel"] = g.panel->panel;
          gait["panel_task"] = TaskLabel(g.panel->task);
          gait["panel_scenario"] = g.panel->scenario;
        }
        gaits.push_back(std::move(gait));
      }
      out_ << json{{"sweep", sweep_.name},      {"index", index},         {"tables", r->tables},
                   {"plots", r->plots},         {"plot_note", r->plot_note}, {"gaits", gaits},
                   {"gait_note", r->gait_note}, {"unfinished", r->unfinished}}
                  .dump(2)
           << '\n';
    } else {
      out_ << "wrote " << index << " (" << r->tables.size() << " tables, " << r->plots.size() << " plots, "
           << rendered << (rendered == 1 ? " gait" : " gaits") << ")"
           << (r->unfinished ? "; the sweep is unfinished" : "") << '\n';
      if (!r->plot_note.empty()) out_ << r->plot_note << '\n';
      if (!r->gait_note.empty() && !opts_.no_gaits) out_ << r->gait_note << '\n';
    }
    // loud, on stderr, whatever the output format
    auto list = [&](GaitCheck check) {
      std::string ids;
      for (const Gait& g : r->gaits) {
        if (g.check == check) ids += (ids.empty() ? "" : ", ") + std::to_string(g.experiment);
      }
      return ids;
    };
    if (r->gaits_not_reproduced > 0) {
      err_ << "ercs-query: DETERMINISM FAILURE: " << r->gaits_not_reproduced << " of " << r->gaits.size()
           << " replays do not reproduce the stored fitness (experiments " << list(GaitCheck::kNotReproduced)
           << "); see " << index << '\n';
    }
    if (r->gaits_failed > 0) {
      err_ << "ercs-query: " << r->gaits_failed << " of " << r->gaits.size() << " replays failed (experiments "
           << list(GaitCheck::kFailed) << "); see " << index << '\n';
    }
    if (r->gaits_not_reproduced > 0 || r->gaits_failed > 0) status_ = kExitReportGaitsWrong;
    return OkStatus();
  }

 private:
  const QueryOptions& opts_;
  std::ostream& out_;
  std::ostream& err_;
  int status_ = 0;
  std::unique_ptr<Ledger> ledger_;
  SweepRecord sweep_;
};

// `ercs-query job`: the job file of one stored evaluation, to FILE or stdout.
int WriteJob(const std::string& db, const ReplayQuery& q, const std::string& path, std::ostream& out,
             std::ostream& err) {
  auto fail = [&](const std::string& message) {
    err << "ercs-query job: " << message << '\n';
    return kExitError;
  };
  StatusOr<std::unique_ptr<Ledger>> ledger = Ledger::Open(db, OpenMode::kReadOnly);
  if (!ledger.ok()) return fail("--db: " + ledger.status().message());
  StatusOr<std::string> text = ReplayJobText(**ledger, db, q);
  if (!text.ok()) return fail(text.status().message());
  if (path == "-") {
    out << *text;
    out.flush();
    return out ? 0 : fail("cannot write the job file to stdout");
  }
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (f) f << *text;
  if (f) f.close();
  if (!f) return fail("--out: cannot write '" + path + "': " + std::strerror(errno));
  return 0;
}

// `ercs-query job`'s flags: the selectors of ercs-worker replay --db.
struct JobCommand {
  ReplayQuery query;
  std::string out = "-";
  int generation = -1, index = -1, scenario = -1;
  int64_t panel = 0;

  CLI::App* Add(CLI::App& app) {
    CLI::App* job = app.add_subcommand(
        "job", "one stored evaluation as a job file, for ercs-worker replay --job (the ledger's only sweep "
               "unless --sweep)");
    job->add_option("--experiment", query.experiment, "experiment index (ercs-query experiments)")->required();
    auto* gen = job->add_option("--generation", generation, "the best of this generation (default: the experiment's best)");
    job->add_option("--index", index, "with --generation: this individual of it")->needs(gen);
    job->add_option("--scenario", scenario,
                    "a robust sweep's training scenario N of the individual's generation; with --panel, the panel's "
                    "held-out scenario N (default: its nominal evaluation)");
    auto* pan = job->add_option("--panel", panel, "a held-out panel's evaluation of the champion");
    job->add_option("--task", query.task, "with --panel: the task it scored (name or number)")->needs(pan);
    job->add_option("--out", out, "FILE to write (default -: stdout)");
    return job;
  }

  // The query the parsed flags name.
  ReplayQuery Query(const CLI::App& job, const std::string& sweep) const {
    ReplayQuery q = query;
    q.sweep = sweep;
    if (job.count("--generation")) q.generation = generation;
    if (job.count("--index")) q.index = index;
    if (job.count("--scenario")) q.scenario = scenario;
    if (job.count("--panel")) q.panel = panel;
    return q;
  }
};

}  // namespace

int RunQuery(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  QueryOptions opts;
  CLI::App app{"Reports over an ERCS ledger (opened read-only).", "ercs-query"};
  app.fallthrough();
  app.set_version_flag("--version", std::string("ercs-query ") + ERCS_VERSION + " (" + GitRevision() + ")");
  app.require_subcommand(1);
  app.add_option("--db", opts.db, "ledger file")->required();
  app.add_option("--sweep", opts.sweep, "sweep name (default: the newest)");
  app.add_flag("--json", opts.json, "machine-readable output");

  CLI::App* sweeps = app.add_subcommand("sweeps", "list the sweeps in the ledger");
  CLI::App* bodies = app.add_subcommand("bodies", "the bodies of a body search: parents, operators, traits, fitness");
  bodies->add_option("--search", opts.search, "the body search (default: every one)");
  CLI::App* lineage = app.add_subcommand("lineage", "a body's ancestors back to generation 0");
  lineage->add_option("body", opts.body, "body name (body-...)")->required();
  lineage->add_option("--search", opts.search, "the body search (default: every one)");
  CLI::App* body = app.add_subcommand("body", "a body's .ercs file (for ercs-worker describe, eval, a sweep)");
  body->add_option("name", opts.body, "body name (body-...)")->required();
  CLI::App* experiments = app.add_subcommand("experiments", "experiments with state, generation, best so far");
  CLI::App* workers = app.add_subcommand("workers", "the sweep's worker connections: state, jobs held, results, times");
  CLI::App* best = app.add_subcommand("best", "per experiment: best fitness, its genes, generation found");
  CLI::App* history = app.add_subcommand("history", "best and mean fitness per generation of one experiment");
  history->add_option("experiment", opts.experiment, "experiment index")->required();
  CLI::App* exporter = app.add_subcommand("export", "one row per evaluated individual (CSV unless --json)");
  bool csv = false;
  exporter->add_flag("--csv", csv, "CSV output (the default)");
  CLI::App* stats = app.add_subcommand("stats", "counts of individuals, evaluations, requeues, ...");
  CLI::App* robustness = app.add_subcommand(
      "robustness", "per (experiment, task): the champion's nominal score and held-out panel statistics");
  CLI::App* report = app.add_subcommand("report", "the report's Chapter 4 as HTML, CSV tables and plots");
  report->add_option("--out", opts.report_dir, "output directory (created if missing)")->required();
  report->add_option("--gnuplot", opts.gnuplot, "gnuplot executable (default: gnuplot in PATH; empty: no plots)");
  report->add_option("--optimizer", opts.optimizer,
                     "the study sections cover this optimizer's experiments (default: ga, else the sweep's first)");
  report->add_flag("--no-gaits", opts.no_gaits, "do not replay the experiments' best gaits into OUT/gaits");
  report->add_option("--worker-binary", opts.worker_binary,
                     "ercs-worker for the gaits (default: the one beside ercs-query)");
  report->add_option("--jobs", opts.jobs, "replays at a time (default: one per CPU)")->check(CLI::PositiveNumber);
  JobCommand job_command;
  CLI::App* job = job_command.Add(app);
  CLI::App* serve = app.add_subcommand("serve", "a live dashboard in the browser (read-only; loopback by default)");
  std::string bind = "127.0.0.1:8765";
  serve->add_option("--bind", bind, "HOST:PORT to listen on (default 127.0.0.1:8765; port 0: any free port)");

  // CLI11 wants argv; it writes help and errors through the streams we pass.
  std::vector<std::string> storage = {"ercs-query"};
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : storage) argv.push_back(s.data());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError& e) {
    // the first word that is neither an option nor a global option's value
    // is the command: name it if it is none of ours
    for (size_t i = 0; e.get_exit_code() != 0 && i < args.size(); ++i) {
      if (args[i] == "--db" || args[i] == "--sweep") {
        ++i;
        continue;
      }
      if (args[i].empty() || args[i][0] == '-') continue;
      if (!app.get_subcommands([&](CLI::App* sub) { return sub->get_name() == args[i]; }).empty()) break;
      std::string known;
      for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
        known += (known.empty() ? "" : ", ") + sub->get_name();
      err << "ercs-query: unknown command '" << args[i] << "' (expected one of: " << known << ")\n";
      return kExitError;
    }
    int code = app.exit(e, out, err);
    return code == 0 ? 0 : kExitError;
  }
  if (csv && opts.json) {
    err << "ercs-query: export takes --csv or --json, not both\n";
    return kExitError;
  }

  if (job->parsed()) return WriteJob(opts.db, job_command.Query(*job, opts.sweep), job_command.out, out, err);
  if (serve->parsed()) {
    const size_t colon = bind.rfind(':');
    ServeOptions so;
    so.db = opts.db;
    char* end = nullptr;
    const long port = colon == std::string::npos ? -1 : std::strtol(bind.c_str() + colon + 1, &end, 10);
    if (colon == std::string::npos || colon == 0 || end == nullptr || *end != '\0' || port < 0 || port > 65535) {
      err << "ercs-query serve: --bind '" << bind << "' is not HOST:PORT (e.g. 127.0.0.1:8765)\n";
      return kExitError;
    }
    so.host = bind.substr(0, colon);
    so.port = static_cast<int>(port);
    static std::atomic<bool> stop{false};
    std::signal(SIGINT, [](int) { stop = true; });
    std::signal(SIGTERM, [](int) { stop = true; });
    if (Status st = Serve(so, stop, out, err); !st.ok()) {
      err << "ercs-query: " << st.message() << '\n';
      return kExitError;
    }
    return 0;
  }
  QueryRunner runner(opts, out, err);
  Status s = runner.Open();
  // what becomes findings is read only from a ledger whose pages and
  // indexes agree (PRAGMA integrity_check: about 4.5 s per 100 MB here;
  // every open runs the cheaper quick_check)
  if (s.ok() && (exporter->parsed() || report->parsed())) s = runner.CheckIntegrity();
  if (s.ok() && sweeps->parsed()) {
    s = runner.Sweeps();
  } else if (s.ok() && bodies->parsed()) {
    s = runner.Bodies();
  } else if (s.ok() && lineage->parsed()) {
    s = runner.Lineage();
  } else if (s.ok() && body->parsed()) {
    s = runner.Body();
  } else if (s.ok()) {
    s = runner.SelectSweep();
    if (s.ok() && experiments->parsed()) s = runner.Experiments();
    if (s.ok() && best->parsed()) s = runner.Best();
    if (s.ok() && history->parsed()) s = runner.History();
    if (s.ok() && exporter->parsed()) s = runner.Export();
    if (s.ok() && robustness->parsed()) s = runner.Robustness();
    if (s.ok() && stats->parsed()) s = runner.Stats();
    if (s.ok() && workers->parsed()) s = runner.Workers();
    if (s.ok() && report->parsed()) s = runner.Report();
  }
  if (!s.ok()) {
    err << "ercs-query: " << s.message() << '\n';
    return kExitError;
  }
  return runner.status();
}

}  // namespace ercs
