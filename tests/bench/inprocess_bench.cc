// ercs-bench-inprocess: the distribution-free baseline of a sweep.
//
//   ercs-bench-inprocess --db FILE [--sweep NAME] [--limit N] [--json]
//
// Re-runs, in this one process and back to back, exactly the evaluations a
// finished (or partly run) sweep stored: every done job in job-id order (the
// order the master created and, FIFO, leased them), rebuilt from the ledger
// as the master built it (master/sweep_board.cc MakeJob: the experiment's
// canonical morphology text, task, the sweep's stored settings, the job's
// genes, JobSeed of the experiment's seed key and, for a robust sweep's
// scenario job, its training draw) and run through the worker's own RunJob
// (parse, body plan, checks, Evaluate), so the only thing missing beside
// `ercs-master` + `ercs-worker serve` is the distribution: sockets, leases,
// commits. A held-out panel's jobs (ercs-master panel) are not re-run: they
// are not part of the sweep's training.
//
// Prints evaluations per second of the loop, the summed Evaluate wall time,
// and checks that every fitness (and validity) equals the stored one bit for
// bit. Exit status: 0 all reproduced, 1 a fitness differs (DETERMINISM
// FAILURE, first mismatches listed), 2 bad input. The ledger is opened
// read-only and closed before the loop, so it is safe while a master runs.
// It measures; it is a benchmark binary, not a test (tests/bench).
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <bit>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/job_seed.h"
#include "common/perturbation.h"
#include "common/sweep_config.h"
#include "db/ledger.h"
#include "db/seed_key.h"
#include "proto/wire_codec.h"
#include "proto/ercs.pb.h"
#include "worker/job_runner.h"

