// SocketMonitor: reads the events libzmq reports about a socket
// (zmq_socket_monitor). Failed handshakes (a plain client at a CURVE
// master, a refused key, a wrong server key) never reach the application
// as messages; both the broker and the worker learn of them only here.
//
// Start it right after creating the monitored socket, poll handle() beside
// that socket, and call Next() until it has nothing. Close it (or destroy
// it) before the monitored socket is closed. Not thread-safe: the thread of
// the monitored socket uses it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <zmq.hpp>

#include "common/status.h"

namespace ercs {

// One monitor event (libzmq's monitor protocol v1: a 6-byte frame, then the
// endpoint).
struct MonitorEvent {
  uint16_t event = 0;   // ZMQ_EVENT_*
  uint32_t value = 0;   // errno, ZMQ_PROTOCOL_ERROR_* or ZAP status, by event
  std::string address;  // the endpoint of the connection it is about
};

class SocketMonitor {
 public:
  SocketMonitor() = default;  // monitors nothing
  SocketMonitor(SocketMonitor&&) = default;
  SocketMonitor& operator=(SocketMonitor&&) = default;

  // Monitors `socket` (of `context`) for the ZMQ_EVENT_* bits in `events`,
  // over an inproc:// pair of its own. Error if libzmq refuses.
  [[nodiscard]] static StatusOr<SocketMonitor> Start(zmq::context_t& context, zmq::socket_t& socket, int events);

  // The next event if one is waiting (nullopt: none now); malformed events
  // are skipped. Error only if the monitor socket fails (IOError).
  [[nodiscard]] StatusOr<std::optional<MonitorEvent>> Next();

  // For zmq::poll; nullptr when monitoring nothing.
  void* handle() { return pair_.handle(); }
  explicit operator bool() const { return static_cast<bool>(pair_); }
  void Close() { pair_.close(); }

 private:
  explicit SocketMonitor(zmq::socket_t pair) : pair_(std::move(pair)) {}
  zmq::socket_t pair_;
};

}  // namespace ercs
