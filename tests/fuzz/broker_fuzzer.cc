// libFuzzer harness for the master's message decoding and dispatch: each
// input is split into frames (tests/fuzz/broker_fuzz_input.h) that three
// DEALER sockets, playing workers, send to a real Broker (master/broker.h)
// over loopback TCP. The broker runs on a manual clock against an in-memory
// FuzzBoard and lives across inputs (binding and connecting cost more than
// an input); after each input the clock jumps past every deadline and
// liveness limit, so every worker is forgotten and every lease released,
// and the board starts again: one input does not depend on the ones before.
//
// Invariants checked (a violation aborts with a message):
// - PollOnce always returns ok (bad input never stops the broker);
// - every ReleaseJob and FailJob names a lease the board granted and that
//   was not released or failed before; every lease is resolved by the end of
//   the input (released, failed or answered by a committed result);
// - CommitResult never sees a non-finite fitness, energy or wall_s;
// - every Job a worker receives is a lease the board granted, once, and a
//   worker never receives more jobs than the credits it sent in Ready;
// - after the reset the broker holds no workers and no leases.
// Results for jobs the sender does not hold are passed to the board by
// design (proto/PROTOCOL.md), so a commit of an unleased job is allowed.
//
// The broker cannot be reached over inproc:// (it owns its ZeroMQ context),
// hence loopback TCP. ERCS_FUZZ_LOG=1 keeps the broker's log on stderr.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <google/protobuf/stubs/logging.h>
#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>
#include <zmq.hpp>

#include "common/clock.h"
#include "master/broker.h"
#include "common/job.h"
#include "master/job_board.h"
#include "proto/wire_codec.h"
#include "proto/zmq_retry.h"
#include "proto/ercs.pb.h"
#include "tests/fuzz/broker_fuzz_input.h"

namespace ercs::fuzz {
namespace {

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "broker_fuzzer: invariant broken: %s\n", what.c_str());
  std::abort();
}

std::string LeaseName(uint64_t job_id, uint32_t attempt) {
  return "job " + std::to_string(job_id) + " attempt " + std::to_string(attempt);
}

// A fixed set of jobs with the JobBoard rules of PROTOCOL.md (re-lease after
// release, quarantine after 3 strikes, duplicates), checking the broker's
// calls against the leases it granted.
class FuzzBoard : public JobBoard {
 public:
  static constexpr int kJobs = 4;

  FuzzBoard() { Reset(); }

  void Reset() {
    jobs_.clear();
    pending_.clear();
    leases_.clear();
    commits = 0;
    for (uint64_t id = 1; id <= kJobs; ++id) {
      Job job;
      job.id = id;
      job.morphology_text = "name x\nroot A\ndepth 0\nnode A\n";
      job.genes = {0.5};
      jobs_[id] = State{std::move(job)};
      pending_.push_back(id);
    }
  }

  StatusOr<std::optional<Job>> LeaseJob(std::string_view worker, double, const JobChoice& choice) override {
    auto it = std::find_if(pending_.begin(), pending_.end(), [&](uint64_t id) {
      if (choice.only) return id == *choice.only;
      return choice.skip == nullptr || choice.skip->count(id) == 0;
    });
    if (it == pending_.end()) return std::optional<Job>();
    const uint64_t id = *it;
    pending_.erase(it);
    State& s = jobs_.at(id);
    Job job = s.job;
    job.attempt = ++s.attempts;
    leases_[{id, job.attempt}] = LeaseState{std::string(worker)};
    return std::optional<Job>(std::move(job));
  }

  StatusOr<ResultDisposition> CommitResult(const JobResult& r, std::string_view) override {
    if (!std::isfinite(r.fitness) || !std::isfinite(r.energy) || !std::isfinite(r.wall_s)) {
      Fail("CommitResult with a non-finite value for " + LeaseName(r.job_id, r.attempt));
    }
    ++commits;
    if (auto lease = leases_.find({r.job_id, r.attempt}); lease != leases_.end()) {
      lease->second.answered = true;
    }
    auto it = jobs_.find(r.job_id);
    if (it == jobs_.end()) return ResultDisposition::kUnknown;
    if (it->second.done) return ResultDisposition::kDuplicate;
    it->second.done = true;
    std::erase(pending_, r.job_id);
    return ResultDisposition::kAccepted;
  }

