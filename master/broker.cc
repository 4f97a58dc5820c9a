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
#include "proto/wire_codec.h"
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

namespace {

const std::shared_ptr<spdlog::logger>& Log() {
  static const std::shared_ptr<spdlog::logger> log = Logger("ercs.broker");
  return log;
}

// Messages handled per loop iteration at most, so that a flood cannot
// starve timers.
constexpr int kMaxMessagesPerIteration = 10000;

// Refused handshakes: one line per 10 s (the rest counted).
constexpr RateLimitPolicy kHandshakeLogPolicy{/*per_key_window_s=*/10, /*per_key_limit=*/1};

enum class SendOutcome { kSent, kUnreachable, kWouldBlock };

// A board failure stops the broker; the master says so and exits.
Status BoardFailed(const Status& s) { return s.WithContext("job board failed"); }

// Why a handshake failed, from a socket-monitor event value.
std::string HandshakeFailure(uint16_t event, uint32_t value) {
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

}  // namespace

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
        handshakes_(kHandshakeLogPolicy) {}

  Status Bind() {
    // access rules first (docs/security.md): no plain socket off this host
    const bool curve = !options_.curve_secret_key.empty();
    if (!curve && BindNeedsCurve(options_.bind)) {
      return Status::InvalidArgument(CurveRequiredMessage(options_.bind));
    }
    if (curve && !IsZ85Key(options_.curve_secret_key)) {
      return Status::InvalidArgument("the CURVE secret key is not a 40-character Z85 key");
    }
    // the authenticator runs before the socket binds, so no key slips in
    if (curve && !zap_) {
      StatusOr<std::unique_ptr<ZapHandler>> zap = ZapHandler::Start(context_, options_.curve_allowed_keys);
      if (!zap.ok()) return zap.status();
      zap_ = std::move(zap).value();
    }
    if (Status s = OpenSocket(curve); !s.ok()) {
      monitor_.Close();
      socket_.close();
      // refused like bad input: nothing ran yet (an address in use, a bad endpoint)
      return Status::InvalidArgument("cannot bind " + options_.bind + ": " + s.message());
    }
    bound_ = true;
    last_tick_ = clock_.Now();
    if (curve) {
      Log()->info("broker listening on {} (CURVE; master public key {}; {} worker key(s) allowed)", endpoint_,
                  CurvePublicKey(options_.curve_secret_key).value(), options_.curve_allowed_keys.size());
    } else {
      Log()->info("broker listening on {}", endpoint_);
    }
    return OkStatus();
  }

  Status PollOnce(int timeout_ms) {
    if (!bound_) return Status::Internal("broker is not bound");
    try {
      return Iterate(timeout_ms);
    } catch (const zmq::error_t& e) {
      return Status::IOError(std::string("broker socket error: ") + e.what());
    }
  }

  void Shutdown() {
    if (!bound_) return;
    for (const std::string& peer : table_.Peers()) {
      try {
        (void)Send(peer, EncodeBye());
      } catch (const zmq::error_t& e) {
        Log()->error("broker shutdown: {}", e.what());
      }
      for (const Lease& lease : table_.RemoveWorker(peer)) {
        SafeRelease(lease, "master stopping", false);
      }
    }
    monitor_.Close();
    socket_.close();
    bound_ = false;
    Log()->info("broker stopped: {} jobs sent, {} results committed, {} bad messages", stats_.jobs_sent,
                stats_.results_committed, stats_.bad_messages);
    if (stats_.results_unheld + stats_.results_unknown_peer > 0) {
      // only leased work is stored: say what was not, once
      Log()->warn("dropped {} result(s) never leased to their sender: {} from admitted workers for jobs they did "
                  "not hold, {} from peers that never said hello",
                  stats_.results_unheld + stats_.results_unknown_peer, stats_.results_unheld,
                  stats_.results_unknown_peer);
    }
  }

  Status Run(const std::atomic<bool>& stop, const std::function<void()>& each_loop) {
    if (!bound_) {
      if (Status s = Bind(); !s.ok()) return s;
    }
    Status status;
    while (!stop.load() && !board_.Finished()) {
      status = PollOnce(options_.poll_ms);
      if (!status.ok()) break;
      if (each_loop) each_loop();
    }
    // the dashboard's workers: as they ended, then every connection gone
    const std::vector<JobBoard::WorkerSighting> last = Sightings();
    Shutdown();
    if (status.ok()) status = BoardFailed(board_.RecordWorkers(last));
    if (status.ok()) status = BoardFailed(board_.RecordWorkers({}));
    return status;
  }

