// Ledger: jobs, leases, results, batches and their durability.
#include "db/ledger.h"
#include "db/schema.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <bit>
#include <csignal>
#include <cmath>
#include <cstring>
#include <limits>

#include "tests/db/ledger_fixture.h"

namespace ercs {
namespace {

using testing::LedgerTest;

class LedgerJobsTest : public LedgerTest {
 protected:
  void SetUp() override {
    LedgerTest::SetUp();
    ledger_ = OpenMaster();
    ASSERT_NE(ledger_, nullptr);
    sweep_ = *ledger_->CreateSweep(Sweep(), Experiments());
    gen0_ = {Individual(0, {0.1, 0.2, 0.3, 0.4}), Individual(1, {0.5, 0.6, 0.7, 0.8})};
    ASSERT_TRUE(ledger_->InsertGeneration(sweep_, 0, 0, gen0_).ok());
    job_ = gen0_[0].job_id;
  }

  JobRecord Job(int64_t id) {
    auto jobs = ledger_->Jobs(sweep_);
    EXPECT_TRUE(jobs.ok()) << jobs.status().message();
    if (!jobs.ok()) return {};
    for (const JobRecord& j : *jobs) {
      if (j.id == id) return j;
    }
    ADD_FAILURE() << "no job " << id;
    return {};
  }

