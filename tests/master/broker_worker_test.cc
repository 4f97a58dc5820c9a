// The broker with real `ercs-worker serve` processes on loopback: what a user
// of the master would check (jobs done, results committed with the worker's
// host, a killed worker's job re-leased, a crashing job quarantined, exit
// codes). Skipped when the worker binary is not built.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <thread>

#include <zmq.hpp>

#include <gtest/gtest.h>

#include "common/body_plan.h"
#include "common/clock.h"
#include "common/morphology.h"
#include "master/broker.h"
#include "proto/wire_codec.h"
#include "master/launcher.h"
#include "proto/wire_codec.h"
#include "tests/master/broker_test_util.h"
#include "tests/master/fake_board.h"
#include "tests/proto/raw_master.h"

namespace ercs {
namespace {

using testing::FakeBoard;
using testing::PumpUntil;

std::string WorkerBinary() {
  const char* dir = std::getenv("ERCS_BIN_DIR");
  return std::string(dir ? dir : ".") + "/ercs-worker";
}

std::string HostName() {
  char buf[256] = {};
  gethostname(buf, sizeof(buf) - 1);
  return buf;
}

// A job the real worker runs in milliseconds: snake-0, one simulated second.
Job QuickJob(uint64_t id) {
  const std::string text = BuiltinMorphologyText("snake-0").value();
  const BodyPlan plan = BuildBodyPlan(ParseMorphology(text, "snake-0").value()).value();
  Job job;
  job.id = id;
  job.morphology_text = text;
  job.task = 0;
  job.genes.assign(plan.GeneCount(), 0.5);
  job.seed = id;
  job.simulation.locomotion_seconds = 1;
  return job;
}

pid_t PidOf(const std::string& worker) {
  return static_cast<pid_t>(std::stoi(worker.substr(worker.rfind(':') + 1)));
}

class BrokerWorkerTest : public ::testing::Test {
 protected:
  static constexpr const char* kToken = "broker-worker-test-token";
  void SetUp() override {
    if (access(WorkerBinary().c_str(), X_OK) != 0) {
      GTEST_SKIP() << WorkerBinary() << " not built";
    }
    BrokerOptions options;
    options.bind = "tcp://127.0.0.1:*";
    options.heartbeat_interval_s = 0.2;
    options.liveness = 3;
    options.job_deadline_s = 30;
    options.local_token = kToken;  // the pool's workers are the master's own
    broker_ = std::make_unique<Broker>(options, board_, clock_);
    ASSERT_TRUE(broker_->Bind().ok());
  }

  // Job 1 alone quarantined, after exactly three worker deaths; 2 and 3 done.
  void ExpectOnlyJob1QuarantinedAfterThreeDeaths() {
    EXPECT_TRUE(board_.IsQuarantined(1));
    EXPECT_TRUE(board_.IsDone(2));
    EXPECT_TRUE(board_.IsDone(3));
    EXPECT_EQ(std::count_if(board_.releases.begin(), board_.releases.end(),
                            [](const auto& r) { return r.job_id == 1 && r.worker_died; }),
              3);
  }
  // Job 1 crashes every worker that runs it, jobs 2-6 are healthy: job 1
  // alone is struck, three times, and quarantined; the rest are done.
  void RunCrashingJobAmongHealthyOnes(int workers, std::vector<std::string> worker_args) {
    board_.Add(QuickJob(1), 1000, "crash");
    for (int i = 2; i <= 6; ++i) board_.Add(QuickJob(i));
    worker_args.push_back("--enable-test-faults");
    StartWorkers(workers, std::move(worker_args));
    ASSERT_TRUE(Pump([&] { return board_.Done(); }));
    ExpectOnlyJob1QuarantinedAfterThreeDeaths();
    for (int i = 4; i <= 6; ++i) EXPECT_TRUE(board_.IsDone(i));
    EXPECT_EQ(std::count_if(board_.releases.begin(), board_.releases.end(),
                            [](const auto& r) { return r.job_id != 1 && r.worker_died; }),
              0);
  }
  void StartWorkers(int n, std::vector<std::string> extra_args = {}) {
    LocalWorkerPoolOptions o;
    o.count = n;
    o.endpoint = broker_->endpoint();
    o.worker_binary = WorkerBinary();
    o.extra_args = {"--heartbeat-ms", "200"};
    o.extra_args.insert(o.extra_args.end(), extra_args.begin(), extra_args.end());
    o.restart_backoff_s = 0.1;
    o.stop_timeout_s = 3;
    o.env = {{"ERCS_WORKER_TOKEN", kToken}};
    auto pool = LocalWorkerPool::Start(o, clock_);
    ASSERT_TRUE(pool.ok()) << pool.status().message();
    pool_ = std::move(*pool);
  }

  bool Pump(const std::function<bool()>& done, double timeout_s = 15) {
    return PumpUntil(*broker_, done, [&] { pool_->Poll(); }, timeout_s);
  }

  void TearDown() override {
    if (broker_) broker_->Shutdown();
    if (pool_) pool_->Stop();
  }

