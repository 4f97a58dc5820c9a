// SweepBoard driven directly, with no broker and no sockets, over a real
// ledger in a temporary folder: the elite cache, resuming from the ledger,
// quarantine after three strikes, and a batch that fails.
//
// Results are made up here: a job's fitness is a fixed function of its genes,
// so two runs of the same sweep that see the same genes breed the same next
// generation whatever happened in between (crashes, resumes, retries).
#include "master/sweep_board.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/eval_limit.h"
#include "common/fitness.h"
#include "common/status.h"
#include "db/ledger.h"

namespace ercs {
namespace {

// --- The board's fallible calls, with the worker name and reason fixed. ---

Status CommitResult(SweepBoard& board, const JobResult& result, ResultDisposition* disposition) {
  StatusOr<ResultDisposition> d = board.CommitResult(result, "host:1");
  if (!d.ok()) return d.status();
  *disposition = *d;
  return OkStatus();
}

Status ReleaseJob(SweepBoard& board, const Job& job, bool worker_died) {
  return board.ReleaseJob(job.id, job.attempt, "test", worker_died);
}

Status BeginBatch(SweepBoard& board) { return board.BeginBatch(); }

Status CommitBatch(SweepBoard& board) { return board.CommitBatch(); }

std::optional<Job> LeaseJob(SweepBoard& board, const JobChoice& choice = {}) {
  StatusOr<std::optional<Job>> job = board.LeaseJob("host:1", 1000, choice);
  EXPECT_TRUE(job.ok()) << job.status().ToString();
  return job.ok() ? *job : std::nullopt;
}

// --- The sweep and its made-up evaluations. ---------------------------------

// One experiment (snake-0, rotation), `population` chromosomes, two copies
// of the best kept unmutated each generation.
std::string SweepText(int generations, int population, const std::string& name = "unit") {
  return "name = \"" + name + "\"\nseed = 11\nmorphologies = [\"snake-0\"]\ntasks = [\"rotation\"]\nreplicates = 1\n"
         "\n[ga]\npopulation = " +
         std::to_string(population) + "\ngenerations = " + std::to_string(generations) + "\nelitism = 2\n"
         // only the champion is verified (sweep_board_verification_test.cc
         // covers the rest)
         "\n[verification]\nfraction = 0\n";
}

std::vector<double> GenesOf(const Job& job) { return job.genes; }

// Positive and different for different genes, and in [1, 9): inside what
// every task can score at the default settings (FitnessBounds), which the
// board checks.
double FitnessOf(const std::vector<double>& genes) {
  double f = 0;
  for (size_t i = 0; i < genes.size(); ++i) f += (i + 1) * genes[i] * genes[i];
  return 1 + 8 * f / (1 + f);
}

JobResult ResultFor(const Job& job, bool valid = true) {
  JobResult r;
  r.job_id = job.id;
  r.attempt = job.attempt;
  r.fitness = valid ? FitnessOf(GenesOf(job)) : kInvalidFitness;
  r.valid = valid;
  r.energy = 1;
  r.steps = static_cast<uint64_t>(ExpectedSteps(static_cast<Task>(job.task), job.simulation));
  r.wall_s = 0.01;
  return r;
}

// A ledger file and the board on it; either can be closed and reopened.
class BoardRun {
 public:
  BoardRun(std::filesystem::path db, int generations, int population = 4, const std::string& name = "unit")
      : db_(std::move(db)) {
    auto sweep = ResolveSweep(SweepText(generations, population, name), "unit.toml", [](const std::string& path) -> StatusOr<std::string> {
      return Status::NotFound("no files here: " + path);
    });
    EXPECT_TRUE(sweep.ok()) << sweep.status().message();
    if (sweep.ok()) sweep_ = std::move(sweep).value();
  }
  ~BoardRun() { Close(); }

  // Opens the ledger and the board (resuming what the file holds).
  ::testing::AssertionResult Open() {
    auto ledger = Ledger::Open(db_.string(), OpenMode::kMaster);
    if (!ledger.ok()) return ::testing::AssertionFailure() << ledger.status().message();
    ledger_ = std::move(ledger).value();
    return OpenBoard();
  }
  // A new board on the open ledger, as a restarted master would make.
  ::testing::AssertionResult OpenBoard() {
    board_.reset();
    auto board = SweepBoard::Open(*ledger_, sweep_);
    if (!board.ok()) return ::testing::AssertionFailure() << board.status().message();
    board_ = std::move(board).value();
    return ::testing::AssertionSuccess();
  }
  void Close() {
    board_.reset();
    ledger_.reset();
  }