namespace ercs {
namespace {

struct Flags {
  std::string db;
  std::string sweep;  // empty: the newest sweep
  int64_t limit = 0;  // 0: every stored evaluation
  bool json = false;
};

// One job to re-run and what the ledger holds for it.
struct Replay {
  wire::Job job;
  double stored_fitness = 0;
  bool stored_valid = false;
  double stored_wall_s = 0;
};

struct BadInput {
  std::string message;
};

template <typename T>
T Unwrap(StatusOr<T> value, const std::string& what) {
  if (!value.ok()) throw BadInput{what + ": " + value.status().message()};
  return std::move(value).value();
}

std::string G17(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

double ProcessCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

// Everything is read, and every job built, before the clock starts.
std::vector<Replay> LoadReplays(const Flags& f, SweepRecord* sweep_out) {
  std::unique_ptr<Ledger> ledger = Unwrap(Ledger::Open(f.db, OpenMode::kReadOnly), "--db");
  std::vector<SweepRecord> sweeps = Unwrap(ledger->Sweeps(), "reading sweeps");
  if (sweeps.empty()) throw BadInput{f.db + " holds no sweep"};
  const SweepRecord* sweep = &sweeps.back();
  if (!f.sweep.empty()) {
    sweep = nullptr;
    for (const SweepRecord& s : sweeps)
      if (s.name == f.sweep) sweep = &s;
    if (!sweep) throw BadInput{"sweep '" + f.sweep + "' not found in " + f.db};
  }
  *sweep_out = *sweep;
  const SweepConfig config =
      Unwrap(ParseStoredSweepConfig(sweep->config_text, sweep->name + ".toml (stored in the ledger)"),
             "settings of sweep '" + sweep->name + "'");
  std::map<int, ExperimentRecord> experiments;
  for (ExperimentRecord& e : Unwrap(ledger->Experiments(sweep->id), "reading experiments"))
    experiments[e.index] = std::move(e);

  std::vector<Replay> replays;
  for (const JobRecord& j : Unwrap(ledger->Jobs(sweep->id, JobState::kDone), "reading jobs")) {
    if (f.limit > 0 && static_cast<int64_t>(replays.size()) >= f.limit) break;
    if (j.panel_id != 0) continue;  // a held-out panel's evaluation, not training
    std::optional<EvaluationRecord> ev = Unwrap(ledger->Evaluation(j.id), "reading evaluations");
    if (!ev) continue;  // done without a result cannot happen; skip rather than guess
    auto e = experiments.find(j.experiment);
    if (e == experiments.end())
      throw BadInput{"job " + std::to_string(j.id) + " belongs to unknown experiment " +
                     std::to_string(j.experiment)};
    // the job exactly as the master sends it (master/sweep_board.cc MakeJob)
    Replay r;
    r.job.set_job_id(static_cast<uint64_t>(j.id));
    r.job.set_attempt(static_cast<uint32_t>(ev->attempt));
    r.job.set_morphology_text(e->second.morphology_text);
    r.job.set_task(static_cast<uint32_t>(e->second.task));
    for (double g : j.genes) r.job.add_genes(g);
    const uint64_t seed_key = StoredSeedKey(config.experiment_seeds, e->second);
    r.job.set_seed(JobSeed(config.seed, seed_key, j.generation));
    *r.job.mutable_simulation() = ToWire(config.simulation);
    *r.job.mutable_controller() = ToWire(config.controller);
    if (j.scenario >= 0) {
      *r.job.mutable_perturbation() =
          ToWire(DrawTrainingScenario(config.perturbation, config.seed, seed_key, j.draw, j.scenario));
    }
    r.stored_fitness = ev->fitness;
    r.stored_valid = ev->valid;
    r.stored_wall_s = ev->wall_s;
    replays.push_back(std::move(r));
  }
  return replays;
}

int Run(const Flags& f) {
  SweepRecord sweep;
  const std::vector<Replay> replays = LoadReplays(f, &sweep);
  if (replays.empty()) throw BadInput{"sweep '" + sweep.name + "' has no stored evaluation"};

  int64_t mismatches = 0;
  double eval_wall_s = 0;
  std::vector<std::string> first_mismatches;
  const double cpu_start = ProcessCpuSeconds();
  const auto start = std::chrono::steady_clock::now();
  for (const Replay& r : replays) {
    StatusOr<wire::Result> result = RunJob(r.job, "inprocess");
    if (!result.ok())
      throw BadInput{"job " + std::to_string(r.job.job_id()) + ": " + result.status().message()};
    eval_wall_s += result->wall_s();
    if (std::bit_cast<uint64_t>(result->fitness()) != std::bit_cast<uint64_t>(r.stored_fitness) ||
        result->valid() != r.stored_valid) {
      if (++mismatches <= 5)
        first_mismatches.push_back("job " + std::to_string(r.job.job_id()) + ": stored " +
                                   G17(r.stored_fitness) + ", re-run " + G17(result->fitness()));
    }
  }
  const double loop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double loop_cpu_s = ProcessCpuSeconds() - cpu_start;
  double stored_wall_s = 0;
  for (const Replay& r : replays) stored_wall_s += r.stored_wall_s;

  const double n = static_cast<double>(replays.size());
  if (f.json) {
    nlohmann::ordered_json j;
    j["sweep"] = sweep.name;
    j["evaluations"] = replays.size();
    j["loop_s"] = loop_s;
    j["evals_per_s"] = n / loop_s;
    j["loop_cpu_s"] = loop_cpu_s;             // this process's CPU time over the loop
    j["eval_wall_s"] = eval_wall_s;           // summed Evaluate() wall time of this loop
    j["stored_eval_wall_s"] = stored_wall_s;  // the same, as the sweep's workers measured it
    j["mean_eval_s"] = eval_wall_s / n;
    j["mismatches"] = mismatches;
    std::cout << j.dump() << "\n";
  } else {
    std::printf("sweep '%s': %zu evaluations in %.3f s: %.2f evaluations/s\n", sweep.name.c_str(),
                replays.size(), loop_s, n / loop_s);
    std::printf("CPU time of the loop: %.3f s\n", loop_cpu_s);
    std::printf("Evaluate wall time: %.3f s here (mean %.4f s), %.3f s in the sweep's workers\n", eval_wall_s,
                eval_wall_s / n, stored_wall_s);
    if (mismatches == 0) std::printf("every fitness reproduced bit for bit\n");
  }
  if (mismatches > 0) {
    std::cerr << "DETERMINISM FAILURE: " << mismatches << " of " << replays.size()
              << " fitnesses differ from the ledger\n";
    for (const std::string& m : first_mismatches) std::cerr << "  " << m << "\n";
    return 1;
  }
  return 0;
}

}  // namespace
}  // namespace ercs

int main(int argc, char** argv) {
  CLI::App app(
      "Re-runs a sweep's stored evaluations back to back in one process (no distribution) and "
      "checks every fitness bit for bit.",
      "ercs-bench-inprocess");
  ercs::Flags f;
  app.add_option("--db", f.db, "the sweep's SQLite ledger (opened read-only)")->required();
  app.add_option("--sweep", f.sweep, "sweep name (default: the newest)");
  app.add_option("--limit", f.limit, "re-run only the first N stored evaluations (0: all)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--json", f.json, "one JSON object on stdout");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "ercs-bench-inprocess: " << e.what() << "\n";
    return 2;
  }
  try {
    return ercs::Run(f);
  } catch (const ercs::BadInput& bad) {
    std::cerr << "ercs-bench-inprocess: " << bad.message << "\n";
    return 2;
  }
}
