// Broker::Impl (master/broker.h), declared for the files that define it:
// broker.cc (the socket, the loop and the public face), broker_messages.cc
// (what each message from a worker does) and broker_leases.cc (leases,
// liveness, sending and the workers' record). Private to the broker.
#pragma once

#include "master/broker.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include <spdlog/spdlog.h>
#include <zmq.hpp>

#include "common/log.h"
#include "common/rate_limiter.h"
#include "master/lease_planner.h"
#include "master/lease_table.h"
#include "master/master_access.h"
#include "master/zap_handler.h"
#include "proto/curve_keys.h"
#include "proto/endpoint.h"
#include "proto/frames.h"
#include "proto/socket_monitor.h"
#include "proto/wire_codec.h"
#include "proto/zmq_retry.h"

namespace ercs {
namespace broker_internal {

inline const std::shared_ptr<spdlog::logger>& Log() {
  static const std::shared_ptr<spdlog::logger> log = Logger("ercs.broker");
  return log;
}

// Messages handled per loop iteration at most, so that a flood cannot
// starve timers.
inline constexpr int kMaxMessagesPerIteration = 10000;

// Refused handshakes: one line per 10 s (the rest counted).
inline constexpr RateLimitPolicy kHandshakeLogPolicy{/*per_key_window_s=*/10, /*per_key_limit=*/1};

enum class SendOutcome { kSent, kUnreachable, kWouldBlock };

// A board failure stops the broker; the master says so and exits.
inline Status BoardFailed(const Status& s) { return s.WithContext("job board failed"); }

// Why a handshake failed, from a socket-monitor event value.
inline std::string HandshakeFailure(uint16_t event, uint32_t value) {
  if (event == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL) {
    if (value == ZMQ_PROTOCOL_ERROR_ZMTP_MECHANISM_MISMATCH) {
      return "the client does not use CURVE (a worker without --curve-server-key and --curve-secret-key?)";
    }
    if (value == ZMQ_PROTOCOL_ERROR_ZMTP_CRYPTOGRAPHIC) {
      return "CURVE cryptographic error (a worker whose --curve-server-key is not this master's key?)";
    }
    char hex[16];
    std::snprintf(hex, sizeof(hex), "0x%08x", value);
    return std::string("protocol error ") + hex;
  }
  return "handshake failed (" + std::string(std::strerror(static_cast<int>(value))) +
         "; a worker without CURVE keys, or with another master's public key?)";
}

}  // namespace broker_internal

class Broker::Impl {
 public:
  Impl(const BrokerOptions& options, JobBoard& board, const Clock& clock)
      : options_(options),
        board_(board),
        clock_(clock),
        table_(LeaseTableOptions{options.heartbeat_interval_s, options.liveness,
                                 options.job_deadline_s},
               clock),
        offences_(RateLimitPolicy{/*per_key_window_s=*/10, options.offences_logged_per_peer}),
        handshakes_(broker_internal::kHandshakeLogPolicy) {}

  Status Bind();

  Status PollOnce(int timeout_ms);

  void Shutdown();

  Status Run(const std::atomic<bool>& stop, const std::function<void()>& each_loop);

  const BrokerStats& stats();
  size_t worker_count() const { return table_.WorkerCount(); }
  size_t lease_count() const { return table_.LeaseCount(); }
  std::string endpoint() const { return endpoint_; }
  int64_t curve_refusals() const { return (zap_ ? zap_->refused() : 0) + handshake_failures_; }

 private:
  struct Outgoing {
    std::string peer;
    Lease lease;
    std::string payload;
  };

  // Creates, configures and binds the ROUTER (and its monitor with CURVE).
  Status OpenSocket(bool curve);

  // PollOnce without its catch of socket errors.
  Status Iterate(int timeout_ms);

  // Logs the handshake failures the monitor reported, at most every 10 s.
  Status ReadMonitor();

  // Receives and handles one whole message if one is waiting; false when
  // none is. Error only if the socket or the board failed.
  StatusOr<bool> ReceiveOne();

  Status Handle(const std::string& peer, const wire::Envelope& envelope);

  Status OnHello(const std::string& peer, const wire::Hello& hello);

  // A worker the board will not have (other physics): told why and Bye (it
  // exits 0), and forgotten with its leases (no strike).
  Status Refuse(const std::string& peer, const std::string& name, const std::string& why);

  Status OnResult(const std::string& peer, const wire::Result& result);

  // The board refused a result (outside what its task can produce): not
  // committed; if the sender held the lease, a strike against the job (so a
  // job that always yields garbage ends quarantined); after bad results for
  // kBadResultsToBar jobs the worker is barred and its other leases go back.
  Status OnRejected(const std::string& peer, const wire::Result& result, bool held);

  // Workers the board quarantined (a result of theirs was not reproduced by
  // other workers): barred for the rest of the run, their leases go to
  // other workers without a strike.
  Status BarQuarantined();