  SweepBoard& board() { return *board_; }
  Ledger& ledger() { return *ledger_; }

  // Leases every job the board has ready now.
  std::vector<Job> LeaseAll() {
    std::vector<Job> jobs;
    while (std::optional<Job> job = LeaseJob(*board_)) jobs.push_back(*job);
    return jobs;
  }

  // Commits a made-up result for `job`, expecting it accepted.
  void Answer(const Job& job, bool valid = true) {
    ResultDisposition d = ResultDisposition::kUnknown;
    ASSERT_TRUE(CommitResult(*board_, ResultFor(job, valid), &d).ok());
    EXPECT_EQ(d, ResultDisposition::kAccepted) << "job " << job.id;
  }

  // A second worker re-runs what waits for one (the experiments' champions,
  // verified before they finish); not counted as leases. False if none.
  bool VerifyChampions() {
    bool any = false;
    for (;;) {
      StatusOr<std::optional<Job>> job = board_->LeaseJob("host:2", 1000, {});
      EXPECT_TRUE(job.ok()) << job.status().ToString();
      if (!job.ok() || !job->has_value()) return any;
      StatusOr<ResultDisposition> d = board_->CommitResult(ResultFor(**job), "host:2");
      EXPECT_TRUE(d.ok() && *d == ResultDisposition::kAccepted);
      any = true;
    }
  }

  // Answers every job until the sweep is finished; returns the job ids
  // leased, in order (a job leased twice appears twice).
  std::vector<uint64_t> Finish() {
    std::vector<uint64_t> leased;
    for (int round = 0; round < 100 && !board_->Finished(); ++round) {
      const std::vector<Job> jobs = LeaseAll();
      if (jobs.empty() && VerifyChampions()) continue;
      EXPECT_FALSE(jobs.empty()) << "nothing to lease in an unfinished sweep";
      if (jobs.empty()) break;
      for (const Job& job : jobs) {
        leased.push_back(job.id);
        Answer(job);
      }
    }
    EXPECT_TRUE(board_->Finished());
    return leased;
  }

  std::vector<IndividualRecord> Generation(int generation) {
    auto individuals = ledger_->Individuals(board_->sweep_id(), 0, generation);
    EXPECT_TRUE(individuals.ok()) << individuals.status().message();
    return individuals.ok() ? *individuals : std::vector<IndividualRecord>{};
  }
  std::vector<std::vector<double>> GenesOfGeneration(int generation) {
    std::vector<std::vector<double>> genes;
    for (const IndividualRecord& r : Generation(generation)) genes.push_back(r.genes);
    return genes;
  }
  std::map<int64_t, JobRecord> Jobs() {
    std::map<int64_t, JobRecord> by_id;
    auto jobs = ledger_->Jobs(board_->sweep_id());
    EXPECT_TRUE(jobs.ok()) << jobs.status().message();
    if (jobs.ok())
      for (const JobRecord& j : *jobs) by_id[j.id] = j;
    return by_id;
  }
  LedgerStats Stats() {
    auto stats = ledger_->Stats(board_->sweep_id());
    EXPECT_TRUE(stats.ok()) << stats.status().message();
    return stats.ok() ? *stats : LedgerStats{};
  }

