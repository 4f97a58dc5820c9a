// Broker over real loopback sockets, with DEALERs in the test thread playing
// workers and a FakeBoard. The broker runs on a ManualClock, so heartbeat,
// liveness and deadline behaviour is driven explicitly; real time only
// bounds how long a test waits for messages to cross the loopback.
#include "master/broker.h"

#include <arpa/inet.h>
#include <signal.h>
#include <sys/time.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <thread>

#include <gtest/gtest.h>
#include <zmq.hpp>

#include "common/clock.h"
#include "common/task.h"
#include "proto/wire_codec.h"
#include "tests/master/broker_test_util.h"
#include "tests/master/fake_board.h"

namespace ercs {
namespace {

using testing::FakeBoard;
using testing::FakeWorker;
using testing::PumpUntil;

Job MakeJob(uint64_t id) {
  Job job;
  job.id = id;
  job.morphology_text = "name x\nroot A\ndepth 0\nnode A\n";
  job.genes = {0.5};
  return job;
}

class BrokerTest : public ::testing::Test {
 protected:
  void StartBroker(BrokerOptions options = {}) {
    options.bind = "tcp://127.0.0.1:*";
    options.zmtp_heartbeats = false;  // liveness here is the application's, on the manual clock
    if (options.local_token.empty()) options.local_token = testing::kFakeWorkerToken;
    broker_ = std::make_unique<Broker>(options, board_, clock_);
    ASSERT_TRUE(broker_->Bind().ok());
    endpoint_ = broker_->endpoint();
  }
  void AddJobs(int n) {
    for (int i = 1; i <= n; ++i) board_.Add(MakeJob(i));
  }
  bool Pump(const std::function<bool()>& done, const std::function<void()>& step = nullptr,
            double timeout_s = 5) {
    return PumpUntil(*broker_, done, step, timeout_s);
  }
  // `w` says Hello with all its capacity as credit; true once it has `jobs` jobs.
  bool JoinAndTake(FakeWorker& w, uint32_t capacity, uint32_t pid, size_t jobs, uint32_t threads = 0) {
    w.Hello(capacity, pid, threads);
    w.Ready(capacity);
    return Pump([&] { return w.jobs.size() == jobs; }, [&] { w.Drain(); });
  }
  // `w` answers (job, attempt) and takes one more.
  static void Answer(FakeWorker& w, uint64_t job, uint32_t attempt) {
    w.Result(job, attempt, 1.0);
    w.Ready(1);
  }
  // Waits until the broker has received `n` messages in all.
  bool Received(int64_t n) {
    return Pump([&] { return broker_->stats().messages_received >= n; });
  }

