// EvaluatorPool: the serve loop's evaluation threads, their job queue and
// their accounting.
//
// Jobs go in with Submit(); each thread runs one job at a time and hands its
// outcome to the socket itself through `deliver` (true: queued on the
// socket), so that a queued job starts at once, without waiting for the loop
// to wake. Outcomes `deliver` refuses (no connection) wait for the loop
// (TakeOutcomes). `notify` is called after each outcome so the loop's poll
// returns at once.
//
// Crash attribution (proto/PROTOCOL.md): after the loop has taken outcomes,
// no thread starts a queued job until the loop says they are on the socket
// (Sent). If that job kills the process, the results before it have most
// likely left, and the master need not run them again.
//
// Threads: every method is safe from any thread. The destructor joins the
// threads, unless Abandon() let them go (a hung evaluation cannot be
// joined): they then keep what they use alive themselves, and the process
// must end without waiting for them.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

#include "common/status.h"
#include "proto/ercs.pb.h"

namespace ercs {

// What an evaluation thread hands back: the job's Result, or why it is bad.
struct Outcome {
  uint64_t job_id = 0;
  uint32_t attempt = 0;
  StatusOr<wire::Result> result = Status::InvalidArgument("not run");
};

// Where the evaluation threads' time went, summed over threads (seconds of
// real time, whatever clock the loop uses). Logged when the worker stops,
// for the benchmarks (tests/bench/sweep_probe.py).
struct ThreadTimes {
  int64_t jobs = 0;
  double running = 0;       // in the run function: parse, build, simulate, encode
  double delivering = 0;    // sending Result and Ready
  double before_first = 0;  // thread start to its first job
  double between = 0;       // waiting for a job between two (starved)
};

// A job that has run longer than its wall-clock limit.
struct OverdueJob {
  uint64_t job_id = 0;
  uint32_t attempt = 0;
  double elapsed_s = 0;
  double limit_s = 0;
};

class EvaluatorPool {
 public:
  using RunFn = std::function<StatusOr<wire::Result>(const wire::Job&)>;
  using DeliverFn = std::function<bool(const Outcome&)>;
  using NotifyFn = std::function<void()>;

  // Starts `threads` threads. The three functions are called from them, and
  // may be called after the pool is gone if it was abandoned: they must own
  // (or share) whatever they use.
  EvaluatorPool(int threads, RunFn run, DeliverFn deliver, NotifyFn notify);
  ~EvaluatorPool();
  EvaluatorPool(const EvaluatorPool&) = delete;
  EvaluatorPool& operator=(const EvaluatorPool&) = delete;

  // `limit_s`: how long the job may run (real time) before Overdue names it.
  void Submit(wire::Job job, double limit_s = 0);
  // A running job past its limit (the oldest such), if any.
  std::optional<OverdueJob> Overdue() const;
  // Outcomes `deliver` refused, for the loop to send.
  [[nodiscard]] std::vector<Outcome> TakeOutcomes();
  // The loop has handed every outcome taken so far to the socket.
  void Sent();
  // Jobs queued or running.
  int InFlight() const;
  int Running() const;
  // Drops jobs not started yet (on stop: the master re-leases them); how many.
  int DropQueued();
  // Lets the threads go: the destructor will not join them.
  void Abandon();
  ThreadTimes Times() const;
  // How many times a thread found a queued job and held it back because
  // outcomes were not on the socket yet: tests prove a job held, rather
  // than merely not started within some time.
  int64_t HeldLooks() const;

 private:
  struct Core;
  static void Loop(std::shared_ptr<Core> core);

  // Shared with the threads, because abandoned threads outlive the pool.
  std::shared_ptr<Core> core_;
  std::vector<std::thread> threads_;
};

}  // namespace ercs