 private:
  std::filesystem::path db_;
  ResolvedSweep sweep_;
  std::unique_ptr<Ledger> ledger_;
  std::unique_ptr<SweepBoard> board_;
};

class SweepBoardUnitTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (std::filesystem::temp_directory_path() / "ercs-board-unit-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // An undisturbed run of the same sweep in its own file: what every
  // disturbed run must end up with.
  std::vector<std::vector<std::vector<double>>> ReferenceGenerations(int generations, int population = 4) {
    BoardRun reference(dir_ / "reference.db", generations, population);
    EXPECT_TRUE(reference.Open());
    reference.Finish();
    std::vector<std::vector<std::vector<double>>> all;
    for (int g = 0; g < generations; ++g) all.push_back(reference.GenesOfGeneration(g));
    return all;
  }

  std::filesystem::path dir_;
};

// --- The elite cache. ---------------------------------------------------------

TEST_F(SweepBoardUnitTest, EliteInALaterGenerationReusesItsJobAndIsNotEvaluatedAgain) {
  BoardRun run(dir_ / "sweep.db", 3);
  ASSERT_TRUE(run.Open());
  const std::vector<Job> first = run.LeaseAll();
  ASSERT_EQ(first.size(), 4u);
  for (const Job& job : first) run.Answer(job);

  // Generation 1 exists now: its two elites are the best of generation 0 and
  // point at that chromosome's job, which is done, so only the bred two are
  // new jobs.
  uint64_t best = first[0].id;
  double best_fitness = FitnessOf(GenesOf(first[0]));
  for (const Job& job : first) {
    if (FitnessOf(GenesOf(job)) > best_fitness) {
      best = job.id;
      best_fitness = FitnessOf(GenesOf(job));
    }
  }
  int elites = 0;
  for (const IndividualRecord& r : run.Generation(1)) {
    if (r.origin != static_cast<int>(Origin::kElite)) continue;
    ++elites;
    EXPECT_EQ(static_cast<uint64_t>(r.job_id), best);
  }
  EXPECT_EQ(elites, 2);
  const std::vector<Job> second = run.LeaseAll();
  EXPECT_LE(second.size(), 2u);
  EXPECT_FALSE(second.empty());
  for (const Job& job : second) EXPECT_NE(job.id, best);

  for (const Job& job : second) run.Answer(job);
  std::vector<uint64_t> leased;
  for (const Job& job : first) leased.push_back(job.id);
  for (const Job& job : second) leased.push_back(job.id);
  for (uint64_t id : run.Finish()) leased.push_back(id);

  // Every job leased once; every accepted result a distinct job; the reuses
  // counted.
  const std::set<uint64_t> distinct(leased.begin(), leased.end());
  EXPECT_EQ(distinct.size(), leased.size());
  const LedgerStats stats = run.Stats();
  EXPECT_EQ(stats.evaluations, static_cast<int64_t>(leased.size()));
  EXPECT_EQ(stats.duplicates, 0);
  EXPECT_EQ(stats.individuals, 12);
  EXPECT_GE(stats.results_reused, 4);  // two elites in each of generations 1 and 2
  EXPECT_EQ(stats.evaluations + stats.results_reused, stats.individuals);
}

TEST_F(SweepBoardUnitTest, SeedGenesAreGenerationZerosFirstChromosomeAndAWrongCountIsRefused) {
  const auto no_files = [](const std::string& path) -> StatusOr<std::string> {
    return Status::NotFound("no files here: " + path);
  };
  const std::string seeded = SweepText(2, 4) +
                             "\n[[seed_genes]]\nmorphology = \"snake-0\"\ntask = \"rotation\"\n"
                             "genes = [0.125, 0.25, 0.5, 0.75]\n";
  auto sweep = ResolveSweep(seeded, "unit.toml", no_files);
  ASSERT_TRUE(sweep.ok()) << sweep.status().message();
  auto plain = ResolveSweep(SweepText(2, 4), "unit.toml", no_files);
  ASSERT_TRUE(plain.ok());
  EXPECT_NE(sweep->settings_hash, plain->settings_hash);  // the seed is part of what the results depend on
  auto ledger = Ledger::Open((dir_ / "seeded.db").string(), OpenMode::kMaster);
  ASSERT_TRUE(ledger.ok()) << ledger.status().message();
  auto board = SweepBoard::Open(**ledger, *sweep);
  ASSERT_TRUE(board.ok()) << board.status().message();
  std::optional<Job> first = LeaseJob(**board);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->genes, (std::vector<double>{0.125, 0.25, 0.5, 0.75}));

  const std::string wrong = SweepText(2, 4) +
                            "\n[[seed_genes]]\nmorphology = \"snake-0\"\ntask = \"rotation\"\ngenes = [0.5, 0.5]\n";
  auto refused = ResolveSweep(wrong, "unit.toml", no_files);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().message(),
            "unit.toml: seed_genes of morphology 'snake-0' at rotation has 2 genes, but the morphology has 4");
}

// --- Resuming from the ledger. ---------------------------------------------------

