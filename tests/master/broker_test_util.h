// Helpers for broker tests over real sockets: a DEALER in the test thread
// playing a worker, and a pump that runs broker iterations until a condition
// holds (bounded in real time so a broken broker fails instead of hanging).
#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <zmq.hpp>

#include "master/broker.h"
#include "proto/wire_codec.h"
#include "proto/zmq_retry.h"
#include "proto/ercs.pb.h"

namespace ercs::testing {

// The token broker tests give their brokers (BrokerOptions::local_token):
// a FakeWorker shows it unless its `token` is cleared, so that it counts as
// one of the master's own workers (its deaths are evidence against a job).
inline constexpr const char* kFakeWorkerToken = "fake-worker-token";

class FakeWorker {
 public:
  FakeWorker(zmq::context_t& context, const std::string& endpoint)
      : socket_(context, zmq::socket_type::dealer) {
    socket_.set(zmq::sockopt::linger, 0);
    socket_.connect(endpoint);
  }

  void SendFrames(const std::vector<std::string>& frames) {
    for (size_t i = 0; i < frames.size(); ++i) {
      const auto flags = i + 1 < frames.size() ? zmq::send_flags::sndmore : zmq::send_flags::none;
      ASSERT_TRUE(RetryOnSignal([&] { return socket_.send(zmq::buffer(frames[i]), flags); }).has_value());
    }
  }
  void Send(const wire::Envelope& e) { SendFrames({EncodeEnvelope(e)}); }
  void Hello(uint32_t capacity, uint32_t pid = 1234, uint32_t threads = 0) {
    wire::Envelope e;
    e.mutable_hello()->set_host("testhost");
    e.mutable_hello()->set_pid(pid);
    e.mutable_hello()->set_capacity(capacity);
    e.mutable_hello()->set_threads(threads);
    e.mutable_hello()->set_token(token);
    e.mutable_hello()->set_drives(drives);
    Send(e);
  }
  void Ready(uint32_t credits) { SendFrames({EncodeReady(credits)}); }
  void Heartbeat() { SendFrames({EncodeHeartbeat()}); }
  void Bye() { SendFrames({EncodeBye()}); }
  void Result(uint64_t job_id, uint32_t attempt, double fitness) {
    wire::Envelope e;
    e.mutable_result()->set_job_id(job_id);
    e.mutable_result()->set_attempt(attempt);
    e.mutable_result()->set_fitness(fitness);
    e.mutable_result()->set_valid(true);
    e.mutable_result()->set_host("testhost");
    Send(e);
  }

  // Receives everything waiting; jobs are queued in `jobs`.
  void Drain() {
    for (;;) {
      zmq::message_t m;
      if (!RetryOnSignal([&] { return socket_.recv(m, zmq::recv_flags::dontwait); })) return;
      StatusOr<wire::Envelope> e = DecodeFrame(m.to_string_view());
      ASSERT_TRUE(e.ok()) << e.status().message();
      switch (e->body_case()) {
        case wire::Envelope::kJob: jobs.push_back(e->job()); break;
        case wire::Envelope::kHeartbeat: ++heartbeats; break;
        case wire::Envelope::kBye: ++byes; break;
        default: ++others; break;
      }
    }
  }
  void Close() { socket_.close(); }

  std::string token = kFakeWorkerToken;  // cleared: a stranger with no record
  uint32_t drives = 0;                    // Hello.drives: 0 as a worker older than the drive
  std::vector<wire::Job> jobs;  // every job received, in order
  int heartbeats = 0;
  int byes = 0;
  int others = 0;

 private:
  zmq::socket_t socket_;
};

// Runs broker iterations (and `step`, e.g. fake workers draining) until
// `done` holds; false after `timeout_s` of real time.
inline bool PumpUntil(Broker& broker, const std::function<bool()>& done,
                      const std::function<void()>& step = nullptr, double timeout_s = 5) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < give_up) {
    Status s = broker.PollOnce(5);
    EXPECT_TRUE(s.ok()) << s.message();
    if (step) step();
    if (done()) return true;
  }
  return false;
}

}  // namespace ercs::testing
