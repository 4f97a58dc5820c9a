// SweepBoard: every experiment's GA, driven by results as they arrive.
// Its verification, progress line and sweep-file resolution are in
// sweep_board_verification.cc, sweep_board_progress.cc and sweep_resolve.cc.
#include "master/sweep_board.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <spdlog/spdlog.h>

#include "common/build_info.h"
#include "common/check.h"
#include "common/eval_limit.h"
#include "common/fitness.h"
#include "common/job.h"
#include "common/perturbation.h"
#include "common/rng.h"
#include "common/verification.h"
#include "db/seed_key.h"
#include "master/job_key.h"
#include "master/result_record.h"
#include "master/sweep_extension.h"

namespace ercs {

StatusOr<std::unique_ptr<SweepBoard>> SweepBoard::Open(Ledger& ledger, const ResolvedSweep& sweep) {
  std::unique_ptr<SweepBoard> board(new SweepBoard(ledger, sweep));
  Status s = board->Load();
  if (!s.ok()) return s;
  return board;
}

Status SweepBoard::Fail(const Status& status) {
  spdlog::critical("ledger: {}", status.message());
  ledger_.RollbackBatch();  // nothing of a failed batch is kept
  return status;
}

StatusOr<SweepExtension> PlanStoredExtension(Ledger& ledger, const SweepRecord& rec, const ResolvedSweep& now) {
  const SweepConfig& c = now.config;
  const std::string other = "database already holds a sweep named '" + c.name + "' with other settings (settings hash " +
                            rec.config_hash + ", this file " + now.settings_hash +
                            "); rename the sweep or use another database";
  // the stored sweep as it was resolved: its file, and each morphology's text as its jobs used it
  auto stored = ParseStoredSweepConfig(rec.config_text, c.name + ".toml (stored in the ledger)");
  if (!stored.ok()) return Status::InvalidArgument(other + ": the stored file does not parse: " + stored.status().message());
  auto records = ledger.Experiments(rec.id);
  if (!records.ok()) return records.status();
  std::vector<std::string> texts;
  for (const std::string& m : stored->morphologies) {
    auto e = std::find_if(records->begin(), records->end(), [&](const ExperimentRecord& r) { return r.morphology == m; });
    if (e == records->end()) return Status::InvalidArgument(other);
    texts.push_back(e->morphology_text);
  }
  // a sweep stored by a build with other canonical settings (before scenes
  // v2, say) cannot be compared line by line: refused as it always was
  if (Fingerprint(CanonicalSettings(*stored, texts)) != rec.config_hash) return Status::InvalidArgument(other);
  return PlanExtension(*stored, texts, now);
}

Status SweepBoard::Extend(const SweepRecord& rec) {
  const SweepConfig& c = sweep_.config;
  auto plan = PlanStoredExtension(ledger_, rec, sweep_);
  if (!plan.ok()) return plan.status();
  std::vector<ExperimentRecord> added;
  for (const ExperimentSpec& e : plan->added) {
    const auto m = std::find(c.morphologies.begin(), c.morphologies.end(), e.morphology) - c.morphologies.begin();
    ExperimentRecord x;
    x.index = e.index;
    x.morphology = e.morphology;
    x.morphology_text = sweep_.morphology_texts[static_cast<size_t>(m)];
    x.task = static_cast<int>(e.task);
    x.replicate = e.replicate;
    x.gene_count = sweep_.gene_counts[static_cast<size_t>(m)];
    x.optimizer = std::string(OptimizerName(c.optimizers[static_cast<size_t>(e.optimizer)].kind));
    added.push_back(std::move(x));
  }
  if (Status s = ledger_.ExtendSweep(rec.id, sweep_.config_text, sweep_.settings_hash, plan->new_index, added,
                                     plan->more_generations);
      !s.ok()) {
    return s;
  }
  extended_ = true;
  spdlog::info("extending sweep '{}': {}; {} experiments stored, {} added", c.name, plan->summary,
               plan->new_index.size(), added.size());
  return OkStatus();
}

Status SweepBoard::Load() {
  const SweepConfig& c = sweep_.config;
  auto found = ledger_.FindSweep(c.name);
  if (!found.ok()) return found.status();
  if (found->has_value()) {
    const SweepRecord& rec = **found;
    if (rec.config_hash != sweep_.settings_hash) {
      if (Status s = Extend(rec); !s.ok()) return s;
    }
    sweep_id_ = rec.id;
    resumed_ = true;
    sweep_marked_ = rec.finished;
  } else {
    SweepRecord rec;
    rec.name = c.name;
    rec.seed = c.seed;
    rec.config_text = sweep_.config_text;
    rec.config_hash = sweep_.settings_hash;
    rec.ercs_version = ERCS_VERSION;
    rec.git_revision = GitRevision();
    rec.bullet_version = ERCS_BULLET_VERSION;
    std::vector<ExperimentRecord> experiments;
    for (const ExperimentSpec& e : ExpandExperiments(c)) {
      const OptimizerKind kind = c.optimizers[static_cast<size_t>(e.optimizer)].kind;
      const auto m = std::find(c.morphologies.begin(), c.morphologies.end(), e.morphology) - c.morphologies.begin();
      ExperimentRecord x;
      x.index = e.index;
      x.morphology = e.morphology;
      x.morphology_text = sweep_.morphology_texts[m];
      x.task = static_cast<int>(e.task);
      x.replicate = e.replicate;
      x.gene_count = sweep_.gene_counts[m];
      x.optimizer = std::string(OptimizerName(kind));
      experiments.push_back(std::move(x));
    }
    auto id = ledger_.CreateSweep(rec, experiments);
    if (!id.ok()) return id.status();
    sweep_id_ = *id;
  }

  auto requeued = ledger_.RequeueAllLeased(sweep_id_);
  if (!requeued.ok()) return requeued.status();
  if (*requeued > 0) spdlog::info("requeued {} jobs leased by a previous run", *requeued);

  // Jobs and their outcomes so far.
  auto jobs = ledger_.Jobs(sweep_id_);
  if (!jobs.ok()) return jobs.status();
  std::vector<int64_t> unkeyed;  // rows stored before schema 6
  std::map<int, std::pair<double, int64_t>> wall;  // per experiment: summed wall time, results
  for (const JobRecord& j : *jobs) {
    if (j.panel_id > 0) continue;  // a panel's (ercs-master panel), not the sweep's
    JobInfo info;
    if (j.job_key) {
      info.key = *j.job_key;
    } else {
      unkeyed.push_back(j.id);
    }
    info.experiment = j.experiment;
    info.generation = j.generation;
    info.genes = j.genes;
    info.state = j.state;
    info.attempts = j.attempts;
    info.fitness = kInvalidFitness;
    info.scenario = j.scenario;
    info.draw = j.draw;
    if (j.scenario >= 0) IndexScenarioJob(j.experiment, j.draw, j.genes, j.scenario, j.id);
    if (j.state == JobState::kDone) {
      auto ev = ledger_.Evaluation(j.id);
      if (!ev.ok()) return ev.status();
      if (!ev->has_value()) return Status::Corruption("ledger: job " + std::to_string(j.id) + " is done but has no evaluation");
      info.fitness = (*ev)->fitness;
      info.valid = (*ev)->valid;
      info.energy = (*ev)->energy;
      info.steps = (*ev)->steps;
      info.invalid_reason = (*ev)->invalid_reason;
      info.worker = (*ev)->worker;
      wall[j.experiment].first += (*ev)->wall_s;
      ++wall[j.experiment].second;
    }
    if (j.state == JobState::kDone || j.state == JobState::kQuarantined) ++jobs_resolved_;
    if (j.state == JobState::kPending) pending_.push_back(j.id);
    experiment_jobs_[j.experiment].push_back(j.id);
    jobs_.emplace(j.id, std::move(info));
  }

  auto experiments = ledger_.Experiments(sweep_id_);
  if (!experiments.ok()) return experiments.status();
  for (const ExperimentRecord& rec : *experiments) {
    const uint64_t key = StoredSeedKey(c.experiment_seeds, rec);
    experiments_.push_back(ExperimentState{rec, {}, 0, rec.finished, nullptr, 0, key, false, 0, 0});
    if (auto w = wall.find(rec.index); w != wall.end()) {
      experiments_.back().wall_s = w->second.first;
      experiments_.back().results = w->second.second;
    }
  }
  // the keys of jobs stored by builds before keys: computed from the same
  // inputs the jobs are sent with, so another sweep can reuse their results
  if (!unkeyed.empty()) {
    std::vector<std::pair<int64_t, std::string>> keys;
    for (int64_t id : unkeyed) {
      JobInfo& info = jobs_.at(id);
      info.key = KeyOf(id, info);
      keys.emplace_back(id, info.key);
    }
    if (Status s = ledger_.SetJobKeys(keys); !s.ok()) return s;
    spdlog::info("stored the job keys of {} jobs of an earlier build", keys.size());
  }
  // verifications not concluded by the previous run start again (before
  // the experiments, whose finish waits for them)
  if (Status s = LoadChecks(); !s.ok()) return s;
  // Every generation created or bred here is stored in one transaction (one
  // fsync, not one per experiment); a crash before it commits leaves none,
  // and the next start creates them again, identically.
  if (Status s = ledger_.BeginBatch(); !s.ok()) return s;
  Status s = LoadExperiments();
  if (s.ok()) {
    s = ledger_.CommitBatch();
  } else {
    ledger_.RollbackBatch();
  }
  if (!s.ok()) return s;
  if (replayed_experiments_ > 0) {
    spdlog::info("rebuilt the search state of {} experiments by replaying {} stored generations",
                 replayed_experiments_, replayed_generations_);
  }
  std::sort(pending_.begin(), pending_.end());
  return OkStatus();
}

Status SweepBoard::LoadExperiments() {
  const SweepConfig& c = sweep_.config;
  const std::vector<ExperimentSpec> specs = ExpandExperiments(c);
  for (ExperimentState& e : experiments_) {
    if (e.finished) {
      ++experiments_done_;
      continue;
    }
    const ExperimentSpec& spec = specs.at(static_cast<size_t>(e.record.index));
    const OptimizerSpec& optimizer = c.optimizers.at(static_cast<size_t>(spec.optimizer));
    if (e.record.optimizer != OptimizerName(optimizer.kind)) {
      return Status::Corruption("ledger: experiment " + std::to_string(e.record.index) + " ran optimizer '" +
                                e.record.optimizer + "', the sweep file says '" +
                                std::string(OptimizerName(optimizer.kind)) + "'");
    }
    e.strategy = MakeStrategy(optimizer, c.ga, e.record.gene_count, SeedGenesFor(c, spec.morphology, spec.task));
    const int g = std::max(0, e.record.generation);  // -1: no generation stored yet
    if (e.record.generation >= 0) {
      if (Status s = ReplayExperiment(e, e.record.generation); !s.ok()) return s;
    }
    auto individuals = ledger_.Individuals(sweep_id_, e.record.index, g);
    if (!individuals.ok()) return individuals.status();
    if (individuals->empty()) {
      // The generation was never stored (first start, or a crash before it
      // was): create it now, exactly as it would have been.
      std::vector<IndividualRecord> none;
      Status s = StartGeneration(e.record.index, g, std::move(none));
      if (!s.ok()) return s;
    } else {
      e.population = std::move(individuals).value();
      std::set<int64_t> open;
      for (const IndividualRecord& ind : e.population) {
        for (int64_t id : JobsOf(e.record.index, ind)) {
          const JobState st = jobs_.at(id).state;
          if (st == JobState::kPending || st == JobState::kLeased) open.insert(id);
        }
      }
      e.unresolved = static_cast<int>(open.size());
      Status s = AdvanceIfComplete(e.record.index);
      if (!s.ok()) return s;
    }
  }
  return OkStatus();
}

Status SweepBoard::ReplayExperiment(ExperimentState& e, int generation) {
  const int experiment = e.record.index;
  if (!e.strategy->stateful()) {
    e.individuals_before = static_cast<int64_t>(generation) * sweep_.config.ga.population;
    return OkStatus();
  }
  std::vector<std::vector<Individual>> stored;
  for (int k = 0; k <= generation; ++k) {
    auto individuals = ledger_.Individuals(sweep_id_, experiment, k);
    if (!individuals.ok()) return individuals.status();
    std::vector<Individual> scored;
    for (const IndividualRecord& p : *individuals) scored.push_back(Score(experiment, p));
    if (k < generation) e.individuals_before += static_cast<int64_t>(scored.size());
    stored.push_back(std::move(scored));
  }
  replayed_generations_ += generation + 1;
  ++replayed_experiments_;
  const uint64_t seed = sweep_.config.seed;
  Status s = ReplayStrategy(*e.strategy, stored,
                            [&](int k) { return GenerationRng(seed, e.seed_key, k); });
  if (!s.ok()) {
    return Status::Corruption("ledger: experiment " + std::to_string(experiment) + " (" + e.record.optimizer +
                              ") cannot be resumed: " + s.message());
  }
  return OkStatus();
}

// Stores generation `generation` of `experiment` (proposing it from the
// previous one when `individuals` is empty) and queues its new jobs; a
// strategy that proposes nothing has spent its budget: the experiment ends.
Status SweepBoard::StartGeneration(int experiment, int generation, std::vector<IndividualRecord> individuals) {
  ExperimentState& e = experiments_[experiment];
  const SweepConfig& c = sweep_.config;
  if (individuals.empty()) {
    Rng rng = GenerationRng(c.seed, e.seed_key, generation);
    std::vector<Individual> scored;
    if (generation > 0) {
      auto previous = ledger_.Individuals(sweep_id_, experiment, generation - 1);
      if (!previous.ok()) return previous.status();
      for (const IndividualRecord& p : *previous) scored.push_back(Score(experiment, p));
    }
    std::vector<Offspring> offspring = e.strategy->Propose(generation, scored, rng);
    if (offspring.empty()) return FinishExperiment(experiment);
    e.individuals_before += static_cast<int64_t>(scored.size());
    for (size_t i = 0; i < offspring.size(); ++i) {
      IndividualRecord r;
      r.generation = generation;
      r.index = static_cast<int>(i);
      r.genes = std::move(offspring[i].genes);
      r.origin = static_cast<int>(offspring[i].origin);
      r.parent_a = offspring[i].parent_a;
      r.parent_b = offspring[i].parent_b;
      individuals.push_back(std::move(r));
    }
  }
  const int scenarios = c.robustness.scenarios;
  Status s = ledger_.InsertGeneration(sweep_id_, experiment, generation, individuals, scenarios);
  if (!s.ok()) return s;
  e.record.generation = generation;
  std::set<int64_t> open;
  std::vector<std::pair<int64_t, std::string>> keys;  // of the new jobs
  for (const IndividualRecord& ind : individuals) {
    // K > 0: one job per (individual, scenario) of this generation's draws
    std::vector<int64_t> ids = scenarios > 0 ? ind.scenario_job_ids : std::vector<int64_t>{ind.job_id};
    for (size_t k = 0; k < ids.size(); ++k) {
      const int scenario = scenarios > 0 ? static_cast<int>(k) : -1;
      auto it = jobs_.find(ids[k]);
      if (it == jobs_.end()) {
        JobInfo info;
        info.experiment = experiment;
        info.generation = generation;
        info.genes = ind.genes;
        info.fitness = kInvalidFitness;
        info.scenario = scenario;
        info.draw = scenarios > 0 ? generation : -1;
        info.key = KeyOf(ids[k], info);
        keys.emplace_back(ids[k], info.key);
        it = jobs_.emplace(ids[k], std::move(info)).first;
        experiment_jobs_[experiment].push_back(ids[k]);
        if (scenarios > 0) IndexScenarioJob(experiment, generation, ind.genes, scenario, ids[k]);
        pending_.push_back(ids[k]);
      }
      if (it->second.state == JobState::kPending || it->second.state == JobState::kLeased) open.insert(ids[k]);
    }
  }
  if (!keys.empty()) {
    if (Status k = ledger_.SetJobKeys(keys); !k.ok()) return k;
  }
  e.population = std::move(individuals);
  e.unresolved = static_cast<int>(open.size());
  return AdvanceIfComplete(experiment);
}

Status SweepBoard::AdvanceIfComplete(int experiment) {
  ExperimentState& e = experiments_[experiment];
  if (e.finished || e.finishing || e.unresolved > 0) return OkStatus();
  if (BreedingWaits(experiment)) return OkStatus();  // Conclude comes back here
  if (sweep_.config.robustness.scenarios > 0) {
    // the aggregates, for the views and the export (the board recomputes them)
    for (const IndividualRecord& ind : e.population) {
      if (Status s = StoreRobustFitness(experiment, ind); !s.ok()) return s;
    }
  }
  return StartGeneration(experiment, e.record.generation + 1, {});
}

Status SweepBoard::StoreRobustFitness(int experiment, const IndividualRecord& ind) {
  const Individual scored = Score(experiment, ind);
  return ledger_.RecordRobustFitness(sweep_id_, experiment, ind.generation, ind.index, scored.fitness, scored.valid,
                                     sweep_.config.robustness.scenarios);
}

void SweepBoard::IndexScenarioJob(int experiment, int draw, const std::vector<double>& genes, int scenario,
                                  int64_t id) {
  std::vector<int64_t>& ids = scenario_jobs_[ScenarioKey{experiment, draw, genes}];
  if (static_cast<int>(ids.size()) <= scenario) ids.resize(static_cast<size_t>(scenario) + 1, 0);
  ids[static_cast<size_t>(scenario)] = id;
}

std::vector<int64_t> SweepBoard::JobsOf(int experiment, const IndividualRecord& ind) const {
  const int scenarios = sweep_.config.robustness.scenarios;
  if (scenarios == 0) return {ind.job_id};
  auto it = scenario_jobs_.find(ScenarioKey{experiment, ind.generation, ind.genes});
  ERCS_CHECK(it != scenario_jobs_.end() && static_cast<int>(it->second.size()) == scenarios);
  return it->second;
}

Individual SweepBoard::Score(int experiment, const IndividualRecord& ind) const {
  if (sweep_.config.robustness.scenarios == 0) {
    const JobInfo& j = jobs_.at(ind.job_id);
    return Individual{ind.genes, j.fitness, j.state == JobState::kDone && j.valid};
  }
  // an invalid or quarantined scenario enters with kInvalidFitness, and the
  // individual is valid only if every scenario is
  std::vector<double> values;
  bool valid = true;
  for (int64_t id : JobsOf(experiment, ind)) {
    const JobInfo& j = jobs_.at(id);
    const bool ok = j.state == JobState::kDone && j.valid;
    values.push_back(ok ? j.fitness : kInvalidFitness);
    valid = valid && ok;
  }
  return Individual{ind.genes, AggregateFitness(sweep_.config.robustness.aggregate, values), valid};
}

// The strategy has spent its budget: the experiment is finished once its
// verifications are concluded and its champion verified (TryFinish).
Status SweepBoard::FinishExperiment(int experiment) {
  ExperimentState& e = experiments_[experiment];
  e.finishing = true;
  e.strategy.reset();
  return TryFinish(experiment);
}

Status SweepBoard::MarkFinished(int experiment) {
  ExperimentState& e = experiments_[experiment];
  if (!e.finished) {
    Status s = ledger_.MarkExperimentFinished(sweep_id_, experiment);
    if (!s.ok()) return s;
    e.finished = true;
    ++experiments_done_;
  }
  if (Finished() && !sweep_marked_) {
    if (Status s = ledger_.MarkSweepFinished(sweep_id_); !s.ok()) return s;
    sweep_marked_ = true;
  }
  return OkStatus();
}

Status SweepBoard::Resolved(int64_t job_id) {
  ++jobs_resolved_;
  const int experiment = jobs_.at(job_id).experiment;
  ExperimentState& e = experiments_[experiment];
  const JobInfo& info = jobs_.at(job_id);
  const bool in_current =
      info.scenario < 0 ? std::any_of(e.population.begin(), e.population.end(),
                                      [&](const IndividualRecord& r) { return r.job_id == job_id; })
                        : info.draw == e.record.generation;  // scenario jobs belong to one generation
  if (!in_current) return OkStatus();
  --e.unresolved;
  Status s = AdvanceIfComplete(experiment);
  if (!s.ok()) return Fail(s);
  return OkStatus();
}

Job SweepBoard::MakeJob(int64_t job_id, const JobInfo& info) const {
  const ExperimentState& e = experiments_[info.experiment];
  const SweepConfig& c = sweep_.config;
  JobSpec spec{e.record.morphology_text, static_cast<Task>(e.record.task), e.seed_key, info.generation, info.genes,
               std::nullopt};
  if (info.scenario >= 0) {
    spec.perturbation = DrawTrainingScenario(c.perturbation, c.seed, e.seed_key, info.draw, info.scenario);
  }
  Job job = BuildJob(c, spec);
  job.id = static_cast<uint64_t>(job_id);
  job.attempt = static_cast<uint32_t>(info.attempts);
  if (!fault_.empty() && info.genes == fault_genes_) job.fault = fault_;
  return job;
}

// A committed result (evaluated or reused) on the board, and the share of
// results that is checked on another worker sampled.
void SweepBoard::MarkDone(int64_t id, JobInfo& info, const EvaluationRecord& ev) {
  info.state = JobState::kDone;
  info.fitness = ev.fitness;
  info.valid = ev.valid;
  info.energy = ev.energy;
  info.steps = ev.steps;
  info.invalid_reason = ev.invalid_reason;
  info.worker = ev.worker;
  ExperimentState& e = experiments_[info.experiment];
  e.wall_s += ev.wall_s;
  ++e.results;
  if (SelectedForVerification(sweep_.config.seed, info.experiment, info.generation, info.genes,
                              sweep_.config.verification.fraction)) {
    QueueCheck(id, "sample");
  }
}

std::string SweepBoard::KeyOf(int64_t job_id, const JobInfo& info) const {
  return JobKey(MakeJob(job_id, info)).value_or("");
}

// At lease rather than at creation, because the sweep's physics is known
// only once a worker is admitted. The copy keeps the source's values and
// worker (the result's provenance); attempt 0 says no worker of this sweep
// ran it, and the 'reused' event names the source job and sweep. A reused
// result is verified like an evaluated one: the same jobs are sampled as in
// a run that evaluated them, and its champion is run again.
StatusOr<bool> SweepBoard::TryReuse(int64_t id, JobInfo& info) {
  if (!fault_.empty() && info.genes == fault_genes_) {
    // a test fault: never reused, and never a source for another sweep
    if (!info.key.empty()) {
      if (Status s = ledger_.SetJobKeys({{id, ""}}); !s.ok()) return s;
      info.key.clear();
    }
    return false;
  }
  if (!reuse_ || info.key.empty() || !physics_id_) return false;
  auto found = ledger_.FindReusableResult(info.key, sweep_id_, *physics_id_);
  if (!found.ok()) return found.status();
  if (!found->has_value()) return false;
  const ReusableResult& source = **found;
  EvaluationRecord ev = source.result;
  ev.job_id = id;
  ev.attempt = 0;
  auto outcome = ledger_.CommitReusedResult(
      ev, "result of job " + std::to_string(source.result.job_id) + " of sweep '" + source.sweep + "'");
  if (!outcome.ok()) return outcome.status();
  if (*outcome != CommitOutcome::kAccepted) {
    return Status::Corruption("ledger: pending job " + std::to_string(id) + " cannot take a reused result");
  }
  MarkDone(id, info, ev);
  ++reused_;
  ++reused_from_[source.sweep];
  if (Status s = Resolved(id); !s.ok()) return s;
  return true;
}

StatusOr<std::optional<Job>> SweepBoard::LeaseJob(std::string_view worker, double lease_deadline,
                                                  const JobChoice& choice) {
  auto lease = [&](int64_t id, JobInfo& info) -> StatusOr<std::optional<Job>> {
    const int attempt = info.attempts + 1;
    Status s = ledger_.RecordLease(id, attempt, worker, lease_deadline);
    if (!s.ok()) return Fail(s);
    info.attempts = attempt;
    info.state = JobState::kLeased;
    return std::optional<Job>(MakeJob(id, info));
  };
  if (choice.only) {
    const int64_t id = static_cast<int64_t>(*choice.only);
    auto it = jobs_.find(id);
    if (it == jobs_.end() || it->second.state != JobState::kPending) return std::optional<Job>();
    std::erase(pending_, id);
    auto reused = TryReuse(id, it->second);
    if (!reused.ok()) return Fail(reused.status());
    if (*reused) return std::optional<Job>();
    return lease(id, it->second);
  }
  // verifications first: a wrong worker is caught sooner, and they are few
  if (std::optional<Job> check = LeaseCheck(worker, choice)) return check;
  if (!in_batch_) reuses_this_batch_ = 0;
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (reuses_this_batch_ >= max_reuses_per_batch_) return std::optional<Job>();  // the next batch goes on
    const int64_t id = *it;
    JobInfo& info = jobs_.at(id);
    if (info.state != JobState::kPending) {  // stale queue entry
      it = pending_.erase(it);
      continue;
    }
    if (choice.skip != nullptr && choice.skip->count(static_cast<uint64_t>(id)) != 0) {
      ++it;
      continue;
    }
    pending_.erase(it);
    // a reused result may complete a generation, whose successor queues
    // new jobs: the queue is read again from its start
    auto reused = TryReuse(id, info);
    if (!reused.ok()) return Fail(reused.status());
    if (*reused) {
      ++reuses_this_batch_;
      it = pending_.begin();
      continue;
    }
    return lease(id, info);
  }
  return std::optional<Job>();
}

