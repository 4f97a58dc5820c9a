// SweepBoard: the JobBoard of one sweep. It runs every experiment's genetic
// algorithm at once, turns chromosomes into jobs, and records every lease and
// result in the ledger before acting on it.
//
// Determinism: generation g+1 of experiment e is proposed by its search
// strategy (common/search_strategy.h) from generation g's genes and
// fitnesses with Rng(MixSeed({sweep seed, e, g+1})); a stateful strategy
// (CMA-ES) is rebuilt on resume by replaying the stored generations. So
// results do not depend on how many workers ran, on arrival order, on
// crashes or on resumes. Single-threaded (the broker's thread).
//
// Verification (docs/guarantees.md, "Results are verified"): a share of the
// jobs, chosen by common/verification.h, and every experiment's final
// champion are run again on other workers and compared bit for bit. Two
// workers that agree decide; a worker whose result differs from theirs is
// quarantined for the rest of the sweep and every result it committed is
// run again elsewhere. A corrected result replaces the stored one, and the
// generations bred from it are deleted and bred again from the corrected
// results (RebreedIfDiverged), so the export is the same with or without
// verification and with or without a wrong worker. A new worker's first
// results are all verified, and a generation's best before it is bred from
// (VerificationSettings).
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "common/ga.h"
#include "common/search_strategy.h"
#include "common/status.h"
#include "common/sweep_config.h"
#include "db/ledger.h"
#include "master/job_board.h"

namespace ercs {

// A sweep file resolved for running: the parsed config plus, per morphology
// entry, its canonical text and gene count.
struct ResolvedSweep {
  SweepConfig config;
  std::string file_text;                      // the file, verbatim
  std::string config_text;                    // what the ledger stores: the file, its defaults version written first
  std::string source;                         // where the file came from, for messages
  std::vector<std::string> morphology_texts;  // canonical, per config.morphologies entry
  std::vector<int> gene_counts;
  std::string settings_hash;                  // over the canonical settings and morphologies
};

// Everything that changes a sweep's results, in a fixed textual form (one
// `morphology_texts` entry per config.morphologies entry), and the settings
// hash over it that a stored sweep is recognised by.
std::string CanonicalSettings(const SweepConfig& config, const std::vector<std::string>& morphology_texts);
std::string Fingerprint(const std::string& canonical_settings);

// Reads nothing: `read_file` resolves morphology paths (I/O stays at the edge).
StatusOr<ResolvedSweep> ResolveSweep(const std::string& config_text, const std::string& source,
                                     const std::function<StatusOr<std::string>(const std::string&)>& read_file);

// `now` as it continues the stored sweep `stored` of the same name: a file
// that does not say its defaults version (`defaults`) takes the stored
// sweep's, so a sweep created under older defaults resumes as it was
// created. Unchanged when the file says it or the versions agree.
StatusOr<ResolvedSweep> RebaseOnStored(const ResolvedSweep& now, const SweepRecord& stored);

struct SweepExtension;

// How `now` grows the stored sweep `stored` of the same name
// (master/sweep_extension.h), read from `ledger`; InvalidArgument "database
// already holds a sweep named ... with other settings ..." when it does not.
StatusOr<SweepExtension> PlanStoredExtension(Ledger& ledger, const SweepRecord& stored, const ResolvedSweep& now);

struct SweepProgress {
  int experiments = 0;
  int experiments_done = 0;
  double mean_generation = 0;    // over experiments, counting finished ones as complete
  // of the sweep's expected cost, what its complete generations stand for:
  // each experiment's ExpectedEvaluations weighted by its mean wall time per
  // result so far (insect-1, 42 parts, costs about 14 snake-1s; one with no
  // result yet weighs the mean of the others). What the ETA extrapolates.
  double work_fraction = 0;
  int64_t evaluations = 0;       // accepted this run
  int64_t reused = 0;            // results taken from other sweeps this run
  int64_t jobs_total = 0;        // jobs created so far (all runs)
  int64_t jobs_done = 0;         // done or quarantined (all runs)
  // per task, in the sweep's order, the best valid result so far (a task's
  // scores are in its own unit: metres, degrees): "level", 11.95, "snake-1/0"
  struct TaskBest {
    std::string task;
    double fitness = 0;
    std::string experiment;  // "morphology/replicate"
  };
  std::vector<TaskBest> best;
};

// The evaluations an experiment is expected to run in its first
// `generations` generations (fractional: a budget's worth of `population`
// individuals each): generation 0 evaluates all `population`, a later one
// about `population - carried`, the `carried` elites being scored already
// (the elite cache; the GA and ga-spine carry `elitism`, CMA-ES none). The
// pilot ran 308-320 evaluations per GA experiment against 320 expected, so
// weighting progress by it keeps generation 0 from counting for a tenth of
// a 10-generation sweep when it is a sixth of its work.
double ExpectedEvaluations(double generations, int population, int carried);

// One experiment's share of a sweep's work: expected evaluations done and in
// all (ExpectedEvaluations), and the wall time its results took so far.
struct ExperimentWork {
  double done = 0;
  double total = 0;
  double wall_s = 0;
  int64_t results = 0;
};

// The fraction of the sweep's cost done: each experiment's evaluations
// weighted by its mean wall time per result, or, with no result yet, by
// the mean of the others' (all equal when none has any). 1 when empty.
double CostWeightedFraction(const std::vector<ExperimentWork>& work);

// Seconds left, extrapolated from this run alone: `fraction` of the sweep's
// work is done now, `start_fraction` was done when this run started
// (a resumed run has done none of the earlier work), `elapsed` seconds ago.
// nullopt until this run has done 1% of the sweep and run for a second.
std::optional<double> RemainingSeconds(double elapsed, double start_fraction, double fraction);

class SweepBoard final : public JobBoard {
 public:
  // Creates the sweep in the ledger, or resumes it if the ledger holds a sweep
  // of that name with the same settings hash, or extends it if this file only
  // grows it (master/sweep_extension.h); refuses a same-named sweep with
  // other settings. Leased jobs of a previous run are requeued.
  static StatusOr<std::unique_ptr<SweepBoard>> Open(Ledger& ledger, const ResolvedSweep& sweep);

