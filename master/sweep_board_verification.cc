// SweepBoard's verification: results run again on other workers and
// compared bit for bit (sweep_board.h; docs/guarantees.md, "Results are
// verified").
//
// A check holds the results of one job by distinct workers, the stored one
// first. It is leased, like a job, to a worker that has not run it (and is
// not quarantined); it is concluded when two workers agree bit for bit (the
// workers that disagree are quarantined and the agreed result replaces the
// stored one if they differ), when kMaxRuns workers all disagree
// (unresolved: the stored result stays, nobody is quarantined), or when no
// present worker may run it (unverified). A check of a quarantined
// worker's result ("rerun") adopts the next result: one trusted run, like
// any result not verified. Nothing of a check is durable until it is
// concluded; a master that restarts starts the open ones again.
#include <algorithm>
#include <bit>
#include <cinttypes>
#include <cstdio>
#include <tuple>

#include <spdlog/spdlog.h>

#include "common/verification.h"
#include "master/result_record.h"
#include "master/sweep_board.h"

namespace ercs {
namespace {

// Ours: how long no present worker may run a waiting check before it is
// recorded as unverified. Longer than a restarted local worker takes to say
// Hello again (well under a second here); a sweep with one worker ends this
// long after its last result.
constexpr double kUnverifiableGraceS = 2.0;

// Ours: verifiers lost (died, timed out, let the deadline pass) before a
// check gives up as unverified; as the strikes of a job (ledger.h).
constexpr int kMaxCheckDeaths = 3;

// Ours: distinct workers whose results may all differ before a check is
// unresolved; three is the least that can outvote one wrong worker.
constexpr size_t kMaxRuns = 3;

bool SameBits(double a, double b) { return std::bit_cast<uint64_t>(a) == std::bit_cast<uint64_t>(b); }

// Bit for bit: fitness, validity, energy, steps and the invalid reason (the
// wall time differs between any two runs).
bool SameResult(const EvaluationRecord& a, const EvaluationRecord& b) {
  return SameBits(a.fitness, b.fitness) && a.valid == b.valid && SameBits(a.energy, b.energy) &&
         a.steps == b.steps && a.invalid_reason == b.invalid_reason;
}

std::string Describe(const EvaluationRecord& r) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "fitness %.17g, energy %.17g, %" PRId64 " steps%s", r.fitness, r.energy, r.steps,
                r.valid ? "" : ", invalid");
  return buf;
}

}  // namespace

EvaluationRecord SweepBoard::StoredResult(int64_t job_id) const {
  const JobInfo& j = jobs_.at(job_id);
  EvaluationRecord r;
  r.job_id = job_id;
  r.fitness = j.fitness;
  r.valid = j.valid;
  r.energy = j.energy;
  r.steps = j.steps;
  r.invalid_reason = j.invalid_reason;
  r.worker = j.worker;
  return r;
}

void SweepBoard::QueueCheck(int64_t job_id, std::string purpose) {
  if (checks_.count(job_id) != 0) return;
  const JobInfo& j = jobs_.at(job_id);
  Check c;
  c.purpose = std::move(purpose);
  c.first_worker = j.worker;
  c.first_fitness = j.fitness;
  c.ran.insert(j.worker);
  // a quarantined worker's result does not count: the next result is adopted
  if (quarantined_.count(j.worker) == 0) c.runs.push_back(Run{j.worker, StoredResult(job_id)});
  checks_.emplace(job_id, std::move(c));
  ++experiments_[j.experiment].open_checks;
  check_queue_.push_back(job_id);
}

