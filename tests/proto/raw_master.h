// RawMaster: a bare ROUTER on loopback that plays the master in tests: what a
// worker sends, and what the test answers, message by message. Real time
// (zmq::poll); one thread.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <utility>

#include <gtest/gtest.h>
#include <zmq.hpp>

#include "proto/wire_codec.h"

namespace ercs {

class RawMaster {
 public:
  RawMaster() : socket_(context_, zmq::socket_type::router) {
    socket_.set(zmq::sockopt::linger, 0);
    socket_.bind("tcp://127.0.0.1:*");
    endpoint_ = socket_.get(zmq::sockopt::last_endpoint);
  }
  // Next message within `timeout_s` of real time: (routing id, envelope).
  std::optional<std::pair<std::string, wire::Envelope>> Next(double timeout_s) {
    zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
    if (zmq::poll(&item, 1, std::chrono::milliseconds(static_cast<int>(timeout_s * 1000))) == 0) {
      return std::nullopt;
    }
    zmq::message_t id, body;
    (void)socket_.recv(id);
    (void)socket_.recv(body);
    StatusOr<wire::Envelope> e = DecodeFrame(body.to_string_view());
    EXPECT_TRUE(e.ok()) << e.status().message();
    return std::make_pair(id.to_string(), e.ok() ? *e : wire::Envelope());
  }
  // Next message that is not a heartbeat, within `timeout_s` in all.
  std::optional<std::pair<std::string, wire::Envelope>> NextSkippingHeartbeats(double timeout_s) {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      const double left = std::chrono::duration<double>(give_up - std::chrono::steady_clock::now()).count();
      if (left <= 0) return std::nullopt;
      auto m = Next(left);
      if (!m || !m->second.has_heartbeat()) return m;
    }
  }
  void Send(const std::string& id, const wire::Envelope& e) {
    socket_.send(zmq::buffer(id), zmq::send_flags::sndmore);
    socket_.send(zmq::buffer(EncodeEnvelope(e)));
  }
  const std::string& endpoint() const { return endpoint_; }

 private:
  zmq::context_t context_;
  zmq::socket_t socket_;
  std::string endpoint_;
};

}  // namespace ercs