StatusOr<ResultDisposition> SweepBoard::CommitResult(const JobResult& result, std::string_view worker) {
  const int64_t id = static_cast<int64_t>(result.job_id);
  auto it = jobs_.find(id);
  if (it == jobs_.end()) {
    if (discarded_.count(id) == 0) return ResultDisposition::kUnknown;
    // leased before its generation was bred again: not an offence
    spdlog::info("job {} from {}: its generation was bred again since it was leased; ignored", id, worker);
    return ResultDisposition::kDuplicate;
  }
  if (quarantined_.count(worker) != 0) {
    // a late answer of a quarantined worker: never stored
    last_rejection_ = "job " + std::to_string(id) + ": its worker is quarantined (a result it sent was not reproduced)";
    if (Status s = ledger_.CountRejected(id, last_rejection_); !s.ok()) return Fail(s);
    return ResultDisposition::kRejected;
  }
  if (!std::isfinite(result.fitness) || !std::isfinite(result.energy) || !std::isfinite(result.wall_s)) {
    last_rejection_ = "non-finite fitness, energy or wall time";
    Status s = ledger_.CountRejected(id, last_rejection_);
    if (!s.ok()) return Fail(s);
    return ResultDisposition::kRejected;
  }
  // what the job's task can produce, from the settings it ran with
  // (common/fitness.h): a number outside is never stored
  const Task task = static_cast<Task>(experiments_[it->second.experiment].record.task);
  const JobInfo& job = it->second;
  const SimulationSettings sim =
      job.scenario < 0 ? sweep_.config.simulation
                       : BoundingSettings(sweep_.config.simulation,
                                          DrawTrainingScenario(sweep_.config.perturbation, sweep_.config.seed,
                                                               experiments_[job.experiment].seed_key, job.draw,
                                                               job.scenario));
  if (Status plausible = CheckResultPlausible(task, sim, ExpectedSteps(task, sim), result.fitness, result.valid,
                                              result.energy, static_cast<int64_t>(result.steps));
      !plausible.ok()) {
    last_rejection_ = "job " + std::to_string(id) + ": " + plausible.message();
    Status s = ledger_.CountRejected(id, plausible.message() + " (from " + std::string(worker) + ")");
    if (!s.ok()) return Fail(s);
    return ResultDisposition::kRejected;
  }
  if (auto c = checks_.find(id); c != checks_.end() && c->second.leased_attempt == static_cast<int>(result.attempt) &&
                                  c->second.leased_to == worker) {
    if (Status s = CheckResult(id, result, worker); !s.ok()) return Fail(s);
    return ResultDisposition::kAccepted;
  }
  if (check_attempts_.count({id, static_cast<int>(result.attempt)}) != 0) {
    // a verification lease's answer after it was released: the job's own
    // result stands; not a duplicate of it either
    spdlog::info("job {} attempt {} from {}: a late verification answer; ignored", id, result.attempt, worker);
    return ResultDisposition::kDuplicate;
  }
  // the registered host:pid; what the result says only for unregistered peers
  const bool registered = worker.rfind("unknown:", 0) != 0;
  EvaluationRecord ev =
      ResultRecord(id, result, registered || result.host.empty() ? std::string(worker) : result.host);
  if (auto p = worker_physics_.find(worker); p != worker_physics_.end()) ev.physics_id = p->second;
  auto outcome = ledger_.CommitResult(ev);
  if (!outcome.ok()) return Fail(outcome.status());
  if (*outcome == CommitOutcome::kDuplicate) return ResultDisposition::kDuplicate;
  if (*outcome == CommitOutcome::kUnknownJob) return ResultDisposition::kUnknown;
  JobInfo& info = it->second;
  const bool was_open = info.state == JobState::kPending || info.state == JobState::kLeased;
  MarkDone(id, info, ev);
  ++evaluations_;
  // trust is earned: a worker's first results are all verified
  const VerificationSettings& verify = sweep_.config.verification;
  if (verify.fraction > 0 && verify.newcomer_results > 0 && own_workers_.count(worker) == 0) {
    int& queued = newcomer_checked_[std::string(worker)];
    if (queued < verify.newcomer_results) {
      ++queued;
      QueueCheck(id, "newcomer");
    }
  }
  if (was_open) {
    if (Status s = Resolved(id); !s.ok()) return s;
  }
  return ResultDisposition::kAccepted;
}