  // Every failure below is a ledger failure: it is logged, the open batch is
  // rolled back, and the master must stop (JobBoard).
  StatusOr<std::optional<Job>> LeaseJob(std::string_view worker, double lease_deadline,
                                        const JobChoice& choice) override;
  StatusOr<ResultDisposition> CommitResult(const JobResult& result, std::string_view worker) override;
  Status ReleaseJob(uint64_t job_id, uint32_t attempt, std::string_view reason, bool worker_died) override;
  Status FailJob(uint64_t job_id, uint32_t attempt, std::string_view message) override;
  Status BeginBatch() override;
  Status CommitBatch() override;
  StatusOr<std::string> AdmitWorker(std::string_view worker, std::string_view fingerprint) override;
  std::string LastRejection() const override { return last_rejection_; }
  // An own worker earns no trust: its results are not newcomer-checked.
  void OwnWorker(std::string_view worker) override { own_workers_.insert(std::string(worker)); }
  void KeyedWorker(std::string_view worker, std::string_view key) override {
    worker_keys_.insert_or_assign(std::string(worker), std::string(key));
  }
  // The master runs workers of its own (--local-workers): plain peers then
  // never run checks (their connections may all be one operator's), and
  // while none of its own workers is present (before they join, while one
  // restarts) no check is given up as unverified.
  void ExpectOwnWorkers(bool expect) { expect_own_ = expect; }
  Status RecordWorkerEvent(std::string_view kind, std::string_view detail) override;
  std::vector<std::string> TakeQuarantinedWorkers() override;
  Status WorkersPresent(const std::vector<std::string>& workers, double now) override;
  Status RecordWorkers(const std::vector<WorkerSighting>& workers) override;
  // Every experiment finished and every verification concluded.
  bool Finished() const override {
    return experiments_done_ == static_cast<int>(experiments_.size()) && checks_.empty();
  }
  void Tick(double now) override;

