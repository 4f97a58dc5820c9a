// Broker: the master's ZeroMQ ROUTER. It registers workers (Hello), collects
// their credits (Ready), leases jobs from a JobBoard to workers with credit,
// commits their Results through the board, and keeps workers honest with
// heartbeats (Paranoid Pirate) and per-lease deadlines. proto/PROTOCOL.md is
// the wire contract; LeaseTable holds the socket-free bookkeeping. Each loop
// iteration is one board batch: everything received in it is committed with
// one fsync, and the jobs leased in it leave only after that commit.
//
// Single-threaded: the broker, its socket and every JobBoard call live on the
// thread that calls Bind/Run/PollOnce. With CURVE, a ZapHandler
// (master/zap_handler.h) answers authentication requests on a thread of its
// own that owns only the ZAP socket. Bad input from the network (garbage,
// wrong version, multi-frame messages, non-finite results) is logged (rate
// limited per peer) to the "ercs.broker" stderr logger and dropped; the
// broker never stops because of it. A JobBoard call that fails stops the
// broker with that Status ("job board failed: ..."); a socket error stops it
// with an IOError. No exception leaves the broker.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/clock.h"
#include "common/status.h"
#include "master/job_board.h"

namespace ercs {

struct BrokerOptions {
  // Where the ROUTER binds. "tcp://127.0.0.1:*" picks a free port (endpoint()).
  std::string bind = "tcp://127.0.0.1:5555";
  // Heartbeat period both ways; also the ZMTP heartbeat period.
  double heartbeat_interval_s = 1;
  // A worker silent for liveness * heartbeat_interval_s is dead.
  int liveness = 3;
  // A lease not answered within this is released and the job re-leased.
  double job_deadline_s = 120;
  // libzmq drops a peer that sends a larger frame (ZMQ_MAXMSGSIZE).
  int64_t max_message_bytes = 1 << 20;
  // How long Bye messages may linger on close (ZMQ_LINGER).
  int linger_ms = 100;
  // Also enable libzmq's ZMTP pings (detect stopped peers at the TCP level).
  bool zmtp_heartbeats = true;
  // Make each loop iteration's results, releases and leases durable with
  // one commit (JobBoard::BeginBatch/CommitBatch). Off: a commit per call
  // (only for measuring what batching buys).
  bool batch_commits = true;
  // Upper bound of one poll; keeps stop flags and deadlines timely.
  int poll_ms = 100;
  // Offence log lines per peer per 10 s before suppression.
  int offences_logged_per_peer = 5;
  // CURVE (docs/security.md): the master's secret key in Z85; empty for a
  // plain socket, which Bind allows only on a local-only endpoint (loopback,
  // ipc://, inproc://). Never logged.
  std::string curve_secret_key;
  // With CURVE: the Z85 public keys of the workers admitted (by a ZAP
  // handler the broker runs); every other client is refused and logged.
  std::vector<std::string> curve_allowed_keys;
  // Called when a worker is taken for hung (a lease of it passed its
  // deadline), with the host and pid of its Hello: the local pool kills and
  // restarts it if it is one of its children. Null: nothing is done.
  std::function<void(const std::string& host, uint32_t pid)> on_hung_worker;
  // The token of the workers this master started (Hello.token). A worker
  // showing it is trusted from its first job: its death, timeout or error is
  // evidence against the job it ran alone. Others earn that by a first
  // accepted result. Empty: no local workers.
  std::string local_token;
  // Admit only workers showing local_token (a master whose only workers are
  // its own: no --bind given); others are refused at Hello.
  bool require_local_token = false;
  // The sweep uses the spring drive: workers whose Hello says they know only
  // the servo (Hello.drives 0, older binaries) are refused.
  bool require_spring_drive = false;
};

// Counters for progress display and tests.
struct BrokerStats {
  int64_t messages_received = 0;
  int64_t bad_messages = 0;        // undecodable, wrong version, multi-frame, misplaced
  int64_t jobs_sent = 0;
  int64_t results_received = 0;
  int64_t results_committed = 0;   // passed to CommitResult
  int64_t results_rejected = 0;    // non-finite: never committed
  int64_t results_unheld = 0;      // for a lease the sender did not hold: dropped, never stored
  int64_t results_unknown_peer = 0; // from a peer that never said Hello: dropped, never stored
  int64_t strikes_withheld = 0;    // deaths, timeouts, errors of unestablished workers: no strike
  int64_t errors_received = 0;
  int64_t workers_joined = 0;
  int64_t workers_lost = 0;        // dead by silence or unreachable
  int64_t workers_left = 0;        // said Bye
  int64_t leases_expired = 0;
  int64_t timeouts_received = 0;   // Timeout messages from the holder of the lease
  int64_t workers_drained = 0;     // episodes: a worker's lease passed its deadline
  int64_t results_implausible = 0; // refused by the board (outside what the task can produce)
  int64_t workers_barred = 0;      // for bad results (lease_table.h)
  int64_t workers_refused = 0;     // Hellos refused by the board (other physics)
  int64_t workers_quarantined = 0; // by the board's verification (a result not reproduced)
  int64_t no_worker_hints = 0;     // "no worker for 10 s: start one with ..." and "no usable worker" lines
};

// Ours: how long a sweep with work left waits without any worker before the
// master says how to start one.
inline constexpr double kNoWorkerHintS = 10;
// Ours: how often the master repeats that workers are connected but none is
// usable (all barred, drained or never ready), while that lasts.
inline constexpr double kNoUsableWorkerRepeatS = 60;

class Broker {
 public:
  // `board` and `clock` must outlive the broker.
  Broker(const BrokerOptions& options, JobBoard& board, const Clock& clock);
  ~Broker();
  Broker(const Broker&) = delete;
  Broker& operator=(const Broker&) = delete;

  // Creates and binds the ROUTER (with CURVE: starts the ZAP handler first).
  // Error if the endpoint cannot be bound, if it is not local-only and no
  // CURVE key is set, or if the keys are malformed.
  [[nodiscard]] Status Bind();
  // The endpoint actually bound (resolves a "*" port); empty before Bind.
  std::string endpoint() const;

  // One loop iteration: waits at most min(timeout_ms, poll_ms) for messages,
  // handles all that arrived, expires leases, reaps dead workers, leases
  // jobs to workers with credit, sends due heartbeats and ticks the board.
  // Error only if the board failed (the master must stop) or the socket did.
  [[nodiscard]] Status PollOnce(int timeout_ms);

  // Sends Bye to every worker and releases their leases ("master stopping").
  void Shutdown();

  // Binds if needed, then PollOnce until `stop` or board.Finished(), calling
  // `each_loop` (if set) after every iteration; then Shutdown.
  [[nodiscard]] Status Run(const std::atomic<bool>& stop,
                           const std::function<void()>& each_loop = nullptr);

  const BrokerStats& stats() const;
  size_t worker_count() const;
  size_t lease_count() const;
  // CURVE clients refused by the ZAP handler so far (0 without CURVE).
  int64_t curve_refusals() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

// Whether `endpoint` can be bound now (bound on a throw-away socket and
// released at once), so that a master refuses an address in use or a bad
// endpoint before it creates or touches its database. InvalidArgument
// ("cannot bind ...") if not. A "*" port always binds.
[[nodiscard]] Status ProbeBind(const std::string& endpoint);

// Convenience: Broker(options, board, clock).Run(stop).
[[nodiscard]] Status RunBroker(const BrokerOptions& options, JobBoard& board, const Clock& clock,
                               const std::atomic<bool>& stop);

}  // namespace ercs
