#include "proto/socket_monitor.h"

#include <atomic>
#include <cstring>
#include <utility>
#include <vector>

#include "proto/frames.h"
#include "proto/zmq_retry.h"

namespace ercs {

StatusOr<SocketMonitor> SocketMonitor::Start(zmq::context_t& context, zmq::socket_t& socket, int events) {
  // one name per monitor in the process, so that several sockets of one
  // context can each have theirs
  static std::atomic<uint64_t> count{0};
  const std::string endpoint = "inproc://ercs-monitor-" + std::to_string(count++);
  if (zmq_socket_monitor(socket.handle(), endpoint.c_str(), events) != 0) {
    return Status::IOError(std::string("cannot monitor the socket: ") + zmq_strerror(zmq_errno()));
  }
  try {
    zmq::socket_t pair(context, zmq::socket_type::pair);
    pair.set(zmq::sockopt::linger, 0);
    pair.connect(endpoint);
    return SocketMonitor(std::move(pair));
  } catch (const zmq::error_t& e) {
    return Status::IOError(std::string("cannot monitor the socket: ") + e.what());
  }
}

StatusOr<std::optional<MonitorEvent>> SocketMonitor::Next() {
  for (;;) {
    zmq::message_t event;
    try {
      if (!RetryOnSignal([&] { return pair_.recv(event, zmq::recv_flags::dontwait); })) {
        return std::optional<MonitorEvent>();
      }
    } catch (const zmq::error_t& e) {
      return Status::IOError(std::string("socket monitor: ") + e.what());
    }
    std::vector<zmq::message_t> rest;  // the endpoint frame
    if (Status s = ReceiveRestOfMessage(pair_, event.more(), rest); !s.ok()) {
      return s.WithContext("socket monitor");
    }
    if (event.size() < 6) continue;
    MonitorEvent out;
    std::memcpy(&out.event, event.data(), 2);
    std::memcpy(&out.value, static_cast<const char*>(event.data()) + 2, 4);
    if (!rest.empty()) out.address = rest.front().to_string();
    return std::optional<MonitorEvent>(std::move(out));
  }
}

}  // namespace ercs