Status SweepBoard::LoadChecks() {
  auto quarantined = ledger_.QuarantinedWorkers(sweep_id_);
  if (!quarantined.ok()) return quarantined.status();
  quarantined_.insert(quarantined->begin(), quarantined->end());
  auto concluded = ledger_.Verifications(sweep_id_);
  if (!concluded.ok()) return concluded.status();
  std::set<int64_t> done;
  for (const VerificationRecord& v : *concluded) {
    auto it = jobs_.find(v.job_id);
    if (it == jobs_.end()) continue;
    done.insert(v.job_id);
    it->second.verified_once = true;
    if (v.outcome == "match" || (v.outcome == "mismatch" && v.fitness)) it->second.trusted = true;
    if (v.purpose == "champion") it->second.champion_checked = true;
  }
  // a finished sweep (perhaps from before verification) is left as it is
  if (sweep_marked_) return OkStatus();
  std::vector<int64_t> ids;
  for (const auto& [id, j] : jobs_) {
    if (j.state == JobState::kDone) ids.push_back(id);
  }
  std::sort(ids.begin(), ids.end());
  for (int64_t id : ids) {
    const JobInfo& j = jobs_.at(id);
    if (quarantined_.count(j.worker) != 0) {
      QueueCheck(id, "rerun");
    } else if (done.count(id) == 0 && SelectedForVerification(sweep_.config.seed, j.experiment, j.generation, j.genes,
                                                              sweep_.config.verification.fraction)) {
      QueueCheck(id, "sample");
    }
  }
  if (!checks_.empty()) spdlog::info("{} verification(s) of the previous run start again", checks_.size());
  return OkStatus();
}

std::string SweepBoard::VoiceOf(std::string_view worker) const {
  if (own_workers_.count(worker) != 0) return "own:" + std::string(worker);
  if (auto k = worker_keys_.find(worker); k != worker_keys_.end()) return "key:" + k->second;
  return "plain:" + std::string(worker);
}

bool SweepBoard::Vouched(std::string_view worker) const {
  return own_workers_.count(worker) != 0 || worker_keys_.count(worker) != 0;
}

bool SweepBoard::VoiceRan(const Check& c, std::string_view worker) const {
  const std::string voice = VoiceOf(worker);
  return std::any_of(c.ran.begin(), c.ran.end(), [&](const std::string& r) { return VoiceOf(r) == voice; });
}

bool SweepBoard::MayRunCheck(const Check& c, std::string_view worker) const {
  if (quarantined_.count(worker) != 0 || c.ran.count(worker) != 0) return false;
  if (VoiceRan(c, worker)) {
    // another connection of a key that ran it: a process of its own (it
    // catches a faulty node or build), but the same principal, so only when
    // no present vouched worker of a voice that has not run it may
    if (worker_keys_.count(worker) == 0) return false;
    return std::none_of(present_.begin(), present_.end(), [&](const std::string& w) {
      return w != worker && Vouched(w) && quarantined_.count(w) == 0 && !VoiceRan(c, w);
    });
  }
  if (Vouched(worker)) return true;
  // plain peers may all be one operator's: with the master's own workers
  // they check nothing, and otherwise not while a vouched worker that may
  // run the check is present
  if (expect_own_) return false;
  return std::none_of(present_.begin(), present_.end(), [&](const std::string& w) {
    return w != worker && Vouched(w) && MayRunCheck(c, w);
  });
}

bool SweepBoard::AwaitingOwnWorkers() const {
  return expect_own_ && std::none_of(present_.begin(), present_.end(),
                                     [&](const std::string& w) { return own_workers_.count(w) != 0; });
}

std::optional<Job> SweepBoard::LeaseCheck(std::string_view worker, const JobChoice& choice) {
  if (choice.only || quarantined_.count(worker) != 0) return std::nullopt;
  for (auto it = check_queue_.begin(); it != check_queue_.end();) {
    const int64_t id = *it;
    auto c = checks_.find(id);
    if (c == checks_.end() || c->second.leased_attempt != 0) {  // stale entry
      it = check_queue_.erase(it);
      continue;
    }
    if (!MayRunCheck(c->second, worker) ||
        (choice.skip != nullptr && choice.skip->count(static_cast<uint64_t>(id)) != 0)) {
      ++it;
      continue;
    }
    check_queue_.erase(it);
    JobInfo& info = jobs_.at(id);
    // an attempt of its own, so that a late answer of an earlier lease is a duplicate
    info.attempts += 1;
    c->second.leased_attempt = info.attempts;
    check_attempts_.insert({id, info.attempts});
    c->second.leased_to = std::string(worker);
    c->second.stuck_since = -1;
    return MakeJob(id, info);
  }
  return std::nullopt;
}