  const BrokerStats& stats() {
    const LeaseTableStats& t = table_.stats();
    stats_.workers_joined = t.workers_joined;
    stats_.leases_expired = t.leases_expired;
    return stats_;
  }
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
  Status OpenSocket(bool curve) {
    try {
      socket_ = zmq::socket_t(context_, zmq::socket_type::router);
      if (curve) {
        socket_.set(zmq::sockopt::curve_server, 1);
        socket_.set(zmq::sockopt::curve_secretkey, options_.curve_secret_key);
        // handshake failures (plain or mis-keyed clients) never reach the
        // application: a socket monitor reports them
        StatusOr<SocketMonitor> monitor = SocketMonitor::Start(
            context_, socket_, ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL | ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL);
        if (!monitor.ok()) return monitor.status();
        monitor_ = std::move(monitor).value();
      }
      socket_.set(zmq::sockopt::router_mandatory, 1);
      socket_.set(zmq::sockopt::maxmsgsize, options_.max_message_bytes);
      socket_.set(zmq::sockopt::linger, options_.linger_ms);
      if (options_.zmtp_heartbeats) {
        const int ivl_ms = std::max(1, static_cast<int>(options_.heartbeat_interval_s * 1000));
        socket_.set(zmq::sockopt::heartbeat_ivl, ivl_ms);
        socket_.set(zmq::sockopt::heartbeat_timeout, ivl_ms * std::max(1, options_.liveness));
      }
      socket_.bind(BindableEndpoint(options_.bind));
      endpoint_ = socket_.get(zmq::sockopt::last_endpoint);
    } catch (const zmq::error_t& e) {
      return Status::IOError(e.what());
    }
    return OkStatus();
  }

  // PollOnce without its catch of socket errors.
  Status Iterate(int timeout_ms) {
    zmq::pollitem_t items[2] = {{socket_.handle(), 0, ZMQ_POLLIN, 0}, {monitor_.handle(), 0, ZMQ_POLLIN, 0}};
    try {
      zmq::poll(items, monitor_ ? 2 : 1, std::chrono::milliseconds(std::clamp(timeout_ms, 0, options_.poll_ms)));
    } catch (const zmq::error_t& e) {
      // a signal (Ctrl-C, SIGTERM) woke the poll: not an error, the caller
      // checks its stop flag. Every call below retries instead (zmq_retry.h),
      // so no batch is ever left open and no message half read or sent.
      if (e.num() == EINTR) return OkStatus();
      throw;
    }
    if (monitor_) {
      if (Status s = ReadMonitor(); !s.ok()) return s.WithContext("broker socket error");
    }
    // One batch per iteration: every result, release and lease of it is
    // made durable by one commit, and the jobs leased in it are sent only
    // after that commit. Drain everything that is queued, so a flood
    // cannot starve timers (and a busy master commits bigger batches).
    if (options_.batch_commits) {
      if (Status s = board_.BeginBatch(); !s.ok()) return BoardFailed(s);
    }
    for (int i = 0; i < kMaxMessagesPerIteration; ++i) {
      StatusOr<bool> received = ReceiveOne();
      if (!received.ok()) return received.status();
      if (!*received) break;
    }
    if (Status s = Housekeeping(); !s.ok()) return s;
    std::vector<Outgoing> outgoing;
    if (Status s = LeaseJobs(outgoing); !s.ok()) return s;
    if (options_.batch_commits) {
      if (Status s = board_.CommitBatch(); !s.ok()) return BoardFailed(s);
    }
    if (Status s = SendJobs(outgoing); !s.ok()) return s;
    return SendHeartbeats();
  }

  // Logs the handshake failures the monitor reported, at most every 10 s.
  Status ReadMonitor() {
    for (;;) {
      StatusOr<std::optional<MonitorEvent>> next = monitor_.Next();
      if (!next.ok()) return next.status();
      if (!next->has_value()) return OkStatus();
      const MonitorEvent& event = **next;
      ++handshake_failures_;
      const RateLimiter::Decision d = handshakes_.Check("", clock_.Now());
      if (!d.admit) continue;
      if (d.suppressed_before > 0) {
        Log()->warn("refused a connection on {}: {} ({} more refused handshake(s) not logged)", event.address,
                    HandshakeFailure(event.event, event.value), d.suppressed_before);
      } else {
        Log()->warn("refused a connection on {}: {}", event.address, HandshakeFailure(event.event, event.value));
      }
    }
  }