  std::unique_ptr<Ledger> ledger_;
  int64_t sweep_ = 0;
  std::vector<IndividualRecord> gen0_;
  int64_t job_ = 0;
};

TEST_F(LedgerJobsTest, RecordLeaseMarksJobLeased) {
  ASSERT_TRUE(ledger_->RecordLease(job_, 1, "host:7", 12.5).ok());
  JobRecord j = Job(job_);
  EXPECT_EQ(j.state, JobState::kLeased);
  EXPECT_EQ(j.attempts, 1);
  EXPECT_EQ(j.lease_worker, "host:7");
  EXPECT_EQ(j.lease_expiry, 12.5);
  EXPECT_EQ(ledger_->Jobs(sweep_, JobState::kLeased)->size(), 1u);
  EXPECT_EQ(ledger_->Jobs(sweep_, JobState::kPending)->size(), 1u);
  EXPECT_EQ(ledger_->RecordLease(999, 1, "host:7", 1).message(), "record lease of job 999: no job 999");
}

TEST_F(LedgerJobsTest, CommitResultStoresEvaluationAndMarksJobDone) {
  ASSERT_TRUE(ledger_->RecordLease(job_, 1, "host:42", 10).ok());
  EvaluationRecord r = Result(job_, 3.25);
  r.invalid_reason = "";
  auto outcome = ledger_->CommitResult(r);
  ASSERT_TRUE(outcome.ok()) << outcome.status().message();
  EXPECT_EQ(*outcome, CommitOutcome::kAccepted);
  EXPECT_EQ(Job(job_).state, JobState::kDone);
  EXPECT_EQ(Job(job_).lease_worker, "");
  auto e = ledger_->Evaluation(job_);
  ASSERT_TRUE(e.ok());
  ASSERT_TRUE(e->has_value());
  EXPECT_EQ((*e)->fitness, 3.25);
  EXPECT_TRUE((*e)->valid);
  EXPECT_EQ((*e)->energy, 1.5);
  EXPECT_EQ((*e)->steps, 3600);
  EXPECT_EQ((*e)->wall_s, 0.25);
  EXPECT_EQ((*e)->worker, "host:42");
  EXPECT_EQ((*e)->attempt, 1);
  EXPECT_FALSE(ledger_->Evaluation(gen0_[1].job_id)->has_value());
}

TEST_F(LedgerJobsTest, SecondResultForDoneJobIsCountedAsDuplicateNotStored) {
  ASSERT_EQ(*ledger_->CommitResult(Result(job_, 3.25)), CommitOutcome::kAccepted);
  EvaluationRecord late = Result(job_, 99.0);
  late.attempt = 2;
  auto outcome = ledger_->CommitResult(late);
  ASSERT_TRUE(outcome.ok());
  EXPECT_EQ(*outcome, CommitOutcome::kDuplicate);
  EXPECT_EQ((*ledger_->Evaluation(job_))->fitness, 3.25);
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM evaluations"), 1);
  auto stats = ledger_->Stats(sweep_);
  EXPECT_EQ(stats->duplicates, 1);
  EXPECT_EQ(stats->evaluations, 1);
}

TEST_F(LedgerJobsTest, ResultForUnknownJobIsReportedAndNotStored) {
  auto outcome = ledger_->CommitResult(Result(12345, 1.0));
  ASSERT_TRUE(outcome.ok());
  EXPECT_EQ(*outcome, CommitOutcome::kUnknownJob);
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM evaluations"), 0);
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM events"), 0);
}

TEST_F(LedgerJobsTest, NonFiniteFitnessIsRefused) {
  auto outcome = ledger_->CommitResult(Result(job_, std::nan("")));
  ASSERT_FALSE(outcome.ok());
  EXPECT_EQ(outcome.status().message(), "commit result for job " + std::to_string(job_) +
                                            ": fitness nan is not finite (count it with CountRejected)");
  EXPECT_EQ(Job(job_).state, JobState::kPending);
}

TEST_F(LedgerJobsTest, RejectedResultsAreCounted) {
  ASSERT_TRUE(ledger_->CountRejected(job_, "fitness is NaN").ok());
  ASSERT_TRUE(ledger_->CountRejected(777, "unknown job: nothing to count").ok());
  EXPECT_EQ(ledger_->Stats(sweep_)->rejected, 1);
  EXPECT_EQ(RawText("SELECT detail FROM events WHERE kind = 'rejected'"), "fitness is NaN");
}

TEST_F(LedgerJobsTest, ReleaseRequeuesLeasedJob) {
  ASSERT_TRUE(ledger_->RecordLease(job_, 1, "host:1", 10).ok());
  auto state = ledger_->ReleaseJob(job_, "lease deadline passed", /*worker_died=*/false);
  ASSERT_TRUE(state.ok()) << state.status().message();
  EXPECT_EQ(*state, JobState::kPending);
  JobRecord j = Job(job_);
  EXPECT_EQ(j.state, JobState::kPending);
  EXPECT_EQ(j.attempts, 1);  // kept
  EXPECT_EQ(j.deaths, 0);
  EXPECT_EQ(j.lease_worker, "");
  EXPECT_EQ(ledger_->Stats(sweep_)->requeues, 1);
}

TEST_F(LedgerJobsTest, QuarantinesAfterThreeDeaths) {
  for (int attempt = 1; attempt <= 3; ++attempt) {
    ASSERT_TRUE(ledger_->RecordLease(job_, attempt, "host:" + std::to_string(attempt), 10).ok());
    auto state = ledger_->ReleaseJob(job_, "worker disconnected", /*worker_died=*/true);
    ASSERT_TRUE(state.ok()) << state.status().message();
    EXPECT_EQ(*state, attempt < 3 ? JobState::kPending : JobState::kQuarantined) << attempt;
    EXPECT_EQ(Job(job_).deaths, attempt);
  }
  JobRecord j = Job(job_);
  EXPECT_EQ(j.state, JobState::kQuarantined);
  EXPECT_EQ(j.attempts, 3);
  EXPECT_EQ(j.failure, "worker disconnected");
  auto stats = ledger_->Stats(sweep_);
  EXPECT_EQ(stats->requeues, 2);
  EXPECT_EQ(stats->quarantined, 1);
  // A late result for a quarantined job does not change it.
  EXPECT_EQ(*ledger_->CommitResult(Result(job_, 1.0)), CommitOutcome::kDuplicate);
  EXPECT_EQ(Job(job_).state, JobState::kQuarantined);
  // Leasing a quarantined job is a bug in the caller.
  EXPECT_EQ(ledger_->RecordLease(job_, 4, "host:4", 10).message(),
            "record lease of job " + std::to_string(job_) + ": job is quarantined");
}

TEST_F(LedgerJobsTest, TimeoutsWithoutDeathsNeverQuarantine) {
  for (int attempt = 1; attempt <= 5; ++attempt) {
    ASSERT_TRUE(ledger_->RecordLease(job_, attempt, "host:1", 10).ok());
    EXPECT_EQ(*ledger_->ReleaseJob(job_, "deadline", false), JobState::kPending);
  }
  EXPECT_EQ(Job(job_).deaths, 0);
  EXPECT_EQ(ledger_->Stats(sweep_)->requeues, 5);
}

TEST_F(LedgerJobsTest, ReleaseAfterResultLeavesJobDone) {
  ASSERT_TRUE(ledger_->RecordLease(job_, 1, "host:1", 10).ok());
  ASSERT_EQ(*ledger_->CommitResult(Result(job_, 2.0)), CommitOutcome::kAccepted);
  EXPECT_EQ(*ledger_->ReleaseJob(job_, "worker died", true), JobState::kDone);
  EXPECT_EQ(Job(job_).deaths, 0);
  EXPECT_EQ(ledger_->Stats(sweep_)->requeues, 0);
}

TEST_F(LedgerJobsTest, QuarantineJobRecordsReason) {
  ASSERT_TRUE(ledger_->RecordLease(job_, 1, "host:1", 10).ok());
  ASSERT_TRUE(ledger_->QuarantineJob(job_, "worker: genes outside domain").ok());
  EXPECT_EQ(Job(job_).state, JobState::kQuarantined);
  EXPECT_EQ(Job(job_).failure, "worker: genes outside domain");
  EXPECT_EQ(ledger_->QuarantineJob(4242, "x").message(), "quarantine job 4242: no job 4242");
}

TEST_F(LedgerJobsTest, RequeueAllLeasedAtMasterStart) {
  ASSERT_TRUE(ledger_->RecordLease(gen0_[0].job_id, 1, "host:1", 10).ok());
  ASSERT_TRUE(ledger_->RecordLease(gen0_[1].job_id, 1, "host:2", 10).ok());
  ASSERT_EQ(*ledger_->CommitResult(Result(gen0_[1].job_id, 2.0)), CommitOutcome::kAccepted);
  ledger_.reset();  // the master "crashes" with one job leased

  ledger_ = OpenMaster();
  auto n = ledger_->RequeueAllLeased(sweep_);
  ASSERT_TRUE(n.ok()) << n.status().message();
  EXPECT_EQ(*n, 1);
  auto stats = ledger_->Stats(sweep_);
  EXPECT_EQ(stats->pending, 1);
  EXPECT_EQ(stats->leased, 0);
  EXPECT_EQ(stats->done, 1);
  EXPECT_EQ(stats->requeues, 1);
  EXPECT_EQ(*ledger_->RequeueAllLeased(sweep_), 0);
}

TEST_F(LedgerJobsTest, StatsCountEverything) {
  // gen 1 reuses both genes of gen 0 and adds one.
  std::vector<IndividualRecord> gen1 = {Individual(0, {0.1, 0.2, 0.3, 0.4}, 1), Individual(1, {0.5, 0.6, 0.7, 0.8}, 1),
                                        Individual(2, {0.9, 0.9, 0.9, 0.9}, 2)};
  ASSERT_TRUE(ledger_->InsertGeneration(sweep_, 0, 1, gen1).ok());
  const int64_t a = gen0_[0].job_id, b = gen0_[1].job_id, c = gen1[2].job_id;
  ASSERT_TRUE(ledger_->RecordLease(a, 1, "w1", 1).ok());
  ASSERT_TRUE(ledger_->ReleaseJob(a, "timeout", false).ok());
  ASSERT_TRUE(ledger_->RecordLease(a, 2, "w2", 1).ok());
  ASSERT_EQ(*ledger_->CommitResult(Result(a, 1.0)), CommitOutcome::kAccepted);
  ASSERT_EQ(*ledger_->CommitResult(Result(a, 1.0)), CommitOutcome::kDuplicate);
  ASSERT_TRUE(ledger_->CountRejected(b, "NaN").ok());
  ASSERT_TRUE(ledger_->RecordLease(b, 1, "w1", 1).ok());
  ASSERT_TRUE(ledger_->QuarantineJob(c, "bad").ok());

  auto st = ledger_->Stats(sweep_);
  ASSERT_TRUE(st.ok()) << st.status().message();
  EXPECT_EQ(st->individuals, 5);
  EXPECT_EQ(st->evaluations, 1);
  EXPECT_EQ(st->results_reused, 2);
  EXPECT_EQ(st->requeues, 1);
  EXPECT_EQ(st->duplicates, 1);
  EXPECT_EQ(st->rejected, 1);
  EXPECT_EQ(st->quarantined, 1);
  EXPECT_EQ(st->pending, 0);
  EXPECT_EQ(st->leased, 1);
  EXPECT_EQ(st->done, 1);
}

TEST_F(LedgerJobsTest, VerificationReplacesTheStoredResultInPlaceAndIsCounted) {
  ASSERT_EQ(*ledger_->CommitResult(Result(job_, 3.25)), CommitOutcome::kAccepted);
  EvaluationRecord agreed = Result(job_, 3.5);
  agreed.worker = "host:9";
  agreed.attempt = 3;
  ASSERT_TRUE(ledger_->ReplaceEvaluation(agreed).ok());
  auto e = ledger_->Evaluation(job_);
  ASSERT_TRUE(e.ok() && e->has_value());
  EXPECT_EQ((*e)->fitness, 3.5);
  EXPECT_EQ((*e)->worker, "host:9");
  // one row per job: the export never holds the verification as a second result
  auto st = ledger_->Stats(sweep_);
  ASSERT_TRUE(st.ok());
  EXPECT_EQ(st->evaluations, 1);
  EXPECT_EQ(ledger_->ReplaceEvaluation(Result(gen0_[1].job_id, 1)).message(),
            "replace the result of job " + std::to_string(gen0_[1].job_id) + ": job " +
                std::to_string(gen0_[1].job_id) + " has no stored result to replace");

  VerificationRecord v;
  v.job_id = job_;
  v.purpose = "sample";
  v.outcome = "mismatch";
  v.first_worker = "host:1";
  v.first_fitness = 3.25;
  v.workers = "host:2,host:9";
  v.fitness = 3.5;
  v.corrected = true;
  ASSERT_TRUE(ledger_->RecordVerification(sweep_, v).ok());
  v.outcome = "unverified";
  v.fitness.reset();
  v.corrected = false;
  ASSERT_TRUE(ledger_->RecordVerification(sweep_, v).ok());
  ASSERT_TRUE(ledger_->QuarantineWorker(sweep_, "host:1", "not reproduced").ok());
  ASSERT_TRUE(ledger_->QuarantineWorker(sweep_, "host:1", "again").ok());  // idempotent
  auto all = ledger_->Verifications(sweep_);
  ASSERT_TRUE(all.ok()) << all.status().message();
  ASSERT_EQ(all->size(), 2u);
  EXPECT_EQ((*all)[0].fitness, 3.5);
  EXPECT_FALSE((*all)[1].fitness.has_value());
  EXPECT_EQ(*ledger_->QuarantinedWorkers(sweep_), std::vector<std::string>{"host:1"});
  st = ledger_->Stats(sweep_);
  EXPECT_EQ(st->verification_mismatches, 1);
  EXPECT_EQ(st->unverified, 1);
  EXPECT_EQ(st->results_corrected, 1);
  EXPECT_EQ(st->workers_quarantined, 1);
  EXPECT_EQ(st->verified, 0);
  // the schema refuses an outcome it does not know
  v.outcome = "maybe";
  EXPECT_FALSE(ledger_->RecordVerification(sweep_, v).ok());
}

TEST_F(LedgerJobsTest, GenerationStatsAndBestFollowResults) {
  std::vector<IndividualRecord> gen1 = {Individual(0, {0.5, 0.6, 0.7, 0.8}, 1), Individual(1, {0.9, 0.9, 0.9, 0.9}, 2)};
  ASSERT_TRUE(ledger_->InsertGeneration(sweep_, 0, 1, gen1).ok());
  ASSERT_EQ(*ledger_->CommitResult(Result(gen0_[0].job_id, 1.0)), CommitOutcome::kAccepted);
  ASSERT_EQ(*ledger_->CommitResult(Result(gen0_[1].job_id, 4.0)), CommitOutcome::kAccepted);

  auto gens = ledger_->GenerationStats(sweep_, 0);
  ASSERT_TRUE(gens.ok()) << gens.status().message();
  ASSERT_EQ(gens->size(), 2u);
  EXPECT_EQ((*gens)[0].best, 4.0);
  EXPECT_EQ((*gens)[0].mean, 2.5);
  EXPECT_TRUE((*gens)[0].complete);
  EXPECT_EQ((*gens)[1].evaluated, 1);  // the elite's shared result
  EXPECT_EQ((*gens)[1].best, 4.0);
  EXPECT_FALSE((*gens)[1].complete);

  ASSERT_EQ(*ledger_->CommitResult(Result(gen1[1].job_id, -1000.0, false)), CommitOutcome::kAccepted);
  gens = ledger_->GenerationStats(sweep_, 0);
  EXPECT_TRUE((*gens)[1].complete);
  EXPECT_EQ((*gens)[1].valid, 1);
  EXPECT_EQ((*gens)[1].mean, (4.0 - 1000.0) / 2);

  // The best is first found in generation 0 (the elite repeats it in 1).
  auto best = ledger_->BestPerExperiment(sweep_);
  ASSERT_TRUE(best.ok()) << best.status().message();
  ASSERT_EQ(best->size(), 1u);
  EXPECT_EQ((*best)[0].experiment, 0);
  EXPECT_EQ((*best)[0].fitness, 4.0);
  EXPECT_EQ((*best)[0].generation, 0);
  EXPECT_EQ((*best)[0].index, 1);
  EXPECT_EQ((*best)[0].genes, (std::vector<double>{0.5, 0.6, 0.7, 0.8}));
}

// Ties in fitness go to the earliest generation, then the lowest index (the
// order of v_best); an experiment with nothing evaluated has no best.
TEST_F(LedgerJobsTest, BestPerExperimentBreaksTiesByGenerationThenIndex) {
  std::vector<IndividualRecord> more = {Individual(2, {0.9, 0.1, 0.1, 0.1}), Individual(3, {0.2, 0.9, 0.1, 0.1})};
  std::vector<IndividualRecord> gen1 = {Individual(0, {0.3, 0.3, 0.9, 0.1}), Individual(1, {0.4, 0.4, 0.4, 0.9})};
  ASSERT_TRUE(ledger_->InsertGeneration(sweep_, 0, 1, gen1).ok());
  ASSERT_EQ(*ledger_->CommitResult(Result(gen0_[0].job_id, 2.0)), CommitOutcome::kAccepted);
  ASSERT_EQ(*ledger_->CommitResult(Result(gen0_[1].job_id, 7.0)), CommitOutcome::kAccepted);
  ASSERT_EQ(*ledger_->CommitResult(Result(gen1[0].job_id, 7.0)), CommitOutcome::kAccepted);  // tie, later
  ASSERT_EQ(*ledger_->CommitResult(Result(gen1[1].job_id, 7.0)), CommitOutcome::kAccepted);
  auto best = ledger_->BestPerExperiment(sweep_);
  ASSERT_TRUE(best.ok()) << best.status().message();
  ASSERT_EQ(best->size(), 1u);  // experiment 1 has no individuals
  EXPECT_EQ((*best)[0].fitness, 7.0);
  EXPECT_EQ((*best)[0].generation, 0);
  EXPECT_EQ((*best)[0].index, 1);
  // the same as the view
  EXPECT_EQ(RawInt("SELECT generation * 100 + \"index\" FROM v_best WHERE experiment = 0"), 1);

  // an invalid best still counts by fitness, as in the view
  ASSERT_TRUE(ledger_->InsertGeneration(sweep_, 1, 0, more).ok());
  ASSERT_EQ(*ledger_->CommitResult(Result(more[1].job_id, 3.0, false)), CommitOutcome::kAccepted);
  best = ledger_->BestPerExperiment(sweep_);
  ASSERT_EQ(best->size(), 2u);
  EXPECT_EQ((*best)[1].experiment, 1);
  EXPECT_EQ((*best)[1].index, 3);
  EXPECT_FALSE((*best)[1].valid);
  EXPECT_EQ(RawInt("SELECT \"index\" FROM v_best WHERE experiment = 1"), 3);
}

// A full disk, simulated by capping the file's size on the ledger's own
// connection: the call fails with a clear Status, nothing partial is left.
TEST_F(LedgerJobsTest, FailedCommitOnFullDiskLeavesDatabaseConsistent) {
  const int64_t pages = RawInt("PRAGMA page_count");
  ASSERT_TRUE(ledger_->ExecuteForTesting("PRAGMA max_page_count = " + std::to_string(pages)).ok());

  std::vector<IndividualRecord> big;
  for (int i = 0; i < 2000; ++i) big.push_back(Individual(i, {0.001 * i, 0.2, 0.3, 0.4}));
  Status s = ledger_->InsertGeneration(sweep_, 0, 1, big);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "insert generation 1 of experiment 0: database or disk is full");
  EXPECT_TRUE(s.IsIOError());
  EXPECT_EQ(big[0].job_id, 0);