Status SweepBoard::ReleaseJob(uint64_t job_id, uint32_t attempt, std::string_view reason, bool worker_died) {
  if (auto c = checks_.find(static_cast<int64_t>(job_id));
      c != checks_.end() && c->second.leased_attempt == static_cast<int>(attempt)) {
    return ReleaseCheck(static_cast<int64_t>(job_id), attempt, reason, worker_died);
  }
  auto it = jobs_.find(static_cast<int64_t>(job_id));
  if (it == jobs_.end() || it->second.state != JobState::kLeased) return OkStatus();
  if (static_cast<int>(attempt) != it->second.attempts) return OkStatus();  // an older lease
  auto state = ledger_.ReleaseJob(static_cast<int64_t>(job_id), reason, worker_died);
  if (!state.ok()) return Fail(state.status());
  it->second.state = *state;
  if (*state == JobState::kPending) {
    pending_.push_front(static_cast<int64_t>(job_id));
  } else if (*state == JobState::kQuarantined) {
    spdlog::warn("job {} quarantined after its workers died: {}", job_id, reason);
    return Resolved(static_cast<int64_t>(job_id));
  }
  return OkStatus();
}

Status SweepBoard::FailJob(uint64_t job_id, uint32_t attempt, std::string_view message) {
  if (auto c = checks_.find(static_cast<int64_t>(job_id));
      c != checks_.end() && c->second.leased_attempt == static_cast<int>(attempt)) {
    // a verifier that cannot run what another ran: another worker checks it
    spdlog::warn("job {}: verifier {} cannot run it ({}); another worker verifies it", job_id, c->second.leased_to,
                 message);
    c->second.ran.insert(c->second.leased_to);
    c->second.leased_attempt = 0;
    check_queue_.push_front(static_cast<int64_t>(job_id));
    return OkStatus();
  }
  auto it = jobs_.find(static_cast<int64_t>(job_id));
  if (it == jobs_.end()) return OkStatus();
  if (it->second.state != JobState::kPending && it->second.state != JobState::kLeased) return OkStatus();
  (void)attempt;
  Status s = ledger_.QuarantineJob(static_cast<int64_t>(job_id), message);
  if (!s.ok()) return Fail(s);
  spdlog::warn("job {} quarantined: worker could not run it: {}", job_id, message);
  it->second.state = JobState::kQuarantined;
  return Resolved(static_cast<int64_t>(job_id));
}

