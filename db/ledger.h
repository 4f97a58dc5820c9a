// The ledger: a sweep's durable record in one SQLite file.
//
// WAL mode, synchronous=FULL; the master is the only writer (an exclusive
// lock on "<db>.lock" keeps a second master out) and read-only tools open it
// with a busy timeout. Every mutating call is one transaction: when it returns
// ok, the change survives a crash or power loss; or, between BeginBatch and
// CommitBatch, part of one transaction that is durable once CommitBatch is. Not thread-safe: one Ledger
// per thread. The schema is versioned and migrated forward on open; a file
// from a newer schema is refused.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/status.h"

namespace ercs {

inline constexpr int kSchemaVersion = 8;

enum class OpenMode { kReadOnly, kMaster };

enum class JobState : int { kPending = 0, kLeased = 1, kDone = 2, kQuarantined = 3 };

// "pending", "leased", "done", "quarantined": the one spelling of the states
// in messages and output.
const char* ToString(JobState state);

struct SweepRecord {
  int64_t id = 0;
  std::string name;
  uint64_t seed = 0;
  std::string config_text;   // the sweep file, verbatim but for a first `defaults = N` line (WithDefaultsLine)
  std::string config_hash;   // hex digest of the canonical settings
  std::string ercs_version;
  std::string git_revision;
  std::string bullet_version;
  std::string created_at;    // UTC ISO-8601
  bool finished = false;
};

struct ExperimentRecord {
  int64_t sweep_id = 0;
  int index = 0;             // position in the sweep (ExpandExperiments order)
  std::string morphology;    // as named in the sweep file
  std::string morphology_text;  // canonical text used for every job
  int task = 0;
  int replicate = 0;
  int gene_count = 0;
  int generation = 0;        // newest generation created (-1 before the first)
  bool finished = false;
  std::string optimizer = "ga";  // OptimizerName(): "ga", "ga-spine", "cmaes", "sep-cmaes"
};

struct IndividualRecord {
  int generation = 0;
  int index = 0;                // position in the population
  std::vector<double> genes;
  int origin = 0;               // ercs::Origin
  int parent_a = -1, parent_b = -1;
  int64_t job_id = 0;           // the job that evaluates these genes (shared by identical genes)
  // With K > 0 scenarios (InsertGeneration's `scenarios`): the K jobs of this
  // generation's draws, scenario order; job_id is the first. Filled by
  // InsertGeneration only.
  std::vector<int64_t> scenario_job_ids;
};

struct JobRecord {
  int64_t id = 0;
  int64_t sweep_id = 0;
  int experiment = 0;
  int generation = 0;           // generation that first needed it
  std::vector<double> genes;
  JobState state = JobState::kPending;
  int attempts = 0;             // leases handed out so far
  int deaths = 0;               // leases lost because the worker died
  std::string lease_worker;
  double lease_expiry = 0;      // broker clock seconds
  std::string failure;          // why it was quarantined
  // Scenario jobs (schema v4, common/perturbation.h): scenario k >= 0 of the
  // training draws of generation `draw`, or of panel `panel_id` (draw =
  // kPanelDraw) on `task`; nominal: scenario = draw = -1, panel_id = 0, task = -1.
  int scenario = -1;
  int draw = -1;
  int64_t panel_id = 0;
  int task = -1;                // -1: the experiment's task
  // Schema 6 (master/job_key.h): nullopt before it is computed; "" never
  // reused nor a source.
  std::optional<std::string> job_key;
};
inline constexpr int kPanelDraw = -2;

// Where a job sits among an experiment's evaluations (JobRecord's last fields).
struct JobSlot {
  int draw = -1;
  int scenario = -1;
  int64_t panel_id = 0;
  int task = -1;
};

struct EvaluationRecord {
  int64_t job_id = 0;
  double fitness = 0;
  bool valid = false;
  double energy = 0;
  int64_t steps = 0;
  double wall_s = 0;
  std::string worker;
  int attempt = 0;
  std::string invalid_reason;
  int64_t physics_id = 0;       // the worker's physics fingerprint (PhysicsId); 0: unknown
};

// A concluded verification (docs/guarantees.md, "Results are verified").
struct VerificationRecord {
  int64_t job_id = 0;
  std::string purpose;          // "sample", "champion", "rerun", "newcomer", "best"
  std::string outcome;          // "match", "mismatch", "unresolved", "unverified", "rerun"
  std::string first_worker;     // whose stored result was checked
  double first_fitness = 0;
  std::string workers;          // who re-ran it, comma-separated
  std::optional<double> fitness;  // the result that stands, if any agreed
  bool corrected = false;       // the stored result was replaced
  std::string detail;
};

// Generations of an experiment bred again after a corrected result
// (schema 7; Ledger::RewindExperiment).
struct RebreedRecord {
  int experiment = 0;
  int kept_through = 0;             // generations 0..this stand
  int64_t discarded_generations = 0;
  int64_t discarded_jobs = 0;
  int64_t discarded_evaluations = 0;
  int64_t cause_job = 0;            // the job whose corrected result changed the breeding
  std::string detail;
  std::vector<int64_t> discarded_job_ids;  // RewindExperiment's answer only
};

// One body of a body search's outer generation (schema 7, table bodies).
struct BodyRecord {
  std::string search;
  int generation = 0;
  int index = 0;
  std::string body;
  std::string text;        // the .ercs file
  int parent_a = -1;
  int parent_b = -1;
  std::string operators;  // '; '-separated
  std::optional<double> fitness;
  std::string sweep;       // Bodies' answer: the generation's sweep
};

// A worker connection of a sweep as the master last saw it (schema 8).
struct WorkerRecord {
  std::string worker;  // host:pid, or host:pid#k
  bool own = false;    // one of the master's own workers
  std::string state;   // waiting (no Ready yet), ready, drained, barred, left
  int threads = 1;
  int leases = 0;
  int64_t results = 0;  // accepted from this connection
  std::string joined_at, seen_at;  // set by the ledger
  std::optional<std::string> left_at;
  bool quarantined = false;  // read: verification quarantined it in this sweep
};

enum class CommitOutcome { kAccepted, kDuplicate, kUnknownJob };

struct LedgerStats {
  int64_t individuals = 0;
  int64_t evaluations = 0;
  int64_t result_workers = 0;  // distinct workers among the stored results this sweep evaluated itself       // results accepted (evaluations actually used)
  int64_t results_reused = 0;    // individuals whose genes were already evaluated
  int64_t requeues = 0;          // leases lost and requeued
  int64_t duplicates = 0;        // late or repeated results ignored
  int64_t rejected = 0;          // malformed results (NaN fitness, ...)
  int64_t quarantined = 0;       // jobs given up on
  int64_t pending = 0, leased = 0, done = 0;
  // misbehaving workers (docs/guarantees.md): leases that passed their
  // deadline, evaluations a worker reported past its time limit, episodes of
  // a worker drained (no new job until it answers), workers barred for bad
  // results
  int64_t lease_expiries = 0;
  int64_t timeouts = 0;
  int64_t workers_drained = 0;
  int64_t workers_barred = 0;
  int64_t workers_refused = 0;   // Hellos refused for other physics
  // worker connections (schema 8's workers): every one the sweep had, and
  // those open now (as the master last wrote; a killed master's stay open)
  int64_t workers_seen = 0;
  int64_t workers_connected = 0;
  // verification (schema 5): results reproduced bit for bit by another
  // worker; verifications where the results differed (mismatch or
  // unresolved); results no other worker could check; results of
  // quarantined workers run again; stored results replaced; workers
  // quarantined
  int64_t verified = 0;
  int64_t verification_mismatches = 0;
  int64_t unresolved = 0;  // of the mismatches: results that differed and no third worker settled
  int64_t unverified = 0;
  int64_t reruns = 0;
  int64_t results_corrected = 0;
  int64_t workers_quarantined = 0;
  // results taken from another sweep of the database (schema 6, event 'reused')
  int64_t reused_across_sweeps = 0;
  // rewinds after a corrected result (schema 7): how many, the generations
  // bred again, and the evaluations of the discarded ones
  int64_t rebreeds = 0;
  int64_t rebred_generations = 0;
  int64_t discarded_evaluations = 0;
};

// A result another sweep committed for a job with the same key
// (FindReusableResult).
struct ReusableResult {
  EvaluationRecord result;      // job_id: the source job
  int64_t sweep_id = 0;         // the source sweep
  std::string sweep;            // its name
};

// --- read models for reports (additions to the lead's contract) ---

// One generation's summary, as in the v_generation_stats view. `best` and
// `mean` cover evaluated individuals (invalid ones count with their stored
// fitness, kInvalidFitness); empty while nothing is evaluated.
struct GenerationStatsRecord {
  int experiment = 0;
  int generation = 0;
  int64_t individuals = 0;
  int64_t evaluated = 0;
  int64_t valid = 0;
  std::optional<double> best;
  std::optional<double> mean;
  bool complete = false;        // no job of this generation is pending or leased
};

// The evaluations run for one generation of an experiment: its done jobs
// that this generation first needed (elites and repeats re-use earlier ones).
struct EvaluationCountRecord {
  int experiment = 0;
  int generation = 0;
  int64_t evaluations = 0;
};

// An experiment's best evaluated individual so far, as in the v_best view
// (ties go to the earliest generation, then the lowest index).
struct BestRecord {
  int experiment = 0;
  double fitness = 0;
  bool valid = false;
  std::vector<double> genes;
  int generation = 0;           // first generation in which it appeared
  int index = 0;
};

// One evaluated individual, as in the v_evaluated_individuals view.
struct EvaluatedIndividualRecord {
  int experiment = 0;
  std::string morphology;
  int task = 0;
  int replicate = 0;
  int generation = 0;
  int index = 0;
  std::vector<double> genes;
  double fitness = 0;
  bool valid = false;
  std::string optimizer;
  bool robust = false;          // fitness is the aggregate of K > 0 scenarios
  int64_t job_id = 0;           // shared by identical genes within the experiment (the elite cache)
};

// One job's result, for the per-scenario export and the panel.
struct ScenarioResultRecord {
  int experiment = 0;
  int draw = -1;
  int scenario = -1;
  int64_t panel_id = 0;
  int task = -1;
  std::vector<double> genes;
  JobState state = JobState::kPending;
  std::optional<double> fitness;  // set once done
  bool valid = false;
};

struct PanelRecord {
  int64_t id = 0;
  int64_t sweep_id = 0;
  uint64_t seed = 0;
  int scenarios = 0;
  std::string tasks;            // "own" | "all"
  std::string perturbation;     // canonical ranges
  bool finished = false;
};

class Ledger {
 public:
  // kMaster creates the file (mode 0600) if missing, migrates, takes the
  // writer lock and fails with a clear message if another master holds it
  // (Busy). kReadOnly never writes and fails if the file is missing
  // (NotFound). A file SQLite cannot read is Corruption; an SQLite file that
  // is not a ledger, or has another schema version, InvalidArgument; a disk
  // or permission failure IOError.
  static StatusOr<std::unique_ptr<Ledger>> Open(const std::string& path, OpenMode mode);
  ~Ledger();
  Ledger(const Ledger&) = delete;
  Ledger& operator=(const Ledger&) = delete;