  // A commit that fails keeps the job as it was.
  std::string text(1 << 20, 'x');
  EvaluationRecord r = Result(job_, 2.0);
  r.invalid_reason = text;
  auto outcome = ledger_->CommitResult(r);
  ASSERT_FALSE(outcome.ok());
  EXPECT_EQ(outcome.status().message(), "commit result for job " + std::to_string(job_) + ": database or disk is full");
  EXPECT_TRUE(outcome.status().IsIOError());

  EXPECT_EQ(RawText("PRAGMA integrity_check"), "ok");
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM generations"), 1);
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM individuals"), 2);
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM jobs"), 2);
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM evaluations"), 0);
  EXPECT_EQ(Job(job_).state, JobState::kPending);

  // Once space is back the ledger carries on.
  ASSERT_TRUE(ledger_->ExecuteForTesting("PRAGMA max_page_count = 1073741823").ok());
  EXPECT_TRUE(ledger_->InsertGeneration(sweep_, 0, 1, big).ok());
  EXPECT_EQ(*ledger_->CommitResult(r), CommitOutcome::kAccepted);
  EXPECT_EQ(RawText("PRAGMA integrity_check"), "ok");
}

TEST_F(LedgerJobsTest, DamagedGeneBlobIsCorruption) {
  RawExec("UPDATE jobs SET genes = x'0102' WHERE id = " + std::to_string(job_));
  auto jobs = ledger_->Jobs(sweep_);
  ASSERT_FALSE(jobs.ok());
  EXPECT_TRUE(jobs.status().IsCorruption());
  EXPECT_EQ(jobs.status().message(), "list jobs of sweep " + std::to_string(sweep_) + ": job " +
                                         std::to_string(job_) + ": gene blob of 2 bytes is not a whole number of doubles");
  auto individuals = ledger_->Individuals(sweep_, 0, 0);
  ASSERT_FALSE(individuals.ok());
  EXPECT_TRUE(individuals.status().IsCorruption());
}

TEST_F(LedgerJobsTest, BatchIsInvisibleToReadersUntilCommittedThenDurableAsAWhole) {
  auto reader = Ledger::Open(path_, OpenMode::kReadOnly);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  ASSERT_TRUE(ledger_->BeginBatch().ok());
  EXPECT_TRUE(ledger_->InBatch());
  ASSERT_TRUE(ledger_->RecordLease(job_, 1, "host:1", 5).ok());
  ASSERT_EQ(*ledger_->CommitResult(Result(job_, 2.0)), CommitOutcome::kAccepted);
  ASSERT_TRUE(ledger_->RecordLease(gen0_[1].job_id, 1, "host:1", 5).ok());
  // the batch's own reads see its writes; another connection does not
  EXPECT_EQ(ledger_->Stats(sweep_)->evaluations, 1);
  EXPECT_EQ((*reader)->Stats(sweep_)->evaluations, 0);
  EXPECT_EQ((*reader)->Stats(sweep_)->leased, 0);
  EXPECT_EQ(ledger_->BeginBatch().message(), "begin batch: a batch is already open");
  ASSERT_TRUE(ledger_->CommitBatch().ok());
  EXPECT_FALSE(ledger_->InBatch());
  EXPECT_EQ((*reader)->Stats(sweep_)->evaluations, 1);
  EXPECT_EQ((*reader)->Stats(sweep_)->leased, 1);
  EXPECT_EQ(ledger_->CommitBatch().message(), "commit batch: no batch is open");
}

TEST_F(LedgerJobsTest, RolledBackBatchLeavesNothing) {
  ASSERT_TRUE(ledger_->BeginBatch().ok());
  ASSERT_TRUE(ledger_->RecordLease(job_, 1, "host:1", 5).ok());
  ASSERT_EQ(*ledger_->CommitResult(Result(job_, 2.0)), CommitOutcome::kAccepted);
  ledger_->RollbackBatch();
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM evaluations"), 0);
  EXPECT_EQ(Job(job_).state, JobState::kPending);
  EXPECT_EQ(Job(job_).attempts, 0);
  // and the ledger carries on outside a batch
  EXPECT_EQ(*ledger_->CommitResult(Result(job_, 2.0)), CommitOutcome::kAccepted);
}

TEST_F(LedgerJobsTest, AFailedWriteDoomsTheWholeBatch) {
  ASSERT_TRUE(ledger_->BeginBatch().ok());
  ASSERT_EQ(*ledger_->CommitResult(Result(job_, 2.0)), CommitOutcome::kAccepted);
  EXPECT_EQ(ledger_->RecordLease(999, 1, "host:7", 1).message(), "record lease of job 999: no job 999");
  // later writes of the batch are refused, and the commit rolls everything back
  EXPECT_EQ(ledger_->RecordLease(gen0_[1].job_id, 1, "host:7", 1).message(),
            "record lease of job " + std::to_string(gen0_[1].job_id) + ": an earlier write of this batch failed");
  EXPECT_EQ(ledger_->CommitBatch().message(),
            "batch rolled back: record lease of job 999: no job 999");
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM evaluations"), 0);
  EXPECT_EQ(Job(job_).state, JobState::kPending);
}

TEST_F(LedgerJobsTest, BatchThatHitsAFullDiskFailsAndLeavesTheDatabaseAsBefore) {
  ASSERT_TRUE(ledger_->BeginBatch().ok());
  ASSERT_TRUE(ledger_->RecordLease(job_, 1, "host:1", 5).ok());
  const int64_t pages = RawInt("PRAGMA page_count");
  ASSERT_TRUE(ledger_->ExecuteForTesting("PRAGMA max_page_count = " + std::to_string(pages)).ok());
  EvaluationRecord r = Result(job_, 2.0);
  r.invalid_reason = std::string(1 << 20, 'x');
  EXPECT_FALSE(ledger_->CommitResult(r).ok());
  EXPECT_FALSE(ledger_->CommitBatch().ok());
  EXPECT_FALSE(ledger_->InBatch());
  EXPECT_EQ(RawText("PRAGMA integrity_check"), "ok");
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM evaluations"), 0);
  EXPECT_EQ(Job(job_).state, JobState::kPending);
  ASSERT_TRUE(ledger_->ExecuteForTesting("PRAGMA max_page_count = 1073741823").ok());
  EXPECT_EQ(*ledger_->CommitResult(Result(job_, 2.0)), CommitOutcome::kAccepted);
}

TEST_F(LedgerJobsTest, ReaderSeesCommittedResultsWhileMasterWrites) {
  auto reader = Ledger::Open(path_, OpenMode::kReadOnly);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  EXPECT_EQ((*reader)->Stats(sweep_)->evaluations, 0);
  ASSERT_EQ(*ledger_->CommitResult(Result(job_, 2.0)), CommitOutcome::kAccepted);
  EXPECT_EQ((*reader)->Stats(sweep_)->evaluations, 1);
}

// A master killed with SIGKILL mid-sweep loses no result it had committed:
// the child reports each job id only after CommitResult returned.
TEST_F(LedgerTest, AcknowledgedResultsSurviveKill9) {
  std::vector<IndividualRecord> gen0;
  int64_t sweep = 0;
  {
    auto ledger = OpenMaster();
    sweep = *ledger->CreateSweep(Sweep(), Experiments());
    for (int i = 0; i < 400; ++i) gen0.push_back(Individual(i, {0.001 * i, 0.2, 0.3, 0.4}));
    ASSERT_TRUE(ledger->InsertGeneration(sweep, 0, 0, gen0).ok());
  }
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(fds[0]);
    auto ledger = Ledger::Open(path_, OpenMode::kMaster);
    if (!ledger.ok()) _exit(3);
    for (const IndividualRecord& ind : gen0) {
      auto outcome = (*ledger)->CommitResult(Result(ind.job_id, ind.index));
      if (!outcome.ok() || *outcome != CommitOutcome::kAccepted) _exit(4);
      int64_t id = ind.job_id;
      if (write(fds[1], &id, sizeof id) != sizeof id) _exit(5);
    }
    _exit(0);
  }
  close(fds[1]);
  std::vector<int64_t> acked;
  int64_t id = 0;
  while (acked.size() < 50 && read(fds[0], &id, sizeof id) == sizeof id) acked.push_back(id);
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  while (read(fds[0], &id, sizeof id) == sizeof id) acked.push_back(id);
  close(fds[0]);
  ASSERT_GE(acked.size(), 50u);

  // The lock died with the child; the file is whole and has every acked result.
  auto ledger = OpenMaster();
  ASSERT_NE(ledger, nullptr);
  for (int64_t job : acked) {
    auto e = ledger->Evaluation(job);
    ASSERT_TRUE(e.ok());
    EXPECT_TRUE(e->has_value()) << "job " << job;
  }
  EXPECT_EQ(RawText("PRAGMA integrity_check"), "ok");
  auto st = ledger->Stats(sweep);
  EXPECT_EQ(st->done, st->evaluations);
  EXPECT_GE(st->evaluations, static_cast<int64_t>(acked.size()));
}

}  // namespace
}  // namespace ercs
