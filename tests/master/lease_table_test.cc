#include "master/lease_table.h"

#include <gtest/gtest.h>

#include "common/clock.h"

namespace ercs {
namespace {

class LeaseTableTest : public ::testing::Test {
 protected:
  LeaseTableTest() : table_(LeaseTableOptions{1.0, 3, 10.0}, clock_) {}

  void Join(const std::string& peer, uint32_t capacity, uint32_t credits) {
    EXPECT_TRUE(table_.Hello(peer, "host", 42, capacity).empty());
    table_.Grant(peer, credits);
  }

  ManualClock clock_{100};
  LeaseTable table_;
};

TEST_F(LeaseTableTest, HelloNamesWorkerByHostAndPid) {
  Join("A", 1, 0);
  EXPECT_TRUE(table_.Known("A"));
  EXPECT_EQ(table_.WorkerName("A"), "host:42");
  EXPECT_EQ(table_.WorkerName(std::string("\x00\x1f", 2)), "unknown:001f");
}

TEST_F(LeaseTableTest, CreditsNeverExceedCapacityMinusLeases) {
  Join("A", 2, 0);
  EXPECT_EQ(table_.Grant("A", 1), 1u);
  EXPECT_EQ(table_.Grant("A", 100), 2u);
  table_.AddLease("A", 1, 1);
  EXPECT_EQ(table_.Credits("A"), 1u);
  EXPECT_EQ(table_.Grant("A", 5), 1u);  // one slot busy
  table_.AddLease("A", 2, 1);
  EXPECT_EQ(table_.Credits("A"), 0u);
  EXPECT_TRUE(table_.WorkersWithCredit().empty());
  EXPECT_EQ(table_.Complete("A", 1, 1), LeaseMatch::kHeld);
  EXPECT_EQ(table_.Grant("A", 1), 1u);
}

TEST_F(LeaseTableTest, ReadyFromUnknownPeerGrantsNothing) {
  EXPECT_EQ(table_.Grant("ghost", 3), 0u);
  EXPECT_TRUE(table_.WorkersWithCredit().empty());
}

TEST_F(LeaseTableTest, CapacityIsClampedToAtLeastOne) {
  Join("A", 0, 5);
  EXPECT_EQ(table_.Credits("A"), 1u);
}

TEST_F(LeaseTableTest, WorkersWithCreditLeastRecentlyLeasedFirst) {
  Join("A", 2, 2);
  Join("B", 2, 2);
  EXPECT_EQ(table_.WorkersWithCredit(), (std::vector<std::string>{"A", "B"}));
  clock_.Advance(1);
  table_.AddLease("A", 1, 1);
  EXPECT_EQ(table_.WorkersWithCredit(), (std::vector<std::string>{"B", "A"}));
}

TEST_F(LeaseTableTest, LeaseExpiresAtDeadlineAndIsReturnedOnce) {
  Join("A", 1, 1);
  const Lease lease = table_.AddLease("A", 7, 1);
  EXPECT_DOUBLE_EQ(lease.deadline, 110);
  clock_.Set(109.9);
  EXPECT_TRUE(table_.ExpireLeases().empty());
  clock_.Set(110);
  std::vector<Lease> expired = table_.ExpireLeases();
  ASSERT_EQ(expired.size(), 1u);
  EXPECT_EQ(expired[0].job_id, 7u);
  EXPECT_EQ(expired[0].attempt, 1u);
  EXPECT_EQ(expired[0].worker, "host:42");
  EXPECT_TRUE(table_.ExpireLeases().empty());
  EXPECT_EQ(table_.LeaseCount("A"), 0);
  // the late result no longer matches a lease
  EXPECT_EQ(table_.Complete("A", 7, 1), LeaseMatch::kNotLeased);
}

TEST_F(LeaseTableTest, ResultForJobLeasedElsewhereIsNotHeld) {
  Join("A", 1, 1);
  Join("B", 1, 1);
  table_.AddLease("B", 7, 2);
  EXPECT_EQ(table_.Complete("A", 7, 2), LeaseMatch::kHeldByOther);
  EXPECT_EQ(table_.Complete("B", 7, 1), LeaseMatch::kHeldByOther);  // stale attempt
  EXPECT_EQ(table_.Complete("A", 99, 1), LeaseMatch::kNotLeased);
  EXPECT_TRUE(table_.Find(7).has_value());
  EXPECT_EQ(table_.Complete("B", 7, 2), LeaseMatch::kHeld);
  EXPECT_FALSE(table_.Find(7).has_value());
}

TEST_F(LeaseTableTest, WorkerSilentForLivenessTimesIntervalIsDeadWithItsLeases) {
  Join("A", 2, 2);
  Join("B", 1, 1);
  table_.AddLease("A", 1, 1);
  table_.AddLease("A", 2, 1);
  table_.AddLease("B", 3, 1);
  clock_.Advance(2);
  table_.Heard("B");
  clock_.Advance(1);  // A silent for exactly 3 s: still alive
  EXPECT_TRUE(table_.ReapDeadWorkers().empty());
  clock_.Advance(0.01);
  std::vector<LeaseTable::DeadWorker> dead = table_.ReapDeadWorkers();
  ASSERT_EQ(dead.size(), 1u);
  EXPECT_EQ(dead[0].peer, "A");
  EXPECT_NEAR(dead[0].silent_s, 3.01, 1e-9);
  ASSERT_EQ(dead[0].leases.size(), 2u);
  EXPECT_EQ(dead[0].leases[0].job_id, 1u);
  EXPECT_EQ(dead[0].leases[1].job_id, 2u);
  EXPECT_FALSE(table_.Known("A"));
  EXPECT_TRUE(table_.Known("B"));
  EXPECT_EQ(table_.LeaseCount(), 1u);
  EXPECT_EQ(table_.stats().workers_dead, 1);
}

TEST_F(LeaseTableTest, HeartbeatDueAfterIntervalOfSendSilence) {
  Join("A", 1, 0);
  Join("B", 1, 0);
  EXPECT_TRUE(table_.HeartbeatsDue().empty());
  clock_.Advance(0.5);
  table_.Sent("B");
  clock_.Advance(0.5);
  EXPECT_EQ(table_.HeartbeatsDue(), (std::vector<std::string>{"A"}));
  table_.Sent("A");
  EXPECT_TRUE(table_.HeartbeatsDue().empty());
  clock_.Advance(0.5);
  EXPECT_EQ(table_.HeartbeatsDue(), (std::vector<std::string>{"B"}));
}

TEST_F(LeaseTableTest, RemoveWorkerReturnsItsLeases) {
  Join("A", 2, 2);
  table_.AddLease("A", 5, 1);
  std::vector<Lease> leases = table_.RemoveWorker("A");
  ASSERT_EQ(leases.size(), 1u);
  EXPECT_EQ(leases[0].job_id, 5u);
  EXPECT_FALSE(table_.Known("A"));
  EXPECT_TRUE(table_.RemoveWorker("A").empty());
}

TEST_F(LeaseTableTest, ThreadsDefaultToCapacityAndNeverExceedIt) {
  EXPECT_TRUE(table_.Hello("A", "host", 1, 4, 2).empty());
  EXPECT_TRUE(table_.Hello("B", "host", 2, 3).empty());
  EXPECT_TRUE(table_.Hello("C", "host", 3, 2, 5).empty());
  EXPECT_EQ(table_.Threads("A"), 2u);
  EXPECT_EQ(table_.Threads("B"), 3u);
  EXPECT_EQ(table_.Threads("C"), 2u);
  EXPECT_EQ(table_.Threads("nobody"), 0u);
}

TEST_F(LeaseTableTest, RemovedWorkerReturnsItsLeasesOldestFirst) {
  Join("A", 4, 4);
  for (uint64_t job : {9, 3, 7, 5}) table_.AddLease("A", job, 1);  // not in id order
  (void)table_.Complete("A", 9, 1);
  std::vector<Lease> leases = table_.RemoveWorker("A");
  ASSERT_EQ(leases.size(), 3u);
  EXPECT_EQ(leases[0].job_id, 3u);
  EXPECT_EQ(leases[1].job_id, 7u);
  EXPECT_EQ(leases[2].job_id, 5u);
}

TEST_F(LeaseTableTest, SuspectIsLeasedSoloAndItsWorkerGetsNothingMoreUntilItIsBack) {
  Join("A", 3, 3);
  table_.AddSuspect(7);
  EXPECT_TRUE(table_.SuspectWaiting());
  EXPECT_EQ(table_.WaitingSuspects(), std::vector<uint64_t>{7});
  const Lease& lease = table_.AddLease("A", 7, 2);
  EXPECT_TRUE(lease.solo);
  EXPECT_TRUE(table_.HoldsSolo("A"));
  EXPECT_FALSE(table_.SuspectWaiting());  // leased, no longer waiting
  EXPECT_EQ(table_.Credits("A"), 2u);
  EXPECT_TRUE(table_.WorkersWithCredit().empty());  // credits, but solo
  EXPECT_EQ(table_.Complete("A", 7, 2), LeaseMatch::kHeld);
  EXPECT_FALSE(table_.HoldsSolo("A"));
  EXPECT_EQ(table_.WorkersWithCredit(), std::vector<std::string>{"A"});
  EXPECT_TRUE(table_.IsSuspect(7));  // until the broker hears it is done
  table_.DropSuspect(7);
  EXPECT_FALSE(table_.IsSuspect(7));
  EXPECT_FALSE(table_.AddLease("A", 8, 1).solo);
}

TEST_F(LeaseTableTest, SoloEndsWhenTheSuspectsLeaseExpires) {
  Join("A", 2, 2);
  table_.AddSuspect(4);
  table_.AddLease("A", 4, 1);
  clock_.Advance(11);
  ASSERT_EQ(table_.ExpireLeases().size(), 1u);
  EXPECT_FALSE(table_.HoldsSolo("A"));
  EXPECT_TRUE(table_.SuspectWaiting());
}

TEST_F(LeaseTableTest, SuspectLeasedToABusyWorkerIsABrokerBug) {
  Join("A", 2, 2);
  table_.AddLease("A", 1, 1);
  table_.AddSuspect(2);
  EXPECT_DEATH(table_.AddLease("A", 2, 1), "");
}

TEST_F(LeaseTableTest, NothingIsLeasedBesideASoloLease) {
  Join("A", 2, 2);
  table_.AddSuspect(2);
  table_.AddLease("A", 2, 1);
  EXPECT_DEATH(table_.AddLease("A", 3, 1), "");
}

TEST_F(LeaseTableTest, SecondHelloReturnsOldLeasesAndResetsCredits) {
  Join("A", 2, 2);
  table_.AddLease("A", 5, 1);
  std::vector<Lease> old = table_.Hello("A", "host", 43, 3);
  ASSERT_EQ(old.size(), 1u);
  EXPECT_EQ(old[0].job_id, 5u);
  EXPECT_EQ(table_.Credits("A"), 0u);
  EXPECT_EQ(table_.WorkerName("A"), "host:43");
  EXPECT_EQ(table_.Grant("A", 9), 3u);
}

// --- Deadlines, against the manual clock. ---------------------------------------

TEST_F(LeaseTableTest, EachLeaseExpiresJobDeadlineAfterItsOwnGrant) {
  Join("A", 2, 2);
  EXPECT_DOUBLE_EQ(table_.NextDeadline(), 110);
  table_.AddLease("A", 1, 1);
  clock_.Advance(5);
  EXPECT_DOUBLE_EQ(table_.NextDeadline(), 115);
  EXPECT_DOUBLE_EQ(table_.AddLease("A", 2, 1).deadline, 115);
  clock_.Set(110);
  std::vector<Lease> expired = table_.ExpireLeases();
  ASSERT_EQ(expired.size(), 1u);
  EXPECT_EQ(expired[0].job_id, 1u);
  EXPECT_TRUE(table_.Find(2).has_value());
  clock_.Set(115);
  expired = table_.ExpireLeases();
  ASSERT_EQ(expired.size(), 1u);
  EXPECT_EQ(expired[0].job_id, 2u);
  EXPECT_EQ(table_.stats().leases_expired, 2);
  EXPECT_EQ(table_.stats().leases_granted, 2);
}

TEST_F(LeaseTableTest, HearingFromTheWorkerDoesNotExtendItsLeases) {
  Join("A", 1, 1);
  table_.AddLease("A", 7, 1);
  for (int i = 0; i < 9; ++i) {  // heartbeats keep it alive, not its lease
    clock_.Advance(1);
    table_.Heard("A");
    table_.Sent("A");
  }
  EXPECT_TRUE(table_.ExpireLeases().empty());
  clock_.Advance(1);
  EXPECT_TRUE(table_.ReapDeadWorkers().empty());
  ASSERT_EQ(table_.ExpireLeases().size(), 1u);
  EXPECT_TRUE(table_.Known("A"));  // the worker stays; only the lease is lost
}

TEST_F(LeaseTableTest, CompletedLeaseNeverExpires) {
  Join("A", 1, 1);
  table_.AddLease("A", 7, 1);
  clock_.Advance(9);
  EXPECT_EQ(table_.Complete("A", 7, 1), LeaseMatch::kHeld);
  clock_.Advance(100);
  EXPECT_TRUE(table_.ExpireLeases().empty());
  EXPECT_EQ(table_.stats().leases_expired, 0);
}

TEST_F(LeaseTableTest, ExpiredLeaseFreesItsSlotForTheNextReady) {
  Join("A", 1, 1);
  table_.AddLease("A", 7, 1);
  EXPECT_EQ(table_.Grant("A", 1), 0u);  // full: the job is still held
  clock_.Advance(10);
  ASSERT_EQ(table_.ExpireLeases().size(), 1u);
  EXPECT_EQ(table_.LeaseCount("A"), 0);
  EXPECT_EQ(table_.Grant("A", 1), 1u);
  EXPECT_EQ(table_.WorkersWithCredit(), std::vector<std::string>{"A"});
}

// --- Liveness. ----------------------------------------------------------------

TEST_F(LeaseTableTest, MessagesFromUnknownOrReapedPeersChangeNothing) {
  table_.Heard("ghost");
  table_.Sent("ghost");
  EXPECT_FALSE(table_.Known("ghost"));
  Join("A", 1, 1);
  clock_.Advance(3.5);
  ASSERT_EQ(table_.ReapDeadWorkers().size(), 1u);
  table_.Heard("A");  // too late: it must say Hello again
  EXPECT_FALSE(table_.Known("A"));
  EXPECT_EQ(table_.Grant("A", 1), 0u);
  EXPECT_TRUE(table_.HeartbeatsDue().empty());
}

// --- Credits. -----------------------------------------------------------------

TEST_F(LeaseTableTest, CreditsAccumulateOverReadysAndCapacityIsClampedToTheMaximum) {
  LeaseTable table(LeaseTableOptions{1.0, 3, 10.0, /*max_capacity=*/4}, clock_);
  EXPECT_TRUE(table.Hello("A", "host", 1, 1000).empty());
  EXPECT_EQ(table.Grant("A", 1), 1u);
  EXPECT_EQ(table.Grant("A", 2), 3u);
  EXPECT_EQ(table.Grant("A", 1000), 4u);
  EXPECT_EQ(table.Threads("A"), 4u);
  table.AddLease("A", 1, 1);
  EXPECT_EQ(table.Credits("A"), 3u);
  EXPECT_EQ(table.LeaseCount("A"), 1);
}

TEST_F(LeaseTableTest, LeaseWithoutCreditIsABrokerBug) {
  Join("A", 1, 0);
  EXPECT_DEATH(table_.AddLease("A", 1, 1), "without credit");
}

TEST_F(LeaseTableTest, JobLeasedTwiceIsABrokerBug) {
  Join("A", 1, 1);
  Join("B", 1, 1);
  table_.AddLease("A", 1, 1);
  EXPECT_DEATH(table_.AddLease("B", 1, 2), "leased twice");
}

// --- Suspects. ----------------------------------------------------------------

TEST_F(LeaseTableTest, SuspectsWaitInIdOrderAndEachRunsAloneOnItsOwnWorker) {
  Join("A", 2, 2);
  Join("B", 2, 2);
  table_.AddSuspect(9);
  table_.AddSuspect(3);
  EXPECT_EQ(table_.WaitingSuspects(), (std::vector<uint64_t>{3, 9}));
  EXPECT_TRUE(table_.AddLease("A", 3, 1).solo);
  EXPECT_EQ(table_.WaitingSuspects(), std::vector<uint64_t>{9});
  EXPECT_EQ(table_.WorkersWithCredit(), std::vector<std::string>{"B"});
  EXPECT_TRUE(table_.AddLease("B", 9, 1).solo);
  EXPECT_FALSE(table_.SuspectWaiting());
  EXPECT_TRUE(table_.WorkersWithCredit().empty());
  EXPECT_TRUE(table_.HoldsSolo("A") && table_.HoldsSolo("B"));
}

TEST_F(LeaseTableTest, DeathDuringASoloLeaseReturnsOnlyTheSuspect) {
  Join("A", 3, 3);
  Join("B", 1, 1);
  table_.AddSuspect(7);
  table_.AddLease("A", 7, 2);
  clock_.Advance(2);
  table_.Heard("B");
  clock_.Advance(1.5);
  std::vector<LeaseTable::DeadWorker> dead = table_.ReapDeadWorkers();
  ASSERT_EQ(dead.size(), 1u);
  EXPECT_EQ(dead[0].peer, "A");
  ASSERT_EQ(dead[0].leases.size(), 1u);  // the death is this job's doing: an exact strike
  EXPECT_EQ(dead[0].leases[0].job_id, 7u);
  EXPECT_EQ(dead[0].leases[0].attempt, 2u);
  EXPECT_TRUE(dead[0].leases[0].solo);
  EXPECT_TRUE(table_.SuspectWaiting());  // the broker decides whether it stays suspect
}

TEST_F(LeaseTableTest, SecondHelloEndsASoloLease) {
  Join("A", 2, 2);
  table_.AddSuspect(4);
  table_.AddLease("A", 4, 1);
  std::vector<Lease> old = table_.Hello("A", "host", 43, 2);
  ASSERT_EQ(old.size(), 1u);
  EXPECT_TRUE(old[0].solo);
  EXPECT_FALSE(table_.HoldsSolo("A"));
  EXPECT_EQ(table_.LeaseCount("A"), 0);
  EXPECT_EQ(table_.WaitingSuspects(), std::vector<uint64_t>{4});
  table_.Grant("A", 2);
  EXPECT_TRUE(table_.AddLease("A", 4, 2).solo);  // leasable again, alone
}

}  // namespace
}  // namespace ercs