  // --- sweeps and experiments (master) ---
  StatusOr<std::optional<SweepRecord>> FindSweep(std::string_view name);
  StatusOr<int64_t> CreateSweep(const SweepRecord& sweep, const std::vector<ExperimentRecord>& experiments);
  Status MarkSweepFinished(int64_t sweep_id);

  // Grows a stored sweep (docs/usage.md, "Extending a sweep"), in one
  // transaction: stored experiment `i` becomes experiment `new_index[i]`
  // (its generations, jobs and individuals move with it; nothing else
  // changes), `added` are created, the sweep's file and hash become
  // `config_text` and `config_hash`, the sweep is unfinished again, and with
  // `reopen` so is every experiment (more generations to run). Errors:
  // InvalidArgument when `new_index` does not cover the stored experiments
  // or collides; a failed write leaves the ledger as it was.
  Status ExtendSweep(int64_t sweep_id, const std::string& config_text, const std::string& config_hash,
                     const std::vector<int>& new_index, const std::vector<ExperimentRecord>& added, bool reopen);
  Status MarkExperimentFinished(int64_t sweep_id, int experiment);

  // Stores one generation's population and creates jobs for the genes that
  // this experiment has never evaluated nor queued; individuals with known
  // genes point at the existing job (the elite cache). Fills job_id in
  // `individuals`. Idempotent: a generation that already exists is left as is.
  // Errors: NotFound without the experiment; InvalidArgument for a wrong
  // gene count, a duplicate index, or a population other than the stored one.
  // With `scenarios` = K > 0, each individual gets K jobs of this
  // generation's draws instead (shared only within the generation).
  Status InsertGeneration(int64_t sweep_id, int experiment, int generation,
                          std::vector<IndividualRecord>& individuals, int scenarios = 0);
  // The [robustness] aggregate of an individual's K scenarios, stored once
  // its generation is complete (idempotent: the same values again are ok).
  Status RecordRobustFitness(int64_t sweep_id, int experiment, int generation, int index, double fitness,
                             bool valid, int scenarios);
  // Every scenario job of the sweep (training and panel) with its result,
  // ordered by experiment, draw, genes, scenario.
  StatusOr<std::vector<ScenarioResultRecord>> ScenarioResults(int64_t sweep_id);