  // Receives and handles one whole message if one is waiting; false when
  // none is. Error only if the socket or the board failed.
  StatusOr<bool> ReceiveOne() {
    zmq::message_t id;
    if (!RetryOnSignal([&] { return socket_.recv(id, zmq::recv_flags::dontwait); })) return false;
    const std::string peer = id.to_string();
    std::vector<zmq::message_t> frames;
    if (Status s = ReceiveRestOfMessage(socket_, id.more(), frames); !s.ok()) {
      return s.WithContext("broker socket error");
    }
    ++stats_.messages_received;
    // with CURVE the ZAP handler made the client's public key its User-Id
    current_key_.clear();
    if (zap_ && !frames.empty()) {
      try {
        current_key_ = frames.front().gets("User-Id");
      } catch (const zmq::error_t&) {
      }
    }
    std::vector<std::string_view> views;
    for (const zmq::message_t& f : frames) views.push_back(f.to_string_view());
    StatusOr<wire::Envelope> envelope = DecodeMessage(views);
    if (!envelope.ok()) {
      Offence(peer, envelope.status().message());
      return true;
    }
    if (Status s = Handle(peer, *envelope); !s.ok()) return s;
    return true;
  }

  Status Handle(const std::string& peer, const wire::Envelope& envelope) {
    using E = wire::Envelope;
    if (envelope.body_case() == E::kHello) return OnHello(peer, envelope.hello());
    const bool known = table_.Known(peer);
    if (known) table_.Heard(peer);
    switch (envelope.body_case()) {
      case E::kResult:
        if (known) return OnResult(peer, envelope.result());
        // only leased work is stored: a peer that never said Hello holds nothing
        ++stats_.results_unknown_peer;
        Offence(peer, "result from a peer that has not said hello; dropped");
        return OkStatus();
      case E::kReady:
        if (known) {
          table_.Grant(peer, envelope.ready().credits());
          return OkStatus();
        }
        break;
      case E::kHeartbeat:
        if (known) return OkStatus();
        break;
      case E::kError:
        return OnError(peer, envelope.error());
      case E::kTimeout:
        if (known) return OnTimeout(peer, envelope.timeout());
        break;
      case E::kBye:
        if (known) return OnBye(peer);
        break;
      case E::kJob:
        Offence(peer, "a worker may not send a job");
        return OkStatus();
      default:
        break;
    }
    // a peer we do not know (never said Hello, or was declared dead): it will
    // notice our silence, reconnect and say Hello again
    Offence(peer, std::string(BodyName(envelope)) + " from a peer that has not said hello");
    return OkStatus();
  }

  Status OnHello(const std::string& peer, const wire::Hello& hello) {
    const bool again = table_.Known(peer);
    // its name is its connection's (two peers claiming one host:pid are two
    // workers); the physics first: a worker with another one is never registered
    const std::string name = table_.NameFor(peer, hello.host(), hello.pid());
    const bool trusted = !options_.local_token.empty() && hello.token() == options_.local_token;
    if (options_.require_local_token && !trusted) {
      return Refuse(peer, name,
                    "this master admits only the workers it started (--local-workers without --bind); bind an "
                    "endpoint to admit others (docs/security.md)");
    }
    if (options_.require_spring_drive && hello.drives() < 1) {
      return Refuse(peer, name,
                    "this sweep uses the spring drive and this worker knows only the servo (it would run the jobs "
                    "with the wrong physics); run a worker built since the drive setting");
    }
    StatusOr<std::string> refusal = board_.AdmitWorker(name, hello.fingerprint());
    if (!refusal.ok()) return BoardFailed(refusal.status());
    if (!refusal->empty()) return Refuse(peer, name, *refusal);
    for (const Lease& lease : table_.Hello(peer, hello.host(), hello.pid(), hello.capacity(), hello.threads())) {
      if (Status s = Release(lease, "worker said hello again", false); !s.ok()) return s;
    }
    if (trusted) {
      table_.Trust(peer);
      board_.OwnWorker(table_.WorkerName(peer));
    } else if (!current_key_.empty()) {
      board_.KeyedWorker(table_.WorkerName(peer), current_key_);
    }
    // the same words as the worker's "connecting" line (threads 0: all of capacity)
    const uint32_t threads = hello.threads() == 0 ? hello.capacity() : std::min(hello.threads(), hello.capacity());
    Log()->info("worker {} {} (capacity {} jobs: {} evaluation thread(s) + {} prefetched, version {}{}{})",
                table_.WorkerName(peer), again ? "re-registered" : "joined", hello.capacity(), threads,
                hello.capacity() - threads,
                hello.version().empty() ? "?" : hello.version(), current_key_.empty() ? "" : ", key ",
                current_key_);
    return OkStatus();
  }

