// The broker: its ROUTER socket, the loop and the public face (master/broker.h).
#include "master/broker_impl.h"

namespace ercs {

using broker_internal::Log;
using broker_internal::kMaxMessagesPerIteration;
using broker_internal::BoardFailed;
using broker_internal::HandshakeFailure;

Status Broker::Impl::Bind() {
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

Status Broker::Impl::PollOnce(int timeout_ms) {
  if (!bound_) return Status::Internal("broker is not bound");
  try {
    return Iterate(timeout_ms);
  } catch (const zmq::error_t& e) {
    return Status::IOError(std::string("broker socket error: ") + e.what());
  }
}

void Broker::Impl::Shutdown() {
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

Status Broker::Impl::Run(const std::atomic<bool>& stop, const std::function<void()>& each_loop) {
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

const BrokerStats& Broker::Impl::stats() {
  const LeaseTableStats& t = table_.stats();
  stats_.workers_joined = t.workers_joined;
  stats_.leases_expired = t.leases_expired;
  return stats_;
}

Status Broker::Impl::OpenSocket(bool curve) {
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

Status Broker::Impl::Iterate(int timeout_ms) {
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

Status Broker::Impl::ReadMonitor() {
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

StatusOr<bool> Broker::Impl::ReceiveOne() {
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