Status SweepBoard::CheckResult(int64_t id, const JobResult& result, std::string_view worker) {
  Check& c = checks_.at(id);
  c.leased_attempt = 0;
  c.ran.insert(std::string(worker));
  c.workers += (c.workers.empty() ? "" : ",") + std::string(worker);
  Run run{std::string(worker), ResultRecord(id, result, std::string(worker))};
  EvaluationRecord& ev = run.result;
  if (auto p = worker_physics_.find(worker); p != worker_physics_.end()) ev.physics_id = p->second;
  if (c.runs.empty()) return Conclude(id, "rerun", &run, "");
  std::vector<Run> all = c.runs;
  all.push_back(run);
  // A vouched worker's result (own or CURVE-keyed) outranks plain peers',
  // which may all be one operator's connections: when the vouched results
  // agree with each other and a plain one differs, the vouched one stands.
  const Run* vouched = nullptr;
  bool vouched_agree = true;
  for (const Run& r : all) {
    if (!Vouched(r.worker)) continue;
    if (vouched == nullptr) vouched = &r;
    else if (!SameResult(vouched->result, r.result)) vouched_agree = false;
  }
  std::optional<Run> agreed;
  if (vouched != nullptr && vouched_agree &&
      std::any_of(all.begin(), all.end(),
                  [&](const Run& r) { return !Vouched(r.worker) && !SameResult(r.result, vouched->result); })) {
    agreed = *vouched;
  } else if (std::any_of(c.runs.begin(), c.runs.end(), [&](const Run& r) {
               return SameResult(r.result, ev) && VoiceOf(r.worker) != VoiceOf(worker);
             })) {
    agreed = run;  // two voices agree
  } else if (worker_keys_.count(worker) != 0 &&
             std::any_of(c.runs.begin(), c.runs.end(), [&](const Run& r) { return SameResult(r.result, ev); }) &&
             std::all_of(all.begin(), all.end(), [&](const Run& r) {
               return SameResult(r.result, ev) || VoiceOf(r.worker) == VoiceOf(worker);
             })) {
    // two connections of one key agree and no other voice differs: one
    // key's workers check each other (a cluster sharing one key), but never
    // outvote another voice
    agreed = run;
  }
  if (agreed) {
    // every other result is wrong
    std::vector<std::string> dissent;
    std::string detail;
    for (const Run& other : all) {
      if (!SameResult(other.result, agreed->result)) dissent.push_back(other.worker);
      detail += (detail.empty() ? "" : "; ") + other.worker + ": " + Describe(other.result);
    }
    // the dissenters first, so that their other results are queued to run
    // again before this one is corrected: breeding then waits for all of
    // them and is redone once, not once per correction
    const std::string purpose = c.purpose;  // QuarantineWorker relabels the checks of its results
    for (const std::string& w : dissent) {
      const std::string why = "its result for job " + std::to_string(id) + " was not reproduced: " + detail;
      if (Status s = QuarantineWorker(w, why); !s.ok()) return s;
    }
    c.purpose = purpose;
    return Conclude(id, dissent.empty() ? "match" : "mismatch", &*agreed, dissent.empty() ? "" : detail);
  }
  spdlog::warn("verification of job {}: {} from {} differs from {} from {}; another worker decides", id,
               Describe(ev), worker, Describe(c.runs.front().result), c.runs.front().worker);
  c.runs.push_back(std::move(run));
  if (c.runs.size() >= kMaxRuns) {
    std::string detail = "no two of " + std::to_string(c.runs.size()) + " workers agree:";
    for (const Run& r : c.runs) detail += " " + r.worker + ": " + Describe(r.result) + ";";
    return Conclude(id, "unresolved", nullptr, detail);
  }
  check_queue_.push_front(id);
  return OkStatus();
}

// A corrected scenario job changes the aggregate of every individual that
// met it (those of its draw's generation with its genes). An aggregate is
// stored once its generation is complete; a generation still open stores it
// when it completes, from the corrected result.
Status SweepBoard::RefreshRobustFitness(int64_t job_id) {
  const JobInfo& j = jobs_.at(job_id);
  if (j.scenario < 0 || sweep_.config.robustness.scenarios == 0) return OkStatus();
  const ExperimentState& e = experiments_[j.experiment];
  if (j.draw > e.record.generation || (j.draw == e.record.generation && e.unresolved > 0 && !e.finished))
    return OkStatus();
  auto individuals = ledger_.Individuals(sweep_id_, j.experiment, j.draw);
  if (!individuals.ok()) return individuals.status();
  for (const IndividualRecord& ind : *individuals) {
    if (ind.genes != j.genes) continue;
    if (Status s = StoreRobustFitness(j.experiment, ind); !s.ok()) return s;
  }
  return OkStatus();
}