  Status ReleaseJob(uint64_t job_id, uint32_t attempt, std::string_view reason, bool worker_died) override {
    Close(job_id, attempt, "ReleaseJob (" + std::string(reason) + ")");
    State& s = jobs_.at(job_id);
    if (s.done || s.quarantined) return OkStatus();
    if (worker_died && ++s.strikes >= 3) {
      s.quarantined = true;
      return OkStatus();
    }
    pending_.push_back(job_id);
    return OkStatus();
  }

  Status FailJob(uint64_t job_id, uint32_t attempt, std::string_view) override {
    Close(job_id, attempt, "FailJob");
    jobs_.at(job_id).quarantined = true;
    return OkStatus();
  }

  bool Finished() const override { return false; }

  bool Leased(uint64_t job_id, uint32_t attempt) const { return leases_.count({job_id, attempt}) > 0; }

  // Every lease granted was released, failed or answered.
  void CheckAllResolved() const {
    for (const auto& [key, lease] : leases_) {
      if (!lease.closed && !lease.answered) {
        Fail(LeaseName(key.first, key.second) + " leased to " + lease.worker +
             " was never released, failed or answered");
      }
    }
  }

  int64_t commits = 0;

 private:
  struct State {
    Job job;
    uint32_t attempts = 0;
    int strikes = 0;
    bool done = false;
    bool quarantined = false;
  };
  struct LeaseState {
    std::string worker;
    bool closed = false;    // released or failed
    bool answered = false;  // a result for it was committed
  };

  void Close(uint64_t job_id, uint32_t attempt, const std::string& call) {
    auto it = leases_.find({job_id, attempt});
    if (it == leases_.end()) Fail(call + " for " + LeaseName(job_id, attempt) + ", which was never leased");
    if (it->second.closed) Fail(call + " for " + LeaseName(job_id, attempt) + ", which was already closed");
    it->second.closed = true;
  }

  std::map<uint64_t, State> jobs_;
  std::deque<uint64_t> pending_;
  std::map<std::pair<uint64_t, uint32_t>, LeaseState> leases_;
};

class Harness {
 public:
  Harness() {
    if (std::getenv("ERCS_FUZZ_LOG") == nullptr) {
      // Broker looks the logger up by name before creating its own
      auto quiet = std::make_shared<spdlog::logger>("ercs.broker", std::make_shared<spdlog::sinks::null_sink_mt>());
      quiet->set_level(spdlog::level::off);
      spdlog::register_logger(quiet);
      // and protobuf's complaints about invalid UTF-8 in string fields
      google::protobuf::SetLogHandler(nullptr);
    }
    BrokerOptions options;
    options.bind = "tcp://127.0.0.1:*";
    options.zmtp_heartbeats = false;  // liveness is the application's, on the manual clock
    options.heartbeat_interval_s = 1;
    options.liveness = 3;
    options.job_deadline_s = 60;
    broker_ = std::make_unique<Broker>(options, board_, clock_);
    if (Status s = broker_->Bind(); !s.ok()) Fail("bind: " + s.message());
    for (int p = 0; p < kPeers; ++p) {
      peers_.emplace_back(context_, zmq::socket_type::dealer);
      peers_.back().set(zmq::sockopt::linger, 0);
      peers_.back().connect(broker_->endpoint());
    }
  }

