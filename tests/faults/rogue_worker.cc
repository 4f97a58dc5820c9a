// ercs-rogue-worker: peers that misbehave on purpose, for the fault suite.
// Bare DEALERs speaking ercs.proto (proto/PROTOCOL.md), no evaluator:
//
//   --mode hoard   Hello with capacity 1024, Ready(1024), heartbeats, and
//                  never answers a job (a worker that takes work and sits on it)
//   --mode lie     answers every job at once with a valid Result of fitness
//                  --fitness (default 1e300) and the job's exact step count,
//                  then Ready(1) (a worker that is wrong, not slow)
//   --mode idle    Hello, Ready(0), heartbeats: present, takes nothing
//   --mode spray   never says Hello; sends --rate valid-looking Results per
//                  second for job ids 1..--jobs, attempts 1..3 (a peer writing
//                  into the ledger without being leased anything)
//   --mode replay  Hello, Ready(0), heartbeats, and sprays like `spray`: an
//                  admitted worker answering jobs it never held
//   --mode churn   Hello, Ready(1); each job it is leased it holds for a
//                  random 0..--hold-ms, then drops the connection without a
//                  word and comes back as a new peer with a new pid (a
//                  preempted or flaky worker)
//
// --peers N runs N such peers in this process (each its own connection).
// --pid P claims pid P in Hello (default: this process's), --host NAME the
// host (default "rogue"): with an honest worker's host and pid, a clone.
// --rejoin-after K: after answering K jobs (lie), or being told Bye or barred,
// the peer reconnects as a new connection claiming the next pid (a forger
// that keeps the fingerprint and changes identity); default never.
// Hello carries --fingerprint (default none: pass `ercs-worker fingerprint`
// to look like a real worker of this build, anything else to look like
// another build).
//
// Runs until the master says Bye (to every peer, without --rejoin-after),
// SIGTERM, or --seconds pass; prints one line of counts at the end. Test
// only: never installed.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <zmq.hpp>

#include "common/eval_limit.h"
#include "proto/wire_codec.h"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

using Clock = std::chrono::steady_clock;

struct Args {
  std::string connect;
  std::string mode;
  double fitness = 1e300;
  double seconds = 600;
  uint32_t capacity = 1024;
  std::string host = "rogue";
  std::string fingerprint;
  int peers = 1;
  long pid = -1;
  long rejoin_after = -1;
  double rate = 2000;
  long jobs = 64;
  double hold_ms = 2000;
};

bool ParseNumber(const std::string& v, double& out) {
  char* end = nullptr;
  out = std::strtod(v.c_str(), &end);
  return !v.empty() && end != nullptr && *end == '\0';
}

bool Parse(int argc, char** argv, Args& a) {
  if (argc % 2 == 0) return false;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    double x = 0;
    const bool number = ParseNumber(v, x);
    if (k == "--connect") a.connect = v;
    else if (k == "--mode") a.mode = v;
    else if (k == "--host") a.host = v;
    else if (k == "--fingerprint") a.fingerprint = v;
    else if (!number) return false;
    else if (k == "--fitness") a.fitness = x;
    else if (k == "--seconds") a.seconds = x;
    else if (k == "--capacity") a.capacity = static_cast<uint32_t>(x);
    else if (k == "--peers") a.peers = static_cast<int>(x);
    else if (k == "--pid") a.pid = static_cast<long>(x);
    else if (k == "--rejoin-after") a.rejoin_after = static_cast<long>(x);
    else if (k == "--rate") a.rate = x;
    else if (k == "--jobs") a.jobs = static_cast<long>(x);
    else if (k == "--hold-ms") a.hold_ms = x;
    else return false;
  }
  const std::vector<std::string> modes = {"hoard", "lie", "idle", "spray", "replay", "churn"};
  return !a.connect.empty() && std::find(modes.begin(), modes.end(), a.mode) != modes.end() && a.peers >= 1 &&
         a.jobs >= 1 && a.rate > 0;
}

void Send(zmq::socket_t& s, const std::string& payload) {
  (void)s.send(zmq::buffer(payload), zmq::send_flags::dontwait);
}

std::string Hello(const Args& a, uint32_t pid) {
  ercs::wire::Envelope e;
  ercs::wire::Hello* h = e.mutable_hello();
  h->set_host(a.host);
  h->set_pid(pid);
  const uint32_t capacity = a.mode == "churn" ? 1 : a.capacity;
  h->set_capacity(capacity);
  h->set_threads(capacity);
  h->set_version(ERCS_VERSION);
  h->set_fingerprint(a.fingerprint);
  h->set_drives(1);
  return ercs::EncodeEnvelope(std::move(e));
}

std::string MakeResult(uint64_t job_id, uint32_t attempt, double fitness, int64_t steps) {
  ercs::wire::Envelope e;
  ercs::wire::Result* r = e.mutable_result();
  r->set_job_id(job_id);
  r->set_attempt(attempt);
  r->set_fitness(fitness);
  r->set_valid(true);
  r->set_energy(1);
  r->set_steps(static_cast<uint64_t>(steps));
  r->set_wall_s(0.01);
  return ercs::EncodeEnvelope(std::move(e));
}

std::string Lie(const ercs::wire::Job& job, double fitness) {
  const auto task = static_cast<ercs::Task>(std::min<uint32_t>(job.task(), ercs::kNumTasks - 1));
  return MakeResult(job.job_id(), job.attempt(), fitness,
                    ercs::ExpectedSteps(task, ercs::FromWire(job.simulation())));
}

struct Counts {
  long jobs = 0, answered = 0, sprayed = 0, rejoins = 0, byes = 0;
};