TEST_F(SweepBoardUnitTest, ReopenedMidGenerationContinuesWithTheSamePendingJobsAndNextGeneration) {
  const auto reference = ReferenceGenerations(3, 6);
  ASSERT_EQ(reference.size(), 3u);

  BoardRun run(dir_ / "sweep.db", 3, 6);
  ASSERT_TRUE(run.Open());
  EXPECT_FALSE(run.board().resumed());
  for (const Job& job : run.LeaseAll()) run.Answer(job);  // generation 0
  // Generation 1, half done: one answered, one leased (its worker is gone
  // with the master), the rest pending.
  const std::optional<Job> answered = LeaseJob(run.board());
  const std::optional<Job> in_flight = LeaseJob(run.board());
  ASSERT_TRUE(answered && in_flight);
  run.Answer(*answered);
  std::set<uint64_t> open = {in_flight->id};
  for (const auto& [id, job] : run.Jobs())
    if (job.state == JobState::kPending) open.insert(static_cast<uint64_t>(id));
  ASSERT_GE(open.size(), 2u) << "nothing left pending in generation 1: the test needs a larger population";
  const SweepProgress before = run.board().Progress();
  run.Close();

  ASSERT_TRUE(run.Open());
  EXPECT_TRUE(run.board().resumed());
  const SweepProgress after = run.board().Progress();
  EXPECT_EQ(after.jobs_total, before.jobs_total);
  EXPECT_EQ(after.jobs_done, before.jobs_done);
  EXPECT_EQ(after.mean_generation, 1);
  EXPECT_FALSE(run.board().Finished());

  // Exactly the open jobs come back, the interrupted one on its second attempt.
  const std::vector<Job> resumed = run.LeaseAll();
  std::set<uint64_t> ids;
  for (const Job& job : resumed) {
    EXPECT_TRUE(ids.insert(job.id).second) << "job " << job.id << " leased twice";
    EXPECT_EQ(job.attempt, job.id == in_flight->id ? 2u : 1u) << "job " << job.id;
  }
  EXPECT_EQ(ids, open);
  for (const Job& job : resumed) run.Answer(job);
  run.Finish();

  for (int g = 0; g < 3; ++g) EXPECT_EQ(run.GenesOfGeneration(g), reference[g]) << "generation " << g;
  EXPECT_EQ(run.Stats().duplicates, 0);
}

TEST_F(SweepBoardUnitTest, ReopenedBetweenGenerationsStoresNothingTwice) {
  BoardRun run(dir_ / "sweep.db", 2);
  ASSERT_TRUE(run.Open());
  for (const Job& job : run.LeaseAll()) run.Answer(job);
  const LedgerStats before = run.Stats();
  run.Close();
  ASSERT_TRUE(run.Open());
  const LedgerStats after = run.Stats();
  EXPECT_EQ(after.individuals, before.individuals);
  EXPECT_EQ(after.pending, before.pending);
  EXPECT_EQ(after.evaluations, before.evaluations);
}

// --- Quarantine. --------------------------------------------------------------

TEST_F(SweepBoardUnitTest, JobStruckThreeTimesIsQuarantinedCountsAsInvalidAndTheSweepGoesOn) {
  // The same sweep where that chromosome was simply evaluated as invalid:
  // breeding must treat a quarantined job exactly like that.
  std::vector<std::vector<double>> invalid_next;
  std::vector<double> poison;
  {
    BoardRun invalid(dir_ / "invalid.db", 2);
    ASSERT_TRUE(invalid.Open());
    const std::vector<Job> jobs = invalid.LeaseAll();
    ASSERT_EQ(jobs.size(), 4u);
    poison = GenesOf(jobs[1]);
    for (const Job& job : jobs) invalid.Answer(job, /*valid=*/job.id != jobs[1].id);
    invalid_next = invalid.GenesOfGeneration(1);
    ASSERT_EQ(invalid_next.size(), 4u);
  }

  BoardRun run(dir_ / "sweep.db", 2);
  ASSERT_TRUE(run.Open());
  std::vector<Job> jobs = run.LeaseAll();
  ASSERT_EQ(jobs.size(), 4u);
  ASSERT_EQ(GenesOf(jobs[1]), poison);
  const uint64_t struck = jobs[1].id;
  for (const Job& job : jobs)
    if (job.id != struck) run.Answer(job);

  // A lost lease that was not a death does not count.
  ASSERT_TRUE(ReleaseJob(run.board(), jobs[1], /*worker_died=*/false).ok());
  for (int strike = 1; strike <= 3; ++strike) {
    const std::optional<Job> again = LeaseJob(run.board(), {struck});
    ASSERT_TRUE(again) << "strike " << strike << ": job " << struck << " is not pending";
    EXPECT_EQ(again->attempt, static_cast<uint32_t>(strike + 1));
    ASSERT_TRUE(ReleaseJob(run.board(), *again, /*worker_died=*/true).ok());
  }

  const JobRecord record = run.Jobs().at(static_cast<int64_t>(struck));
  EXPECT_EQ(record.state, JobState::kQuarantined);
  EXPECT_EQ(record.deaths, 3);
  EXPECT_FALSE(LeaseJob(run.board(), {struck}));
  EXPECT_EQ(run.Stats().quarantined, 1);
  EXPECT_EQ(run.board().Progress().jobs_done, 4);

  // The generation is complete without it: generation 1 exists, bred as if
  // the chromosome were invalid, and the sweep runs to its end.
  EXPECT_EQ(run.GenesOfGeneration(1), invalid_next);
  const std::vector<uint64_t> rest = run.Finish();
  EXPECT_FALSE(rest.empty());
  for (uint64_t id : rest) EXPECT_NE(id, struck);
}

