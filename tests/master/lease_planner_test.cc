// The broker's leasing policy (master/lease_planner.h) against a FakeBoard and
// a LeaseTable on the manual clock: no sockets.
#include "master/lease_planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "common/clock.h"
#include "tests/master/fake_board.h"

namespace ercs {
namespace {

using testing::FakeBoard;

Job MakeJob(uint64_t id) {
  Job job;
  job.id = id;
  job.genes = {0.5};
  return job;
}

class LeasePlannerTest : public ::testing::Test {
 protected:
  LeasePlannerTest() : table_(LeaseTableOptions{1.0, 3, 10.0}, clock_) {}

  // A worker holding up to `capacity` jobs, running `threads` of them.
  void Join(const std::string& peer, uint32_t capacity, uint32_t threads) {
    EXPECT_TRUE(table_.Hello(peer, "host-" + peer, 1, capacity, threads).empty());
    table_.Grant(peer, capacity);
  }
  void AddJobs(int n) {
    for (int i = 0; i < n; ++i) board_.Add(MakeJob(next_id_++));
  }
  // peer -> job ids leased to it this turn, in order
  std::map<std::string, std::vector<uint64_t>> Plan() {
    StatusOr<std::vector<PlannedLease>> planned = LeasePlanner(table_, board_).Plan();
    EXPECT_TRUE(planned.ok()) << planned.status().ToString();
    std::map<std::string, std::vector<uint64_t>> by_peer;
    if (planned.ok()) {
      for (const PlannedLease& p : *planned) {
        EXPECT_EQ(p.lease.job_id, p.job.id);
        by_peer[p.peer].push_back(p.job.id);
      }
    }
    return by_peer;
  }

