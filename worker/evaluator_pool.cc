#include "worker/evaluator_pool.h"

#include <chrono>
#include <condition_variable>
#include <deque>
#include <iterator>
#include <map>
#include <mutex>
#include <utility>

namespace ercs {

struct EvaluatorPool::Core {
  Core(RunFn r, DeliverFn d, NotifyFn n) : run(std::move(r)), deliver(std::move(d)), notify(std::move(n)) {}

  const RunFn run;
  const DeliverFn deliver;
  const NotifyFn notify;
  mutable std::mutex mu;
  std::condition_variable cv;
  struct Queued {
    wire::Job job;
    double limit_s = 0;
  };
  struct Running {
    uint64_t job_id = 0;
    uint32_t attempt = 0;
    std::chrono::steady_clock::time_point started;
    double limit_s = 0;
  };
  std::deque<Queued> jobs;
  std::map<uint64_t, Running> running_jobs;  // by start order
  uint64_t next_start = 0;
  std::deque<Outcome> outcomes;
  int running = 0;
  // outcomes left for the loop / taken by it / handed by it to the socket
  uint64_t queued = 0, taken = 0, sent = 0;
  ThreadTimes times;
  bool closing = false;
  int64_t held_looks = 0;  // HeldLooks()
};

EvaluatorPool::EvaluatorPool(int threads, RunFn run, DeliverFn deliver, NotifyFn notify)
    : core_(std::make_shared<Core>(std::move(run), std::move(deliver), std::move(notify))) {
  for (int i = 0; i < threads; ++i) threads_.emplace_back(Loop, core_);
}

EvaluatorPool::~EvaluatorPool() {
  {
    std::lock_guard lock(core_->mu);
    core_->closing = true;
    core_->jobs.clear();
  }
  core_->cv.notify_all();
  for (std::thread& t : threads_) {
    if (t.joinable()) t.join();
  }
}

void EvaluatorPool::Submit(wire::Job job, double limit_s) {
  {
    std::lock_guard lock(core_->mu);
    core_->jobs.push_back(Core::Queued{std::move(job), limit_s});
  }
  core_->cv.notify_one();
}

std::optional<OverdueJob> EvaluatorPool::Overdue() const {
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard lock(core_->mu);
  for (const auto& [order, r] : core_->running_jobs) {
    const double elapsed = std::chrono::duration<double>(now - r.started).count();
    if (r.limit_s > 0 && elapsed > r.limit_s) return OverdueJob{r.job_id, r.attempt, elapsed, r.limit_s};
  }
  return std::nullopt;
}

std::vector<Outcome> EvaluatorPool::TakeOutcomes() {
  std::lock_guard lock(core_->mu);
  std::vector<Outcome> out(std::make_move_iterator(core_->outcomes.begin()),
                           std::make_move_iterator(core_->outcomes.end()));
  core_->outcomes.clear();
  core_->taken = core_->queued;
  return out;
}

void EvaluatorPool::Sent() {
  {
    std::lock_guard lock(core_->mu);
    core_->sent = core_->taken;
  }
  core_->cv.notify_all();
}

int EvaluatorPool::InFlight() const {
  std::lock_guard lock(core_->mu);
  return static_cast<int>(core_->jobs.size()) + core_->running;
}

int EvaluatorPool::Running() const {
  std::lock_guard lock(core_->mu);
  return core_->running;
}

int EvaluatorPool::DropQueued() {
  std::lock_guard lock(core_->mu);
  const int n = static_cast<int>(core_->jobs.size());
  core_->jobs.clear();
  return n;
}

void EvaluatorPool::Abandon() {
  for (std::thread& t : threads_) {
    if (t.joinable()) t.detach();
  }
}

int64_t EvaluatorPool::HeldLooks() const {
  std::lock_guard lock(core_->mu);
  return core_->held_looks;
}

ThreadTimes EvaluatorPool::Times() const {
  std::lock_guard lock(core_->mu);
  return core_->times;
}

void EvaluatorPool::Loop(std::shared_ptr<Core> core) {
  // real time, not the loop's clock: this is accounting, not logic
  using Steady = std::chrono::steady_clock;
  auto seconds = [](Steady::time_point a, Steady::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  };
  Steady::time_point free_since = Steady::now();
  bool first = true;
  for (;;) {
    wire::Job job;
    Steady::time_point started;
    uint64_t order = 0;
    {
      std::unique_lock lock(core->mu);
      core->cv.wait(lock, [&] {
        if (core->closing) return true;
        if (core->jobs.empty()) return false;
        if (core->sent == core->queued) return true;
        ++core->held_looks;  // a job is queued, but outcomes are not on the socket yet
        return false;
      });
      if (core->closing) return;
      Core::Queued queued = std::move(core->jobs.front());
      core->jobs.pop_front();
      job = std::move(queued.job);
      ++core->running;
      started = Steady::now();
      order = core->next_start++;
      core->running_jobs.emplace(order, Core::Running{job.job_id(), job.attempt(), started, queued.limit_s});
      (first ? core->times.before_first : core->times.between) += seconds(free_since, started);
      first = false;
    }
    Outcome outcome{job.job_id(), job.attempt(), core->run(job)};
    const Steady::time_point ran = Steady::now();
    {
      // finished: no longer a candidate for a timeout, whatever it took
      std::lock_guard lock(core->mu);
      core->running_jobs.erase(order);
    }
    const bool delivered = core->deliver(outcome);  // before running drops: a Bye cannot overtake it
    free_since = Steady::now();
    {
      std::lock_guard lock(core->mu);
      --core->running;
      ++core->times.jobs;
      core->times.running += seconds(started, ran);
      core->times.delivering += seconds(ran, free_since);
      if (!delivered) {
        core->outcomes.push_back(std::move(outcome));
        ++core->queued;
      }
    }
    core->notify();
  }
}

}  // namespace ercs
