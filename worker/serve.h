// `ercs-worker serve`: a stateless evaluation worker. A ZeroMQ DEALER connects
// to the master's ROUTER, says Hello, grants `capacity + prefetch` credits
// (Ready) and evaluates every Job it is sent, answering with a Result (or an
// Error for a job it cannot run) followed by Ready(1). See proto/PROTOCOL.md.
//
// The parts, each in its own file: job_runner.h checks and runs one job;
// evaluator_pool.h holds the evaluation threads, so heartbeats continue
// during long evaluations; master_connection.h is the socket (its monitor,
// CURVE, backoff); serve_loop.h is the loop, one method per state. If the
// master is silent for liveness * heartbeat the socket is recreated
// (Paranoid Pirate) with a backoff doubling from 1 s to 32 s. On `stop`
// running jobs get a few seconds to finish, then the worker says Bye. A Bye
// from the master also ends the worker. With CURVE keys the connection is
// encrypted and authenticated; a refused handshake (unknown key, wrong master
// key, CURVE on one side only) is logged, rate limited.
//
// Nothing here ends the process: Serve returns, and main() decides.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "common/clock.h"
#include "common/status.h"

namespace ercs {

struct ServeOptions {
  std::string connect;                  // master endpoint, e.g. tcp://host:5555
  int capacity = 1;                     // evaluation threads (jobs running at once)
  // More jobs queued behind the running ones (credits = capacity + prefetch):
  // hides the round trip to the master. A worker killed by one job also
  // loses the queued ones; the master requeues them all without a strike and
  // runs each alone (PROTOCOL.md, "Crash attribution").
  int prefetch = 1;
  int heartbeat_ms = 1000;              // heartbeat period both ways
  int liveness = 3;                     // master silent for liveness * heartbeat: reconnect
  int64_t max_message_bytes = 1 << 20;  // ZMQ_MAXMSGSIZE
  int initial_backoff_ms = 1000;        // first reconnect delay, doubling...
  int max_backoff_ms = 32000;           // ...up to this
  double stop_grace_s = 5;              // on stop, how long running jobs may finish
  // CURVE (docs/security.md): the master's public key and this worker's
  // secret key, both Z85; both empty for a plain connection (which a master
  // accepts only on loopback). The public key is derived. Never logged.
  std::string curve_server_key;
  std::string curve_secret_key;
  // Wall-clock limit of one evaluation (s) when the job carries none (the
  // sweep's [limits]); 0: derived from the job's size (common/eval_limit.h).
  // A job past it is reported as a Timeout and the worker exits (a running
  // simulation cannot be stopped): its supervisor starts a fresh one.
  double eval_time_limit_s = 0;
  // Test only: answer every job at once with RunNullJob (load benchmarks).
  bool null_evaluator = false;
  // Test only (--enable-test-faults): honour Job.fault ("crash" aborts the
  // process, "hang" never returns). Without it such a job is refused.
  bool enable_test_faults = false;
  // Test only (with enable_test_faults): move every valid fitness by one
  // ulp (JobRunOptions::perturb_fitness), for the verification test.
  bool perturb_fitness = false;
  // Test only (with enable_test_faults): a liar (JobRunOptions::scale_fitness).
  double scale_fitness = 1;
  uint64_t lie_one_in = 1;
  uint64_t lie_seed = 0;
};

struct ServeOutcome {
  // Error: the socket or the CURVE keys could not be set up (InvalidArgument
  // for bad keys, IOError for the socket). OK on a stop or a master's Bye.
  Status status;
  // Evaluation threads were still running (a hung or long job) and were let
  // go: the process must end at once (std::_Exit) rather than return from
  // main(), whose static destructors those threads might still use.
  bool abandoned_threads = false;
  // An evaluation passed its wall-clock limit: the worker said Timeout and
  // Bye, and the process should exit with kExitTimedOut (its supervisor
  // restarts it).
  bool timed_out = false;
};

// Exit status of `ercs-worker serve` after a Timeout: not 0 (a clean leave)
// nor 2 (bad flags), so every supervisor in deploy/ restarts it.
inline constexpr int kExitTimedOut = 3;

// The serve loop. Returns when `stop` becomes true, the master says Bye, or
// the socket cannot be made. `stop` is checked at least every 50 ms, and at
// once when the handlers of InstallStopSignalHandlers set it. `clock` paces
// heartbeats, silence, backoff and the stop grace; it is read from the
// evaluation threads too, so it must be safe from any thread.
[[nodiscard]] ServeOutcome Serve(const ServeOptions& options, const std::atomic<bool>& stop, const Clock& clock);

// Makes SIGTERM and SIGINT set the returned flag (and wake a running Serve at
// once); ignores SIGPIPE. For main(): pass the flag to Serve as `stop`.
const std::atomic<bool>& InstallStopSignalHandlers();

}  // namespace ercs