  // A worker the board will not have (other physics): told why and Bye (it
  // exits 0), and forgotten with its leases (no strike).
  Status Refuse(const std::string& peer, const std::string& name, const std::string& why) {
    ++stats_.workers_refused;
    const RateLimiter::Decision d = offences_.Check(name, clock_.Now());
    if (d.admit) Log()->error("refused worker {}: {}", name, why);
    (void)Send(peer, EncodeError(0, 0, why));
    (void)Send(peer, EncodeBye());
    for (const Lease& lease : table_.RemoveWorker(peer)) {
      if (Status s = Release(lease, "worker refused", false); !s.ok()) return s;
    }
    return OkStatus();
  }

  Status OnResult(const std::string& peer, const wire::Result& result) {
    ++stats_.results_received;
    const std::string name = table_.WorkerName(peer);
    table_.Answered(peer);
    const LeaseMatch match = table_.Complete(peer, result.job_id(), result.attempt());
    if (Status valid = ValidateResult(result); !valid.ok()) {
      ++stats_.results_rejected;
      Offence(peer, valid.message() + "; not committed");
      // a strike, so that a job that always yields garbage ends quarantined
      if (match != LeaseMatch::kHeld) return OkStatus();
      return BoardFailed(
          board_.ReleaseJob(result.job_id(), result.attempt(), "result rejected: non-finite", Evidence(peer)));
    }
    if (match != LeaseMatch::kHeld) {
      // only leased work is stored: a late answer (its lease expired or was
      // released), a replay or a result for a lease held by another worker
      // is dropped and counted, and never reaches the board or the GA
      ++stats_.results_unheld;
      Unheld(peer, "result for job " + std::to_string(result.job_id()) + " attempt " +
                       std::to_string(result.attempt()) + " it does not hold; dropped");
      return OkStatus();
    }
    // commit first: nothing else happens before the board returns
    ++stats_.results_committed;
    const StatusOr<ResultDisposition> d = board_.CommitResult(JobResultFromWire(result), name);
    if (!d.ok()) return BoardFailed(d.status());
    if (Status s = BarQuarantined(); !s.ok()) return s;
    switch (*d) {
      case ResultDisposition::kAccepted:
        table_.DropSuspect(result.job_id());
        table_.Accepted(peer);
        break;
      case ResultDisposition::kDuplicate:
        table_.DropSuspect(result.job_id());
        Log()->info("result for job {} attempt {} from {} is a duplicate", result.job_id(),
                    result.attempt(), name);
        break;
      case ResultDisposition::kUnknown:
        Offence(peer, "result for unknown job " + std::to_string(result.job_id()));
        break;
      case ResultDisposition::kRejected:
        return OnRejected(peer, result, match == LeaseMatch::kHeld);
    }
    return OkStatus();
  }

  // The board refused a result (outside what its task can produce): not
  // committed; if the sender held the lease, a strike against the job (so a
  // job that always yields garbage ends quarantined); after bad results for
  // kBadResultsToBar jobs the worker is barred and its other leases go back.
  Status OnRejected(const std::string& peer, const wire::Result& result, bool held) {
    ++stats_.results_implausible;
    const std::string name = table_.WorkerName(peer);
    const std::string why = board_.LastRejection();
    Offence(peer, "result for job " + std::to_string(result.job_id()) + " attempt " +
                      std::to_string(result.attempt()) + " rejected by the board" + (why.empty() ? "" : ": " + why) +
                      "; not committed");
    if (held) {
      if (Status s = Release(Lease{result.job_id(), result.attempt(), peer, name}, "result rejected by the board",
                             Evidence(peer));
          !s.ok()) {
        return s;
      }
    }
    if (!table_.Known(peer) || !table_.BadResult(peer, result.job_id())) return OkStatus();
    ++stats_.workers_barred;
    last_bar_why_ = why.empty() ? "results rejected by the board" : why;
    std::vector<Lease> leases = table_.TakeLeases(peer);
    Log()->error("worker {} is barred for the rest of this run: {} of its results were outside what their tasks can "
                 "produce (last: {}); {} lease(s) it held go to other workers",
                 name, kBadResultsToBar, why.empty() ? "rejected by the board" : why, leases.size());
    if (Status s = BoardFailed(board_.RecordWorkerEvent("worker_barred", name + ": " + why)); !s.ok()) return s;
    for (const Lease& lease : leases) {
      if (Status s = Release(lease, "its worker was barred for bad results", false); !s.ok()) return s;
    }
    return OkStatus();
  }