  SweepProgress Progress() const;
  int64_t sweep_id() const { return sweep_id_; }
  bool resumed() const { return resumed_; }
  bool extended() const { return extended_; }

  // Admit workers whose physics fingerprint differs from the sweep's.
  void SetAllowMixedPhysics(bool allow) { allow_mixed_physics_ = allow; }

  // Results reused across sweeps (docs/usage.md): on (the default), a job
  // about to be leased takes the result another sweep of the database
  // committed for a job with the same key (master/job_key.h) under this
  // sweep's physics instead of being evaluated.
  void SetReuse(bool reuse) { reuse_ = reuse; }
  // At most this many results are reused per broker batch (or per LeaseJob
  // call outside a batch); then LeaseJob returns nullopt and the next batch
  // goes on. Each reuse is a lookup and a commit (about 0.2 ms here), so a
  // sweep that shares thousands of jobs with another would otherwise hold
  // the broker for seconds in one call, past the workers' liveness (3 s):
  // 28,491 reuses took 4.8 s.
  static constexpr int kDefaultMaxReusesPerBatch = 1000;
  void SetMaxReusesPerBatch(int n) { max_reuses_per_batch_ = n; }
  // Results reused this run, per source sweep name.
  const std::map<std::string, int64_t>& ReusedFrom() const { return reused_from_; }

  // Test-only: jobs whose genes equal these get this fault string.
  void SetFaultForTesting(std::string fault, std::vector<double> genes);

 private:
  struct JobInfo {
    int experiment = 0;
    int generation = 0;
    std::vector<double> genes;
    JobState state = JobState::kPending;
    int attempts = 0;
    double fitness = 0;
    bool valid = false;
    int scenario = -1;  // K > 0: scenario of the draws of generation `draw`
    int draw = -1;
    // the rest of the stored result, compared bit for bit by verification
    double energy = 0;
    int64_t steps = 0;
    std::string invalid_reason;
    std::string worker;           // who the stored result came from
    bool trusted = false;         // reproduced by a second worker
    bool champion_checked = false;  // a champion verification concluded on it
    bool verified_once = false;   // a verification of any purpose concluded on it
    std::string key;              // master/job_key.h; "": never reused nor a source
  };
  // One result of a job by one worker.
  struct Run {
    std::string worker;
    EvaluationRecord result;
  };
  // A verification in progress (sweep_board_verification.cc).
  struct Check {
    std::string purpose;          // "sample", "champion", "rerun"
    std::string first_worker;     // whose stored result is checked
    double first_fitness = 0;
    std::vector<Run> runs;        // results by distinct workers; empty: adopt the next one
    std::set<std::string, std::less<>> ran;  // never leased to these again
    std::string workers;          // who re-ran it, for the record
    int leased_attempt = 0;       // while leased
    std::string leased_to;
    int deaths = 0;               // its verifiers lost
    double stuck_since = -1;      // no present worker may run it, since
  };
  // (experiment, draw generation, genes) -> the K scenario jobs
  struct ScenarioKey {
    int experiment;
    int draw;
    std::vector<double> genes;
    auto operator<=>(const ScenarioKey&) const = default;
  };
  struct ExperimentState {
    ExperimentRecord record;
    std::vector<IndividualRecord> population;  // current generation
    int unresolved = 0;                        // distinct jobs of it not done yet
    bool finished = false;
    std::unique_ptr<SearchStrategy> strategy;  // unfinished experiments only
    int64_t individuals_before = 0;            // in the generations before the current one
    uint64_t seed_key = 0;                     // ExperimentSeedKey: what its random streams derive from
    bool finishing = false;                    // bred its last generation; waits for its checks
    double wall_s = 0;                         // summed over its results (the ETA's cost weights)
    int64_t results = 0;
    int open_checks = 0;                       // entries of checks_ for its jobs
  };