TEST_F(SweepBoardUnitTest, WorkerReportedFailureQuarantinesAtOnce) {
  BoardRun run(dir_ / "sweep.db", 1);
  ASSERT_TRUE(run.Open());
  const std::vector<Job> jobs = run.LeaseAll();
  ASSERT_EQ(jobs.size(), 4u);
  ASSERT_TRUE(run.board().FailJob(jobs[0].id, jobs[0].attempt, "cannot build the body").ok());
  EXPECT_EQ(run.Jobs().at(static_cast<int64_t>(jobs[0].id)).state, JobState::kQuarantined);
  for (size_t i = 1; i < jobs.size(); ++i) run.Answer(jobs[i]);
  // the champion waits for a second worker's check, then the sweep is done
  EXPECT_FALSE(run.board().Finished());
  EXPECT_TRUE(run.VerifyChampions());
  EXPECT_TRUE(run.board().Finished());
}

// --- A batch that fails. --------------------------------------------------------

// An injected failure (a temporary trigger on the ledger's connection, so the
// file keeps no trace of it) makes one write of the batch fail.
void FailEvaluationOf(BoardRun& run, uint64_t job_id) {
  ASSERT_TRUE(run.ledger()
                  .ExecuteForTesting("CREATE TEMP TRIGGER fail_commit BEFORE INSERT ON main.evaluations WHEN NEW.job_id = " +
                                     std::to_string(job_id) + " BEGIN SELECT RAISE(ABORT, 'injected failure'); END")
                  .ok());
}
void HealLedger(BoardRun& run) { ASSERT_TRUE(run.ledger().ExecuteForTesting("DROP TRIGGER temp.fail_commit").ok()); }

TEST_F(SweepBoardUnitTest, FailedBatchLeavesNothingInTheLedgerAndARestartedBoardCarriesOn) {
  const auto reference = ReferenceGenerations(2);
  BoardRun run(dir_ / "sweep.db", 2);
  ASSERT_TRUE(run.Open());
  std::vector<Job> jobs;
  for (int i = 0; i < 2; ++i) jobs.push_back(*LeaseJob(run.board()));
  run.Answer(jobs[0]);  // outside a batch: durable now
  const std::map<int64_t, JobRecord> before = run.Jobs();
  const LedgerStats stats_before = run.Stats();

  // One batch: a lease, an accepted result, then a result that cannot be
  // stored.
  FailEvaluationOf(run, jobs[1].id);
  ASSERT_TRUE(BeginBatch(run.board()).ok());
  const std::optional<Job> leased_in_batch = LeaseJob(run.board());
  ASSERT_TRUE(leased_in_batch);
  ResultDisposition d = ResultDisposition::kUnknown;
  ASSERT_TRUE(CommitResult(run.board(), ResultFor(*leased_in_batch), &d).ok());
  Status failed = CommitResult(run.board(), ResultFor(jobs[1]), &d);
  if (failed.ok()) failed = CommitBatch(run.board());
  EXPECT_FALSE(failed.ok());
  EXPECT_NE(failed.message().find("injected failure"), std::string::npos) << failed.message();
  EXPECT_FALSE(run.ledger().InBatch());

  // Nothing of the batch is stored: the lease and both results are gone.
  HealLedger(run);
  const std::map<int64_t, JobRecord> after = run.Jobs();
  ASSERT_EQ(after.size(), before.size());
  for (const auto& [id, job] : before) {
    EXPECT_EQ(after.at(id).state, job.state) << "job " << id;
    EXPECT_EQ(after.at(id).attempts, job.attempts) << "job " << id;
  }
  const LedgerStats stats_after = run.Stats();
  EXPECT_EQ(stats_after.evaluations, stats_before.evaluations);
  EXPECT_EQ(stats_after.leased, stats_before.leased);
  auto lost = run.ledger().Evaluation(static_cast<int64_t>(leased_in_batch->id));
  ASSERT_TRUE(lost.ok());
  EXPECT_FALSE(lost->has_value());

  // The master stops on a failed batch; restarted on the same ledger, the
  // board finds every job that was not committed before the batch open
  // again and ends with the undisturbed run's generations.
  ASSERT_TRUE(run.OpenBoard());
  EXPECT_EQ(run.board().Progress().jobs_done, 1);
  const std::vector<Job> again = run.LeaseAll();
  std::set<uint64_t> open;
  for (const Job& job : again) open.insert(job.id);
  EXPECT_EQ(open.size(), 3u);
  EXPECT_EQ(open.count(jobs[0].id), 0u);
  EXPECT_EQ(open.count(jobs[1].id), 1u);
  EXPECT_EQ(open.count(leased_in_batch->id), 1u);
  for (const Job& job : again) run.Answer(job);
  run.Finish();
  EXPECT_EQ(run.GenesOfGeneration(1), reference[1]);
  EXPECT_EQ(run.Stats().duplicates, 0);
}