  // Workers the board quarantined (a result of theirs was not reproduced by
  // other workers): barred for the rest of the run, their leases go to
  // other workers without a strike.
  Status BarQuarantined() {
    for (const std::string& name : board_.TakeQuarantinedWorkers()) {
      if (!table_.Bar(name)) continue;
      ++stats_.workers_quarantined;
      last_bar_why_ = "quarantined by verification";
      for (const std::string& peer : table_.Peers()) {
        if (table_.WorkerName(peer) != name) continue;
        std::vector<Lease> leases = table_.TakeLeases(peer);
        Log()->error("worker {} is barred for the rest of this run: quarantined by verification; {} lease(s) it "
                     "held go to other workers",
                     name, leases.size());
        for (const Lease& lease : leases) {
          if (Status s = Release(lease, "its worker was quarantined by verification", false); !s.ok()) return s;
        }
      }
    }
    return OkStatus();
  }

  // The holder of a lease says its evaluation passed its wall-clock limit;
  // it says Bye and exits next. Attributed like a death (PROTOCOL.md,
  // "Crash attribution"): a strike if it held only that job, else none and
  // each of its jobs runs alone next.
  Status OnTimeout(const std::string& peer, const wire::Timeout& timeout) {
    const std::optional<Lease> lease = table_.Find(timeout.job_id());
    if (!lease || lease->peer != peer || lease->attempt != timeout.attempt()) {
      Offence(peer, "timeout for job " + std::to_string(timeout.job_id()) + " attempt " +
                        std::to_string(timeout.attempt()) + " it does not hold");
      return OkStatus();
    }
    ++stats_.timeouts_received;
    const std::string name = table_.WorkerName(peer);
    char why[160];
    std::snprintf(why, sizeof why, "evaluation timed out after %.1f s (limit %.1f s) on %s", timeout.elapsed_s(),
                  timeout.limit_s(), name.c_str());
    Log()->warn("job {} attempt {}: {}", timeout.job_id(), timeout.attempt(), why);
    return ReleaseOfDead(table_.TakeLeases(peer), why, Evidence(peer));
  }

  Status OnError(const std::string& peer, const wire::Error& error) {
    ++stats_.errors_received;
    const std::string name = table_.WorkerName(peer);
    if (error.job_id() == 0) {
      Log()->warn("error from {}: {}", name, error.message());
      return OkStatus();
    }
    table_.Answered(peer);
    // only the holder of a lease may fail its job: a stray Error cannot
    // quarantine work somebody else is doing
    if (table_.Complete(peer, error.job_id(), error.attempt()) != LeaseMatch::kHeld) {
      Offence(peer, "error for job " + std::to_string(error.job_id()) + " attempt " +
                        std::to_string(error.attempt()) + " it does not hold: " + error.message());
      return OkStatus();
    }
    Log()->warn("worker {} cannot run job {} attempt {}: {}", name, error.job_id(), error.attempt(),
                error.message());
    table_.DropSuspect(error.job_id());
    if (!Evidence(peer)) {
      // a worker with no record may not quarantine a job: it goes to another
      return Release(Lease{error.job_id(), error.attempt(), peer, name},
                     "worker with no accepted result cannot run it: " + error.message(), false);
    }
    return BoardFailed(board_.FailJob(error.job_id(), error.attempt(), error.message()));
  }

  Status OnBye(const std::string& peer) {
    ++stats_.workers_left;
    Log()->info("worker {} said bye", table_.WorkerName(peer));
    for (const Lease& lease : table_.RemoveWorker(peer)) {
      if (Status s = Release(lease, "worker left", false); !s.ok()) return s;
    }
    return OkStatus();
  }

  Status Housekeeping() {
    const double now = clock_.Now();
    if (Status s = ExpireLeases(); !s.ok()) return s;
    for (const LeaseTable::DeadWorker& dead : table_.ReapDeadWorkers()) {
      ++stats_.workers_lost;
      Log()->warn("worker {} silent for {:.1f} s: dead, releasing {} lease(s)", dead.worker,
                  dead.silent_s, dead.leases.size());
      if (Status s = ReleaseOfDead(dead.leases, "worker silent (dead)", dead.established); !s.ok()) return s;
    }
    // the board gives up on what no present worker may do (verification
    // with one worker)
    std::vector<std::string> present;
    for (const std::string& peer : table_.Peers()) {
      // a drained worker has not answered its last lease, and one that never
      // sent Ready takes no work: either may never
      if (!table_.Barred(peer) && !table_.Drained(peer) && table_.EverReady(peer)) {
        present.push_back(table_.WorkerName(peer));
      }
    }
    if (Status s = BoardFailed(board_.WorkersPresent(present, now)); !s.ok()) return s;
    NoWorkerHint(present.empty(), now);
    const bool tick = now - last_tick_ >= 1.0;
    // the dashboard's workers: each second, and at once when one joins or goes
    if (tick || table_.WorkerCount() != recorded_workers_ || table_.stats().workers_joined != recorded_joins_) {
      recorded_workers_ = table_.WorkerCount();
      recorded_joins_ = table_.stats().workers_joined;
      if (Status s = BoardFailed(board_.RecordWorkers(Sightings())); !s.ok()) return s;
    }
    if (tick) {
      last_tick_ = now;
      offences_.Prune(now);
      board_.Tick(now);
    }
    return OkStatus();
  }

