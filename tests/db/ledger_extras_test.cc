// Ledger: reuse across sweeps, the workers table and rewinding an experiment.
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

TEST_F(LedgerTest, RecordWorkersKeepsThePresentOpenAndClosesTheRest) {
  auto ledger = OpenMaster();
  auto id = ledger->CreateSweep(Sweep(), Experiments());
  ASSERT_TRUE(id.ok()) << id.status().message();
  auto worker = [](std::string name, std::string state, int leases, int64_t results) {
    WorkerRecord w;
    w.worker = std::move(name);
    w.own = true;
    w.state = std::move(state);
    w.threads = 2;
    w.leases = leases;
    w.results = results;
    return w;
  };
  ASSERT_TRUE(ledger->RecordWorkers(*id, {worker("h:1", "waiting", 0, 0), worker("h:2", "ready", 2, 5)}).ok());
  usleep(3000);  // timestamps have millisecond resolution
  ASSERT_TRUE(ledger->RecordWorkers(*id, {worker("h:2", "drained", 1, 9)}).ok());
  auto rows = ledger->Workers(*id);
  ASSERT_TRUE(rows.ok()) << rows.status().message();
  ASSERT_EQ(rows->size(), 2u);
  const WorkerRecord one = (*rows)[0].worker == "h:1" ? (*rows)[0] : (*rows)[1];  // copies: `rows` is read again below
  const WorkerRecord two = (*rows)[0].worker == "h:2" ? (*rows)[0] : (*rows)[1];
  // h:1 was not seen the second time: it left when last seen
  EXPECT_EQ(one.state, "left");
  ASSERT_TRUE(one.left_at.has_value());
  EXPECT_EQ(*one.left_at, one.seen_at);
  // h:2 is open with what was seen last; it joined at the first sighting
  EXPECT_EQ(two.state, "drained");
  EXPECT_FALSE(two.left_at.has_value());
  EXPECT_EQ(two.leases, 1);
  EXPECT_EQ(two.results, 9);
  EXPECT_EQ(two.threads, 2);
  EXPECT_TRUE(two.own);
  EXPECT_LT(two.joined_at, two.seen_at);
  EXPECT_EQ(two.joined_at, one.joined_at);
  // the master stops: every row closes, holding nothing
  ASSERT_TRUE(ledger->RecordWorkers(*id, {}).ok());
  rows = ledger->Workers(*id);
  for (const WorkerRecord& w : *rows) {
    EXPECT_EQ(w.state, "left") << w.worker;
    EXPECT_EQ(w.leases, 0) << w.worker;
    EXPECT_TRUE(w.left_at.has_value()) << w.worker;
  }
  // a name seen again (a later run's pid) joins again
  usleep(3000);
  ASSERT_TRUE(ledger->RecordWorkers(*id, {worker("h:1", "ready", 0, 1)}).ok());
  rows = ledger->Workers(*id);
  const WorkerRecord& back = (*rows)[0].worker == "h:1" ? (*rows)[0] : (*rows)[1];
  EXPECT_EQ(back.state, "ready");
  EXPECT_FALSE(back.left_at.has_value());
  EXPECT_GT(back.joined_at, one.joined_at);
  // a state the schema does not know is refused, naming the worker
  Status bad = ledger->RecordWorkers(*id, {worker("h:3", "sleeping", 0, 0)});
  EXPECT_TRUE(bad.IsInvalidArgument()) << bad.message();
  EXPECT_NE(bad.message().find("h:3"), std::string::npos) << bad.message();
}

class LedgerReuseTest : public LedgerTest {
 protected:
  void SetUp() override {
    LedgerTest::SetUp();
    ledger_ = OpenMaster();
    ASSERT_NE(ledger_, nullptr);
    a_ = *ledger_->CreateSweep(Sweep("a"), Experiments());
    b_ = *ledger_->CreateSweep(Sweep("b"), Experiments());
    physics_ = *ledger_->PhysicsId("p");
    other_physics_ = *ledger_->PhysicsId("q");
    a_job_ = JobIn(a_, 0.1);
    b_job_ = JobIn(b_, 0.1);
  }

