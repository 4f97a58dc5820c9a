// PanelBoard: the held-out panel's jobs, leased and committed like a sweep's.
#include "master/panel_board.h"

#include <cinttypes>
#include <cmath>
#include <cstdio>

#include <spdlog/spdlog.h>

#include "common/eval_limit.h"
#include "common/fitness.h"
#include "common/job.h"
#include "db/seed_key.h"
#include "master/result_record.h"

namespace ercs {

StatusOr<std::unique_ptr<PanelBoard>> PanelBoard::Open(Ledger& ledger, const PanelOptions& options) {
  std::unique_ptr<PanelBoard> board(new PanelBoard(ledger));
  if (Status s = board->Load(options); !s.ok()) return s;
  return board;
}

Status PanelBoard::Load(const PanelOptions& options) {
  StatusOr<std::vector<SweepRecord>> sweeps = ledger_.Sweeps();
  if (!sweeps.ok()) return sweeps.status();
  const SweepRecord* found = nullptr;
  for (const SweepRecord& s : *sweeps) {
    if (options.sweep.empty() ? sweeps->size() == 1 : s.name == options.sweep) found = &s;
  }
  if (found == nullptr) {
    if (sweeps->empty()) return Status::NotFound("the database holds no sweep: nothing to measure");
    return Status::InvalidArgument(options.sweep.empty() ? "the database holds several sweeps; name one with --sweep"
                                                         : "the database holds no sweep named '" + options.sweep + "'");
  }
  sweep_ = *found;
  StatusOr<SweepConfig> config = ParseStoredSweepConfig(sweep_.config_text, sweep_.name + ".toml (stored in the ledger)");
  if (!config.ok()) return config.status();
  config_ = *config;
  ranges_ = config_.perturbation;
  if (!options.perturbation_file.empty()) {
    StatusOr<SweepConfig> other = ParseSweepConfig(options.perturbation_text, options.perturbation_file);
    if (!other.ok()) return other.status().WithContext("--perturbation");
    ranges_ = other->perturbation;
  }
  if (!ranges_.any()) {
    return Status::InvalidArgument("no perturbation ranges: sweep '" + sweep_.name +
                                   "' has no [perturbation]; give a sweep file that has one with --perturbation");
  }
  StatusOr<std::vector<ExperimentRecord>> experiments = ledger_.Experiments(sweep_.id);
  if (!experiments.ok()) return experiments.status();
  experiments_ = *experiments;
  bool any_finished = false;
  for (const ExperimentRecord& e : experiments_) any_finished = any_finished || e.finished;
  if (!any_finished) {
    return Status::InvalidArgument("sweep '" + sweep_.name +
                                   "' has no finished experiment yet: no champion to measure (run it first)");
  }
  StatusOr<PanelRecord> panel = ledger_.FindOrCreatePanel(sweep_.id, options.seed, options.scenarios,
                                                          options.all_tasks ? "all" : "own",
                                                          CanonicalPerturbation(ranges_));
  if (!panel.ok()) return panel.status();
  panel_ = *panel;
  if (Status s = CreateJobs(experiments_); !s.ok()) return s;
  if (StatusOr<int> requeued = ledger_.RequeueAllLeased(sweep_.id); !requeued.ok()) return requeued.status();
  StatusOr<std::vector<JobRecord>> jobs = ledger_.Jobs(sweep_.id);
  if (!jobs.ok()) return jobs.status();
  for (const JobRecord& j : *jobs) {
    if (j.panel_id != panel_.id) continue;
    JobInfo info{j, std::nullopt};
    if (j.scenario >= 0) info.draw = DrawPanelScenario(ranges_, panel_.seed, static_cast<Task>(j.task), j.scenario);
    if (j.state == JobState::kPending) pending_.push_back(j.id);
    if (j.state == JobState::kDone || j.state == JobState::kQuarantined) ++resolved_;
    jobs_.emplace(j.id, std::move(info));
  }
  return OkStatus();
}

// Every finished experiment's champion: a nominal job and M scenario jobs per
// task, all in one transaction (a rerun finds them and adds none).
Status PanelBoard::CreateJobs(const std::vector<ExperimentRecord>& experiments) {
  StatusOr<std::vector<BestRecord>> best = ledger_.BestPerExperiment(sweep_.id);
  if (!best.ok()) return best.status();
  if (Status s = ledger_.BeginBatch(); !s.ok()) return s;
  for (const BestRecord& b : *best) {
    const ExperimentRecord& e = experiments.at(static_cast<size_t>(b.experiment));
    if (!e.finished) continue;
    std::vector<int> tasks = {e.task};
    if (panel_.tasks == "all") {
      tasks.clear();
      for (Task t : config_.tasks) tasks.push_back(static_cast<int>(t));
    }
    for (int task : tasks) {
      for (int m = -1; m < panel_.scenarios; ++m) {
        StatusOr<int64_t> id = ledger_.EnsureJob(sweep_.id, b.experiment, b.genes, JobSlot{kPanelDraw, m, panel_.id, task});
        if (!id.ok()) {
          ledger_.RollbackBatch();
          return id.status();
        }
      }
    }
  }
  return ledger_.CommitBatch();
}

Job PanelBoard::MakeJob(const JobInfo& info) const {
  const JobRecord& j = info.record;
  const ExperimentRecord& e = experiments_.at(static_cast<size_t>(j.experiment));
  // seeded as the sweep seeded it (so an identity-seeded sweep's nominal
  // scores are the panel's too when spawn_jitter draws from the seed)
  const JobSpec spec{e.morphology_text, static_cast<Task>(j.task), StoredSeedKey(config_.experiment_seeds, e),
                     j.generation, j.genes, info.draw};
  Job job = BuildJob(config_, spec);
  job.id = static_cast<uint64_t>(j.id);
  job.attempt = static_cast<uint32_t>(j.attempts);
  return job;
}

StatusOr<std::optional<Job>> PanelBoard::LeaseJob(std::string_view worker, double lease_deadline,
                                                  const JobChoice& choice) {
  for (auto it = pending_.begin(); it != pending_.end(); ++it) {
    const int64_t id = *it;
    JobInfo& info = jobs_.at(id);
    if (info.record.state != JobState::kPending) continue;
    if (choice.only && static_cast<int64_t>(*choice.only) != id) continue;
    if (choice.skip != nullptr && choice.skip->count(static_cast<uint64_t>(id)) != 0) continue;
    const int attempt = info.record.attempts + 1;
    if (Status s = ledger_.RecordLease(id, attempt, worker, lease_deadline); !s.ok()) return s;
    info.record.attempts = attempt;
    info.record.state = JobState::kLeased;
    pending_.erase(it);
    return std::optional<Job>(MakeJob(info));
  }
  return std::optional<Job>();
}

StatusOr<ResultDisposition> PanelBoard::CommitResult(const JobResult& result, std::string_view worker) {
  auto it = jobs_.find(static_cast<int64_t>(result.job_id));
  if (it == jobs_.end()) return ResultDisposition::kUnknown;
  JobInfo& info = it->second;
  const Task task = static_cast<Task>(info.record.task);
  const SimulationSettings sim =
      info.draw ? BoundingSettings(config_.simulation, *info.draw) : config_.simulation;
  Status plausible = std::isfinite(result.fitness) && std::isfinite(result.energy) && std::isfinite(result.wall_s)
                         ? CheckResultPlausible(task, sim, ExpectedSteps(task, sim), result.fitness, result.valid,
                                                result.energy, static_cast<int64_t>(result.steps))
                         : Status::InvalidArgument("non-finite fitness, energy or wall time");
  if (!plausible.ok()) {
    last_rejection_ = "job " + std::to_string(result.job_id) + ": " + plausible.message();
    if (Status s = ledger_.CountRejected(info.record.id, plausible.message()); !s.ok()) return s;
    return ResultDisposition::kRejected;
  }
  EvaluationRecord ev = ResultRecord(info.record.id, result, std::string(worker));
  StatusOr<CommitOutcome> outcome = ledger_.CommitResult(ev);
  if (!outcome.ok()) return outcome.status();
  if (*outcome == CommitOutcome::kDuplicate) return ResultDisposition::kDuplicate;
  if (*outcome == CommitOutcome::kUnknownJob) return ResultDisposition::kUnknown;
  const bool was_open = info.record.state == JobState::kPending || info.record.state == JobState::kLeased;
  info.record.state = JobState::kDone;
  ++evaluations_;
  if (was_open) Resolve();
  return ResultDisposition::kAccepted;
}

Status PanelBoard::ReleaseJob(uint64_t job_id, uint32_t attempt, std::string_view reason, bool worker_died) {
  auto it = jobs_.find(static_cast<int64_t>(job_id));
  if (it == jobs_.end() || it->second.record.state != JobState::kLeased) return OkStatus();
  if (static_cast<int>(attempt) != it->second.record.attempts) return OkStatus();
  StatusOr<JobState> state = ledger_.ReleaseJob(static_cast<int64_t>(job_id), reason, worker_died);
  if (!state.ok()) return state.status();
  it->second.record.state = *state;
  if (*state == JobState::kPending) pending_.push_front(static_cast<int64_t>(job_id));
  if (*state == JobState::kQuarantined) Resolve();
  return OkStatus();
}

Status PanelBoard::FailJob(uint64_t job_id, uint32_t attempt, std::string_view message) {
  (void)attempt;
  auto it = jobs_.find(static_cast<int64_t>(job_id));
  if (it == jobs_.end()) return OkStatus();
  JobRecord& j = it->second.record;
  if (j.state != JobState::kPending && j.state != JobState::kLeased) return OkStatus();
  if (Status s = ledger_.QuarantineJob(j.id, message); !s.ok()) return s;
  j.state = JobState::kQuarantined;
  Resolve();
  return OkStatus();
}

StatusOr<std::string> PanelBoard::AdmitWorker(std::string_view worker, std::string_view fingerprint) {
  // the panel is measured with the sweep's physics, or refused
  StatusOr<std::optional<std::string>> physics = ledger_.SweepPhysics(sweep_.id);
  if (!physics.ok()) return physics.status();
  if (*physics && **physics != fingerprint) {
    return "worker " + std::string(worker) + " runs other physics than sweep '" + sweep_.name + "': " +
           std::string(fingerprint) + " (sweep: " + **physics + "); refused";
  }
  return std::string();
}

Status PanelBoard::RecordWorkers(const std::vector<WorkerSighting>& workers) {
  return ledger_.RecordWorkers(sweep_.id, WorkerRecords(workers));
}

void PanelBoard::Tick(double now) {
  if (now - last_progress_ < 2.0) return;
  last_progress_ = now;
  spdlog::info("panel {} of sweep '{}': {}/{} evaluations", panel_.id, sweep_.name, resolved_, jobs_.size());
}

}  // namespace ercs