  SteadyClock clock_;
  FakeBoard board_;
  std::unique_ptr<Broker> broker_;
  std::unique_ptr<LocalWorkerPool> pool_;
};

TEST_F(BrokerWorkerTest, JobsAreEvaluatedAndAKilledWorkersJobIsReLeased) {
  board_.Add(QuickJob(1), 1, "hang");  // attempt 1 never finishes...
  for (int i = 2; i <= 6; ++i) board_.Add(QuickJob(i));
  // the victim holds job 1 alone: its death is a strike
  StartWorkers(2, {"--prefetch", "0", "--enable-test-faults"});

  ASSERT_TRUE(Pump([&] { return !board_.leases.empty() && board_.leases[0].job_id == 1; }));
  const pid_t victim = PidOf(board_.leases[0].worker);
  ASSERT_TRUE(Pump([&] { return board_.commits.size() >= 1; }));  // the other worker is busy
  kill(victim, SIGKILL);  // ...so its worker is killed

  ASSERT_TRUE(Pump([&] { return board_.Done() && pool_->restarts() >= 1; }));
  EXPECT_EQ(board_.Accepted(), 6);
  const auto died = std::find_if(board_.releases.begin(), board_.releases.end(),
                                 [](const auto& r) { return r.job_id == 1 && r.attempt == 1; });
  ASSERT_NE(died, board_.releases.end());
  EXPECT_TRUE(died->worker_died);
  for (const FakeBoard::Commit& c : board_.commits) {
    EXPECT_EQ(c.result.host, HostName());
    EXPECT_TRUE(std::isfinite(c.result.fitness));
    EXPECT_GT(c.result.steps, 0u);
    if (c.result.job_id == 1) {
      EXPECT_EQ(c.result.attempt, 2u);
    }
  }
  EXPECT_EQ(pool_->restarts(), 1);
}

TEST_F(BrokerWorkerTest, CrashingJobIsQuarantinedAfterThreeWorkerDeaths) {
  board_.Add(QuickJob(1), 1000, "crash");
  board_.Add(QuickJob(2));
  board_.Add(QuickJob(3));
  StartWorkers(2, {"--prefetch", "0", "--enable-test-faults"});
  ASSERT_TRUE(Pump([&] { return board_.Done(); }));
  ExpectOnlyJob1QuarantinedAfterThreeDeaths();
}

// A worker holding several jobs dies: none is struck, each runs alone next
// (PROTOCOL.md, "Crash attribution"), so only the crashing job collects
// strikes, however the jobs were spread over queues and threads.
TEST_F(BrokerWorkerTest, WithPrefetchOnlyTheCrashingJobIsStruckAndQuarantined) {
  RunCrashingJobAmongHealthyOnes(2, {"--prefetch", "2"});
}

TEST_F(BrokerWorkerTest, WithTwoThreadsOnlyTheCrashingJobIsStruckAndQuarantined) {
  RunCrashingJobAmongHealthyOnes(1, {"--capacity", "2", "--prefetch", "0"});
}

TEST_F(BrokerWorkerTest, BadJobIsReportedAndTheWorkerCarriesOn) {
  Job bad = QuickJob(1);
  bad.genes = {0.5};  // snake-0 needs more than one gene
  board_.Add(bad);
  board_.Add(QuickJob(2));
  StartWorkers(1);
  ASSERT_TRUE(Pump([&] { return board_.Done(); }));
  ASSERT_EQ(board_.fails.size(), 1u);
  EXPECT_EQ(board_.fails[0].job_id, 1u);
  EXPECT_FALSE(board_.fails[0].reason.empty());
  EXPECT_TRUE(board_.IsDone(2));
}

// A production worker (no --enable-test-faults) refuses a job that asks it
// to crash: the job fails with the reason, the worker stays up.
TEST_F(BrokerWorkerTest, WorkerWithoutTheTestFlagRefusesAFaultJobAndStaysUp) {
  board_.Add(QuickJob(1), 1000, "crash");
  board_.Add(QuickJob(2));
  StartWorkers(1);
  ASSERT_TRUE(Pump([&] { return board_.Done(); }));
  ASSERT_EQ(board_.fails.size(), 1u);
  EXPECT_EQ(board_.fails[0].job_id, 1u);
  EXPECT_NE(board_.fails[0].reason.find("--enable-test-faults"), std::string::npos) << board_.fails[0].reason;
  EXPECT_TRUE(board_.IsDone(2));
  EXPECT_EQ(pool_->restarts(), 0);
  EXPECT_EQ(std::count_if(board_.releases.begin(), board_.releases.end(), [](const auto& r) { return r.worker_died; }),
            0);
}

// Runs the worker binary directly; returns its pid.
pid_t Spawn(const std::vector<std::string>& args) {
  std::vector<std::string> all = {WorkerBinary()};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

int WaitExit(pid_t pid, double timeout_s) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > give_up) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST_F(BrokerWorkerTest, SigtermMakesTheWorkerSayByeAndExitZero) {
  const pid_t pid = Spawn({"serve", "--connect", broker_->endpoint(), "--heartbeat-ms", "200"});
  ASSERT_TRUE(PumpUntil(*broker_, [&] { return broker_->worker_count() == 1; }, nullptr, 10));
  kill(pid, SIGTERM);
  ASSERT_TRUE(PumpUntil(*broker_, [&] { return broker_->stats().workers_left == 1; }, nullptr, 10));
  EXPECT_EQ(WaitExit(pid, 10), 0);
}

TEST_F(BrokerWorkerTest, MasterByeEndsTheWorker) {
  const pid_t pid = Spawn({"serve", "--connect", broker_->endpoint(), "--heartbeat-ms", "200"});
  ASSERT_TRUE(PumpUntil(*broker_, [&] { return broker_->worker_count() == 1; }, nullptr, 10));
  broker_->Shutdown();
  EXPECT_EQ(WaitExit(pid, 10), 0);
}

TEST_F(BrokerWorkerTest, WorkerStartedBeforeTheMasterConnectsWhenItAppears) {
  // a second broker on a port chosen now but bound only after the worker runs
  broker_->Shutdown();
  const std::string endpoint = broker_->endpoint();
  const pid_t pid = Spawn({"serve", "--connect", endpoint, "--heartbeat-ms", "200"});
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  BrokerOptions options;
  options.bind = endpoint;
  options.heartbeat_interval_s = 0.2;
  FakeBoard board;
  board.Add(QuickJob(1));
  Broker late(options, board, clock_);
  ASSERT_TRUE(late.Bind().ok());
  EXPECT_TRUE(PumpUntil(late, [&] { return board.Done(); }, nullptr, 15));
  late.Shutdown();
  EXPECT_EQ(WaitExit(pid, 10), 0);
}

TEST(WorkerFlags, BadFlagsExitWithTwo) {
  if (access(WorkerBinary().c_str(), X_OK) != 0) GTEST_SKIP() << WorkerBinary() << " not built";
  EXPECT_EQ(WaitExit(Spawn({"serve"}), 10), 2);  // --connect is required
  EXPECT_EQ(WaitExit(Spawn({"serve", "--connect", "tcp://127.0.0.1:1", "--capacity", "0"}), 10), 2);
}

TEST(WorkerLiveness, SilentMasterMakesTheWorkerReconnectAndSayHelloAgain) {
  if (access(WorkerBinary().c_str(), X_OK) != 0) GTEST_SKIP() << WorkerBinary() << " not built";
  RawMaster master;
  const pid_t pid = Spawn({"serve", "--connect", master.endpoint(), "--heartbeat-ms", "100",
                           "--liveness", "3"});
  std::vector<std::string> hello_ids;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (hello_ids.size() < 2 && std::chrono::steady_clock::now() < give_up) {
    auto m = master.Next(0.5);
    if (m && m->second.has_hello()) hello_ids.push_back(m->first);
  }
  kill(pid, SIGTERM);
  EXPECT_EQ(WaitExit(pid, 10), 0);
  ASSERT_EQ(hello_ids.size(), 2u);
  EXPECT_NE(hello_ids[0], hello_ids[1]);  // a fresh socket, so a new routing id
}

TEST(WorkerLiveness, HeartbeatsContinueDuringALongEvaluationAndSigtermAbandonsIt) {
  if (access(WorkerBinary().c_str(), X_OK) != 0) GTEST_SKIP() << WorkerBinary() << " not built";
  RawMaster master;
  const pid_t pid = Spawn({"serve", "--connect", master.endpoint(), "--heartbeat-ms", "100",
                           "--stop-grace-s", "0.3", "--enable-test-faults"});
  auto hello = master.Next(5);
  ASSERT_TRUE(hello && hello->second.has_hello());
  EXPECT_EQ(hello->second.hello().pid(), static_cast<uint32_t>(pid));
  // by default one evaluation thread and one job prefetched
  EXPECT_EQ(hello->second.hello().capacity(), 2u);
  EXPECT_EQ(hello->second.hello().threads(), 1u);
  auto ready = master.Next(5);
  ASSERT_TRUE(ready && ready->second.has_ready());
  EXPECT_EQ(ready->second.ready().credits(), 2u);

  wire::Envelope job;
  *job.mutable_job() = JobToWire(QuickJob(1));
  job.mutable_job()->set_attempt(1);
  job.mutable_job()->set_fault("hang");
  master.Send(hello->first, job);
  // the evaluation never ends, yet the worker keeps heartbeating; we answer
  // so that it does not reconnect
  int heartbeats = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(800);
  while (std::chrono::steady_clock::now() < until) {
    auto m = master.Next(0.2);
    if (!m) continue;
    EXPECT_FALSE(m->second.has_result());
    if (m->second.has_heartbeat()) {
      ++heartbeats;
      wire::Envelope beat;
      beat.mutable_heartbeat();
      master.Send(m->first, beat);
    }
  }
  EXPECT_GE(heartbeats, 4);

  kill(pid, SIGTERM);
  bool bye = false;
  for (int i = 0; i < 20 && !bye; ++i) {
    auto m = master.Next(0.5);
    bye = m && m->second.has_bye();
  }
  EXPECT_TRUE(bye);
  EXPECT_EQ(WaitExit(pid, 10), 0);
}

}  // namespace
}  // namespace ercs
