// SocketMonitor over real sockets: a CURVE server's monitor reports a plain
// client's failed handshake with its endpoint; an idle monitor has nothing.
#include "proto/socket_monitor.h"

#include <chrono>
#include <optional>
#include <thread>

#include <gtest/gtest.h>
#include <zmq.hpp>

#include "proto/curve_keys.h"

namespace ercs {
namespace {

TEST(SocketMonitor, AnIdleMonitorHasNoEvent) {
  zmq::context_t context;
  zmq::socket_t socket(context, zmq::socket_type::router);
  StatusOr<SocketMonitor> monitor = SocketMonitor::Start(context, socket, ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL);
  ASSERT_TRUE(monitor.ok()) << monitor.status().ToString();
  EXPECT_TRUE(static_cast<bool>(*monitor));
  StatusOr<std::optional<MonitorEvent>> event = monitor->Next();
  ASSERT_TRUE(event.ok()) << event.status().ToString();
  EXPECT_FALSE(event->has_value());
}

TEST(SocketMonitor, ReportsAPlainClientRefusedByACurveServer) {
  zmq::context_t context;
  const CurveKeyPair server_keys = GenerateCurveKeyPair().value();
  zmq::socket_t server(context, zmq::socket_type::router);
  server.set(zmq::sockopt::curve_server, 1);
  server.set(zmq::sockopt::curve_secretkey, server_keys.secret_key);
  StatusOr<SocketMonitor> monitor = SocketMonitor::Start(
      context, server, ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL | ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL);
  ASSERT_TRUE(monitor.ok()) << monitor.status().ToString();
  server.bind("tcp://127.0.0.1:*");
  const std::string endpoint = server.get(zmq::sockopt::last_endpoint);

  zmq::socket_t plain(context, zmq::socket_type::dealer);
  plain.set(zmq::sockopt::linger, 0);
  plain.connect(endpoint);
  std::optional<MonitorEvent> seen;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!seen && std::chrono::steady_clock::now() < give_up) {
    StatusOr<std::optional<MonitorEvent>> event = monitor->Next();
    ASSERT_TRUE(event.ok()) << event.status().ToString();
    if (event->has_value()) {
      seen = **event;
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  ASSERT_TRUE(seen) << "no handshake failure reported";
  EXPECT_EQ(seen->event, ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL);
  EXPECT_EQ(seen->value, static_cast<uint32_t>(ZMQ_PROTOCOL_ERROR_ZMTP_MECHANISM_MISMATCH));
  EXPECT_EQ(seen->address.rfind("tcp://127.0.0.1:", 0), 0u) << seen->address;
  monitor->Close();
}

TEST(SocketMonitor, ADefaultMonitorWatchesNothing) {
  SocketMonitor none;
  EXPECT_FALSE(static_cast<bool>(none));
  EXPECT_EQ(none.handle(), nullptr);
}

}  // namespace
}  // namespace ercs