  int64_t JobIn(int64_t sweep, double gene) {
    std::vector<IndividualRecord> gen = {Individual(0, {gene, 0, 0, 0})};
    EXPECT_TRUE(ledger_->InsertGeneration(sweep, 0, 0, gen).ok());
    EXPECT_TRUE(ledger_->SetJobKeys({{gen[0].job_id, "key"}}).ok());
    return gen[0].job_id;
  }

  void Commit(int64_t job, int64_t physics, const std::string& worker = "host:42") {
    EvaluationRecord r = Result(job, 3.25);
    r.physics_id = physics;
    r.worker = worker;
    ASSERT_EQ(*ledger_->CommitResult(r), CommitOutcome::kAccepted);
  }

  std::optional<ReusableResult> Find(int64_t sweep, int64_t physics) {
    auto found = ledger_->FindReusableResult("key", sweep, physics);
    EXPECT_TRUE(found.ok()) << found.status().message();
    return found.ok() ? *found : std::nullopt;
  }

  std::unique_ptr<Ledger> ledger_;
  int64_t a_ = 0, b_ = 0, physics_ = 0, other_physics_ = 0, a_job_ = 0, b_job_ = 0;
};

TEST_F(LedgerReuseTest, FindsADoneJobOfAnotherSweepWithTheSameKeyAndPhysics) {
  EXPECT_FALSE(Find(b_, physics_).has_value());  // A's job not done yet
  Commit(a_job_, physics_);
  auto found = Find(b_, physics_);
  ASSERT_TRUE(found.has_value());
  EXPECT_EQ(found->result.job_id, a_job_);
  EXPECT_EQ(found->result.fitness, 3.25);
  EXPECT_EQ(found->result.physics_id, physics_);
  EXPECT_EQ(found->sweep, "a");
  EXPECT_FALSE(Find(a_, physics_).has_value());  // never its own sweep's
  EXPECT_FALSE(Find(b_, other_physics_).has_value());
  EXPECT_FALSE(ledger_->FindReusableResult("other key", b_, physics_)->has_value());
}

TEST_F(LedgerReuseTest, NeverFindsAResultOfOtherOrUnknownPhysics) {
  Commit(a_job_, 0);  // before fingerprints: NULL
  EXPECT_FALSE(Find(b_, physics_).has_value());
}

TEST_F(LedgerReuseTest, NeverFindsAResultOfAWorkerQuarantinedInItsSweep) {
  Commit(a_job_, physics_, "bad:1");
  ASSERT_TRUE(ledger_->QuarantineWorker(a_, "bad:1", "not reproduced").ok());
  EXPECT_FALSE(Find(b_, physics_).has_value());
}

TEST_F(LedgerReuseTest, NeverFindsAJobWhoseKeyWasCleared) {
  Commit(a_job_, physics_);
  ASSERT_TRUE(ledger_->SetJobKeys({{a_job_, ""}}).ok());
  EXPECT_FALSE(Find(b_, physics_).has_value());
}

TEST_F(LedgerReuseTest, AReusedResultIsCommittedWithItsEventAndCounted) {
  Commit(a_job_, physics_);
  EvaluationRecord copy = Find(b_, physics_)->result;
  copy.job_id = b_job_;
  copy.attempt = 0;
  ASSERT_EQ(*ledger_->CommitReusedResult(copy, "result of job 1 of sweep 'a'"), CommitOutcome::kAccepted);
  EXPECT_EQ((*ledger_->Evaluation(b_job_))->fitness, 3.25);
  EXPECT_EQ(ledger_->Stats(b_)->reused_across_sweeps, 1);
  EXPECT_EQ(ledger_->Stats(a_)->reused_across_sweeps, 0);
  // a second copy for the same job is a duplicate, with no second event
  EXPECT_EQ(*ledger_->CommitReusedResult(copy, "again"), CommitOutcome::kDuplicate);
  EXPECT_EQ(ledger_->Stats(b_)->reused_across_sweeps, 1);
}

