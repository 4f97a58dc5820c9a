// `ercs-worker serve`: a stateless evaluation worker. A ZeroMQ DEALER connects
// to the master's ROUTER, says Hello, grants `capacity` credits (Ready) and
// evaluates every Job it is sent, answering with a Result (or an Error for a
// job it cannot run) followed by Ready(1). See proto/PROTOCOL.md.
//
// Threads: `capacity` evaluation threads run the simulations while the main
// loop receives jobs and beats, so heartbeats continue during long
// evaluations. A thread sends its own Result and Ready(1) and goes straight
// on to the next queued job; one mutex serializes every use of the socket,
// and the loop polls the socket's ZMQ_FD (plus an eventfd the threads write
// after each send) instead of the socket itself. If the master is silent for
// liveness * heartbeat the socket is recreated (Paranoid Pirate) with a
// backoff doubling from 1 s to 32 s. SIGTERM/SIGINT: running jobs get a few
// seconds to finish, then the worker says Bye and exits 0. A Bye from the
// master also ends the worker (exit 0). With CURVE keys the connection is
// encrypted and authenticated; a refused handshake (unknown key, wrong master
// key, CURVE on one side only) is logged, rate limited, from a socket monitor.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <string_view>

#include "common/status.h"
#include "proto/ercs.pb.h"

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
  // Test only: answer every job at once with RunNullJob (load benchmarks).
  bool null_evaluator = false;
};

// Runs one job: builds the plan (ParseMorphology, BuildBodyPlan,
// ValidateGenes, settings checks), applies the test-only fault hook
// ("crash": abort(); "hang": sleep forever), evaluates and fills a Result
// (job id and attempt echoed, `host`). Error: the job is bad (its text names
// what is wrong); the caller sends it as an Error message.
[[nodiscard]] StatusOr<wire::Result> RunJob(const wire::Job& job, std::string_view host);

// Test-only null evaluator: a valid Result at once, without simulating; the
// fitness, -sum((g - 0.5)^2), is a deterministic function of the genes so a
// GA still makes progress. Steps and wall time are 0.
wire::Result RunNullJob(const wire::Job& job, std::string_view host);

// The serve loop; returns the process exit code (0 on a clean stop, 1 if the
// socket or the CURVE keys could not be set up). Stops when `stop` becomes true or the master
// says Bye. `stop` is checked at least every 50 ms, and at once when it is set
// by ServeMain's signal handler.
int Serve(const ServeOptions& options, const std::atomic<bool>& stop);

// Entry point of `ercs-worker serve ...` (argv[0] == "serve"). Installs
// SIGTERM/SIGINT handlers. Exit code 0 on clean stop, 2 on bad flags or
// bad or missing key files (--curve-server-key, --curve-secret-key).
int ServeMain(int argc, char** argv);

}  // namespace ercs