  // --- panels (ercs-master panel) ---
  // The panel with these settings, created if new.
  StatusOr<PanelRecord> FindOrCreatePanel(int64_t sweep_id, uint64_t seed, int scenarios, std::string_view tasks,
                                          std::string_view perturbation);
  StatusOr<std::vector<PanelRecord>> Panels(int64_t sweep_id);
  // Creates the panel's jobs that do not exist yet (idempotent).
  StatusOr<int64_t> EnsureJob(int64_t sweep_id, int experiment, const std::vector<double>& genes,
                              const JobSlot& slot);
  Status MarkPanelFinished(int64_t panel_id);

  // --- jobs (master) ---
  Status RecordLease(int64_t job_id, int attempt, std::string_view worker, double expiry);
  // Lease lost: back to pending (attempts kept). When `worker_died` and the
  // job has now died `max_deaths` times, it is quarantined with `reason`.
  // Returns the job's new state.
  StatusOr<JobState> ReleaseJob(int64_t job_id, std::string_view reason, bool worker_died, int max_deaths = 3);
  Status QuarantineJob(int64_t job_id, std::string_view reason);
  // Stores the result and marks the job done, in one transaction; a result for
  // a job already done is counted as a duplicate and not stored again.
  StatusOr<CommitOutcome> CommitResult(const EvaluationRecord& result);
  Status CountRejected(int64_t job_id, std::string_view reason);
  // An event about a worker, not a job ("worker_drained", "worker_barred",
  // "worker_refused", "mixed_physics").
  Status RecordWorkerEvent(int64_t sweep_id, std::string_view kind, std::string_view detail);
  // The workers connected now (`present`: worker, own, state, threads,
  // leases, results), about once a second: each row is added or updated and
  // seen now; every other open row of the sweep is closed (left when last
  // seen). An empty `present` closes them all (the master stops).
  Status RecordWorkers(int64_t sweep_id, const std::vector<WorkerRecord>& present);
  // Every worker connection the sweep has had, by join time, each marked
  // if verification quarantined it.
  StatusOr<std::vector<WorkerRecord>> Workers(int64_t sweep_id);
  // --- verification (master) ---
  Status RecordVerification(int64_t sweep_id, const VerificationRecord& record);
  // Rewrites the stored result of a done job with one another worker
  // reproduced (NotFound without a stored result).
  Status ReplaceEvaluation(const EvaluationRecord& result);
  // A worker (host:pid) whose result another could not reproduce; idempotent.
  Status QuarantineWorker(int64_t sweep_id, std::string_view worker, std::string_view reason);
  StatusOr<std::vector<std::string>> QuarantinedWorkers(int64_t sweep_id);
  StatusOr<std::vector<VerificationRecord>> Verifications(int64_t sweep_id);
  // Deletes generations kept_through+1.. of `experiment` with the jobs they
  // first needed (and those jobs' results and verifications; their events
  // keep their text, without the job), marks the experiment unfinished at
  // generation kept_through, and records the rewind, all in one transaction.
  // The board then breeds generation kept_through+1 again.
  StatusOr<RebreedRecord> RewindExperiment(int64_t sweep_id, int experiment, int kept_through, int64_t cause_job,
                                           std::string_view detail);
  StatusOr<std::vector<RebreedRecord>> Rebreeds(int64_t sweep_id);
  // The bodies of one outer generation, its sweep `sweep_id` (replaces what
  // a previous run stored for it: the same bodies, bred again identically).
  Status RecordBodies(int64_t sweep_id, const std::vector<BodyRecord>& bodies);
  // Every body of the search `search` ("": of every search), by generation and index.
  StatusOr<std::vector<BodyRecord>> Bodies(std::string_view search);
  // --- physics fingerprints (master) ---
  // The id of `fingerprint` in the physics table, added if new.
  StatusOr<int64_t> PhysicsId(std::string_view fingerprint);
  // The sweep's fingerprint (set by its first worker), if any.
  StatusOr<std::optional<std::string>> SweepPhysics(int64_t sweep_id);
  Status SetSweepPhysics(int64_t sweep_id, int64_t physics_id);
  // The sweep admitted a worker with other physics (--allow-mixed-physics).
  Status MarkMixedPhysics(int64_t sweep_id);
  // --- results reused across sweeps (schema 6, master/job_key.h) ---
  // Stores job keys ("" : never reused nor a source).
  Status SetJobKeys(const std::vector<std::pair<int64_t, std::string>>& keys);
  // The lowest-id done job with key `key` in a sweep other than `sweep_id`
  // whose evaluation ran under physics `physics_id` and whose worker is not
  // quarantined in its own sweep, with that evaluation; nullopt if none.
  StatusOr<std::optional<ReusableResult>> FindReusableResult(std::string_view key, int64_t sweep_id,
                                                             int64_t physics_id);
  // Per sweep other than `sweep_id` (0: none excluded), its done jobs that
  // have a key: what a sweep of this database could reuse at most. By name.
  StatusOr<std::vector<std::pair<std::string, int64_t>>> KeyedResults(int64_t sweep_id);
  // Commits `result` (a copy of a source's, for job result.job_id) as
  // CommitResult does, with a 'reused' event carrying `detail`.
  StatusOr<CommitOutcome> CommitReusedResult(const EvaluationRecord& result, std::string_view detail);
  // At master start: every leased job goes back to pending (no worker holds
  // it any more); returns how many.
  StatusOr<int> RequeueAllLeased(int64_t sweep_id);