  // The holder of a lease says its evaluation passed its wall-clock limit;
  // it says Bye and exits next. Attributed like a death (PROTOCOL.md,
  // "Crash attribution"): a strike if it held only that job, else none and
  // each of its jobs runs alone next.
  Status OnTimeout(const std::string& peer, const wire::Timeout& timeout);

  Status OnError(const std::string& peer, const wire::Error& error);

  Status OnBye(const std::string& peer);

  Status Housekeeping();

  // Every registered connection as the dashboard shows it.
  std::vector<JobBoard::WorkerSighting> Sightings() const;

  // A sweep with work left and no worker to do it for kNoWorkerHintS says
  // how to start one, once per such stretch.
  // With work left and no usable worker for kNoWorkerHintS: if nobody is
  // connected, how to start one (once per stretch); if workers are
  // connected but none may take work, why not (again every
  // kNoUsableWorkerRepeatS while it lasts).
  void NoWorkerHint(bool none, double now);

  // Leases past their deadline. The worker holding one is taken for hung
  // (a hung simulation or a hoarder: no answer in time): all its leases go
  // back, attributed like a death (a strike if it held one, else none and
  // each runs alone next), and it is drained: no new job until it answers.
  // A local worker is killed and restarted (on_hung_worker).
  Status ExpireLeases();

  // Drains a worker whose lease expired: one line and one ledger event per
  // episode (until it answers), however many leases it held.
  Status Drained(const std::string& peer, size_t leases);

  // Leases jobs to every worker with credit (recorded in the current batch)
  // into `outgoing`, by the policy of LeasePlanner; nothing is sent yet.
  Status LeaseJobs(std::vector<Outgoing>& outgoing);

  // Sends the jobs leased by LeaseJobs, once their leases are durable. A job
  // that cannot be sent is released (no strike against it).
  Status SendJobs(const std::vector<Outgoing>& outgoing);

  Status SendHeartbeats();

  // The peer disconnected (its routing id is gone): its leases are strikes.
  Status Lost(const std::string& peer, std::string_view why);

  // Sends one message to `peer`. Throws zmq::error_t on socket errors other
  // than an unreachable peer (PollOnce turns them into a Status).
  broker_internal::SendOutcome Send(const std::string& peer, const std::string& payload);

  // The leases of a worker that died. With one, that job killed it (or
  // something outside did): a strike. With several, which one did is unknown
  // (a result handed to libzmq just before the crash may never have left),
  // so none is struck: each becomes a suspect and runs alone next.
  //
  // A worker with no record (no accepted result, not one this master
  // started) is no witness: a peer that takes a lease and vanishes, churn and
  // preemption look like that, so its leases go back with no strike and no
  // suspicion (PROTOCOL.md, "Crash attribution").
  Status ReleaseOfDead(const std::vector<Lease>& leases, std::string_view why, bool evidence);

  Status Release(const Lease& lease, std::string_view reason, bool died);

  // Releases during shutdown: a failure is logged, the others still go.
  void SafeRelease(const Lease& lease, std::string_view reason, bool died);

  // Whether what happens to `peer`'s leases is evidence against the job:
  // it is one of this master's own workers or has had a result accepted.
  bool Evidence(const std::string& peer) const { return table_.Established(peer); }

  // A result dropped because its sender did not hold the lease: counted
  // by the caller, logged at a rate limit, nothing stored.
  void Unheld(const std::string& peer, std::string_view what);

  void Offence(const std::string& peer, std::string_view what);

  // One line per peer at the offence rate limit, saying how many were held back.
  void LogLimited(const std::string& peer, spdlog::level::level_enum level, const std::string& line);

  BrokerOptions options_;
  JobBoard& board_;
  const Clock& clock_;
  LeaseTable table_;
  RateLimiter offences_;    // bad messages, per peer
  RateLimiter handshakes_;  // refused handshakes, all peers
  zmq::context_t context_;
  // after the context (closed before it), before the socket (outlives it)
  std::unique_ptr<ZapHandler> zap_;
  zmq::socket_t socket_;
  SocketMonitor monitor_;
  std::string current_key_;  // User-Id of the message being handled
  int64_t handshake_failures_ = 0;
  bool bound_ = false;
  std::string endpoint_;
  double last_tick_ = 0;
  size_t recorded_workers_ = 0;  // the connections and joins the workers were last recorded at
  int64_t recorded_joins_ = 0;
  double no_worker_since_ = -1;  // NoWorkerHint: since when no worker was present (-1: one is)
  double no_worker_hinted_ = -1;  // NoWorkerHint: when it last spoke this stretch (-1: not yet)
  std::string last_bar_why_;      // why the last worker was barred, for NoWorkerHint
  BrokerStats stats_;
};

}  // namespace ercs