// Rewinding deletes the later generations and the jobs only they needed
// (with their results), keeps every job an earlier generation uses, and
// records what it discarded.
TEST_F(LedgerTest, RewindExperimentDeletesTheLaterGenerationsAndTheJobsOnlyTheyNeeded) {
  auto ledger = OpenMaster();
  int64_t sweep = *ledger->CreateSweep(Sweep(), Experiments());
  std::vector<IndividualRecord> gen0 = {Individual(0, {0.1, 0.2, 0.3, 0.4}), Individual(1, {0.5, 0.6, 0.7, 0.8})};
  ASSERT_TRUE(ledger->InsertGeneration(sweep, 0, 0, gen0).ok());
  for (const IndividualRecord& i : gen0) ASSERT_TRUE(ledger->CommitResult(Result(i.job_id, 1.0 + i.index)).ok());
  // generation 1 carries an elite and adds one job; generation 2 adds another
  std::vector<IndividualRecord> gen1 = {Individual(0, {0.5, 0.6, 0.7, 0.8}, 1), Individual(1, {0.9, 0.9, 0.9, 0.9}, 2)};
  ASSERT_TRUE(ledger->InsertGeneration(sweep, 0, 1, gen1).ok());
  ASSERT_TRUE(ledger->CommitResult(Result(gen1[1].job_id, 3.0)).ok());
  std::vector<IndividualRecord> gen2 = {Individual(0, {0.9, 0.9, 0.9, 0.9}, 1), Individual(1, {0.3, 0.3, 0.3, 0.3}, 2)};
  ASSERT_TRUE(ledger->InsertGeneration(sweep, 0, 2, gen2).ok());
  ASSERT_TRUE(ledger->RecordLease(gen2[1].job_id, 1, "w:1", 10).ok());
  ASSERT_TRUE(ledger->ReleaseJob(gen2[1].job_id, "lease deadline passed", false).ok());  // an event naming it
  VerificationRecord v;
  v.job_id = gen1[1].job_id;
  v.purpose = "sample";
  v.outcome = "match";
  v.first_worker = "w:1";
  ASSERT_TRUE(ledger->RecordVerification(sweep, v).ok());

  auto r = ledger->RewindExperiment(sweep, 0, 0, gen0[1].job_id, "why");
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->discarded_generations, 2);
  EXPECT_EQ(r->discarded_jobs, 2);
  EXPECT_EQ(r->discarded_evaluations, 1);
  EXPECT_EQ(r->discarded_job_ids, (std::vector<int64_t>{gen1[1].job_id, gen2[1].job_id}));
  auto jobs = ledger->Jobs(sweep);
  ASSERT_TRUE(jobs.ok());
  ASSERT_EQ(jobs->size(), 2u);  // generation 0's, with their results
  EXPECT_EQ(ledger->Individuals(sweep, 0, 1)->size(), 0u);
  EXPECT_EQ(ledger->Individuals(sweep, 0, 0)->size(), 2u);
  EXPECT_EQ((*ledger->Experiments(sweep))[0].generation, 0);
  EXPECT_FALSE((*ledger->Experiments(sweep))[0].finished);
  EXPECT_TRUE(ledger->Verifications(sweep)->empty());
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM events WHERE job_id IS NULL AND kind = 'requeue'"), 1);
  auto st = ledger->Stats(sweep);
  EXPECT_EQ(st->evaluations, 2);
  EXPECT_EQ(st->rebreeds, 1);
  EXPECT_EQ(st->rebred_generations, 2);
  EXPECT_EQ(st->discarded_evaluations, 1);
  auto rebreeds = ledger->Rebreeds(sweep);
  ASSERT_EQ(rebreeds->size(), 1u);
  EXPECT_EQ((*rebreeds)[0].cause_job, gen0[1].job_id);
  EXPECT_EQ((*rebreeds)[0].detail, "why");
  // generation 1 is bred again: the same genes get a new job
  std::vector<IndividualRecord> again = {Individual(0, {0.5, 0.6, 0.7, 0.8}, 1), Individual(1, {0.9, 0.9, 0.9, 0.9}, 2)};
  ASSERT_TRUE(ledger->InsertGeneration(sweep, 0, 1, again).ok());
  EXPECT_EQ(again[0].job_id, gen0[1].job_id);
  EXPECT_EQ(ledger->Jobs(sweep)->back().state, JobState::kPending);
  EXPECT_EQ(RawText("PRAGMA foreign_key_check"), "");
  EXPECT_EQ(RawText("PRAGMA integrity_check"), "ok");
}

}  // namespace
}  // namespace ercs