TEST_F(SweepBoardUnitTest, FailedBatchThatBredAGenerationStoresNoneOfIt) {
  const auto reference = ReferenceGenerations(2);
  BoardRun run(dir_ / "sweep.db", 2);
  ASSERT_TRUE(run.Open());
  const std::vector<Job> jobs = run.LeaseAll();
  ASSERT_EQ(jobs.size(), 4u);
  for (size_t i = 0; i + 1 < jobs.size(); ++i) run.Answer(jobs[i]);

  // The last result completes generation 0, so the batch also breeds and
  // stores generation 1; the insert of its first individual fails.
  ASSERT_TRUE(run.ledger()
                  .ExecuteForTesting("CREATE TEMP TRIGGER fail_commit BEFORE INSERT ON main.individuals "
                                     "WHEN NEW.generation = 1 BEGIN SELECT RAISE(ABORT, 'injected failure'); END")
                  .ok());
  ASSERT_TRUE(BeginBatch(run.board()).ok());
  ResultDisposition d = ResultDisposition::kUnknown;
  Status failed = CommitResult(run.board(), ResultFor(jobs[3]), &d);
  if (failed.ok()) failed = CommitBatch(run.board());
  EXPECT_FALSE(failed.ok());
  HealLedger(run);

  EXPECT_TRUE(run.Generation(1).empty());
  EXPECT_EQ(run.Stats().evaluations, 3);
  EXPECT_EQ(run.Jobs().size(), 4u);

  ASSERT_TRUE(run.OpenBoard());
  const std::vector<Job> again = run.LeaseAll();
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].id, jobs[3].id);
  run.Answer(again[0]);
  run.Finish();
  EXPECT_EQ(run.GenesOfGeneration(0), reference[0]);
  EXPECT_EQ(run.GenesOfGeneration(1), reference[1]);
}