StatusOr<std::string> SweepBoard::AdmitWorker(std::string_view worker, std::string_view fingerprint) {
  if (quarantined_.count(worker) != 0) {
    return "worker " + std::string(worker) + " is quarantined for this sweep: a result it sent was not reproduced "
           "by other workers (ercs-query stats, verifications)";
  }
  const std::string print = fingerprint.empty() ? std::string("(none: a worker older than fingerprints)")
                                                : std::string(fingerprint);
  if (!physics_loaded_) {
    auto stored = ledger_.SweepPhysics(sweep_id_);
    if (!stored.ok()) return Fail(stored.status());
    physics_ = *stored;
    physics_loaded_ = true;
  }
  auto id = ledger_.PhysicsId(print);
  if (!id.ok()) return Fail(id.status());
  if (!physics_) {
    // the first worker of the sweep sets its physics
    if (Status s = ledger_.SetSweepPhysics(sweep_id_, *id); !s.ok()) return Fail(s);
    physics_ = print;
    spdlog::info("sweep physics (from worker {}): {}", worker, print);
  }
  if (!physics_id_) {
    if (print == *physics_) {
      physics_id_ = *id;
    } else {
      auto sweep_id = ledger_.PhysicsId(*physics_);
      if (!sweep_id.ok()) return Fail(sweep_id.status());
      physics_id_ = *sweep_id;
    }
  }
  if (print != *physics_) {
    const std::string why = "worker " + std::string(worker) + " runs other physics than this sweep: " + print +
                            " (sweep: " + *physics_ + ")";
    if (!allow_mixed_physics_) {
      if (Status s = ledger_.RecordWorkerEvent(sweep_id_, "worker_refused", why); !s.ok()) return Fail(s);
      return why + "; refused (ercs-master run --allow-mixed-physics admits it, recorded in the ledger)";
    }
    if (!mixed_recorded_) {
      if (Status s = ledger_.MarkMixedPhysics(sweep_id_); !s.ok()) return Fail(s);
      mixed_recorded_ = true;
    }
    if (Status s = ledger_.RecordWorkerEvent(sweep_id_, "mixed_physics", why); !s.ok()) return Fail(s);
    spdlog::warn("{}; admitted (--allow-mixed-physics)", why);
  }
  worker_physics_[std::string(worker)] = *id;
  return std::string();
}