Status SweepBoard::Conclude(int64_t job_id, const std::string& outcome, const Run* agreed, const std::string& detail) {
  auto node = checks_.extract(job_id);
  Check& c = node.mapped();
  JobInfo& j = jobs_.at(job_id);
  --experiments_[j.experiment].open_checks;
  VerificationRecord v;
  v.job_id = job_id;
  v.purpose = c.purpose;
  v.outcome = outcome;
  v.first_worker = c.first_worker;
  v.first_fitness = c.first_fitness;
  v.workers = c.workers;
  v.detail = detail;
  const int experiment = j.experiment;
  const std::string before = Describe(StoredResult(job_id));
  if (agreed != nullptr) {
    v.fitness = agreed->result.fitness;
    const bool differs = !SameResult(StoredResult(job_id), agreed->result);
    // a result not reproduced, or from a quarantined worker, is replaced
    // in place: the export never holds two rows for a job
    if (differs || quarantined_.count(j.worker) != 0) {
      if (Status s = ledger_.ReplaceEvaluation(agreed->result); !s.ok()) return s;
      j.fitness = agreed->result.fitness;
      j.valid = agreed->result.valid;
      j.energy = agreed->result.energy;
      j.steps = agreed->result.steps;
      j.invalid_reason = agreed->result.invalid_reason;
      j.worker = agreed->worker;
      v.corrected = differs;
    }
    if (outcome != "rerun") j.trusted = true;
  }
  if (v.corrected) {
    spdlog::error("job {}: stored result {} from {} replaced by {} (verification: {})", job_id,
                  before, c.first_worker, Describe(agreed->result), outcome);
    if (Status s = RefreshRobustFitness(job_id); !s.ok()) return s;
  }
  if (c.purpose == "champion") j.champion_checked = true;
  j.verified_once = true;
  const bool corrected = v.corrected;
  if (Status s = ledger_.RecordVerification(sweep_id_, v); !s.ok()) return s;
  // after the record: a rebreed may delete the job, and its verification with it
  if (corrected) {
    if (Status s = RebreedIfDiverged(experiment, job_id); !s.ok()) return s;
  }
  if (outcome == "unresolved") spdlog::error("job {} is unresolved: {}", job_id, detail);
  if (outcome == "unverified") {
    // with one worker every check ends so: say it once, count the rest
    if (unverified_++ == 0) {
      spdlog::warn("job {} is unverified: {} (further ones are counted in ercs-query stats)", job_id, detail);
    }
  }
  const ExperimentState& e = experiments_[experiment];
  if (e.finishing || e.finished) return TryFinish(experiment);
  return AdvanceIfComplete(experiment);  // breeding may have waited for this check
}

Status SweepBoard::TryFinish(int experiment) {
  if (experiments_[experiment].open_checks > 0) return OkStatus();  // a check may still change a result
  // the champion: the best valid result, ties to the earliest generation, then the lowest job id
  int64_t champion = -1;
  for (const int64_t id : experiment_jobs_[experiment]) {
    auto found = jobs_.find(id);
    if (found == jobs_.end()) continue;  // discarded by a rebreed
    const JobInfo& j = found->second;
    if (j.state != JobState::kDone || !j.valid) continue;
    if (champion >= 0) {
      const JobInfo& b = jobs_.at(champion);
      if (j.fitness < b.fitness) continue;
      if (j.fitness == b.fitness && std::tie(j.generation, id) > std::tie(b.generation, champion)) continue;
    }
    champion = id;
  }
  if (champion >= 0 && !jobs_.at(champion).trusted && !jobs_.at(champion).champion_checked) {
    QueueCheck(champion, "champion");
    return OkStatus();
  }
  return MarkFinished(experiment);
}

