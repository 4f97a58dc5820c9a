#include "worker/serve.h"

#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <functional>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <variant>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <zmq.hpp>

#include "common/body_plan.h"
#include "common/genes.h"
#include "common/morphology.h"
#include "common/task.h"
#include "proto/curve.h"
#include "proto/wire_codec.h"
#include "proto/zmq_retry.h"
#include "worker/evaluate.h"

namespace ercs {

namespace {

std::shared_ptr<spdlog::logger> Log() {
  static const std::shared_ptr<spdlog::logger> log = [] {
    if (auto existing = spdlog::get("ercs.worker")) return existing;
    return spdlog::stderr_color_mt("ercs.worker");
  }();
  return log;
}

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string HostName() {
  char buf[256] = {};
  if (gethostname(buf, sizeof(buf) - 1) != 0) return "unknown";
  return buf;
}

// Signal handlers may only touch these: the flag, and the eventfd that wakes
// the loop (write is async-signal-safe).
std::atomic<bool> g_signalled{false};
std::atomic<int> g_wake_fd{-1};

void OnSignal(int) {
  g_signalled.store(true);
  const int fd = g_wake_fd.load();
  if (fd >= 0) {
    const uint64_t one = 1;
    (void)!write(fd, &one, sizeof(one));
  }
}

Status CheckRange(const char* field, double v, double lo, double hi) {
  if (std::isfinite(v) && v >= lo && v <= hi) return OkStatus();
  return Status::InvalidArgument(std::string(field) + " is " + std::to_string(v) + ", outside [" +
                       std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

// Settings that would make the simulation meaningless or endless.
Status CheckSettings(const SimulationSettings& s, const ControllerSettings& c) {
  const std::pair<const char*, std::tuple<double, double, double>> checks[] = {
      {"simulation.physics_hz", {s.physics_hz, 1, 100000}},
      {"simulation.solver_iterations", {static_cast<double>(s.solver_iterations), 1, 10000}},
      {"simulation.control_hz", {s.control_hz, 1e-3, 100000}},
      {"simulation.locomotion_seconds", {s.locomotion_seconds, 1e-3, 3600}},
      {"simulation.rotation_seconds", {s.rotation_seconds, 1e-3, 3600}},
      {"simulation.box_distance", {s.box_distance, 0, 1e6}},
      {"simulation.alpha", {s.alpha, -1e9, 1e9}},
      {"simulation.beta", {s.beta, -1e9, 1e9}},
      {"simulation.ground_friction", {s.ground_friction, 0, 1e3}},
      {"simulation.slippery_friction", {s.slippery_friction, 0, 1e3}},
      {"simulation.spawn_jitter", {s.spawn_jitter, 0, 1e3}},
      {"controller.raise_amount", {c.raise_amount, -1e6, 1e6}},
      {"controller.swing_amount", {c.swing_amount, -1e6, 1e6}},
      {"controller.spring", {c.spring, 0, 1e9}},
      {"controller.max_frequency", {c.max_frequency, 0, 1e6}},
  };
  for (const auto& [field, range] : checks) {
    const auto& [v, lo, hi] = range;
    if (Status st = CheckRange(field, v, lo, hi); !st.ok()) return st;
  }
  return OkStatus();
}

// What an evaluation thread hands back to the loop.
struct Outcome {
  uint64_t job_id = 0;
  uint32_t attempt = 0;
  StatusOr<wire::Result> result = Status::InvalidArgument("not run");
};

// Evaluation threads: jobs in, outcomes out. A thread hands its outcome to
// the socket itself through `deliver` (true: queued on the socket), so that a
// queued job starts at once, without waiting for the loop to wake. Outcomes
// `deliver` refuses (no connection) wait for the loop. `wake_fd` is written
// after each outcome so the loop's poll returns at once.
// Where the evaluation threads' time went, summed over threads (seconds).
// Logged when the worker stops, for the benchmarks (tests/bench/sweep_probe.py).
struct ThreadTimes {
  int64_t jobs = 0;
  double running = 0;       // in RunJob: parse, build, simulate, encode
  double delivering = 0;    // sending Result and Ready
  double before_first = 0;  // thread start to its first job
  double between = 0;       // waiting for a job between two (starved)
};

class Evaluators {
 public:
  using Deliver = std::function<bool(const Outcome&)>;

  Evaluators(int threads, int wake_fd, std::string host, bool null_evaluator, Deliver deliver)
      : wake_fd_(wake_fd), host_(std::move(host)), null_evaluator_(null_evaluator), deliver_(std::move(deliver)) {
    for (int i = 0; i < threads; ++i) threads_.emplace_back([this] { Loop(); });
  }
  ~Evaluators() {
    {
      std::lock_guard lock(mu_);
      closing_ = true;
      jobs_.clear();
    }
    cv_.notify_all();
    for (std::thread& t : threads_) {
      if (t.joinable()) t.join();
    }
  }

  void Submit(wire::Job job) {
    {
      std::lock_guard lock(mu_);
      jobs_.push_back(std::move(job));
    }
    cv_.notify_one();
  }

  // Outcomes `deliver` refused, for the loop to send.
  std::vector<Outcome> TakeOutcomes() {
    std::lock_guard lock(mu_);
    std::vector<Outcome> out(std::make_move_iterator(outcomes_.begin()),
                             std::make_move_iterator(outcomes_.end()));
    outcomes_.clear();
    taken_ = queued_;
    return out;
  }

  // The loop has handed every outcome taken so far to the socket. Until then
  // no thread starts a queued job: if that job kills the process, the result
  // before it has most likely left, and the job need not run again (the
  // master strikes nobody for a worker that died holding several jobs).
  void Sent() {
    {
      std::lock_guard lock(mu_);
      sent_ = taken_;
    }
    cv_.notify_all();
  }

  // Jobs queued or running.
  int InFlight() const {
    std::lock_guard lock(mu_);
    return static_cast<int>(jobs_.size()) + running_;
  }
  int Running() const {
    std::lock_guard lock(mu_);
    return running_;
  }
  // Drops jobs not started yet (on stop: the master re-leases them).
  int DropQueued() {
    std::lock_guard lock(mu_);
    const int n = static_cast<int>(jobs_.size());
    jobs_.clear();
    return n;
  }
  // A hung evaluation cannot be joined: let the process exit around it.
  void Abandon() {
    for (std::thread& t : threads_) t.detach();
  }

  ThreadTimes Times() const {
    std::lock_guard lock(mu_);
    return times_;
  }

 private:
  void Loop() {
    using Clock = std::chrono::steady_clock;
    auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
    Clock::time_point free_since = Clock::now();
    bool first = true;
    for (;;) {
      wire::Job job;
      Clock::time_point started;
      {
        std::unique_lock lock(mu_);
        cv_.wait(lock, [&] { return closing_ || (!jobs_.empty() && sent_ == queued_); });
        if (closing_) return;
        job = std::move(jobs_.front());
        jobs_.pop_front();
        ++running_;
        started = Clock::now();
        (first ? times_.before_first : times_.between) += seconds(free_since, started);
        first = false;
      }
      Outcome outcome{job.job_id(), job.attempt(), null_evaluator_ ? RunNullJob(job, host_) : RunJob(job, host_)};
      const Clock::time_point ran = Clock::now();
      const bool delivered = deliver_(outcome);  // before running_ drops: a Bye cannot overtake it
      free_since = Clock::now();
      {
        std::lock_guard lock(mu_);
        --running_;
        ++times_.jobs;
        times_.running += seconds(started, ran);
        times_.delivering += seconds(ran, free_since);
        if (!delivered) {
          outcomes_.push_back(std::move(outcome));
          ++queued_;
        }
      }
      const uint64_t one = 1;
      (void)!write(wake_fd_, &one, sizeof(one));
    }
  }

  const int wake_fd_;
  const std::string host_;
  const bool null_evaluator_;
  const Deliver deliver_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<wire::Job> jobs_;
  std::deque<Outcome> outcomes_;
  int running_ = 0;
  // outcomes left for the loop / taken by it / handed by it to the socket
  uint64_t queued_ = 0, taken_ = 0, sent_ = 0;
  ThreadTimes times_;
  bool closing_ = false;
  std::vector<std::thread> threads_;
};

// Refused handshakes, logged at most every 30 s across reconnects.
struct HandshakeLog {
  double logged_at = -1e300;
  int64_t unlogged = 0;
};

// The DEALER and when we last heard from / sent to the master. Not thread
// safe: Serve's `io_mu` serializes every call (the loop receives, evaluation
// threads send), which is why the loop polls fd() rather than the socket.
class Connection {
 public:
  // `curve_public_key`: this worker's, derived from options.curve_secret_key.
  Connection(zmq::context_t& context, const ServeOptions& options, const std::string& curve_public_key)
      : curve_public_key_(curve_public_key) {
    socket_ = zmq::socket_t(context, zmq::socket_type::dealer);
    if (!options.curve_server_key.empty()) {
      socket_.set(zmq::sockopt::curve_serverkey, options.curve_server_key);
      socket_.set(zmq::sockopt::curve_publickey, curve_public_key);
      socket_.set(zmq::sockopt::curve_secretkey, options.curve_secret_key);
    }
    // handshake failures never reach the application: a monitor reports them
    static std::atomic<int> monitors{0};
    const std::string monitor = "inproc://ercs-worker-monitor-" + std::to_string(monitors++);
    if (zmq_socket_monitor(socket_.handle(), monitor.c_str(),
                           ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL | ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL |
                               ZMQ_EVENT_HANDSHAKE_FAILED_AUTH) != 0) {
      throw zmq::error_t();
    }
    monitor_ = zmq::socket_t(context, zmq::socket_type::pair);
    monitor_.set(zmq::sockopt::linger, 0);
    monitor_.connect(monitor);
    socket_.set(zmq::sockopt::linger, 0);
    socket_.set(zmq::sockopt::maxmsgsize, options.max_message_bytes);
    socket_.set(zmq::sockopt::reconnect_ivl, 100);
    socket_.set(zmq::sockopt::reconnect_ivl_max, 2000);
    socket_.set(zmq::sockopt::heartbeat_ivl, options.heartbeat_ms);
    socket_.set(zmq::sockopt::heartbeat_timeout, options.heartbeat_ms * options.liveness);
    socket_.connect(options.connect);
    last_heard_ = last_sent_ = Now();
  }

  // False if the message could not be queued (it is dropped and logged).
  // A failed attempt counts as sent for heartbeat pacing, so that a socket
  // with no usable pipe (e.g. a refused handshake) is not retried in a busy
  // loop; drops are logged at most every 10 s.
  bool Send(const std::string& payload) {
    std::string failure;
    try {
      if (!RetryOnSignal([&] { return socket_.send(zmq::buffer(payload), zmq::send_flags::dontwait); })) {
        failure = "send queue to the master is full";
      }
    } catch (const zmq::error_t& e) {
      failure = std::string("send to the master failed: ") + e.what();
    }
    const double now = Now();
    last_sent_ = now;
    if (failure.empty()) return true;
    ++drops_;
    if (now - drop_logged_at_ >= 10) {
      Log()->warn("{}; message dropped ({} dropped so far)", failure, drops_);
      drop_logged_at_ = now;
    }
    return false;
  }

  // Next whole message, if one is waiting: its frames.
  std::optional<std::vector<zmq::message_t>> Receive() {
    zmq::message_t first;
    if (!RetryOnSignal([&] { return socket_.recv(first, zmq::recv_flags::dontwait); })) return std::nullopt;
    last_heard_ = Now();
    std::vector<zmq::message_t> frames;
    bool more = first.more();
    frames.push_back(std::move(first));
    while (more) {
      zmq::message_t part;
      (void)RetryOnSignal([&] { return socket_.recv(part, zmq::recv_flags::none); });
      more = part.more();
      if (frames.size() < 16) frames.push_back(std::move(part));
    }
    return frames;
  }

  // Logs refused handshakes reported by the monitor (rate limited by `log`).
  void ReadMonitor(HandshakeLog& log) {
    for (;;) {
      zmq::message_t event;
      if (!RetryOnSignal([&] { return monitor_.recv(event, zmq::recv_flags::dontwait); })) return;
      while (event.more()) {  // the endpoint frame
        zmq::message_t part;
        (void)RetryOnSignal([&] { return monitor_.recv(part, zmq::recv_flags::none); });
        if (!part.more()) break;
      }
      if (event.size() < 6) continue;
      uint16_t id;
      uint32_t value;
      std::memcpy(&id, event.data(), 2);
      std::memcpy(&value, static_cast<const char*>(event.data()) + 2, 4);
      const double now = Now();
      if (now - log.logged_at < 30) {
        ++log.unlogged;
        continue;
      }
      log.logged_at = now;
      std::string why;
      if (id == ZMQ_EVENT_HANDSHAKE_FAILED_AUTH) {
        why = "the master refused this worker's CURVE key " + curve_public_key_ + " (status " +
              std::to_string(value) + "): add it to the master's --curve-allow list";
      } else if (id == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL && value == ZMQ_PROTOCOL_ERROR_ZMTP_MECHANISM_MISMATCH) {
        why = curve_public_key_.empty()
                  ? "the master requires CURVE: start the worker with --curve-server-key and --curve-secret-key"
                  : "the master does not use CURVE but this worker does";
      } else if (id == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL) {
        why = "protocol error " + std::to_string(value) + " (is --curve-server-key the master's public key?)";
      } else {
        why = std::string(std::strerror(static_cast<int>(value))) +
              " (is --curve-server-key the master's public key?)";
      }
      if (log.unlogged > 0) {
        Log()->warn("handshake with the master failed: {} ({} more not logged)", why, log.unlogged);
        log.unlogged = 0;
      } else {
        Log()->warn("handshake with the master failed: {}", why);
      }
    }
  }

  void SetLinger(int ms) { socket_.set(zmq::sockopt::linger, ms); }
  // The socket's ZMQ_FD: readable when its state may have changed. It is
  // edge-like (any send or receive may consume the edge), so check
  // InputWaiting() before sleeping on it.
  int fd() { return socket_.get(zmq::sockopt::fd); }
  bool InputWaiting() {
    return (RetryOnSignal([&] { return socket_.get(zmq::sockopt::events); }) & ZMQ_POLLIN) != 0;
  }
  void* monitor_handle() { return monitor_.handle(); }
  double last_heard() const { return last_heard_; }
  double last_sent() const { return last_sent_; }

 private:
  std::string curve_public_key_;
  zmq::socket_t socket_;
  zmq::socket_t monitor_;  // declared after socket_: closed first
  double last_heard_ = 0;
  double last_sent_ = 0;
  int64_t drops_ = 0;
  double drop_logged_at_ = -1e300;
};

std::string EncodeOutcome(const Outcome& o) {
  if (!o.result.ok()) return EncodeError(o.job_id, o.attempt, o.result.status().message());
  wire::Envelope e;
  *e.mutable_result() = o.result.value();
  return EncodeEnvelope(std::move(e));
}

std::string EncodeHello(const std::string& host, int capacity, int threads) {
  wire::Envelope e;
  wire::Hello* hello = e.mutable_hello();
  hello->set_host(host);
  hello->set_pid(static_cast<uint32_t>(getpid()));
  hello->set_capacity(static_cast<uint32_t>(capacity));
  hello->set_threads(static_cast<uint32_t>(threads));
  hello->set_version(ERCS_VERSION);
  return EncodeEnvelope(std::move(e));
}

// zmq::poll that treats a signal's EINTR as an ordinary wake-up.
void Poll(zmq::pollitem_t* items, size_t n, int timeout_ms) {
  try {
    zmq::poll(items, n, std::chrono::milliseconds(timeout_ms));
  } catch (const zmq::error_t& e) {
    if (e.num() != EINTR) throw;
  }
}

void DrainEventFd(int fd) {
  uint64_t value;
  (void)!read(fd, &value, sizeof(value));
}

}  // namespace

StatusOr<wire::Result> RunJob(const wire::Job& job, std::string_view host) {
  StatusOr<MorphologyGraph> graph = ParseMorphology(job.morphology_text(),
                                                    "job " + std::to_string(job.job_id()));
  if (!graph.ok()) return graph.status();
  StatusOr<BodyPlan> plan = BuildBodyPlan(*graph);
  if (!plan.ok()) return plan.status();
  if (job.task() >= static_cast<uint32_t>(kNumTasks)) {
    return Status::InvalidArgument("task " + std::to_string(job.task()) + " is not one of 0.." +
                         std::to_string(kNumTasks - 1));
  }
  EvaluationInput input;
  input.plan = &*plan;
  input.task = static_cast<Task>(job.task());
  input.genes.assign(job.genes().begin(), job.genes().end());
  input.seed = job.seed();
  input.simulation = FromWire(job.simulation());
  input.controller = FromWire(job.controller());
  if (Status s = ValidateGenes(input.genes, static_cast<int>(plan->spines.size())); !s.ok()) return s;
  if (Status s = CheckSettings(input.simulation, input.controller); !s.ok()) return s;

  // test-only fault hooks (quarantine and deadline tests)
  if (job.fault() == "crash") std::abort();
  if (job.fault() == "hang") {
    for (;;) std::this_thread::sleep_for(std::chrono::hours(1));
  }
  if (!job.fault().empty()) return Status::InvalidArgument("unknown fault hook '" + job.fault() + "'");

  const EvaluationResult r = Evaluate(input);
  wire::Result result;
  result.set_job_id(job.job_id());
  result.set_attempt(job.attempt());
  result.set_fitness(r.fitness);
  result.set_valid(r.valid);
  result.set_energy(r.energy);
  result.set_steps(static_cast<uint64_t>(std::max<int64_t>(0, r.steps)));
  result.set_wall_s(r.wall_s);
  result.set_host(std::string(host));
  result.set_invalid_reason(r.invalid_reason);
  return result;
}

wire::Result RunNullJob(const wire::Job& job, std::string_view host) {
  double fitness = 0;
  for (double g : job.genes()) fitness -= (g - 0.5) * (g - 0.5);
  wire::Result result;
  result.set_job_id(job.job_id());
  result.set_attempt(job.attempt());
  result.set_fitness(fitness);
  result.set_valid(true);
  result.set_host(std::string(host));
  return result;
}

int Serve(const ServeOptions& options, const std::atomic<bool>& stop) {
  const int wake_fd = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (wake_fd < 0) {
    Log()->error("eventfd: {}", std::strerror(errno));
    return 1;
  }
  g_wake_fd.store(wake_fd);
  const std::string host = HostName();
  std::string curve_public_key;
  if (!options.curve_server_key.empty() || !options.curve_secret_key.empty()) {
    StatusOr<std::string> derived = CurvePublicKey(options.curve_secret_key);
    if (!IsZ85Key(options.curve_server_key) || !derived.ok()) {
      Log()->error("CURVE needs the master's public key and this worker's secret key, 40-character Z85 each");
      g_wake_fd.store(-1);
      close(wake_fd);
      return 1;
    }
    curve_public_key = *derived;
  }
  HandshakeLog handshake_log;
  const double interval_s = options.heartbeat_ms / 1000.0;
  const double silence_limit_s = interval_s * options.liveness;
  int exit_code = 0;
  bool abandon = false;
  {
    zmq::context_t context(1);
    // Every use of the connection's socket holds io_mu: the loop receives and
    // beats, evaluation threads send their own results (Evaluators).
    std::mutex io_mu;
    Connection* live = nullptr;  // guarded by io_mu; null between connections
    Evaluators evaluators(options.capacity, wake_fd, host, options.null_evaluator, [&](const Outcome& o) {
      if (!o.result.ok()) {
        Log()->warn("job {} attempt {} is bad: {}", o.job_id, o.attempt, o.result.status().message());
      }
      const std::string payload = EncodeOutcome(o);
      const std::string ready = EncodeReady(1);
      std::lock_guard lock(io_mu);
      if (live == nullptr) return false;
      live->Send(payload);
      live->Send(ready);
      return true;
    });
    int backoff_ms = options.initial_backoff_ms;
    bool master_left = false;

    while (!stop.load() && !master_left) {
      std::unique_ptr<Connection> conn;
      int conn_fd = -1;
      try {
        conn = std::make_unique<Connection>(context, options, curve_public_key);
        conn_fd = conn->fd();
      } catch (const zmq::error_t& e) {
        Log()->error("cannot connect to {}: {}", options.connect, e.what());
        exit_code = 1;
        break;
      }
      // credits: whatever is not busy with jobs from before a reconnect
      // the master sees capacity + prefetch: that many jobs may be here at
      // once, `prefetch` of them queued behind the running ones
      const int credits = options.capacity + options.prefetch;
      {
        std::lock_guard lock(io_mu);
        conn->Send(EncodeHello(host, credits, options.capacity));
        conn->Send(EncodeReady(static_cast<uint32_t>(std::max(0, credits - evaluators.InFlight()))));
        live = conn.get();
      }
      Log()->info("worker {}:{} connecting to {} ({} evaluation thread(s), prefetch {}{}{})", host, getpid(),
                  options.connect, options.capacity, options.prefetch, curve_public_key.empty() ? "" : ", CURVE key ",
                  curve_public_key);

      bool reconnect = false;
      while (!reconnect) {
        int timeout_ms = 0;
        {
          std::lock_guard lock(io_mu);
          if (!conn->InputWaiting()) {
            const double next_beat = conn->last_sent() + interval_s - Now();
            timeout_ms = std::clamp(static_cast<int>(next_beat * 1000), 0, 50);
          }
        }
        // an evaluation thread that sends between the check and the poll
        // also writes wake_fd, so the poll returns and the check runs again
        zmq::pollitem_t items[3] = {{nullptr, conn_fd, ZMQ_POLLIN, 0},
                                    {nullptr, wake_fd, ZMQ_POLLIN, 0},
                                    {conn->monitor_handle(), 0, ZMQ_POLLIN, 0}};
        Poll(items, 3, timeout_ms);
        if (items[1].revents & ZMQ_POLLIN) DrainEventFd(wake_fd);
        if (items[2].revents & ZMQ_POLLIN) conn->ReadMonitor(handshake_log);

        std::vector<std::vector<zmq::message_t>> received;
        {
          std::lock_guard lock(io_mu);
          while (auto frames = conn->Receive()) received.push_back(std::move(*frames));
        }
        for (const std::vector<zmq::message_t>& frames : received) {
          std::vector<std::string_view> views;
          for (const zmq::message_t& f : frames) views.push_back(f.to_string_view());
          StatusOr<wire::Envelope> envelope = DecodeMessage(views);
          if (!envelope.ok()) {
            Log()->warn("bad message from the master: {}", envelope.status().message());
            continue;
          }
          backoff_ms = options.initial_backoff_ms;
          switch (envelope->body_case()) {
            case wire::Envelope::kJob:
              evaluators.Submit(std::move(*envelope->mutable_job()));
              break;
            case wire::Envelope::kHeartbeat:
              break;
            case wire::Envelope::kBye:
              Log()->info("master said bye");
              master_left = true;
              break;
            case wire::Envelope::kError:
              Log()->warn("master refused a message: {}", envelope->error().message());
              break;
            default:
              Log()->warn("unexpected {} from the master", BodyName(*envelope));
              break;
          }
        }
        // outcomes finished while there was no connection
        const std::vector<Outcome> left = evaluators.TakeOutcomes();
        if (!left.empty()) {
          std::lock_guard lock(io_mu);
          for (const Outcome& o : left) {
            conn->Send(EncodeOutcome(o));
            conn->Send(EncodeReady(1));
          }
        }
        evaluators.Sent();
        if (master_left) break;

        if (stop.load()) {
          // finish what is running (up to the grace period), then say bye;
          // the threads send their own results, the loop keeps beating
          const int dropped = evaluators.DropQueued();
          const double give_up = Now() + options.stop_grace_s;
          Log()->info("stopping: {} job(s) running, {} queued dropped", evaluators.Running(), dropped);
          while (evaluators.Running() > 0 && Now() < give_up) {
            zmq::pollitem_t wake{nullptr, wake_fd, ZMQ_POLLIN, 0};
            Poll(&wake, 1, 50);
            DrainEventFd(wake_fd);
            std::lock_guard lock(io_mu);
            if (Now() - conn->last_sent() >= interval_s) conn->Send(EncodeHeartbeat());
          }
          std::lock_guard lock(io_mu);
          abandon = evaluators.Running() > 0;
          if (abandon) Log()->warn("abandoning a job still running after {} s", options.stop_grace_s);
          conn->Send(EncodeBye());
          conn->SetLinger(500);
          live = nullptr;  // a result that ends after the Bye is not sent
          break;
        }

        std::lock_guard lock(io_mu);
        const double now = Now();
        if (now - conn->last_heard() > silence_limit_s) {
          // Paranoid Pirate: a silent master gets a fresh socket, after a backoff
          Log()->warn("master silent for {:.1f} s; reconnecting in {} ms", now - conn->last_heard(),
                      backoff_ms);
          reconnect = true;
        } else if (now - conn->last_sent() >= interval_s) {
          conn->Send(EncodeHeartbeat());
        }
      }
      {
        std::lock_guard lock(io_mu);
        live = nullptr;
        conn.reset();
      }
      if (!reconnect) break;
      const double wake_at = Now() + backoff_ms / 1000.0;
      while (!stop.load() && Now() < wake_at) {
        zmq::pollitem_t wake{nullptr, wake_fd, ZMQ_POLLIN, 0};
        Poll(&wake, 1, 50);
        DrainEventFd(wake_fd);
      }
      backoff_ms = std::min(2 * backoff_ms, options.max_backoff_ms);
    }
    if (stop.load() || master_left) {
      const ThreadTimes t = evaluators.Times();
      Log()->info("worker {}:{} stopped: {} job(s); evaluation threads ran jobs {:.3f} s, sent results {:.3f} s, "
                  "waited {:.3f} s for a job between jobs and {:.3f} s before the first",
                  host, getpid(), t.jobs, t.running, t.delivering, t.between, t.before_first);
    }
    if (abandon || evaluators.Running() > 0) {
      // a hung or long simulation cannot be interrupted: leave without it,
      // after the context has flushed our Bye (closing it honours the linger)
      evaluators.Abandon();
      context.close();
      g_wake_fd.store(-1);
      spdlog::default_logger()->flush();
      Log()->flush();
      std::_Exit(exit_code);
    }
  }
  g_wake_fd.store(-1);
  close(wake_fd);
  return exit_code;
}

int ServeMain(int argc, char** argv) {
  ServeOptions options;
  CLI::App app{"Evaluate jobs for an ERCS master", "ercs-worker serve"};
  app.add_option("--connect", options.connect, "master endpoint, e.g. tcp://host:5555")->required();
  app.add_option("--capacity", options.capacity, "evaluation threads (jobs running at once)")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  app.add_option("--prefetch", options.prefetch,
                 "jobs queued behind the running ones, so no round trip to the master idles a thread")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  app.add_option("--heartbeat-ms", options.heartbeat_ms, "heartbeat period (ms)")
      ->check(CLI::Range(10, 600000))
      ->capture_default_str();
  app.add_option("--liveness", options.liveness, "missed heartbeats before reconnecting")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_option("--max-message-bytes", options.max_message_bytes, "largest frame accepted")
      ->check(CLI::Range(int64_t{1024}, int64_t{1} << 40))
      ->capture_default_str();
  app.add_option("--stop-grace-s", options.stop_grace_s,
                 "on SIGTERM, how long running jobs may finish before being abandoned")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  app.add_flag("--null-evaluator", options.null_evaluator,
               "test only: answer every job at once without simulating (load benchmarks)")
      ->group("");
  std::string server_key_file, secret_key_file;
  app.add_option("--curve-server-key", server_key_file,
                 "CURVE: the master's public key file (needed unless the master binds loopback)");
  app.add_option("--curve-secret-key", secret_key_file,
                 "CURVE: this worker's secret key file (mode 0600; from ercs-master keygen)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  if (server_key_file.empty() != secret_key_file.empty()) {
    std::cerr << "ercs-worker serve: --curve-server-key and --curve-secret-key go together\n";
    return 2;
  }
  if (!server_key_file.empty()) {
    StatusOr<std::string> server_key = ReadKeyFile(server_key_file, false);
    StatusOr<std::string> secret_key = server_key.ok() ? ReadKeyFile(secret_key_file, true) : server_key;
    if (!secret_key.ok()) {
      std::cerr << "ercs-worker serve: " << secret_key.status().message() << "\n";
      return 2;
    }
    options.curve_server_key = std::move(server_key).value();
    options.curve_secret_key = std::move(secret_key).value();
  } else if (!IsLocalOnlyEndpoint(options.connect)) {
    Log()->warn("connecting to {} without CURVE keys: a master off this host refuses plain workers",
                options.connect);
  }

  // the handlers only set a flag and wake the loop
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
  return Serve(options, g_signalled);
}

}  // namespace ercs