  zmq::context_t context_;
  ManualClock clock_{1000};
  FakeBoard board_;
  std::unique_ptr<Broker> broker_;
  std::string endpoint_;
};

TEST_F(BrokerTest, JobsFlowAndEveryResultIsCommitted) {
  StartBroker();
  AddJobs(6);
  FakeWorker w(context_, endpoint_);
  w.Hello(2);
  w.Ready(2);
  size_t answered = 0;
  int max_in_flight = 0;
  ASSERT_TRUE(Pump([&] { return board_.Done(); },
                   [&] {
                     w.Drain();
                     max_in_flight = std::max(max_in_flight, static_cast<int>(w.jobs.size() - answered));
                     for (; answered < w.jobs.size(); ++answered) {
                       w.Result(w.jobs[answered].job_id(), w.jobs[answered].attempt(), 1.0 * answered);
                       w.Ready(1);
                     }
                   }));
  EXPECT_EQ(board_.Accepted(), 6);
  EXPECT_EQ(board_.commits.size(), 6u);
  EXPECT_EQ(board_.commits[0].worker, "testhost:1234");
  EXPECT_LE(max_in_flight, 2);
  EXPECT_TRUE(board_.releases.empty());
  for (const wire::Job& j : w.jobs) EXPECT_EQ(j.attempt(), 1u);
}

TEST_F(BrokerTest, NoWorkerForTenSecondsSaysHowToStartOneOncePerStretch) {
  StartBroker();
  AddJobs(2);
  Pump([] { return false; }, [] {}, 0.1);
  clock_.Advance(kNoWorkerHintS - 1);
  Pump([] { return false; }, [] {}, 0.1);
  EXPECT_EQ(broker_->stats().no_worker_hints, 0);
  clock_.Advance(2);
  ASSERT_TRUE(Pump([&] { return broker_->stats().no_worker_hints == 1; }));
  clock_.Advance(60);
  Pump([] { return false; }, [] {}, 0.1);
  EXPECT_EQ(broker_->stats().no_worker_hints, 1);  // once per stretch
  // a worker comes and goes: the next stretch says it again
  FakeWorker w(context_, endpoint_);
  ASSERT_TRUE(JoinAndTake(w, 1, 77, 1));
  w.Bye();
  ASSERT_TRUE(Pump([&] { return broker_->stats().workers_left == 1; }));
  Pump([] { return false; }, [] {}, 0.1);
  clock_.Advance(kNoWorkerHintS + 1);
  ASSERT_TRUE(Pump([&] { return broker_->stats().no_worker_hints == 2; }));
}

TEST_F(BrokerTest, WorkerGetsNoMoreJobsThanItsCredits) {
  StartBroker();
  AddJobs(5);
  FakeWorker w(context_, endpoint_);
  w.Hello(3);
  w.Ready(1);
  ASSERT_TRUE(Received(2));
  Pump([] { return false; }, [&] { w.Drain(); }, 0.2);
  ASSERT_EQ(w.jobs.size(), 1u);
  w.Ready(1);
  ASSERT_TRUE(Pump([&] { return w.jobs.size() == 2; }, [&] { w.Drain(); }));
  Pump([] { return false; }, [&] { w.Drain(); }, 0.2);
  EXPECT_EQ(w.jobs.size(), 2u);
  EXPECT_EQ(broker_->lease_count(), 2u);
}

TEST_F(BrokerTest, ReadyBeyondCapacityIsClamped) {
  StartBroker();
  AddJobs(5);
  FakeWorker w(context_, endpoint_);
  w.Hello(2);
  w.Ready(100);
  ASSERT_TRUE(Received(2));
  Pump([] { return false; }, [&] { w.Drain(); }, 0.2);
  EXPECT_EQ(w.jobs.size(), 2u);
}

TEST_F(BrokerTest, ExpiredLeaseIsReleasedAndReleasedJobGoesToAnotherWorker) {
  BrokerOptions options;
  options.job_deadline_s = 10;
  options.liveness = 1000;  // only the deadline matters here
  StartBroker(options);
  AddJobs(1);
  FakeWorker a(context_, endpoint_);
  a.Hello(1, 1);
  a.Ready(1);
  ASSERT_TRUE(Pump([&] { return a.jobs.size() == 1; }, [&] { a.Drain(); }));
  EXPECT_DOUBLE_EQ(board_.leases[0].deadline, 1010);
  FakeWorker b(context_, endpoint_);
  b.Hello(1, 2);
  b.Ready(1);
  ASSERT_TRUE(Received(4));

  clock_.Advance(10);
  ASSERT_TRUE(Pump([&] { return b.jobs.size() == 1; }, [&] { b.Drain(); }));
  ASSERT_EQ(board_.releases.size(), 1u);
  EXPECT_EQ(board_.releases[0].reason, "lease deadline passed");
  // its only lease: the worker is taken for hung, a strike like a death
  EXPECT_TRUE(board_.releases[0].worker_died);
  EXPECT_EQ(b.jobs[0].job_id(), 1u);
  EXPECT_EQ(b.jobs[0].attempt(), 2u);

  // the old lease's late result is dropped (a lease held by another worker)
  a.Result(1, 1, 4.0);
  ASSERT_TRUE(Pump([&] { return broker_->stats().results_unheld == 1; }));
  EXPECT_TRUE(board_.commits.empty());
  b.Result(1, 2, 5.0);
  ASSERT_TRUE(Pump([&] { return board_.commits.size() == 1; }));
  EXPECT_EQ(board_.commits[0].disposition, ResultDisposition::kAccepted);
  EXPECT_EQ(board_.commits[0].result.attempt, 2u);
}

TEST_F(BrokerTest, AnExpiryOnAWorkerHoldingSeveralStrikesNoneAndDrainsIt) {
  BrokerOptions options;
  options.job_deadline_s = 10;
  options.liveness = 1000;
  std::vector<uint32_t> hung_pids;
  options.on_hung_worker = [&](const std::string&, uint32_t pid) { hung_pids.push_back(pid); };
  StartBroker(options);
  AddJobs(3);
  FakeWorker a(context_, endpoint_);
  a.Hello(2, 77);
  a.Ready(2);
  ASSERT_TRUE(Pump([&] { return a.jobs.size() == 2; }, [&] { a.Drain(); }));
  clock_.Advance(10);
  ASSERT_TRUE(Pump([&] { return board_.releases.size() == 2; }));
  for (const auto& r : board_.releases) EXPECT_FALSE(r.worker_died) << r.reason;  // ambiguous: no strike
  EXPECT_EQ(hung_pids, std::vector<uint32_t>{77});
  EXPECT_EQ(broker_->stats().workers_drained, 1);
  // drained: credits or not, nothing more until it answers
  a.Ready(2);
  ASSERT_TRUE(Received(3));
  ASSERT_FALSE(Pump([&] { return a.jobs.size() > 2; }, [&] { a.Drain(); }, 0.5));
  a.Result(a.jobs[0].job_id(), a.jobs[0].attempt(), 1.0);  // a late answer lifts it
  ASSERT_TRUE(Pump([&] { return a.jobs.size() > 2; }, [&] { a.Drain(); }));
}

TEST_F(BrokerTest, ATimeoutFromTheSoleHolderIsAStrike) {
  BrokerOptions options;
  options.liveness = 1000;
  StartBroker(options);
  AddJobs(1);
  FakeWorker a(context_, endpoint_);
  a.Hello(1);
  a.Ready(1);
  ASSERT_TRUE(Pump([&] { return a.jobs.size() == 1; }, [&] { a.Drain(); }));
  wire::Envelope e;
  e.mutable_timeout()->set_job_id(a.jobs[0].job_id() + 100);  // not its job: ignored
  e.mutable_timeout()->set_attempt(1);
  a.Send(e);
  e.mutable_timeout()->set_job_id(a.jobs[0].job_id());
  e.mutable_timeout()->set_elapsed_s(61);
  e.mutable_timeout()->set_limit_s(60);
  a.Send(e);
  ASSERT_TRUE(Pump([&] { return board_.releases.size() == 1; }));
  EXPECT_TRUE(board_.releases[0].worker_died);
  EXPECT_EQ(board_.releases[0].reason.rfind("evaluation timed out after 61.0 s (limit 60.0 s)", 0), 0u)
      << board_.releases[0].reason;
  EXPECT_EQ(broker_->stats().timeouts_received, 1);
}

TEST_F(BrokerTest, LateResultIsDroppedAndTheJobRunsAgain) {
  BrokerOptions options;
  options.job_deadline_s = 10;
  options.liveness = 1000;
  StartBroker(options);
  AddJobs(1);
  FakeWorker a(context_, endpoint_);
  a.Hello(1);
  a.Ready(1);
  ASSERT_TRUE(Pump([&] { return a.jobs.size() == 1; }, [&] { a.Drain(); }));
  clock_.Advance(11);
  ASSERT_TRUE(Pump([&] { return board_.releases.size() == 1; }));
  a.Result(1, 1, 3.0);  // its lease is gone: only leased work is stored
  ASSERT_TRUE(Pump([&] { return broker_->stats().results_unheld == 1; }));
  EXPECT_TRUE(board_.commits.empty());
  // the answer lifts its drain, and the job (pending again) is leased anew
  a.Ready(1);
  ASSERT_TRUE(Pump([&] { return a.jobs.size() == 2; }, [&] { a.Drain(); }));
  EXPECT_EQ(a.jobs[1].attempt(), 2u);
  a.Result(1, 2, 3.0);
  ASSERT_TRUE(Pump([&] { return board_.commits.size() == 1; }));
  EXPECT_EQ(board_.commits[0].disposition, ResultDisposition::kAccepted);
}

TEST_F(BrokerTest, SilentWorkerIsDeadAfterLivenessIntervalsAndItsJobIsReleased) {
  BrokerOptions options;
  options.heartbeat_interval_s = 1;
  options.liveness = 3;
  StartBroker(options);
  AddJobs(1);
  FakeWorker a(context_, endpoint_);
  a.Hello(1, 1);
  a.Ready(1);
  ASSERT_TRUE(Pump([&] { return a.jobs.size() == 1; }, [&] { a.Drain(); }));
  FakeWorker b(context_, endpoint_);
  b.Hello(1, 2);
  b.Ready(1);
  ASSERT_TRUE(Received(4));

  clock_.Advance(2);
  b.Heartbeat();
  ASSERT_TRUE(Received(5));
  clock_.Advance(1);  // a silent for exactly 3 s: alive
  ASSERT_TRUE(broker_->PollOnce(0).ok());
  EXPECT_TRUE(board_.releases.empty());
  EXPECT_EQ(broker_->worker_count(), 2u);

  clock_.Advance(0.5);
  ASSERT_TRUE(Pump([&] { return b.jobs.size() == 1; }, [&] { b.Drain(); }));
  ASSERT_EQ(board_.releases.size(), 1u);
  EXPECT_EQ(board_.releases[0].reason, "worker silent (dead)");
  EXPECT_TRUE(board_.releases[0].worker_died);
  EXPECT_EQ(b.jobs[0].attempt(), 2u);
  EXPECT_EQ(broker_->worker_count(), 1u);
}

TEST_F(BrokerTest, MasterHeartbeatsIdleWorkersEveryInterval) {
  StartBroker();
  FakeWorker w(context_, endpoint_);
  w.Hello(1);
  ASSERT_TRUE(Received(1));
  ASSERT_TRUE(broker_->PollOnce(0).ok());
  w.Drain();
  EXPECT_EQ(w.heartbeats, 0);
  clock_.Advance(1);
  ASSERT_TRUE(Pump([&] { return w.heartbeats == 1; }, [&] { w.Drain(); }));
  Pump([] { return false; }, [&] { w.Drain(); }, 0.1);
  EXPECT_EQ(w.heartbeats, 1);  // not again until another interval passes
}

TEST_F(BrokerTest, DisconnectedWorkersJobIsReleasedAsDeathAndReLeased) {
  BrokerOptions options;
  options.liveness = 1000;  // detection by EHOSTUNREACH, not by silence...
  options.job_deadline_s = 1e6;  // ...nor by the deadline
  StartBroker(options);
  AddJobs(1);
  FakeWorker a(context_, endpoint_);
  a.Hello(1, 1);
  a.Ready(1);
  ASSERT_TRUE(Pump([&] { return a.jobs.size() == 1; }, [&] { a.Drain(); }));
  FakeWorker b(context_, endpoint_);
  b.Hello(1, 2);
  b.Ready(1);
  ASSERT_TRUE(Received(4));
  a.Close();  // like kill -9: the TCP connection drops

  // each heartbeat round probes a; once libzmq has seen the disconnect the
  // send fails with EHOSTUNREACH
  ASSERT_TRUE(Pump([&] { return b.jobs.size() == 1; },
                   [&] {
                     clock_.Advance(1);
                     b.Drain();
                     std::this_thread::sleep_for(std::chrono::milliseconds(10));
                   }));
  ASSERT_EQ(board_.releases.size(), 1u);
  EXPECT_EQ(board_.releases[0].reason, "worker disconnected");
  EXPECT_TRUE(board_.releases[0].worker_died);
  EXPECT_EQ(b.jobs[0].attempt(), 2u);
}

// Churn and preemption are no evidence against a job: peers with no record
// (not the master's own, no accepted result) that take a lease and vanish
// strike nothing, however many of them there are.
TEST_F(BrokerTest, PeersWithNoRecordThatTakeALeaseAndVanishStrikeNothing) {
  BrokerOptions options;
  options.liveness = 1000;
  options.job_deadline_s = 1e6;
  StartBroker(options);
  AddJobs(1);
  FakeWorker honest(context_, endpoint_);
  honest.Hello(1, 1);
  for (int i = 0; i < 5; ++i) {
    FakeWorker churner(context_, endpoint_);
    churner.token.clear();
    churner.Hello(1, 100 + i);
    churner.Ready(1);
    ASSERT_TRUE(Pump([&] { return churner.jobs.size() == 1; }, [&] { churner.Drain(); }));
    churner.Close();
    ASSERT_TRUE(Pump([&] { return board_.releases.size() == static_cast<size_t>(i + 1); },
                     [&] {
                       clock_.Advance(1);
                       honest.Drain();
                       std::this_thread::sleep_for(std::chrono::milliseconds(10));
                     }));
    EXPECT_FALSE(board_.releases.back().worker_died) << board_.releases.back().reason;
  }
  EXPECT_FALSE(board_.IsQuarantined(1));
  EXPECT_EQ(broker_->stats().strikes_withheld, 5);
  // the job is still healthy and runs on the worker that stayed
  honest.Ready(1);
  ASSERT_TRUE(Pump([&] { return honest.jobs.size() == 1; }, [&] { honest.Drain(); }));
  honest.Result(1, honest.jobs[0].attempt(), 2.0);
  ASSERT_TRUE(Pump([&] { return board_.commits.size() == 1; }));
  EXPECT_EQ(board_.commits[0].disposition, ResultDisposition::kAccepted);
}

TEST_F(BrokerTest, AStrangerWithAnAcceptedResultIsAWitnessAndItsErrorsCountOnlyThen) {
  BrokerOptions options;
  options.liveness = 1000;
  StartBroker(options);
  AddJobs(3);
  FakeWorker w(context_, endpoint_);
  w.token.clear();
  w.Hello(1, 7);
  w.Ready(1);
  ASSERT_TRUE(Pump([&] { return w.jobs.size() == 1; }, [&] { w.Drain(); }));
  wire::Envelope e;
  e.mutable_error()->set_job_id(w.jobs[0].job_id());
  e.mutable_error()->set_attempt(w.jobs[0].attempt());
  e.mutable_error()->set_message("cannot run it");
  w.Send(e);  // no record yet: the job goes back, not failed
  ASSERT_TRUE(Pump([&] { return board_.releases.size() == 1; }));
  EXPECT_FALSE(board_.releases[0].worker_died);
  EXPECT_TRUE(board_.fails.empty());
  w.Ready(1);
  ASSERT_TRUE(Pump([&] { return w.jobs.size() == 2; }, [&] { w.Drain(); }));
  w.Result(w.jobs[1].job_id(), w.jobs[1].attempt(), 1.0);  // now it has a record
  ASSERT_TRUE(Pump([&] { return board_.commits.size() == 1; }));
  w.Ready(1);
  ASSERT_TRUE(Pump([&] { return w.jobs.size() == 3; }, [&] { w.Drain(); }));
  e.mutable_error()->set_job_id(w.jobs[2].job_id());
  e.mutable_error()->set_attempt(w.jobs[2].attempt());
  w.Send(e);
  ASSERT_TRUE(Pump([&] { return board_.fails.size() == 1; }));
}

TEST_F(BrokerTest, TwoPeersClaimingOneHostAndPidAreTwoWorkers) {
  StartBroker();
  AddJobs(2);
  FakeWorker a(context_, endpoint_), b(context_, endpoint_);
  a.Hello(1, 42);
  a.Ready(1);
  ASSERT_TRUE(Pump([&] { return a.jobs.size() == 1; }, [&] { a.Drain(); }));
  b.Hello(1, 42);  // the same host:pid: a clone
  b.Ready(1);
  ASSERT_TRUE(Pump([&] { return b.jobs.size() == 1; }, [&] { b.Drain(); }));
  a.Result(a.jobs[0].job_id(), 1, 1.0);
  b.Result(b.jobs[0].job_id(), 1, 2.0);
  ASSERT_TRUE(Pump([&] { return board_.commits.size() == 2; }));
  std::set<std::string> names;
  for (const auto& c : board_.commits) names.insert(c.worker);
  EXPECT_EQ(names, (std::set<std::string>{"testhost:42", "testhost:42#2"}));
}

TEST_F(BrokerTest, ASpringSweepRefusesAWorkerThatKnowsOnlyTheServo) {
  BrokerOptions options;
  options.require_spring_drive = true;
  StartBroker(options);
  AddJobs(1);
  FakeWorker old(context_, endpoint_);  // its Hello says nothing of drives: older than them
  old.Hello(1, 11);
  old.Ready(1);
  ASSERT_TRUE(Pump([&] { return old.byes == 1; }, [&] { old.Drain(); }));
  EXPECT_TRUE(old.jobs.empty());
  FakeWorker current(context_, endpoint_);
  current.drives = kDrivesVersion;
  current.Hello(1, 12);
  current.Ready(1);
  ASSERT_TRUE(Pump([&] { return current.jobs.size() == 1; }, [&] { current.Drain(); }));
}

TEST_F(BrokerTest, AMasterThatAdmitsOnlyItsOwnWorkersRefusesAStranger) {
  BrokerOptions options;
  options.require_local_token = true;
  StartBroker(options);
  AddJobs(1);
  FakeWorker stranger(context_, endpoint_);
  stranger.token = "a guess";
  stranger.Hello(1, 9);
  stranger.Ready(1);
  ASSERT_TRUE(Pump([&] { return stranger.byes == 1; }, [&] { stranger.Drain(); }));
  EXPECT_TRUE(stranger.jobs.empty());
  EXPECT_EQ(broker_->stats().workers_refused, 1);
  FakeWorker own(context_, endpoint_);
  own.Hello(1, 10);
  own.Ready(1);
  ASSERT_TRUE(Pump([&] { return own.jobs.size() == 1; }, [&] { own.Drain(); }));
}

// Jobs fill the workers' evaluation threads before their queues: the last
// job goes to the idle worker, not into the queue of a busy one.
TEST_F(BrokerTest, IdleWorkerGetsTheLastJobBeforeABusyWorkerQueuesIt) {
  StartBroker();
  AddJobs(5);
  FakeWorker a(context_, endpoint_);
  ASSERT_TRUE(JoinAndTake(a, 2, 1, 2, 1));  // one thread, one job prefetched: 1, 2
  FakeWorker b(context_, endpoint_);
  ASSERT_TRUE(JoinAndTake(b, 2, 2, 2, 1));  // 3, 4
  const int64_t heard = broker_->stats().messages_received;
  // in one loop turn: b is empty with 2 credits; a runs job 2 with 1 credit
  // and comes first (leased at the same time, registered first)
  Answer(b, 3, 1);
  Answer(b, 4, 1);
  Answer(a, 1, 1);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_TRUE(broker_->PollOnce(0).ok());
  ASSERT_EQ(broker_->stats().messages_received, heard + 6) << "the messages did not arrive in one turn";
  Pump([] { return false; }, [&] { a.Drain(); b.Drain(); }, 0.1);
  ASSERT_EQ(b.jobs.size(), 3u);
  EXPECT_EQ(b.jobs[2].job_id(), 5u);
  EXPECT_EQ(a.jobs.size(), 2u);
}

// Crash attribution (PROTOCOL.md): a worker that dies holding several jobs
// strikes none of them; each becomes a suspect and runs alone.
TEST_F(BrokerTest, WorkerThatDiesHoldingSeveralJobsStrikesNoneAndEachThenRunsAlone) {
  BrokerOptions options;
  options.job_deadline_s = 1e6;
  StartBroker(options);
  AddJobs(5);
  FakeWorker a(context_, endpoint_);
  ASSERT_TRUE(JoinAndTake(a, 2, 1, 2));  // 1, 2
  FakeWorker b(context_, endpoint_);
  ASSERT_TRUE(JoinAndTake(b, 2, 2, 2));  // 3, 4
  const int64_t heard = broker_->stats().messages_received;
  clock_.Advance(3.5);
  b.Heartbeat();  // b stays alive, a is silent for 3.5 s: dead
  ASSERT_TRUE(Received(heard + 1));
  ASSERT_TRUE(Pump([&] { return board_.releases.size() == 2; }));
  for (const auto& r : board_.releases) {
    EXPECT_FALSE(r.worker_died) << "job " << r.job_id << ": " << r.reason;
    EXPECT_NE(r.reason.find("no strike, each runs alone next"), std::string::npos) << r.reason;
  }
  // b is busy: while suspects wait it gets nothing, not even job 5
  Answer(b, 3, 1);
  Pump([] { return false; }, [&] { b.Drain(); }, 0.1);
  ASSERT_EQ(b.jobs.size(), 2u);
  // empty, b takes suspect 1 alone, although it has two credits
  Answer(b, 4, 1);
  ASSERT_TRUE(Pump([&] { return b.jobs.size() == 3; }, [&] { b.Drain(); }));
  EXPECT_EQ(b.jobs[2].job_id(), 1u);
  EXPECT_EQ(b.jobs[2].attempt(), 2u);
  Pump([] { return false; }, [&] { b.Drain(); }, 0.1);
  ASSERT_EQ(b.jobs.size(), 3u);
  // then suspect 2 alone, then job 5 and prefetch again
  Answer(b, 1, 2);
  ASSERT_TRUE(Pump([&] { return b.jobs.size() == 4; }, [&] { b.Drain(); }));
  EXPECT_EQ(b.jobs[3].job_id(), 2u);
  Answer(b, 2, 2);
  ASSERT_TRUE(Pump([&] { return b.jobs.size() == 5; }, [&] { b.Drain(); }));
  EXPECT_EQ(b.jobs[4].job_id(), 5u);
  b.Result(5, 1, 1.0);
  ASSERT_TRUE(Pump([&] { return board_.Done(); }));
  EXPECT_EQ(board_.releases.size(), 2u);
}

TEST_F(BrokerTest, SuspectWhoseSoloWorkerDiesIsStruckAndRunsAloneAgain) {
  BrokerOptions options;
  options.job_deadline_s = 1e6;
  StartBroker(options);
  AddJobs(2);
  FakeWorker a(context_, endpoint_);
  ASSERT_TRUE(JoinAndTake(a, 2, 1, 2));
  clock_.Advance(3.5);
  ASSERT_TRUE(Pump([&] { return board_.releases.size() == 2; }));  // no strikes
  FakeWorker c(context_, endpoint_);
  ASSERT_TRUE(JoinAndTake(c, 2, 3, 1));
  EXPECT_EQ(c.jobs[0].job_id(), 1u);
  clock_.Advance(3.5);  // c dies running suspect 1 alone: 1's doing
  ASSERT_TRUE(Pump([&] { return board_.releases.size() == 3; }));
  EXPECT_EQ(board_.releases[2].job_id, 1u);
  EXPECT_TRUE(board_.releases[2].worker_died);
  EXPECT_EQ(board_.releases[2].reason, "worker silent (dead)");
  FakeWorker d(context_, endpoint_);
  ASSERT_TRUE(JoinAndTake(d, 2, 4, 1));
  EXPECT_EQ(d.jobs[0].job_id(), 1u);  // still a suspect: alone again
  EXPECT_EQ(d.jobs[0].attempt(), 3u);
  Answer(d, 1, 3);
  ASSERT_TRUE(Pump([&] { return d.jobs.size() == 2; }, [&] { d.Drain(); }));
  EXPECT_EQ(d.jobs[1].job_id(), 2u);
  d.Result(2, 2, 1.0);
  ASSERT_TRUE(Pump([&] { return board_.Done(); }));
  EXPECT_EQ(std::count_if(board_.releases.begin(), board_.releases.end(), [](const auto& r) { return r.worker_died; }), 1);
}

TEST_F(BrokerTest, ByeReleasesLeasesWithoutAStrike) {
  StartBroker();
  AddJobs(2);
  FakeWorker w(context_, endpoint_);
  w.Hello(2);
  w.Ready(2);
  ASSERT_TRUE(Pump([&] { return w.jobs.size() == 2; }, [&] { w.Drain(); }));
  w.Bye();
  ASSERT_TRUE(Pump([&] { return board_.releases.size() == 2; }));
  for (const auto& r : board_.releases) {
    EXPECT_EQ(r.reason, "worker left");
    EXPECT_FALSE(r.worker_died);
  }
  EXPECT_EQ(broker_->worker_count(), 0u);
}

TEST_F(BrokerTest, ErrorFromLeaseHolderFailsTheJobButStrayErrorsDoNot) {
  StartBroker();
  AddJobs(1);
  FakeWorker w(context_, endpoint_);
  w.Hello(1, 1);
  w.Ready(1);
  ASSERT_TRUE(Pump([&] { return w.jobs.size() == 1; }, [&] { w.Drain(); }));
  FakeWorker stray(context_, endpoint_);
  stray.Hello(1, 2);
  stray.SendFrames({EncodeError(1, 1, "not mine")});
  ASSERT_TRUE(Received(4));
  EXPECT_TRUE(board_.fails.empty());
  w.SendFrames({EncodeError(1, 1, "job 1:1: unknown node 'Q'")});
  ASSERT_TRUE(Pump([&] { return board_.fails.size() == 1; }));
  EXPECT_EQ(board_.fails[0].reason, "job 1:1: unknown node 'Q'");
  EXPECT_TRUE(board_.IsQuarantined(1));
}

TEST_F(BrokerTest, NonFiniteResultIsNeverCommittedAndCountsAStrike) {
  StartBroker();
  AddJobs(1);
  FakeWorker w(context_, endpoint_);
  w.Hello(1);
  w.Ready(1);
  ASSERT_TRUE(Pump([&] { return w.jobs.size() == 1; }, [&] { w.Drain(); }));
  w.Result(1, 1, std::numeric_limits<double>::quiet_NaN());
  w.Ready(1);
  ASSERT_TRUE(Pump([&] { return w.jobs.size() == 2; }, [&] { w.Drain(); }));
  EXPECT_TRUE(board_.commits.empty());
  ASSERT_EQ(board_.releases.size(), 1u);
  EXPECT_EQ(board_.releases[0].reason, "result rejected: non-finite");
  EXPECT_TRUE(board_.releases[0].worker_died);
  EXPECT_EQ(w.jobs[1].attempt(), 2u);
  EXPECT_EQ(broker_->stats().results_rejected, 1);
}

TEST_F(BrokerTest, ResultFromAPeerThatNeverSaidHelloIsDroppedAndNeverReachesTheBoard) {
  StartBroker();
  AddJobs(1);
  FakeWorker w(context_, endpoint_);
  for (int i = 0; i < 50; ++i) w.Result(1, 1, 2.0);  // a sprayer: no Hello, no lease
  ASSERT_TRUE(Pump([&] { return broker_->stats().results_unknown_peer == 50; }));
  EXPECT_TRUE(board_.commits.empty());
  // the job is still there for a worker that is leased it
  FakeWorker a(context_, endpoint_);
  a.Hello(1);
  a.Ready(1);
  ASSERT_TRUE(Pump([&] { return a.jobs.size() == 1; }, [&] { a.Drain(); }));
  EXPECT_EQ(a.jobs[0].attempt(), 1u);
}

// Sends `bytes` over a plain TCP connection to the broker's port.
void SendRawTcp(const std::string& endpoint, const std::string& bytes) {
  const int port = std::stoi(endpoint.substr(endpoint.rfind(':') + 1));
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
  ASSERT_EQ(send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL), static_cast<ssize_t>(bytes.size()));
  close(fd);
}

TEST_F(BrokerTest, HostileInputIsLoggedAndDroppedAndGoodWorkersAreStillServed) {
  BrokerOptions options;
  options.max_message_bytes = 4096;
  StartBroker(options);
  AddJobs(3);

  FakeWorker bad(context_, endpoint_);
  wire::Envelope future;
  future.set_protocol_version(7);
  future.mutable_heartbeat();
  std::string future_bytes;
  future.SerializeToString(&future_bytes);
  wire::Envelope bodiless;
  bodiless.set_protocol_version(wire::VERSION_CURRENT);
  std::string bodiless_bytes;
  bodiless.SerializeToString(&bodiless_bytes);
  wire::Envelope job;
  *job.mutable_job() = JobToWire(MakeJob(99));

  bad.SendFrames({""});                                  // empty frame
  bad.SendFrames({std::string("\x12\x64\x01", 3)});      // malformed protobuf
  bad.SendFrames({future_bytes});                        // wrong version
  bad.SendFrames({bodiless_bytes});                      // no body
  bad.SendFrames({EncodeHeartbeat(), EncodeHeartbeat()});  // two frames
  bad.SendFrames({EncodeEnvelope(job)});                 // workers do not send jobs
  bad.Ready(5);                                          // credits before Hello
  ASSERT_TRUE(Received(7));
  EXPECT_EQ(broker_->stats().bad_messages, 7);
  EXPECT_EQ(broker_->worker_count(), 0u);

  // random bytes on raw TCP connections: libzmq either refuses the handshake
  // or (ZMTP 1.0 fallback) turns them into garbage messages we must refuse
  std::mt19937 rng(12345);
  for (int i = 0; i < 5; ++i) {
    std::string junk(1 + rng() % 2000, '\0');
    for (char& c : junk) c = static_cast<char>(rng());
    SendRawTcp(endpoint_, junk);
  }

  // a frame over ZMQ_MAXMSGSIZE: libzmq drops that peer, nothing reaches us
  FakeWorker huge(context_, endpoint_);
  huge.SendFrames({std::string(8192, 'x')});

  FakeWorker good(context_, endpoint_);
  good.Hello(1);
  good.Ready(1);
  size_t answered = 0;
  ASSERT_TRUE(Pump([&] { return board_.Done(); },
                   [&] {
                     good.Drain();
                     for (; answered < good.jobs.size(); ++answered) {
                       good.Result(good.jobs[answered].job_id(), 1, 1.0);
                       good.Ready(1);
                     }
                   }));
  EXPECT_EQ(board_.Accepted(), 3);
  EXPECT_EQ(board_.commits.size(), 3u);
  EXPECT_EQ(broker_->worker_count(), 1u);
}

TEST_F(BrokerTest, RunStopsOnFlagAndSaysByeToWorkers) {
  StartBroker();
  AddJobs(1);
  FakeWorker w(context_, endpoint_);
  w.Hello(1);
  w.Ready(1);
  std::atomic<bool> stop{false};
  Status result;
  std::thread runner([&] { result = broker_->Run(stop); });
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (w.jobs.empty() && std::chrono::steady_clock::now() < give_up) {
    w.Drain();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(w.jobs.size(), 1u);
  stop = true;
  runner.join();
  EXPECT_TRUE(result.ok()) << result.message();
  while (w.byes == 0 && std::chrono::steady_clock::now() < give_up) {
    w.Drain();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(w.byes, 1);
  // the lease still out is handed back to the board
  ASSERT_EQ(board_.releases.size(), 1u);
  EXPECT_EQ(board_.releases[0].reason, "master stopping");
  EXPECT_FALSE(board_.releases[0].worker_died);
}

TEST_F(BrokerTest, RunReturnsWhenTheBoardIsFinished) {
  StartBroker();
  board_.finish_when_done = true;
  std::atomic<bool> stop{false};
  EXPECT_TRUE(broker_->Run(stop).ok());  // no jobs: finished at once
}

class FailingBoard : public FakeBoard {
 public:
  StatusOr<ResultDisposition> CommitResult(const JobResult&, std::string_view) override {
    return Status::IOError("disk full");
  }
};

TEST(BrokerCommit, FailedCommitStopsTheBrokerWithAnError) {
  zmq::context_t context;
  ManualClock clock;
  FailingBoard board;
  board.Add(MakeJob(1));
  BrokerOptions options;
  options.bind = "tcp://127.0.0.1:*";
  Broker broker(options, board, clock);
  ASSERT_TRUE(broker.Bind().ok());
  FakeWorker w(context, broker.endpoint());
  w.Hello(1);
  w.Ready(1);
  Status failed;
  bool sent = false;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (failed.ok() && std::chrono::steady_clock::now() < give_up) {
    failed = broker.PollOnce(5);
    w.Drain();
    if (!sent && !w.jobs.empty()) {
      w.Result(w.jobs[0].job_id(), w.jobs[0].attempt(), 1.0);  // the result of its lease
      sent = true;
    }
  }
  EXPECT_EQ(failed.message(), "job board failed: disk full");
  EXPECT_TRUE(failed.IsIOError()) << failed.ToString();  // the board's code is kept
}

// Counts batches and batches begun while one was open (the SQLite ledger
// refuses those); with `fail_leases`, a batch that leased a job fails to commit.
class BatchBoard : public FakeBoard {
 public:
  explicit BatchBoard(bool fail_leases) : fail_leases_(fail_leases) {}
  Status BeginBatch() override {
    ++begun;
    if (open_) ++nested;
    open_ = true;
    leases_at_begin_ = leases.size();
    return OkStatus();
  }
  Status CommitBatch() override {
    open_ = false;
    if (fail_leases_ && leases.size() > leases_at_begin_) return Status::IOError("disk full");
    ++committed;
    return OkStatus();
  }
  int begun = 0, committed = 0, nested = 0;

 private:
  bool fail_leases_;
  bool open_ = false;
  size_t leases_at_begin_ = 0;
};

// SIGALRM every `interval_us`, with no SA_RESTART, while the object lives.
// libzmq's own threads block signals, so they land in the test thread.
class SignalStorm {
 public:
  explicit SignalStorm(int interval_us) {
    struct sigaction sa {};
    sa.sa_handler = [](int) { count.fetch_add(1, std::memory_order_relaxed); };
    sigemptyset(&sa.sa_mask);
    sigaction(SIGALRM, &sa, &old_);
    const itimerval timer{{0, interval_us}, {0, interval_us}};
    setitimer(ITIMER_REAL, &timer, nullptr);
  }
  ~SignalStorm() {
    const itimerval off{};
    setitimer(ITIMER_REAL, &off, nullptr);
    sigaction(SIGALRM, &old_, nullptr);
  }
  static inline std::atomic<int> count{0};

 private:
  struct sigaction old_ {};
};

TEST(BrokerSignals, SignalsNeverLeaveABatchOpenOrLoseAMessage) {
  constexpr int kJobs = 300;
  zmq::context_t context;
  ManualClock clock;
  BatchBoard board(/*fail_leases=*/false);
  for (int i = 1; i <= kJobs; ++i) board.Add(MakeJob(i));
  BrokerOptions options;
  options.bind = "tcp://127.0.0.1:*";
  options.zmtp_heartbeats = false;
  Broker broker(options, board, clock);
  ASSERT_TRUE(broker.Bind().ok());
  FakeWorker w(context, broker.endpoint());
  w.Hello(4);
  w.Ready(4);
  const int signals_before = SignalStorm::count.load();
  {
    SignalStorm storm(/*interval_us=*/30);
    size_t answered = 0;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (!board.Done() && std::chrono::steady_clock::now() < give_up) {
      const Status s = broker.PollOnce(1);
      ASSERT_TRUE(s.ok()) << s.message();
      w.Drain();
      for (; answered < w.jobs.size(); ++answered) {
        w.Result(w.jobs[answered].job_id(), w.jobs[answered].attempt(), 0.5);
        w.Ready(1);
      }
    }
  }
  EXPECT_GT(SignalStorm::count.load() - signals_before, 100) << "the storm was too weak to test anything";
  EXPECT_EQ(board.nested, 0) << "a signal left a batch open";
  EXPECT_EQ(board.begun, board.committed);
  EXPECT_EQ(board.Accepted(), kJobs);
  EXPECT_EQ(broker.stats().bad_messages, 0);
  EXPECT_EQ(w.jobs.size(), static_cast<size_t>(kJobs)) << "every job leased once, none lost";
}

TEST(BrokerCommit, EveryLoopIterationIsOneBatchAndJobsLeaveOnlyAfterItCommits) {
  zmq::context_t context;
  ManualClock clock;
  BatchBoard board(/*fail_leases=*/false);
  for (int i = 1; i <= 3; ++i) board.Add(MakeJob(i));
  BrokerOptions options;
  options.bind = "tcp://127.0.0.1:*";
  Broker broker(options, board, clock);
  ASSERT_TRUE(broker.Bind().ok());
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(broker.PollOnce(1).ok());
    EXPECT_EQ(board.begun, board.committed);
  }
  EXPECT_EQ(board.committed, 5);
}

TEST(BrokerCommit, JobLeasedInABatchThatFailsToCommitIsNeverSent) {
  zmq::context_t context;
  ManualClock clock;
  BatchBoard board(/*fail_leases=*/true);
  board.Add(MakeJob(1));
  BrokerOptions options;
  options.bind = "tcp://127.0.0.1:*";
  options.linger_ms = 0;
  Broker broker(options, board, clock);
  ASSERT_TRUE(broker.Bind().ok());
  FakeWorker w(context, broker.endpoint());
  w.Hello(1);
  w.Ready(1);
  Status failed;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (failed.ok() && std::chrono::steady_clock::now() < give_up) failed = broker.PollOnce(5);
  EXPECT_EQ(failed.message(), "job board failed: disk full");
  EXPECT_TRUE(failed.IsIOError()) << failed.ToString();  // the board's code is kept
  EXPECT_EQ(board.leases.size(), 1u);
  // the broker's own count is exact; the socket cannot prove an absence
  EXPECT_EQ(broker.stats().jobs_sent, 0) << "a job left before its lease was durable";
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  w.Drain();
  EXPECT_TRUE(w.jobs.empty()) << "a job left before its lease was durable";
}

TEST(BrokerBind, BadEndpointIsAnError) {
  ManualClock clock;
  FakeBoard board;
  BrokerOptions options;
  options.bind = "bogus://nowhere";
  Broker broker(options, board, clock);
  Status s = broker.Bind();
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.message().rfind("cannot bind bogus://nowhere: ", 0), 0u) << s.message();
}

}  // namespace
}  // namespace ercs