Status SweepBoard::QuarantineWorker(const std::string& worker, const std::string& why) {
  if (!quarantined_.insert(worker).second) return OkStatus();
  newly_quarantined_.push_back(worker);
  if (Status s = ledger_.QuarantineWorker(sweep_id_, worker, why); !s.ok()) return s;
  // its results in checks no longer count; its stored results run again
  // (a check of one of them queued before is a re-run now)
  for (auto& [id, c] : checks_) {
    std::erase_if(c.runs, [&](const Run& r) { return r.worker == worker; });
    if (c.first_worker == worker) c.purpose = "rerun";
  }
  std::vector<int64_t> ids;
  for (const auto& [id, j] : jobs_) {
    if (j.state == JobState::kDone && j.worker == worker) ids.push_back(id);
  }
  std::sort(ids.begin(), ids.end());
  for (int64_t id : ids) QueueCheck(id, "rerun");
  spdlog::error("worker {} is quarantined for the rest of this sweep: {}; its {} stored result(s) run again elsewhere",
                worker, why, ids.size());
  return OkStatus();
}

Status SweepBoard::ReleaseCheck(int64_t job_id, uint32_t attempt, std::string_view reason, bool worker_died) {
  (void)attempt;
  Check& c = checks_.at(job_id);
  c.leased_attempt = 0;
  if (worker_died && ++c.deaths >= kMaxCheckDeaths) {
    return Conclude(job_id, "unverified", nullptr,
                    "its verifiers were lost " + std::to_string(c.deaths) + " times (last: " + std::string(reason) + ")");
  }
  check_queue_.push_front(job_id);
  return OkStatus();
}

std::vector<std::string> SweepBoard::TakeQuarantinedWorkers() {
  std::vector<std::string> out;
  out.swap(newly_quarantined_);
  return out;
}

Status SweepBoard::WorkersPresent(const std::vector<std::string>& workers, double now) {
  present_ = workers;
  if (check_queue_.empty() || workers.empty()) return OkStatus();  // nobody at all: wait for one
  std::vector<int64_t> stuck;
  for (int64_t id : check_queue_) {
    auto it = checks_.find(id);
    if (it == checks_.end() || it->second.leased_attempt != 0) continue;
    Check& c = it->second;
    const bool someone = AwaitingOwnWorkers() || std::any_of(workers.begin(), workers.end(),
                                                             [&](const std::string& w) { return MayRunCheck(c, w); });
    if (someone) {
      c.stuck_since = -1;
    } else if (c.stuck_since < 0) {
      c.stuck_since = now;
    } else if (now - c.stuck_since >= kUnverifiableGraceS &&
               std::find(stuck.begin(), stuck.end(), id) == stuck.end()) {
      stuck.push_back(id);
    }
  }
  for (int64_t id : stuck) {
    const Check& c = checks_.at(id);
    const std::string outcome = c.runs.size() >= 2 ? "unresolved" : "unverified";
    const std::string detail = "no other worker to run it on (" + std::to_string(workers.size()) +
                               " present, every one has run it)";
    if (Status s = Conclude(id, outcome, nullptr, detail); !s.ok()) return Fail(s);
  }
  return OkStatus();
}

bool SweepBoard::BreedingWaits(int experiment) {
  const ExperimentState& e = experiments_[experiment];
  // a quarantined worker's result in this generation, run again (a rerun,
  // or a check queued before it was quarantined)
  for (const IndividualRecord& ind : e.population) {
    for (int64_t id : JobsOf(experiment, ind)) {
      if (auto c = checks_.find(id); c != checks_.end() && quarantined_.count(c->second.first_worker) != 0) return true;
    }
  }
  const VerificationSettings& v = sweep_.config.verification;
  if (!v.best_before_breeding || v.fraction <= 0) return false;
  // the generation's best (valid, highest fitness, ties to the lowest index)
  const IndividualRecord* best = nullptr;
  double best_fitness = 0;
  for (const IndividualRecord& ind : e.population) {
    const Individual scored = Score(experiment, ind);
    if (!scored.valid || (best != nullptr && scored.fitness <= best_fitness)) continue;
    best = &ind;
    best_fitness = scored.fitness;
  }
  if (best == nullptr) return false;
  bool waits = false;
  for (int64_t id : JobsOf(experiment, *best)) {
    const JobInfo& j = jobs_.at(id);
    if (checks_.count(id) == 0 && j.state == JobState::kDone && !j.trusted && !j.verified_once) {
      QueueCheck(id, "best");
    }
    // whatever its purpose, a check may change the best; it waits only if a
    // present worker may run it (else it ends unverified, the generation
    // would only wait for that)
    auto c = checks_.find(id);
    if (c == checks_.end()) continue;
    waits = waits || AwaitingOwnWorkers() ||
            std::any_of(present_.begin(), present_.end(),
                        [&](const std::string& w) { return MayRunCheck(c->second, w); });
  }
  return waits;
}