  void Run(std::string_view input) {
    const std::vector<FuzzMessage> messages = SplitInput(input);
    const BrokerStats before = broker_->stats();
    int64_t received = before.messages_received;
    std::vector<int64_t> credits(kPeers, 0);
    std::vector<int64_t> jobs(kPeers, 0);
    seen_jobs_.clear();

    for (const FuzzMessage& m : messages) {
      if (const double step = kClockSteps[m.clock_step]; step > 0) {
        clock_.Advance(step);
        Poll(0);
      }
      Send(m);
      // credits the peer asked for (an upper bound: Ready from a stranger is dropped)
      if (m.frames.size() == 1) {
        StatusOr<wire::Envelope> e = DecodeFrame(m.frames[0]);
        if (e.ok() && e->body_case() == wire::Envelope::kReady) credits[m.peer] += e->ready().credits();
      }
      // one message at a time, so the order of handling is the input's order
      ++received;
      const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (broker_->stats().messages_received < received) {
        if (std::chrono::steady_clock::now() > give_up) Fail("a message never reached the broker");
        Poll(20);
      }
      Drain(jobs, false);
    }

    // wait for every job the broker sent, then check them
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (Total(jobs) < broker_->stats().jobs_sent - before.jobs_sent) {
      if (std::chrono::steady_clock::now() > give_up) Fail("a job sent never reached its worker");
      Drain(jobs, true);
    }
    for (int p = 0; p < kPeers; ++p) {
      if (jobs[p] > credits[p]) {
        Fail("peer " + std::to_string(p) + " received " + std::to_string(jobs[p]) + " jobs for " +
             std::to_string(credits[p]) + " credits");
      }
    }
    if (broker_->stats().results_committed - before.results_committed != board_.commits) {
      Fail("results_committed does not match the board's commits");
    }

    // everything expires: the broker must forget every worker and lease
    const int64_t received_before_expiry = broker_->stats().messages_received;
    clock_.Advance(1000);
    Poll(0);
    if (broker_->worker_count() != 0 || broker_->lease_count() != 0) {
      // the counts say whether a message reached the broker later than the
      // harness believed (seen once in CI, not reproduced: see issue notes)
      Fail("after every deadline passed the broker still holds " + std::to_string(broker_->worker_count()) +
           " worker(s) and " + std::to_string(broker_->lease_count()) + " lease(s); messages: harness sent " +
           std::to_string(received - before.messages_received) + ", broker received " +
           std::to_string(received_before_expiry - before.messages_received) + " before the expiry and " +
           std::to_string(broker_->stats().messages_received - received_before_expiry) + " in its last poll");
    }
    board_.CheckAllResolved();
    Drain(jobs, false);  // late heartbeats
    board_.Reset();
  }

 private:
  void Poll(int timeout_ms) {
    Status s = broker_->PollOnce(timeout_ms);
    if (!s.ok()) Fail("PollOnce: " + s.message());
  }

  void Send(const FuzzMessage& m) {
    zmq::socket_t& socket = peers_[m.peer];
    for (size_t f = 0; f < m.frames.size(); ++f) {
      const auto flags = f + 1 < m.frames.size() ? zmq::send_flags::sndmore : zmq::send_flags::none;
      // libFuzzer's timeout alarm (SIGALRM) interrupts zmq calls: retry them
      if (!RetryOnSignal([&] { return socket.send(zmq::buffer(m.frames[f]), flags); })) {
        Fail("a worker socket would block");
      }
    }
  }

  // Receives what the workers were sent; jobs are checked against the board.
  void Drain(std::vector<int64_t>& jobs, bool wait) {
    if (wait) {
      std::vector<zmq::pollitem_t> items;
      for (zmq::socket_t& s : peers_) items.push_back({s.handle(), 0, ZMQ_POLLIN, 0});
      RetryOnSignal([&] { return zmq::poll(items, std::chrono::milliseconds(20)); });
    }
    for (int p = 0; p < kPeers; ++p) {
      for (;;) {
        zmq::message_t message;
        if (!RetryOnSignal([&] { return peers_[p].recv(message, zmq::recv_flags::dontwait); })) break;
        StatusOr<wire::Envelope> e = DecodeFrame(message.to_string_view());
        if (!e.ok()) Fail("the broker sent an undecodable frame: " + e.status().message());
        if (e->body_case() != wire::Envelope::kJob) continue;
        const wire::Job& job = e->job();
        if (!board_.Leased(job.job_id(), job.attempt())) {
          Fail("a worker received " + LeaseName(job.job_id(), job.attempt()) + ", never leased");
        }
        if (!seen_jobs_.insert({job.job_id(), job.attempt()}).second) {
          Fail("a worker received " + LeaseName(job.job_id(), job.attempt()) + " twice");
        }
        ++jobs[p];
      }
    }
  }

  static int64_t Total(const std::vector<int64_t>& v) {
    int64_t n = 0;
    for (int64_t x : v) n += x;
    return n;
  }

  ManualClock clock_{1000};
  FuzzBoard board_;
  std::unique_ptr<Broker> broker_;
  zmq::context_t context_;
  std::vector<zmq::socket_t> peers_;
  std::set<std::pair<uint64_t, uint32_t>> seen_jobs_;
};

}  // namespace
}  // namespace ercs::fuzz

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // built on first use and never destroyed: libFuzzer exits without unwinding
  static ercs::fuzz::Harness* harness = new ercs::fuzz::Harness();
  harness->Run(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