// One connection to the master and what it is doing.
class Peer {
 public:
  Peer(zmq::context_t& context, const Args& a, uint32_t pid, std::mt19937_64& rng, Counts& counts)
      : context_(context), a_(a), rng_(rng), counts_(counts), pid_(pid) {
    Connect();
  }

  bool done() const { return done_; }

  // Handles what arrived, then does what is due.
  void Step() {
    const auto now = Clock::now();
    zmq::message_t frame;
    while (!done_ && socket_ && socket_->recv(frame, zmq::recv_flags::dontwait)) {
      ercs::StatusOr<ercs::wire::Envelope> e = ercs::DecodeFrame(frame.to_string_view());
      if (!e.ok()) continue;
      if (e->has_error()) std::printf("master to %u: %s\n", pid_, e->error().message().c_str());
      if (e->has_bye()) {
        ++counts_.byes;
        if (a_.rejoin_after >= 0) {
          Rejoin();
        } else {
          done_ = true;
        }
        return;
      }
      if (!e->has_job()) continue;
      ++counts_.jobs;
      if (a_.mode == "lie") {
        Send(*socket_, Lie(e->job(), a_.fitness));
        Send(*socket_, ercs::EncodeReady(1));
        ++counts_.answered;
        if (a_.rejoin_after > 0 && ++answered_here_ >= a_.rejoin_after) return Rejoin();
      } else if (a_.mode == "churn" && !holding_) {
        holding_ = true;
        std::uniform_real_distribution<double> hold(0, a_.hold_ms);
        drop_at_ = now + std::chrono::microseconds(static_cast<int64_t>(hold(rng_) * 1000));
      }
    }
    if (done_) return;
    if (holding_ && now >= drop_at_) return Rejoin();
    if (a_.mode == "spray" || a_.mode == "replay") Spray(now);
    if (a_.mode != "spray" && now - last_beat_ >= std::chrono::milliseconds(500)) {
      Send(*socket_, ercs::EncodeHeartbeat());
      last_beat_ = now;
    }
  }

 private:
  void Connect() {
    socket_ = std::make_unique<zmq::socket_t>(context_, zmq::socket_type::dealer);
    socket_->set(zmq::sockopt::linger, 0);
    socket_->connect(a_.connect);
    answered_here_ = 0;
    holding_ = false;
    last_beat_ = Clock::now();
    last_spray_ = Clock::now();
    if (a_.mode == "spray") return;
    Send(*socket_, Hello(a_, pid_));
    const bool takes = a_.mode == "hoard" || a_.mode == "lie" || a_.mode == "churn";
    Send(*socket_, ercs::EncodeReady(takes ? (a_.mode == "churn" ? 1 : a_.capacity) : 0));
  }

  // A new connection (a new routing id) claiming the next pid; the old one
  // is closed without a word.
  void Rejoin() {
    ++counts_.rejoins;
    ++pid_;
    Connect();
  }

  void Spray(Clock::time_point now) {
    const double due = std::chrono::duration<double>(now - last_spray_).count() * a_.rate;
    const long n = std::min<long>(static_cast<long>(due), 1000);
    if (n <= 0) return;
    last_spray_ = now;
    for (long i = 0; i < n; ++i) {
      const uint64_t id = 1 + static_cast<uint64_t>(next_spray_ % a_.jobs);
      const uint32_t attempt = 1 + static_cast<uint32_t>((next_spray_ / a_.jobs) % 3);
      ++next_spray_;
      // a plausible distance and a level run's step count at the defaults
      Send(*socket_, MakeResult(id, attempt, 1.0, 3600));
      ++counts_.sprayed;
    }
  }

  zmq::context_t& context_;
  const Args& a_;
  std::mt19937_64& rng_;
  Counts& counts_;
  uint32_t pid_;
  std::unique_ptr<zmq::socket_t> socket_;
  bool done_ = false;
  bool holding_ = false;
  long answered_here_ = 0;
  long next_spray_ = 0;
  Clock::time_point drop_at_{};
  Clock::time_point last_beat_{};
  Clock::time_point last_spray_{};
};

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (!Parse(argc, argv, a)) {
    std::fprintf(stderr,
                 "usage: ercs-rogue-worker --connect ENDPOINT --mode hoard|lie|idle|spray|replay|churn [--fitness F] "
                 "[--seconds S] [--capacity N] [--host NAME] [--pid P] [--fingerprint TEXT] [--peers N] "
                 "[--rejoin-after K] [--rate R] [--jobs N] [--hold-ms MS]\n");
    return 2;
  }
  std::signal(SIGTERM, OnSignal);
  std::signal(SIGINT, OnSignal);
  zmq::context_t context(1);
  std::mt19937_64 rng(static_cast<uint64_t>(getpid()));
  Counts counts;
  const uint32_t first_pid = static_cast<uint32_t>(a.pid >= 0 ? a.pid : getpid());
  std::vector<std::unique_ptr<Peer>> peers;
  for (int i = 0; i < a.peers; ++i) {
    // peers of one process claim pids far apart, so rejoins never collide
    peers.push_back(std::make_unique<Peer>(context, a, first_pid + static_cast<uint32_t>(i) * 100000, rng, counts));
  }
  const auto end = Clock::now() + std::chrono::duration<double>(a.seconds);
  bool all_done = false;
  while (!g_stop && !all_done && Clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(a.mode == "spray" || a.mode == "replay" ? 2 : 20));
    all_done = true;
    for (auto& p : peers) {
      if (!p->done()) p->Step();
      all_done = all_done && p->done();
    }
  }
  std::printf("rogue %s: %ld job(s) received, %ld answered, %ld sprayed, %ld rejoin(s)%s\n", a.mode.c_str(),
              counts.jobs, counts.answered, counts.sprayed, counts.rejoins,
              all_done ? ", master said bye" : "");
  return 0;
}