Status SweepBoard::RebreedIfDiverged(int experiment, int64_t cause_job) {
  ExperimentState& e = experiments_[experiment];
  const SweepConfig& c = sweep_.config;
  const int last = e.record.generation;
  if (last <= 0) return OkStatus();  // nothing was bred yet
  std::vector<std::vector<Individual>> scored;
  std::vector<std::vector<Offspring>> proposed;
  for (int k = 0; k <= last; ++k) {
    auto individuals = ledger_.Individuals(sweep_id_, experiment, k);
    if (!individuals.ok()) return individuals.status();
    scored.emplace_back();
    proposed.emplace_back();
    for (const IndividualRecord& p : *individuals) {
      scored.back().push_back(Score(experiment, p));
      proposed.back().push_back(Offspring{p.genes, static_cast<Origin>(p.origin), p.parent_a, p.parent_b});
    }
  }
  const ExperimentSpec spec = ExpandExperiments(c).at(static_cast<size_t>(experiment));
  const OptimizerSpec& optimizer = c.optimizers.at(static_cast<size_t>(spec.optimizer));
  const std::vector<double>* seed_genes = SeedGenesFor(c, spec.morphology, spec.task);
  std::unique_ptr<SearchStrategy> fresh = MakeStrategy(optimizer, c.ga, e.record.gene_count, seed_genes);
  const uint64_t seed = c.seed, key = e.seed_key;
  const std::optional<int> differs =
      FirstDivergentGeneration(*fresh, scored, proposed, [&](int k) { return GenerationRng(seed, key, k); });
  if (!differs) return OkStatus();
  if (*differs == 0) {
    return Status::Corruption("ledger: experiment " + std::to_string(experiment) +
                              " does not replay its generation 0 (written by another build or other settings?)");
  }
  const int keep = *differs - 1;
  const std::string detail = "the corrected result of job " + std::to_string(cause_job) +
                             " changes what generation " + std::to_string(keep) + " breeds: generations " +
                             std::to_string(*differs) + "-" + std::to_string(last) + " bred again";
  auto rewound = ledger_.RewindExperiment(sweep_id_, experiment, keep, cause_job, detail);
  if (!rewound.ok()) return rewound.status();
  for (int64_t id : rewound->discarded_job_ids) {
    auto it = jobs_.find(id);
    if (it == jobs_.end()) continue;
    if (it->second.state == JobState::kDone || it->second.state == JobState::kQuarantined) --jobs_resolved_;
    jobs_.erase(it);
    if (checks_.erase(id) != 0) --e.open_checks;  // its check_queue_ entry is stale now
    discarded_.insert(id);
  }
  std::erase_if(pending_, [&](int64_t id) { return discarded_.count(id) != 0; });
  std::erase_if(experiment_jobs_[experiment], [&](int64_t id) { return discarded_.count(id) != 0; });
  std::erase_if(scenario_jobs_, [&](const auto& kv) { return kv.first.experiment == experiment && kv.first.draw > keep; });
  if (e.finished) {
    e.finished = false;
    --experiments_done_;
  }
  e.finishing = false;
  e.record.finished = false;
  e.strategy = MakeStrategy(optimizer, c.ga, e.record.gene_count, seed_genes);
  e.individuals_before = 0;
  if (Status s = ReplayExperiment(e, keep); !s.ok()) return s;
  auto population = ledger_.Individuals(sweep_id_, experiment, keep);
  if (!population.ok()) return population.status();
  e.population = std::move(population).value();
  e.record.generation = keep;
  std::set<int64_t> open;
  for (const IndividualRecord& ind : e.population) {
    for (int64_t id : JobsOf(experiment, ind)) {
      const JobState st = jobs_.at(id).state;
      if (st == JobState::kPending || st == JobState::kLeased) open.insert(id);
    }
  }
  e.unresolved = static_cast<int>(open.size());
  spdlog::error("experiment {}: {} ({} job(s), {} evaluation(s) discarded)", experiment, detail,
                rewound->discarded_jobs, rewound->discarded_evaluations);
  return AdvanceIfComplete(experiment);
}

}  // namespace ercs