Status SweepBoard::RecordWorkers(const std::vector<WorkerSighting>& workers) {
  connected_ = static_cast<int>(workers.size());
  barred_ = static_cast<int>(std::count_if(workers.begin(), workers.end(), [](const auto& w) { return w.state == "barred"; }));
  drained_ = static_cast<int>(std::count_if(workers.begin(), workers.end(), [](const auto& w) { return w.state == "drained"; }));
  if (Status s = ledger_.RecordWorkers(sweep_id_, WorkerRecords(workers)); !s.ok()) return Fail(s);
  return OkStatus();
}

Status SweepBoard::RecordWorkerEvent(std::string_view kind, std::string_view detail) {
  if (Status s = ledger_.RecordWorkerEvent(sweep_id_, kind, detail); !s.ok()) return Fail(s);
  return OkStatus();
}

Status SweepBoard::BeginBatch() {
  if (Status s = ledger_.BeginBatch(); !s.ok()) return Fail(s);
  in_batch_ = true;
  reuses_this_batch_ = 0;
  return OkStatus();
}

Status SweepBoard::CommitBatch() {
  in_batch_ = false;
  if (Status s = ledger_.CommitBatch(); !s.ok()) return Fail(s);
  return OkStatus();
}

void SweepBoard::SetFaultForTesting(std::string fault, std::vector<double> genes) {
  fault_ = std::move(fault);
  fault_genes_ = std::move(genes);
}

}  // namespace ercs