  SweepBoard(Ledger& ledger, const ResolvedSweep& sweep) : ledger_(ledger), sweep_(sweep) {}
  Status Load();
  // Grows the stored sweep `rec` to this file (master/sweep_extension.h), or
  // says why this file does not continue it.
  Status Extend(const SweepRecord& rec);
  Status LoadExperiments();  // inside Load's batch
  // Rebuilds a stateful strategy from generations 0..generation of the ledger.
  Status ReplayExperiment(ExperimentState& e, int generation);
  Status StartGeneration(int experiment, int generation, std::vector<IndividualRecord> individuals);
  Status AdvanceIfComplete(int experiment);
  Status FinishExperiment(int experiment);
  // --- verification (sweep_board_verification.cc) ---
  Status LoadChecks();  // at Load: quarantined workers, checks not concluded
  void QueueCheck(int64_t job_id, std::string purpose);
  // Finishes `experiment` once its checks are concluded and its champion verified.
  Status TryFinish(int experiment);
  Status MarkFinished(int experiment);
  std::optional<Job> LeaseCheck(std::string_view worker, const JobChoice& choice);
  // Who vouches for a worker's results in verification: "own:NAME" (the
  // master's own workers), "key:KEY" (CURVE: every connection holding the
  // key), "plain:NAME" (a plain peer: nobody). Vouched: own or keyed.
  std::string VoiceOf(std::string_view worker) const;
  bool Vouched(std::string_view worker) const;
  // Whether `worker` may run check `c` now: not quarantined, not run by it;
  // a voice that ran it only through another connection of its key, when no
  // present vouched worker of a fresh voice may; a plain peer only when no
  // present vouched worker may.
  bool MayRunCheck(const Check& c, std::string_view worker) const;
  // Whether a worker of `worker`'s voice has run check `c`.
  bool VoiceRan(const Check& c, std::string_view worker) const;
  // Whether the master expects its own workers and none is present now.
  bool AwaitingOwnWorkers() const;
  Status CheckResult(int64_t job_id, const JobResult& result, std::string_view worker);
  // Stores the aggregate of `ind`'s scenario results (robust sweeps).
  Status StoreRobustFitness(int experiment, const IndividualRecord& ind);
  Status RefreshRobustFitness(int64_t job_id);
  Status Conclude(int64_t job_id, const std::string& outcome, const Run* agreed, const std::string& detail);
  Status QuarantineWorker(const std::string& worker, const std::string& why);
  Status ReleaseCheck(int64_t job_id, uint32_t attempt, std::string_view reason, bool worker_died);
  // If `experiment`'s stored generations are no longer what its current
  // results breed (the corrected result of `cause_job` was bred from), deletes
  // them from the first that differs on and breeds that one again.
  Status RebreedIfDiverged(int experiment, int64_t cause_job);
  // Whether breeding from `experiment`'s complete current generation waits
  // for a verification: one re-running a quarantined worker's result in it,
  // or one of its best (queued here under best_before_breeding).
  bool BreedingWaits(int experiment);
  EvaluationRecord StoredResult(int64_t job_id) const;
  Status Resolved(int64_t job_id);
  // Logs a ledger failure and rolls the open batch back; returns `status`.
  Status Fail(const Status& status);
  Job MakeJob(int64_t job_id, const JobInfo& info) const;
  // The key a new job stores ("" with a test fault).
  std::string KeyOf(int64_t job_id, const JobInfo& info) const;
  // A committed result (evaluated or reused) on the board; samples it for verification.
  void MarkDone(int64_t id, JobInfo& info, const EvaluationRecord& ev);
  // Commits another sweep's result for the pending job `id` if one may
  // stand for it; true if it did (the job is done, perhaps breeding).
  StatusOr<bool> TryReuse(int64_t id, JobInfo& info);
  void IndexScenarioJob(int experiment, int draw, const std::vector<double>& genes, int scenario, int64_t id);
  // The jobs whose results make up `ind`'s fitness (one, or K scenarios).
  std::vector<int64_t> JobsOf(int experiment, const IndividualRecord& ind) const;
  // `ind` with its fitness: its job's, or the aggregate of its K scenarios.
  Individual Score(int experiment, const IndividualRecord& ind) const;