  // --- batches (master) ---
  // Groups every mutating call until CommitBatch into one transaction: one
  // fsync for all of them. Nothing of a batch is durable before CommitBatch
  // returns ok; if any call in it failed, CommitBatch rolls the whole batch
  // back and fails. Reads inside a batch see its writes.
  Status BeginBatch();
  Status CommitBatch();
  // Drops an open batch (nothing of it is stored); no-op without one.
  void RollbackBatch();
  bool InBatch() const;

  // --- reading (master on resume, query tool) ---
  StatusOr<std::vector<SweepRecord>> Sweeps();
  StatusOr<std::vector<ExperimentRecord>> Experiments(int64_t sweep_id);
  StatusOr<std::vector<IndividualRecord>> Individuals(int64_t sweep_id, int experiment, int generation);
  StatusOr<std::vector<JobRecord>> Jobs(int64_t sweep_id, std::optional<JobState> state = std::nullopt);
  StatusOr<std::optional<EvaluationRecord>> Evaluation(int64_t job_id);
  StatusOr<LedgerStats> Stats(int64_t sweep_id);
  // SQLite's full integrity check (every page, and every index against its
  // table: a flipped byte in an indexed value is found); Corruption naming
  // the first problems. Linear in the file: seconds per 100 MB.
  Status CheckIntegrity();