  // Every registered connection as the dashboard shows it.
  std::vector<JobBoard::WorkerSighting> Sightings() const {
    std::vector<JobBoard::WorkerSighting> out;
    for (const std::string& peer : table_.Peers()) {
      JobBoard::WorkerSighting w;
      w.name = table_.WorkerName(peer);
      w.own = table_.Trusted(peer);
      w.state = table_.Barred(peer)        ? "barred"
                : table_.Drained(peer)     ? "drained"
                : table_.EverReady(peer)   ? "ready"
                                           : "waiting";
      w.threads = static_cast<int>(table_.Threads(peer));
      w.leases = table_.LeaseCount(peer);
      w.results = table_.AcceptedCount(peer);
      out.push_back(std::move(w));
    }
    return out;
  }

  // A sweep with work left and no worker to do it for kNoWorkerHintS says
  // how to start one, once per such stretch.
  // With work left and no usable worker for kNoWorkerHintS: if nobody is
  // connected, how to start one (once per stretch); if workers are
  // connected but none may take work, why not (again every
  // kNoUsableWorkerRepeatS while it lasts).
  void NoWorkerHint(bool none, double now) {
    if (!none) {
      no_worker_since_ = -1;
      no_worker_hinted_ = -1;
      return;
    }
    if (no_worker_since_ < 0) no_worker_since_ = now;
    if (now - no_worker_since_ < kNoWorkerHintS || board_.Finished()) return;
    const std::vector<std::string> peers = table_.Peers();
    if (peers.empty()) {
      if (no_worker_hinted_ >= 0) return;
      no_worker_hinted_ = now;
      ++stats_.no_worker_hints;
      Log()->warn("no worker for {:.0f} s: start one with `ercs-worker serve --connect {}` (on another host, the "
                  "master's address for the host part), or run the master with --local-workers N",
                  now - no_worker_since_, endpoint_);
      return;
    }
    if (no_worker_hinted_ >= 0 && now - no_worker_hinted_ < kNoUsableWorkerRepeatS) return;
    no_worker_hinted_ = now;
    ++stats_.no_worker_hints;
    int barred = 0, drained = 0, unready = 0;
    for (const std::string& peer : peers) {
      if (table_.Barred(peer)) ++barred;
      else if (table_.Drained(peer)) ++drained;
      else if (!table_.EverReady(peer)) ++unready;
    }
    Log()->error("no usable worker for {:.0f} s: {} connected, {} barred{}, {} drained (a lease past its deadline, "
                 "no answer since), {} never ready; the sweep cannot progress until a worker that can run its jobs "
                 "connects (ercs-query stats)",
                 now - no_worker_since_, peers.size(), barred,
                 last_bar_why_.empty() ? "" : " (last for: " + last_bar_why_ + ")", drained, unready);
  }

  // Leases past their deadline. The worker holding one is taken for hung
  // (a hung simulation or a hoarder: no answer in time): all its leases go
  // back, attributed like a death (a strike if it held one, else none and
  // each runs alone next), and it is drained: no new job until it answers.
  // A local worker is killed and restarted (on_hung_worker).
  Status ExpireLeases() {
    std::vector<Lease> expired = table_.ExpireLeases();
    std::vector<std::string> peers;  // in the order of their first expired lease
    for (const Lease& lease : expired) {
      if (std::find(peers.begin(), peers.end(), lease.peer) == peers.end()) peers.push_back(lease.peer);
    }
    for (const std::string& peer : peers) {
      std::vector<Lease> leases;
      for (const Lease& lease : expired) {
        if (lease.peer != peer) continue;
        Log()->warn("lease of job {} attempt {} on {} passed its deadline ({} s); releasing", lease.job_id,
                    lease.attempt, lease.worker, options_.job_deadline_s);
        leases.push_back(lease);
      }
      const bool evidence = Evidence(peer);
      if (table_.Known(peer)) {
        for (Lease& rest : table_.TakeLeases(peer)) leases.push_back(std::move(rest));
        if (Status s = Drained(peer, leases.size()); !s.ok()) return s;
      }
      std::sort(leases.begin(), leases.end(), [](const Lease& a, const Lease& b) { return a.seq < b.seq; });
      if (Status s = ReleaseOfDead(leases, "lease deadline passed", evidence); !s.ok()) return s;
    }
    return OkStatus();
  }