// Results reused across sweeps: a second sweep of the same experiment in
// the database takes the first one's results for the jobs they share, once a
// worker of the same physics is admitted; a job with a test fault is
// evaluated and loses its key, so it never serves as a source.
TEST_F(SweepBoardUnitTest, ReusesAnotherSweepsResultsUnderTheSamePhysicsButNeverAFaultedJob) {
  const std::filesystem::path db = dir_ / "shared.db";
  std::vector<double> faulted;
  {
    BoardRun a(db, 2, 4, "a");
    ASSERT_TRUE(a.Open());
    ASSERT_EQ(*a.board().AdmitWorker("host:1", "physics p"), "");
    a.Finish();
    faulted = a.GenesOfGeneration(0)[1];
  }
  BoardRun b(db, 3, 4, "b");
  ASSERT_TRUE(b.Open());
  ASSERT_EQ(*b.board().AdmitWorker("host:1", "physics p"), "");
  b.board().SetFaultForTesting("crash", faulted);
  // generation 0 is A's but for the faulted job, which alone is leased
  std::vector<Job> jobs = b.LeaseAll();
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0].genes, faulted);
  EXPECT_EQ(jobs[0].fault, "crash");
  for (const auto& [id, j] : b.Jobs()) {
    if (j.genes == faulted) {
      EXPECT_EQ(j.job_key, std::string()) << "job " << id;
    }
  }
  b.Answer(jobs[0]);
  // generation 1 is A's too: the next jobs leased are generation 2's
  jobs = b.LeaseAll();
  ASSERT_FALSE(jobs.empty());
  for (const Job& job : jobs) EXPECT_EQ(b.Jobs().at(static_cast<int64_t>(job.id)).generation, 2);
  int64_t shared = 0;
  for (const auto& [id, j] : b.Jobs()) shared += j.generation < 2 ? 1 : 0;
  EXPECT_EQ(b.Stats().reused_across_sweeps, shared - 1);
  EXPECT_EQ(b.board().ReusedFrom().at("a"), shared - 1);
  EXPECT_EQ(b.board().Progress().reused, shared - 1);
}

// Sweep "a" (2 generations of 4) run to its end under "physics p": the
// source whose results the next sweep in `db` reuses.
void FinishSourceSweep(const std::filesystem::path& db) {
  BoardRun a(db, 2, 4, "a");
  ASSERT_TRUE(a.Open());
  ASSERT_EQ(*a.board().AdmitWorker("host:1", "physics p"), "");
  a.Finish();
}

// A sweep sharing thousands of jobs with another must not hold the broker
// for seconds: each batch reuses at most its cap, and the next goes on.
TEST_F(SweepBoardUnitTest, ReusesAtMostItsCapPerBatchAndTheNextBatchGoesOn) {
  const std::filesystem::path db = dir_ / "shared.db";
  ASSERT_NO_FATAL_FAILURE(FinishSourceSweep(db));
  BoardRun b(db, 3, 4, "b");
  ASSERT_TRUE(b.Open());
  ASSERT_EQ(*b.board().AdmitWorker("host:1", "physics p"), "");
  b.board().SetMaxReusesPerBatch(3);
  int batches = 0;
  std::optional<Job> job;
  while (!job) {
    const int64_t before = b.board().Progress().reused;
    ASSERT_TRUE(BeginBatch(b.board()).ok());
    job = LeaseJob(b.board());
    std::optional<Job> again = job ? std::nullopt : LeaseJob(b.board());  // the cap holds for the whole batch
    ASSERT_TRUE(CommitBatch(b.board()).ok());
    EXPECT_FALSE(again.has_value());
    EXPECT_LE(b.board().Progress().reused - before, 3);
    ASSERT_LT(++batches, 100) << "reuse never finished";
  }
  // generations 0 and 1 are A's, every job of them reused; the first lease is generation 2's
  EXPECT_EQ(b.Jobs().at(static_cast<int64_t>(job->id)).generation, 2);
  int64_t shared = 0;
  for (const auto& [id, j] : b.Jobs()) shared += j.generation < 2 ? 1 : 0;
  EXPECT_EQ(b.board().Progress().reused, shared);
  EXPECT_GE(batches, static_cast<int>((shared + 2) / 3));
}

TEST_F(SweepBoardUnitTest, ReusesNothingUnderOtherPhysicsOrWhenTurnedOff) {
  const std::filesystem::path db = dir_ / "shared.db";
  ASSERT_NO_FATAL_FAILURE(FinishSourceSweep(db));
  for (const bool other_physics : {true, false}) {
    BoardRun b(db, 2, 4, other_physics ? "b" : "c");
    ASSERT_TRUE(b.Open());
    ASSERT_EQ(*b.board().AdmitWorker("host:1", other_physics ? "physics q" : "physics p"), "");
    b.board().SetReuse(other_physics);
    EXPECT_EQ(b.LeaseAll().size(), b.Generation(0).size()) << other_physics;
    EXPECT_EQ(b.Stats().reused_across_sweeps, 0) << other_physics;
  }
}