  // --- additions: reports (query tool) and test hooks ---
  // Per-generation best/mean of one experiment, oldest generation first.
  StatusOr<std::vector<GenerationStatsRecord>> GenerationStats(int64_t sweep_id, int experiment);
  // One row per experiment that has at least one evaluated individual.
  StatusOr<std::vector<BestRecord>> BestPerExperiment(int64_t sweep_id);
  // Per experiment and generation, ordered so; generations without any left out.
  StatusOr<std::vector<EvaluationCountRecord>> EvaluationCounts(int64_t sweep_id);
  // Per experiment and generation, the best valid fitness (an individual of
  // K > 0 scenarios: its aggregate), ordered so; one query for the sweep.
  StatusOr<std::vector<GenerationStatsRecord>> GenerationBests(int64_t sweep_id);
  // Evaluations committed per 10 s of wall clock (UTC "YYYY-MM-DDTHH:MM:S0"),
  // oldest first, at most the last `buckets`.
  StatusOr<std::vector<std::pair<std::string, int64_t>>> EvaluationTimeline(int64_t sweep_id, int buckets);
  // SQLite's PRAGMA data_version: changes when another connection commits
  // (a reader's cache key).
  StatusOr<int64_t> DataVersion();
  // Calls `fn` for every evaluated individual ordered by experiment,
  // generation, index; stops at (and returns) the first non-ok Status.
  Status ForEachEvaluatedIndividual(int64_t sweep_id,
                                    const std::function<Status(const EvaluatedIndividualRecord&)>& fn);
  // Runs raw SQL on this connection (e.g. "PRAGMA max_page_count = 10" to
  // simulate a full disk). Tests only.
  Status ExecuteForTesting(const std::string& sql);
  // The first column of the first row of `sql` on this connection, as text
  // (e.g. "PRAGMA synchronous", a per-connection setting). Tests only.
  StatusOr<std::string> QueryTextForTesting(const std::string& sql);

  struct Impl;

 private:
  explicit Ledger(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace ercs
