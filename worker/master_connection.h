// The worker's side of the wire: one DEALER connected to the master's ROUTER,
// with its socket monitor, its CURVE options and the reconnect backoff.
//
// This file is the one place the worker touches CURVE keys
// (proto/curve_keys.h), socket-monitor events (proto/socket_monitor.h) and
// multi-frame receives (proto/frames.h).
//
// Threads: a MasterConnection is not thread-safe. The serve loop receives
// and evaluation threads send, so every use of the DEALER is made under one
// mutex (the loop polls fd() rather than the socket for that reason); the
// monitor (monitor_handle, ReadMonitor) is the loop's alone and needs no
// lock. The free functions here are safe from any thread.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <zmq.hpp>

#include "common/clock.h"
#include "common/rate_limiter.h"
#include "common/status.h"
#include "proto/socket_monitor.h"

namespace ercs {

// CURVE keys of a worker, Z85: the master's public key and this worker's
// secret and public keys. All empty for a plain connection.
struct CurveClientKeys {
  std::string server_key;
  std::string secret_key;
  std::string public_key;  // derived from secret_key
  bool enabled() const { return !server_key.empty(); }
};

// Checks the two keys and derives the public key. Both empty: a plain
// connection. Error (InvalidArgument) if either is not a Z85 key.
[[nodiscard]] StatusOr<CurveClientKeys> MakeCurveClientKeys(const std::string& server_key,
                                                            const std::string& secret_key);

// Reads --curve-server-key and --curve-secret-key files (the secret one must
// be mode 0600) into server_key and secret_key; public_key is left to
// MakeCurveClientKeys. The error (InvalidArgument) names the file, never its
// contents.
[[nodiscard]] StatusOr<CurveClientKeys> ReadCurveKeyFiles(const std::string& server_key_file,
                                                          const std::string& secret_key_file);

// True for endpoints reachable only from this machine (a master there may
// accept a plain worker).
bool IsLocalOnlyMasterEndpoint(const std::string& endpoint);

// Reconnect delays: the first, doubling up to the largest; back to the first
// once the master is heard from.
class Backoff {
 public:
  Backoff(int initial_ms, int max_ms) : initial_ms_(initial_ms), max_ms_(max_ms), delay_ms_(initial_ms) {}
  int delay_ms() const { return delay_ms_; }
  void Reset() { delay_ms_ = initial_ms_; }
  void Grow() { delay_ms_ = std::min(2 * delay_ms_, max_ms_); }

 private:
  int initial_ms_;
  int max_ms_;
  int delay_ms_;
};

struct ConnectionOptions {
  std::string endpoint;                 // the master, e.g. tcp://host:5555
  int64_t max_message_bytes = 1 << 20;  // ZMQ_MAXMSGSIZE
  int heartbeat_ms = 1000;              // ZMTP heartbeat period...
  int liveness = 3;                     // ...and timeout, in periods
  CurveClientKeys curve;
};

class MasterConnection {
 public:
  // Creates the socket, its monitor, and starts connecting (libzmq retries in
  // the background). `clock` times last_heard()/last_sent() and must be
  // safe from any thread. `handshake_log` limits the refused-handshake lines
  // across connections; it must outlive the connection. Error (IOError):
  // libzmq refused the socket, an option or the endpoint.
  [[nodiscard]] static StatusOr<std::unique_ptr<MasterConnection>> Open(zmq::context_t& context,
                                                                         const ConnectionOptions& options,
                                                                         const Clock& clock,
                                                                         RateLimiter* handshake_log);
  MasterConnection(const MasterConnection&) = delete;
  MasterConnection& operator=(const MasterConnection&) = delete;

  // False if the message could not be queued (it is dropped and logged, at
  // most one line per 10 s). A failed attempt counts as sent for heartbeat
  // pacing, so that a socket with no usable pipe (e.g. a refused handshake)
  // is not retried in a busy loop.
  bool Send(const std::string& payload);
  // Next whole message, if one is waiting: its frames (at most 16 kept).
  std::optional<std::vector<zmq::message_t>> Receive();
  // Logs refused handshakes reported by the monitor (rate limited). Loop only.
  void ReadMonitor();

  void SetLinger(int ms) { socket_.set(zmq::sockopt::linger, ms); }
  // The socket's ZMQ_FD: readable when its state may have changed. It is
  // edge-like (any send or receive may consume the edge), so check
  // InputWaiting() before sleeping on it.
  int fd() { return socket_.get(zmq::sockopt::fd); }
  bool InputWaiting();
  void* monitor_handle() { return monitor_.handle(); }
  double last_heard() const { return last_heard_; }
  double last_sent() const { return last_sent_; }

 private:
  MasterConnection(const Clock& clock, RateLimiter* handshake_log, std::string curve_public_key);
  // Creates the socket and its monitor and connects; may throw zmq::error_t.
  Status Start(zmq::context_t& context, const ConnectionOptions& options);
  std::string HandshakeFailure(uint16_t event, uint32_t value) const;

  const Clock& clock_;
  RateLimiter* handshake_log_;
  std::string curve_public_key_;
  zmq::socket_t socket_;
  SocketMonitor monitor_;  // declared after socket_: closed first
  double last_heard_ = 0;
  double last_sent_ = 0;
  int64_t drops_ = 0;
  RateLimiter drop_log_{RateLimitPolicy{.per_key_window_s = 10, .per_key_limit = 1}};
};

}  // namespace ercs
