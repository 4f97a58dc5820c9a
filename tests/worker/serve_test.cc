// Serve in process against a bare ROUTER on loopback that plays the master,
// with a clock the test moves: greeting and credits, results and refusals,
// heartbeats, silence, backoff and the stop grace, all paced by the clock
// rather than by sleeping through them.
#include "worker/serve.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <optional>
#include <string>
#include <thread>
#include <utility>

#include <gtest/gtest.h>
#include <zmq.hpp>

#include "common/body_plan.h"
#include "common/morphology.h"
#include "common/spine_controller.h"
#include "common/task.h"
#include "proto/wire_codec.h"
#include "tests/proto/raw_master.h"
#include "tests/worker/quick_job.h"

namespace ercs {
namespace {

// A manual clock that the serve loop and its threads may read while the test
// moves it.
class TestClock final : public Clock {
 public:
  double Now() const override { return now_.load(); }
  void Advance(double seconds) { now_.store(now_.load() + seconds); }

 private:
  std::atomic<double> now_{1000};
};

wire::Envelope JobMessage(wire::Job job) {
  wire::Envelope e;
  *e.mutable_job() = std::move(job);
  return e;
}

std::string HostName() {
  char buf[256] = {};
  gethostname(buf, sizeof(buf) - 1);
  return buf;
}

class ServeTest : public ::testing::Test {
 protected:
  void Start(ServeOptions options = {}) {
    options.connect = master_.endpoint();
    options_ = std::move(options);
    thread_ = std::thread([this] { outcome_ = Serve(options_, stop_, clock_); });
  }
  ServeOutcome Join() {
    thread_.join();
    return outcome_;
  }
  void TearDown() override {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  // The worker's Hello and Ready; returns its routing id.
  std::string ExpectHello(uint32_t credits = 2, double timeout_s = 5) {
    auto hello = master_.Next(timeout_s);
    EXPECT_TRUE(hello && hello->second.has_hello());
    if (!hello) return "";
    auto ready = master_.Next(5);
    EXPECT_TRUE(ready && ready->second.has_ready());
    if (ready) {
      EXPECT_EQ(ready->second.ready().credits(), credits);
    }
    return hello->first;
  }

  TestClock clock_;
  RawMaster master_;
  std::atomic<bool> stop_{false};
  ServeOptions options_;
  ServeOutcome outcome_;
  std::thread thread_;
};

TEST_F(ServeTest, HelloOffersCapacityPlusPrefetchCredits) {
  ServeOptions options;
  options.capacity = 2;
  options.prefetch = 3;
  Start(options);
  auto hello = master_.Next(5);
  ASSERT_TRUE(hello && hello->second.has_hello());
  EXPECT_EQ(hello->second.hello().capacity(), 5u);
  EXPECT_EQ(hello->second.hello().threads(), 2u);
  EXPECT_EQ(hello->second.hello().pid(), static_cast<uint32_t>(getpid()));
  EXPECT_EQ(hello->second.hello().host(), HostName());
  auto ready = master_.Next(5);
  ASSERT_TRUE(ready && ready->second.has_ready());
  EXPECT_EQ(ready->second.ready().credits(), 5u);
}

TEST_F(ServeTest, AJobIsAnsweredWithItsResultAndOneCredit) {
  Start();
  const std::string id = ExpectHello();
  master_.Send(id, JobMessage(QuickJob(7)));
  auto result = master_.Next(10);
  ASSERT_TRUE(result && result->second.has_result());
  EXPECT_EQ(result->second.result().job_id(), 7u);
  EXPECT_EQ(result->second.result().attempt(), 1u);
  EXPECT_EQ(result->second.result().host(), HostName());
  EXPECT_EQ(result->second.result().steps(), 48u);  // 0.2 s at 240 Hz
  auto ready = master_.Next(5);
  ASSERT_TRUE(ready && ready->second.has_ready());
  EXPECT_EQ(ready->second.ready().credits(), 1u);
}

// Without --enable-test-faults a job asking to crash or hang is refused like
// any bad job, and the worker goes on (were it to abort, so would this test).
TEST_F(ServeTest, WithoutTheTestFlagAFaultJobIsRefusedAndTheWorkerCarriesOn) {
  Start();
  const std::string id = ExpectHello();
  for (const char* fault : {"crash", "hang"}) {
    wire::Job job = QuickJob(1);
    job.set_fault(fault);
    master_.Send(id, JobMessage(job));
    auto error = master_.Next(10);
    ASSERT_TRUE(error && error->second.has_error()) << fault;
    EXPECT_EQ(error->second.error().job_id(), 1u);
    EXPECT_EQ(error->second.error().attempt(), 1u);
    EXPECT_EQ(error->second.error().message(), std::string("job asks for the test-only fault hook '") + fault +
                                                   "', and this worker was not started with --enable-test-faults");
    auto ready = master_.Next(5);
    ASSERT_TRUE(ready && ready->second.has_ready());
  }
  master_.Send(id, JobMessage(QuickJob(2)));
  auto result = master_.Next(10);
  ASSERT_TRUE(result && result->second.has_result());
  EXPECT_EQ(result->second.result().job_id(), 2u);
}

TEST_F(ServeTest, HeartbeatsFollowTheClock) {
  Start();  // heartbeat 1 s
  ExpectHello();
  // the waits are shorter than the heartbeat in real time: only the clock
  // can make the beat come
  clock_.Advance(0.5);
  EXPECT_FALSE(master_.Next(0.2)) << "a heartbeat before the interval";
  clock_.Advance(0.6);
  auto beat = master_.Next(0.6);
  ASSERT_TRUE(beat);
  EXPECT_TRUE(beat->second.has_heartbeat());
}

TEST_F(ServeTest, ASilentMasterGetsAFreshSocketAfterABackoffThatDoubles) {
  Start();  // heartbeat 1 s, liveness 3, backoff 1 s then 2 s
  const std::string first = ExpectHello();
  clock_.Advance(3.5);  // silent for longer than 3 s: reconnect after 1 s
  EXPECT_FALSE(master_.Next(0.3)) << "reconnected before the backoff";
  clock_.Advance(1.0);
  // within less real time than liveness * heartbeat: only the clock can do it
  const std::string second = ExpectHello(2, 2);
  EXPECT_NE(second, first);  // a fresh socket has a fresh routing id

  clock_.Advance(3.5);  // silent again: now 2 s
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the loop sees the silence
  clock_.Advance(1.0);
  EXPECT_FALSE(master_.Next(0.3)) << "the backoff did not double";
  clock_.Advance(1.0);
  const std::string third = ExpectHello(2, 2);
  EXPECT_NE(third, second);
}

TEST_F(ServeTest, StopSaysByeAndServeReturnsOk) {
  Start();
  ExpectHello();
  stop_ = true;
  auto bye = master_.Next(5);
  ASSERT_TRUE(bye);
  EXPECT_TRUE(bye->second.has_bye());
  const ServeOutcome outcome = Join();
  EXPECT_TRUE(outcome.status.ok()) << outcome.status.message();
  EXPECT_FALSE(outcome.abandoned_threads);
}

TEST_F(ServeTest, TheMastersByeEndsServe) {
  Start();
  const std::string id = ExpectHello();
  wire::Envelope bye;
  bye.mutable_bye();
  master_.Send(id, bye);
  const ServeOutcome outcome = Join();
  EXPECT_TRUE(outcome.status.ok()) << outcome.status.message();
  EXPECT_FALSE(outcome.abandoned_threads);
}

// With the test flag a "hang" job never ends; on stop the worker waits the
// grace period on the clock, says Bye and lets the thread go.
TEST_F(ServeTest, AHungJobIsAbandonedWhenTheGraceEndsOnTheClock) {
  ServeOptions options;
  options.enable_test_faults = true;
  options.stop_grace_s = 5;
  Start(options);
  const std::string id = ExpectHello();
  wire::Job job = QuickJob(1);
  job.set_fault("hang");
  master_.Send(id, JobMessage(job));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the job starts
  stop_ = true;
  EXPECT_FALSE(master_.Next(0.3)) << "Bye before the grace period ended";
  clock_.Advance(5.5);
  auto bye = master_.NextSkippingHeartbeats(2);  // less real time than the grace
  ASSERT_TRUE(bye);
  EXPECT_TRUE(bye->second.has_bye());
  const ServeOutcome outcome = Join();
  EXPECT_TRUE(outcome.status.ok()) << outcome.status.message();
  EXPECT_TRUE(outcome.abandoned_threads);
}

TEST(Serve, BadCurveKeysAreRefusedBeforeAnySocket) {
  ServeOptions options;
  options.connect = "tcp://127.0.0.1:1";
  options.curve_server_key = "short";
  options.curve_secret_key = "keys";
  const std::atomic<bool> stop{false};
  const SteadyClock clock;
  const ServeOutcome outcome = Serve(options, stop, clock);
  EXPECT_TRUE(outcome.status.IsInvalidArgument());
  EXPECT_EQ(outcome.status.message(),
            "CURVE needs the master's public key and this worker's secret key, 40-character Z85 each");
  EXPECT_FALSE(outcome.abandoned_threads);
}

}  // namespace
}  // namespace ercs
