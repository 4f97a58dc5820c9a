// EvaluatorPool: jobs in, outcomes out (delivered by the threads or left for
// the loop), the crash-attribution hold, dropping, and abandoned threads.
#include "worker/evaluator_pool.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <set>
#include <thread>

#include <gtest/gtest.h>

namespace ercs {
namespace {

using namespace std::chrono_literals;

wire::Job Job(uint64_t id) {
  wire::Job job;
  job.set_job_id(id);
  job.set_attempt(1);
  return job;
}

StatusOr<wire::Result> Echo(const wire::Job& job) {
  wire::Result r;
  r.set_job_id(job.job_id());
  r.set_fitness(static_cast<double>(job.job_id()));
  return r;
}

// Polls `done` for up to 5 s of real time.
bool Eventually(const std::function<bool()>& done) {
  for (int i = 0; i < 500; ++i) {
    if (done()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return done();
}

// A gate the run function waits at until the test opens it.
struct Gate {
  std::mutex mu;
  std::condition_variable cv;
  bool open = false;
  void Wait() {
    std::unique_lock lock(mu);
    cv.wait(lock, [&] { return open; });
  }
  void Open() {
    {
      std::lock_guard lock(mu);
      open = true;
    }
    cv.notify_all();
  }
};

TEST(EvaluatorPool, DeliversEveryOutcomeAndNotifiesAfterEach) {
  std::mutex mu;
  std::set<uint64_t> delivered;
  std::atomic<int> notified{0};
  EvaluatorPool pool(
      2, Echo,
      [&](const Outcome& o) {
        std::lock_guard lock(mu);
        delivered.insert(o.result->job_id());
        return true;
      },
      [&] { ++notified; });
  for (uint64_t id = 1; id <= 5; ++id) pool.Submit(Job(id));
  ASSERT_TRUE(Eventually([&] { return notified.load() == 5; }));
  std::lock_guard lock(mu);
  EXPECT_EQ(delivered, (std::set<uint64_t>{1, 2, 3, 4, 5}));
  EXPECT_EQ(pool.InFlight(), 0);
  EXPECT_TRUE(pool.TakeOutcomes().empty());
  EXPECT_EQ(pool.Times().jobs, 5);
}

TEST(EvaluatorPool, OutcomesTheSocketRefusedWaitForTheLoop) {
  std::atomic<int> notified{0};
  EvaluatorPool pool(1, Echo, [](const Outcome&) { return false; }, [&] { ++notified; });
  pool.Submit(Job(4));
  ASSERT_TRUE(Eventually([&] { return notified.load() == 1; }));
  const std::vector<Outcome> left = pool.TakeOutcomes();
  ASSERT_EQ(left.size(), 1u);
  EXPECT_EQ(left[0].job_id, 4u);
  EXPECT_EQ(left[0].attempt, 1u);
  ASSERT_TRUE(left[0].result.ok());
  EXPECT_EQ(left[0].result->fitness(), 4.0);
}

// Crash attribution: once the loop has taken outcomes, the next queued job
// waits until the loop says they are on the socket.
TEST(EvaluatorPool, AQueuedJobWaitsUntilTakenOutcomesAreSent) {
  std::atomic<int> ran{0};
  std::atomic<int> notified{0};
  EvaluatorPool pool(
      1, [&](const wire::Job& job) { ++ran; return Echo(job); }, [](const Outcome&) { return false; },
      [&] { ++notified; });
  pool.Submit(Job(1));
  ASSERT_TRUE(Eventually([&] { return notified.load() == 1; }));
  pool.Submit(Job(2));  // held: job 1's outcome is not taken and sent yet
  // a thread saw job 2 and held it back (not merely: it had not started yet)
  ASSERT_TRUE(Eventually([&] { return pool.HeldLooks() >= 1; }));
  EXPECT_EQ(ran.load(), 1);
  ASSERT_EQ(pool.TakeOutcomes().size(), 1u);
  // taken, not yet sent: a thread woken by another job still holds both
  const int64_t looks = pool.HeldLooks();
  pool.Submit(Job(3));
  ASSERT_TRUE(Eventually([&] { return pool.HeldLooks() > looks; }));
  EXPECT_EQ(ran.load(), 1);
  pool.Sent();
  // job 2 runs; its outcome, refused by the socket too, holds job 3 in turn
  ASSERT_TRUE(Eventually([&] { return ran.load() == 2 && pool.HeldLooks() > looks + 1; }));
  EXPECT_EQ(ran.load(), 2);
  ASSERT_EQ(pool.TakeOutcomes().size(), 1u);
  pool.Sent();
  ASSERT_TRUE(Eventually([&] { return ran.load() == 3; }));
}

TEST(EvaluatorPool, DropQueuedLeavesTheRunningJob) {
  Gate gate;
  EvaluatorPool pool(
      1, [&](const wire::Job& job) { gate.Wait(); return Echo(job); }, [](const Outcome&) { return true; },
      [] {});
  pool.Submit(Job(1));
  ASSERT_TRUE(Eventually([&] { return pool.Running() == 1; }));
  pool.Submit(Job(2));
  pool.Submit(Job(3));
  EXPECT_EQ(pool.InFlight(), 3);
  EXPECT_EQ(pool.DropQueued(), 2);
  EXPECT_EQ(pool.InFlight(), 1);
  gate.Open();
  ASSERT_TRUE(Eventually([&] { return pool.InFlight() == 0; }));
}

// An abandoned thread outlives the pool and finishes later without touching
// freed memory (the sanitizer builds check the "without").
TEST(EvaluatorPool, AnAbandonedThreadMayFinishAfterThePoolIsGone) {
  auto gate = std::make_shared<Gate>();
  auto delivered = std::make_shared<std::atomic<int>>(0);
  {
    EvaluatorPool pool(
        1, [gate](const wire::Job& job) { gate->Wait(); return Echo(job); },
        [delivered](const Outcome&) { ++*delivered; return false; }, [] {});
    pool.Submit(Job(1));
    ASSERT_TRUE(Eventually([&] { return pool.Running() == 1; }));
    pool.Abandon();
  }  // does not wait for the running job
  gate->Open();
  EXPECT_TRUE(Eventually([&] { return delivered->load() == 1; }));
  std::this_thread::sleep_for(50ms);  // let the thread leave its loop
}

TEST(EvaluatorPool, NamesARunningJobPastItsLimitAndForgetsItOnceDone) {
  auto gate = std::make_shared<Gate>();
  std::atomic<int> delivered{0};
  EvaluatorPool pool(
      1, [gate](const wire::Job& job) { gate->Wait(); return Echo(job); },
      [&](const Outcome&) { ++delivered; return true; }, [] {});
  pool.Submit(Job(7), /*limit_s=*/0.05);
  pool.Submit(Job(8), /*limit_s=*/0.05);  // queued: not running, never overdue
  ASSERT_TRUE(Eventually([&] { return pool.Overdue().has_value(); }));
  const std::optional<OverdueJob> overdue = pool.Overdue();
  EXPECT_EQ(overdue->job_id, 7u);
  EXPECT_EQ(overdue->attempt, 1u);
  EXPECT_GT(overdue->elapsed_s, 0.05);
  EXPECT_DOUBLE_EQ(overdue->limit_s, 0.05);
  EXPECT_EQ(pool.DropQueued(), 1);
  gate->Open();
  ASSERT_TRUE(Eventually([&] { return delivered.load() == 1; }));
  EXPECT_FALSE(pool.Overdue().has_value());
}

TEST(EvaluatorPool, AJobWithoutALimitIsNeverOverdue) {
  auto gate = std::make_shared<Gate>();
  EvaluatorPool pool(
      1, [gate](const wire::Job& job) { gate->Wait(); return Echo(job); }, [](const Outcome&) { return true; },
      [] {});
  pool.Submit(Job(1));
  std::this_thread::sleep_for(50ms);
  EXPECT_FALSE(pool.Overdue().has_value());
  gate->Open();
}

}  // namespace
}  // namespace ercs
