#include "worker/master_connection.h"

#include <cstring>
#include <utility>

#include "common/log.h"
#include "proto/curve_keys.h"
#include "proto/endpoint.h"
#include "proto/frames.h"
#include "proto/zmq_retry.h"

namespace ercs {
namespace {

// looked up once: Logger() takes a lock
std::shared_ptr<spdlog::logger> Log() {
  static const std::shared_ptr<spdlog::logger> log = Logger("ercs.worker");
  return log;
}

// The monitor events worth a log line: refused handshakes never reach the
// application otherwise.
constexpr int kMonitorEvents =
    ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL | ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL | ZMQ_EVENT_HANDSHAKE_FAILED_AUTH;

}  // namespace

StatusOr<CurveClientKeys> MakeCurveClientKeys(const std::string& server_key, const std::string& secret_key) {
  CurveClientKeys keys;
  if (server_key.empty() && secret_key.empty()) return keys;
  StatusOr<std::string> derived = CurvePublicKey(secret_key);
  if (!IsZ85Key(server_key) || !derived.ok()) {
    return Status::InvalidArgument(
        "CURVE needs the master's public key and this worker's secret key, 40-character Z85 each");
  }
  keys.server_key = server_key;
  keys.secret_key = secret_key;
  keys.public_key = *derived;
  return keys;
}

StatusOr<CurveClientKeys> ReadCurveKeyFiles(const std::string& server_key_file, const std::string& secret_key_file) {
  StatusOr<std::string> server_key = ReadKeyFile(server_key_file, false);
  if (!server_key.ok()) return server_key.status();
  StatusOr<std::string> secret_key = ReadKeyFile(secret_key_file, true);
  if (!secret_key.ok()) return secret_key.status();
  CurveClientKeys keys;
  keys.server_key = std::move(server_key).value();
  keys.secret_key = std::move(secret_key).value();
  return keys;
}

bool IsLocalOnlyMasterEndpoint(const std::string& endpoint) { return IsLocalOnlyEndpoint(endpoint); }

StatusOr<std::unique_ptr<MasterConnection>> MasterConnection::Open(zmq::context_t& context,
                                                                   const ConnectionOptions& options,
                                                                   const Clock& clock, RateLimiter* handshake_log) {
  std::unique_ptr<MasterConnection> conn(new MasterConnection(clock, handshake_log, options.curve.public_key));
  try {
    if (Status s = conn->Start(context, options); !s.ok()) {
      return Status::IOError("cannot connect to " + options.endpoint + ": " + s.message());
    }
  } catch (const zmq::error_t& e) {
    return Status::IOError("cannot connect to " + options.endpoint + ": " + e.what());
  }
  return conn;
}

MasterConnection::MasterConnection(const Clock& clock, RateLimiter* handshake_log, std::string curve_public_key)
    : clock_(clock), handshake_log_(handshake_log), curve_public_key_(std::move(curve_public_key)) {}

Status MasterConnection::Start(zmq::context_t& context, const ConnectionOptions& options) {
  socket_ = zmq::socket_t(context, zmq::socket_type::dealer);
  if (options.curve.enabled()) {
    socket_.set(zmq::sockopt::curve_serverkey, options.curve.server_key);
    socket_.set(zmq::sockopt::curve_publickey, options.curve.public_key);
    socket_.set(zmq::sockopt::curve_secretkey, options.curve.secret_key);
  }
  StatusOr<SocketMonitor> monitor = SocketMonitor::Start(context, socket_, kMonitorEvents);
  if (!monitor.ok()) return monitor.status();
  monitor_ = std::move(monitor).value();
  socket_.set(zmq::sockopt::linger, 0);
  socket_.set(zmq::sockopt::maxmsgsize, options.max_message_bytes);
  socket_.set(zmq::sockopt::reconnect_ivl, 100);
  socket_.set(zmq::sockopt::reconnect_ivl_max, 2000);
  socket_.set(zmq::sockopt::heartbeat_ivl, options.heartbeat_ms);
  socket_.set(zmq::sockopt::heartbeat_timeout, options.heartbeat_ms * options.liveness);
  socket_.connect(options.endpoint);
  last_heard_ = last_sent_ = clock_.Now();
  return OkStatus();
}

bool MasterConnection::Send(const std::string& payload) {
  std::string failure;
  try {
    if (!RetryOnSignal([&] { return socket_.send(zmq::buffer(payload), zmq::send_flags::dontwait); })) {
      failure = "send queue to the master is full";
    }
  } catch (const zmq::error_t& e) {
    failure = std::string("send to the master failed: ") + e.what();
  }
  const double now = clock_.Now();
  last_sent_ = now;
  if (failure.empty()) return true;
  ++drops_;
  if (drop_log_.Check("drop", now).admit) {
    Log()->warn("{}; message dropped ({} dropped so far)", failure, drops_);
  }
  return false;
}

std::optional<std::vector<zmq::message_t>> MasterConnection::Receive() {
  zmq::message_t first;
  if (!RetryOnSignal([&] { return socket_.recv(first, zmq::recv_flags::dontwait); })) return std::nullopt;
  last_heard_ = clock_.Now();
  std::vector<zmq::message_t> frames;
  const bool more = first.more();
  frames.push_back(std::move(first));
  if (Status s = ReceiveRestOfMessage(socket_, more, frames); !s.ok()) {
    Log()->warn("receiving from the master: {}", s.message());
  }
  return frames;
}

bool MasterConnection::InputWaiting() {
  return (RetryOnSignal([&] { return socket_.get(zmq::sockopt::events); }) & ZMQ_POLLIN) != 0;
}

std::string MasterConnection::HandshakeFailure(uint16_t event, uint32_t value) const {
  if (event == ZMQ_EVENT_HANDSHAKE_FAILED_AUTH) {
    return "the master refused this worker's CURVE key " + curve_public_key_ + " (status " + std::to_string(value) +
           "): add it to the master's --curve-allow list";
  }
  if (event == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL && value == ZMQ_PROTOCOL_ERROR_ZMTP_MECHANISM_MISMATCH) {
    return curve_public_key_.empty()
               ? "the master requires CURVE: start the worker with --curve-server-key and --curve-secret-key"
               : "the master does not use CURVE but this worker does";
  }
  if (event == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL) {
    return "protocol error " + std::to_string(value) + " (is --curve-server-key the master's public key?)";
  }
  return std::string(std::strerror(static_cast<int>(value))) + " (is --curve-server-key the master's public key?)";
}

void MasterConnection::ReadMonitor() {
  for (;;) {
    StatusOr<std::optional<MonitorEvent>> next = monitor_.Next();
    if (!next.ok() || !next->has_value()) return;
    const RateLimiter::Decision d = handshake_log_->Check("handshake", clock_.Now());
    if (!d.admit) continue;
    const std::string why = HandshakeFailure((*next)->event, (*next)->value);
    if (d.suppressed_before > 0) {
      Log()->warn("handshake with the master failed: {} ({} more not logged)", why, d.suppressed_before);
    } else {
      Log()->warn("handshake with the master failed: {}", why);
    }
  }
}

}  // namespace ercs