  ManualClock clock_{100};
  LeaseTable table_;
  FakeBoard board_;
  uint64_t next_id_ = 1;
};

TEST_F(LeasePlannerTest, FillsEveryWorkersThreadsBeforeAnyQueue) {
  Join("A", 2, 1);  // one thread + one prefetched
  Join("B", 2, 1);
  AddJobs(2);
  auto leased = Plan();
  // two jobs, two idle workers: one each, not both queued on A
  EXPECT_EQ(leased["A"].size(), 1u);
  EXPECT_EQ(leased["B"].size(), 1u);
}

// Trust is earned: established workers are served first, and connections
// with no record share at most max(kUnprovenLeaseFloor, the established
// workers' leases), so 50 peers that take jobs and vanish hold a bounded
// share of the work.
TEST_F(LeasePlannerTest, ConnectionsWithoutARecordShareABoundedNumberOfLeases) {
  for (int i = 0; i < 50; ++i) Join("new" + std::to_string(i), 1, 1);
  AddJobs(100);
  auto leased = Plan();
  size_t unproven = 0;
  for (const auto& [peer, ids] : leased) unproven += ids.size();
  EXPECT_EQ(unproven, static_cast<size_t>(kUnprovenLeaseFloor));  // a fresh cluster starts
  Join("A", 3, 2);
  Join("B", 3, 2);
  table_.Trust("A");
  table_.Trust("B");
  leased = Plan();
  // A and B fill first (threads and queues); the newcomers may now hold as
  // many leases as they do (6), of which 4 are held already
  EXPECT_EQ(leased["A"].size(), 3u);
  EXPECT_EQ(leased["B"].size(), 3u);
  unproven = 0;
  for (int i = 0; i < 50; ++i) unproven += static_cast<size_t>(table_.LeaseCount("new" + std::to_string(i)));
  EXPECT_EQ(unproven, 6u);
}

TEST_F(LeasePlannerTest, QueuesOnlyWhatIsLeftAfterTheThreads) {
  Join("A", 2, 1);
  Join("B", 2, 1);
  AddJobs(3);
  auto leased = Plan();
  EXPECT_EQ(leased["A"].size() + leased["B"].size(), 3u);
  EXPECT_EQ(table_.LeaseCount("A") + table_.LeaseCount("B"), 3);
  EXPECT_EQ(table_.Credits("A") + table_.Credits("B"), 1u);
}

TEST_F(LeasePlannerTest, LeasesNothingBeyondCreditsOrPendingJobs) {
  Join("A", 1, 1);
  AddJobs(3);
  EXPECT_EQ(Plan()["A"].size(), 1u);
  EXPECT_TRUE(Plan().empty());  // no credit left
  EXPECT_EQ(board_.leases.size(), 1u);
}

TEST_F(LeasePlannerTest, TellsTheBoardTheLeaseDeadline) {
  Join("A", 1, 1);
  AddJobs(1);
  (void)Plan();
  ASSERT_EQ(board_.leases.size(), 1u);
  EXPECT_EQ(board_.leases[0].deadline, 110.0);  // now 100 + job_deadline_s 10
  EXPECT_EQ(board_.leases[0].worker, "host-A:1");
}

TEST_F(LeasePlannerTest, ASuspectGoesOnlyToAnEmptyWorkerAndRunsAlone) {
  Join("A", 2, 1);
  AddJobs(3);  // jobs 1, 2, 3
  table_.AddSuspect(1);
  auto leased = Plan();
  // A holds nothing: it takes the suspect first, and then nothing more
  ASSERT_EQ(leased["A"], std::vector<uint64_t>{1});
  EXPECT_TRUE(table_.HoldsSolo("A"));
  EXPECT_TRUE(Plan().empty());
}

TEST_F(LeasePlannerTest, BusyWorkersGetNothingWhileASuspectWaits) {
  Join("A", 2, 1);
  AddJobs(3);
  EXPECT_EQ(Plan()["A"].size(), 2u);  // jobs 1 and 2: thread and queue
  // job 1's worker died holding both: each is suspect and waits for an empty worker
  table_.AddSuspect(3);
  Join("B", 2, 1);
  table_.AddLease("B", 99, 1);  // B is busy with another job
  board_.Add(MakeJob(4));
  auto leased = Plan();
  // neither busy worker queues job 4 while suspect 3 waits for one of them to empty
  EXPECT_TRUE(leased.empty());
}

TEST_F(LeasePlannerTest, OtherJobsGoAroundAWaitingSuspect) {
  Join("A", 1, 1);
  AddJobs(2);  // jobs 1, 2
  table_.AddSuspect(1);
  table_.AddLease("A", 50, 1);  // A busy: the suspect cannot run yet
  Join("B", 1, 1);
  (void)table_.Complete("A", 50, 1);
  table_.Grant("A", 1);
  // A is empty again and takes the suspect; B, empty too, takes the other job
  auto leased = Plan();
  std::vector<uint64_t> all;
  for (auto& [peer, ids] : leased) all.insert(all.end(), ids.begin(), ids.end());
  std::sort(all.begin(), all.end());
  EXPECT_EQ(all, (std::vector<uint64_t>{1, 2}));
}

class FailingLeaseBoard : public FakeBoard {
 public:
  StatusOr<std::optional<Job>> LeaseJob(std::string_view, double, const JobChoice&) override {
    return Status::IOError("disk I/O error");
  }
};

TEST(LeasePlanner, ABoardFailureKeepsItsCodeAndSaysWhere) {
  ManualClock clock{0};
  LeaseTable table(LeaseTableOptions{1.0, 3, 10.0}, clock);
  FailingLeaseBoard board;
  (void)table.Hello("A", "h", 1, 1, 1);
  table.Grant("A", 1);
  StatusOr<std::vector<PlannedLease>> planned = LeasePlanner(table, board).Plan();
  ASSERT_FALSE(planned.ok());
  EXPECT_TRUE(planned.status().IsIOError());
  EXPECT_EQ(planned.status().message(), "job board failed: disk I/O error");
  EXPECT_EQ(table.LeaseCount("A"), 0);
}

TEST_F(LeasePlannerTest, ADrainedWorkerGetsNothingUntilItAnswers) {
  Join("H", 1024, 1024);  // a hoarder: takes everything it is offered
  Join("B", 2, 1);
  AddJobs(4);
  auto first = Plan();
  ASSERT_FALSE(first["H"].empty());
  // its leases pass their deadline: the broker takes them back and drains it
  clock_.Advance(11);
  std::vector<Lease> expired = table_.ExpireLeases();
  EXPECT_FALSE(expired.empty());
  for (const Lease& l : table_.TakeLeases("H")) expired.push_back(l);
  EXPECT_TRUE(table_.Drain("H"));
  EXPECT_FALSE(table_.Drain("H"));  // one episode, whatever it held
  for (const Lease& l : expired) ASSERT_TRUE(board_.ReleaseJob(l.job_id, l.attempt, "test", false).ok());
  table_.Grant("H", 1024);
  auto second = Plan();
  EXPECT_TRUE(second["H"].empty()) << "a drained worker was leased a job";
  EXPECT_FALSE(second["B"].empty());
  // an answer (result or error) lifts it
  table_.Answered("H");
  AddJobs(2);
  EXPECT_FALSE(Plan()["H"].empty());
}

TEST_F(LeasePlannerTest, AFreshHelloLiftsTheDrain) {
  Join("H", 4, 4);
  ASSERT_TRUE(table_.Drain("H"));
  AddJobs(2);
  EXPECT_TRUE(Plan()["H"].empty());
  Join("H", 4, 4);
  EXPECT_EQ(Plan()["H"].size(), 2u);
}

TEST_F(LeasePlannerTest, ABarredWorkerGetsNothingEvenAfterAnotherHello) {
  Join("L", 4, 4);
  Join("B", 1, 1);
  EXPECT_FALSE(table_.BadResult("L", 7));
  EXPECT_FALSE(table_.BadResult("L", 7));  // the same job again: still one
  EXPECT_TRUE(table_.BadResult("L", 8));   // a second job: barred, once
  EXPECT_FALSE(table_.BadResult("L", 9));
  AddJobs(3);
  auto leased = Plan();
  EXPECT_TRUE(leased["L"].empty());
  EXPECT_EQ(leased["B"].size(), 1u);
  Join("L", 4, 4);  // same host:pid
  EXPECT_TRUE(Plan()["L"].empty());
}

}  // namespace
}  // namespace ercs