  Ledger& ledger_;
  const ResolvedSweep& sweep_;
  int64_t sweep_id_ = 0;
  bool resumed_ = false;
  bool extended_ = false;
  std::vector<ExperimentState> experiments_;
  std::unordered_map<int64_t, JobInfo> jobs_;
  // the ids of each experiment's jobs (may name jobs discarded since), so
  // that finding its champion reads its jobs, not the sweep's
  std::unordered_map<int, std::vector<int64_t>> experiment_jobs_;
  std::map<ScenarioKey, std::vector<int64_t>> scenario_jobs_;
  std::deque<int64_t> pending_;
  int experiments_done_ = 0;
  int replayed_experiments_ = 0;  // stateful strategies rebuilt at Load
  int replayed_generations_ = 0;
  int64_t evaluations_ = 0;
  int64_t jobs_resolved_ = 0;
  std::string last_rejection_;
  bool allow_mixed_physics_ = false;
  std::optional<std::string> physics_;  // the sweep's fingerprint, once known
  std::optional<int64_t> physics_id_;   // and its id in the physics table
  bool physics_loaded_ = false;
  bool mixed_recorded_ = false;
  std::map<std::string, int64_t, std::less<>> worker_physics_;  // host:pid -> physics id
  std::string fault_;
  std::vector<double> fault_genes_;
  bool reuse_ = true;
  int max_reuses_per_batch_ = kDefaultMaxReusesPerBatch;
  int reuses_this_batch_ = 0;
  bool in_batch_ = false;
  int64_t reused_ = 0;                          // this run
  std::map<std::string, int64_t> reused_from_;  // source sweep -> results, this run
  std::map<int64_t, Check> checks_;             // verifications not concluded, by job
  std::deque<int64_t> check_queue_;             // those waiting for a worker
  std::set<std::pair<int64_t, int>> check_attempts_;  // (job, attempt) of every verification lease
  std::set<std::string, std::less<>> quarantined_;  // host:pid
  std::map<std::string, int, std::less<>> newcomer_checked_;  // worker -> its results queued as newcomer checks
  std::set<int64_t> discarded_;                 // jobs deleted by a rebreed this run
  std::set<std::string, std::less<>> own_workers_;  // OwnWorker
  std::map<std::string, std::string, std::less<>> worker_keys_;  // KeyedWorker: worker -> CURVE key
  bool expect_own_ = false;                                       // ExpectOwnWorkers
  std::vector<std::string> present_;            // the workers at the last WorkersPresent
  // the connections at the last RecordWorkers, for the progress line
  int connected_ = 0, barred_ = 0, drained_ = 0;
  std::vector<std::string> newly_quarantined_;  // for TakeQuarantinedWorkers
  bool sweep_marked_ = false;
  int64_t unverified_ = 0;  // this run
  double last_progress_ = 0;
  double started_ = -1;
  double eta_started_ = 0;     // when the ETA's window opened: the first line, or after reuse alone
  double start_fraction_ = 0;  // of the sweep's work done then (work_fraction)
  int64_t eta_reused_ = -1;    // reuses at the last line (-1: no line yet)
  int64_t eta_evaluations_ = 0;  // evaluations at the last line
};

}  // namespace ercs