  // Drains a worker whose lease expired: one line and one ledger event per
  // episode (until it answers), however many leases it held.
  Status Drained(const std::string& peer, size_t leases) {
    const std::string name = table_.WorkerName(peer);
    if (table_.Drain(peer)) {
      ++stats_.workers_drained;
      Log()->warn("worker {} let a lease pass its deadline ({} lease(s) released); it gets no new job until it "
                  "answers (a result, an error or a fresh hello)",
                  name, leases);
      if (Status s = BoardFailed(board_.RecordWorkerEvent("worker_drained", name)); !s.ok()) return s;
    }
    if (options_.on_hung_worker) options_.on_hung_worker(table_.Host(peer), table_.Pid(peer));
    return OkStatus();
  }

  // Leases jobs to every worker with credit (recorded in the current batch)
  // into `outgoing`, by the policy of LeasePlanner; nothing is sent yet.
  Status LeaseJobs(std::vector<Outgoing>& outgoing) {
    StatusOr<std::vector<PlannedLease>> planned = LeasePlanner(table_, board_).Plan();
    if (!planned.ok()) return planned.status();
    for (PlannedLease& p : *planned) {
      wire::Envelope envelope;
      *envelope.mutable_job() = JobToWire(p.job);
      outgoing.push_back(Outgoing{std::move(p.peer), p.lease, EncodeEnvelope(std::move(envelope))});
    }
    return OkStatus();
  }

  // Sends the jobs leased by LeaseJobs, once their leases are durable. A job
  // that cannot be sent is released (no strike against it).
  Status SendJobs(const std::vector<Outgoing>& outgoing) {
    for (const Outgoing& out : outgoing) {
      // a peer found unreachable earlier in this loop had its leases released
      if (!table_.Known(out.peer)) continue;
      const SendOutcome sent = Send(out.peer, out.payload);
      if (sent == SendOutcome::kSent) {
        ++stats_.jobs_sent;
        continue;
      }
      (void)table_.Complete(out.peer, out.lease.job_id, out.lease.attempt);
      if (Status s = Release(out.lease, "job could not be sent", false); !s.ok()) return s;
      if (sent == SendOutcome::kUnreachable) {
        if (Status s = Lost(out.peer, "unreachable"); !s.ok()) return s;
      }
    }
    return OkStatus();
  }

  Status SendHeartbeats() {
    for (const std::string& peer : table_.HeartbeatsDue()) {
      if (Send(peer, EncodeHeartbeat()) != SendOutcome::kUnreachable) continue;
      if (Status s = Lost(peer, "unreachable"); !s.ok()) return s;
    }
    return OkStatus();
  }

  // The peer disconnected (its routing id is gone): its leases are strikes.
  Status Lost(const std::string& peer, std::string_view why) {
    ++stats_.workers_lost;
    const std::string name = table_.WorkerName(peer);
    const bool evidence = Evidence(peer);
    std::vector<Lease> leases = table_.RemoveWorker(peer);
    Log()->warn("worker {} {}: gone, releasing {} lease(s)", name, why, leases.size());
    return ReleaseOfDead(leases, "worker disconnected", evidence);
  }