TEST(ExpectedEvaluations, CountsGenerationZeroInFullAndLaterOnesWithoutTheirElites) {
  // the pilot's GA: 50 in generation 0, 30 in each of the 9 after it
  EXPECT_DOUBLE_EQ(ExpectedEvaluations(10, 50, 20), 320);
  EXPECT_DOUBLE_EQ(ExpectedEvaluations(1, 50, 20), 50);
  EXPECT_DOUBLE_EQ(ExpectedEvaluations(0.5, 50, 20), 25);
  EXPECT_DOUBLE_EQ(ExpectedEvaluations(2.5, 50, 20), 95);
  EXPECT_DOUBLE_EQ(ExpectedEvaluations(0, 50, 20), 0);
  // CMA-ES carries nothing: linear in the budget
  EXPECT_DOUBLE_EQ(ExpectedEvaluations(10, 50, 0), 500);
  // more elites than the population: no fresh evaluations after generation 0
  EXPECT_DOUBLE_EQ(ExpectedEvaluations(10, 4, 6), 4);
}

TEST_F(SweepBoardUnitTest, ProgressWeighsGenerationsByTheEvaluationsTheyCost) {
  // SweepText: population 4, elitism 2, 3 generations: 4 + 2 + 2 expected
  BoardRun run(dir_ / "sweep.db", 3, 4);
  ASSERT_TRUE(run.Open());
  EXPECT_DOUBLE_EQ(run.board().Progress().work_fraction, 0);
  for (const Job& job : run.LeaseAll()) run.Answer(job);  // generation 0
  const SweepProgress p = run.board().Progress();
  EXPECT_DOUBLE_EQ(p.mean_generation, 1);
  EXPECT_DOUBLE_EQ(p.work_fraction, 0.5);  // a third of the generations, half the work
}

TEST(CostWeightedFraction, WeighsEachExperimentByItsWallTimePerResult) {
  // a snake at 0.04 s per result half done, an insect at 0.56 s not started:
  // by evaluations half of it is done (0.25 of the whole), by cost 0.04 / 1.2
  EXPECT_DOUBLE_EQ(CostWeightedFraction({{5, 10, 0.2, 5}, {0, 10, 2.8, 5}}), 0.2 / 6.0);
  // no results yet: all weigh the same
  EXPECT_DOUBLE_EQ(CostWeightedFraction({{5, 10, 0, 0}, {0, 10, 0, 0}}), 0.25);
  // one without results weighs the mean of the others' (0.1 and 0.3: 0.2)
  EXPECT_DOUBLE_EQ(CostWeightedFraction({{10, 10, 1, 10}, {0, 10, 3, 10}, {10, 10, 0, 0}}), (1 + 2) / 6.0);
  EXPECT_DOUBLE_EQ(CostWeightedFraction({}), 1);
}

TEST(RemainingSeconds, ExtrapolatesFromThisRunsProgressNotFromWorkResumed) {
  // a fresh run: a quarter done in 100 s leaves 300 s
  EXPECT_DOUBLE_EQ(*RemainingSeconds(100, 0.0, 0.25), 300);
  // resumed at half done, 0.6 after 100 s: 0.1 per 100 s, 400 s left
  // (extrapolating from the whole 0.6 would say 66.7 s)
  EXPECT_DOUBLE_EQ(*RemainingSeconds(100, 0.5, 0.6), 400);
  EXPECT_DOUBLE_EQ(*RemainingSeconds(100, 0.5, 1.0), 0);
  // nothing to go on yet
  EXPECT_FALSE(RemainingSeconds(100, 0.5, 0.505).has_value());
  EXPECT_FALSE(RemainingSeconds(0.5, 0.0, 0.5).has_value());
}

}  // namespace
// The progress line's best is per task (metres and degrees are not one
// scale): the task's name, its best valid result and where it came from.
TEST_F(SweepBoardUnitTest, ProgressNamesTheBestResultPerTaskWithItsExperiment) {
  BoardRun run(dir_ / "sweep.db", 2, 4);
  ASSERT_TRUE(run.Open());
  EXPECT_TRUE(run.board().Progress().best.empty());
  double best = 0;
  for (const Job& job : run.LeaseAll()) {
    run.Answer(job);
    best = std::max(best, FitnessOf(GenesOf(job)));
  }
  const SweepProgress p = run.board().Progress();
  ASSERT_EQ(p.best.size(), 1u);
  EXPECT_EQ(p.best[0].task, "rotation");
  EXPECT_EQ(p.best[0].experiment, "snake-0/0");
  EXPECT_EQ(p.best[0].fitness, best);
}

}  // namespace ercs