  // Sends one message to `peer`. Throws zmq::error_t on socket errors other
  // than an unreachable peer (PollOnce turns them into a Status).
  SendOutcome Send(const std::string& peer, const std::string& payload) {
    try {
      if (!RetryOnSignal([&] {
            return socket_.send(zmq::buffer(peer), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
          })) {
        return SendOutcome::kWouldBlock;
      }
      // once the routing frame is accepted the rest of the message goes too
      (void)RetryOnSignal([&] { return socket_.send(zmq::buffer(payload), zmq::send_flags::dontwait); });
    } catch (const zmq::error_t& e) {
      if (e.num() == EHOSTUNREACH) return SendOutcome::kUnreachable;
      throw;
    }
    table_.Sent(peer);
    return SendOutcome::kSent;
  }

  // The leases of a worker that died. With one, that job killed it (or
  // something outside did): a strike. With several, which one did is unknown
  // (a result handed to libzmq just before the crash may never have left),
  // so none is struck: each becomes a suspect and runs alone next.
  //
  // A worker with no record (no accepted result, not one this master
  // started) is no witness: a peer that takes a lease and vanishes, churn and
  // preemption look like that, so its leases go back with no strike and no
  // suspicion (PROTOCOL.md, "Crash attribution").
  Status ReleaseOfDead(const std::vector<Lease>& leases, std::string_view why, bool evidence) {
    if (!evidence) {
      if (!leases.empty()) ++stats_.strikes_withheld;
      const std::string reason = std::string(why) + "; a worker with no accepted result: no strike";
      for (const Lease& lease : leases) {
        if (Status s = Release(lease, reason, false); !s.ok()) return s;
      }
      return OkStatus();
    }
    if (leases.size() == 1) return Release(leases[0], why, true);
    const std::string reason =
        std::string(why) + "; it held " + std::to_string(leases.size()) + " jobs: no strike, each runs alone next";
    for (const Lease& lease : leases) {
      table_.AddSuspect(lease.job_id);
      if (Status s = Release(lease, reason, false); !s.ok()) return s;
    }
    return OkStatus();
  }

  Status Release(const Lease& lease, std::string_view reason, bool died) {
    return BoardFailed(board_.ReleaseJob(lease.job_id, lease.attempt, reason, died));
  }

  // Releases during shutdown: a failure is logged, the others still go.
  void SafeRelease(const Lease& lease, std::string_view reason, bool died) {
    if (Status s = board_.ReleaseJob(lease.job_id, lease.attempt, reason, died); !s.ok()) {
      Log()->error("releasing job {}: {}", lease.job_id, s.message());
    }
  }

  // Whether what happens to `peer`'s leases is evidence against the job:
  // it is one of this master's own workers or has had a result accepted.
  bool Evidence(const std::string& peer) const { return table_.Established(peer); }

  // A result dropped because its sender did not hold the lease: counted
  // by the caller, logged at a rate limit, nothing stored.
  void Unheld(const std::string& peer, std::string_view what) {
    LogLimited(peer, spdlog::level::info, table_.WorkerName(peer) + ": " + std::string(what));
  }

  void Offence(const std::string& peer, std::string_view what) {
    ++stats_.bad_messages;
    LogLimited(peer, spdlog::level::warn, "bad message from " + table_.WorkerName(peer) + ": " + std::string(what));
  }

  // One line per peer at the offence rate limit, saying how many were held back.
  void LogLimited(const std::string& peer, spdlog::level::level_enum level, const std::string& line) {
    const RateLimiter::Decision d = offences_.Check(table_.WorkerName(peer), clock_.Now());
    if (!d.admit) return;
    if (d.suppressed_before > 0) {
      Log()->log(level, "{} ({} similar suppressed)", line, d.suppressed_before);
    } else {
      Log()->log(level, "{}", line);
    }
  }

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

Broker::Broker(const BrokerOptions& options, JobBoard& board, const Clock& clock)
    : impl_(std::make_unique<Impl>(options, board, clock)) {}

Broker::~Broker() { impl_->Shutdown(); }

Status Broker::Bind() { return impl_->Bind(); }
std::string Broker::endpoint() const { return impl_->endpoint(); }
Status Broker::PollOnce(int timeout_ms) { return impl_->PollOnce(timeout_ms); }
void Broker::Shutdown() { impl_->Shutdown(); }
Status Broker::Run(const std::atomic<bool>& stop, const std::function<void()>& each_loop) {
  return impl_->Run(stop, each_loop);
}
const BrokerStats& Broker::stats() const { return impl_->stats(); }

Status ProbeBind(const std::string& endpoint) {
  try {
    zmq::context_t context(1);
    zmq::socket_t socket(context, zmq::socket_type::router);
    socket.set(zmq::sockopt::linger, 0);
    socket.bind(BindableEndpoint(endpoint));
    socket.unbind(socket.get(zmq::sockopt::last_endpoint));
  } catch (const zmq::error_t& e) {
    return Status::InvalidArgument("cannot bind " + endpoint + ": " + e.what());
  }
  return OkStatus();
}
size_t Broker::worker_count() const { return impl_->worker_count(); }
size_t Broker::lease_count() const { return impl_->lease_count(); }
int64_t Broker::curve_refusals() const { return impl_->curve_refusals(); }

Status RunBroker(const BrokerOptions& options, JobBoard& board, const Clock& clock,
                 const std::atomic<bool>& stop) {
  Broker broker(options, board, clock);
  return broker.Run(stop);
}

}  // namespace ercs
