#include "worker/serve_loop.h"

#include <cstdlib>

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <string_view>
#include <utility>

#include "common/log.h"
#include "proto/wire_codec.h"
#include "worker/job_runner.h"
#include "worker/physics_fingerprint.h"

namespace ercs {
namespace {

// looked up once: Logger() takes a lock
std::shared_ptr<spdlog::logger> Log() {
  static const std::shared_ptr<spdlog::logger> log = Logger("ercs.worker");
  return log;
}

std::string EncodeOutcome(const Outcome& o) {
  if (!o.result.ok()) return EncodeError(o.job_id, o.attempt, o.result.status().message());
  wire::Envelope e;
  *e.mutable_result() = o.result.value();
  return EncodeEnvelope(std::move(e));
}

// A null evaluator's answers are not physics: it says so, so that a master
// never admits it beside real workers nor reuses its results for a sweep
// of theirs (results reused across sweeps match the physics fingerprint).
std::string EncodeHello(const std::string& host, int capacity, int threads, bool null_evaluator) {
  wire::Envelope e;
  wire::Hello* hello = e.mutable_hello();
  hello->set_host(host);
  hello->set_pid(static_cast<uint32_t>(getpid()));
  hello->set_capacity(static_cast<uint32_t>(capacity));
  hello->set_threads(static_cast<uint32_t>(threads));
  hello->set_version(ERCS_VERSION);
  hello->set_drives(kDrivesVersion);
  if (const char* token = std::getenv("ERCS_WORKER_TOKEN"); token != nullptr) hello->set_token(token);
  hello->set_fingerprint(null_evaluator ? "null evaluator (no physics); " + PhysicsFingerprint()
                                        : PhysicsFingerprint());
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

EvaluatorPool::RunFn MakeRun(const ServeOptions& options, std::string host) {
  const bool null_evaluator = options.null_evaluator;
  const JobRunOptions run_options{.enable_test_faults = options.enable_test_faults,
                                  .perturb_fitness = options.perturb_fitness,
                                  .scale_fitness = options.scale_fitness,
                                  .lie_one_in = options.lie_one_in,
                                  .lie_seed = options.lie_seed};
  return [=](const wire::Job& job) -> StatusOr<wire::Result> {
    if (null_evaluator) return RunNullJob(job, host);
    return RunJob(job, host, run_options);
  };
}

// An evaluation thread sends its own Result and Ready(1), if connected.
EvaluatorPool::DeliverFn MakeDeliver(std::shared_ptr<SocketLink> link) {
  return [link = std::move(link)](const Outcome& o) {
    if (!o.result.ok()) {
      Log()->warn("job {} attempt {} is bad: {}", o.job_id, o.attempt, o.result.status().message());
    }
    const std::string payload = EncodeOutcome(o);
    const std::string ready = EncodeReady(1);
    std::lock_guard lock(link->mu);
    if (link->live == nullptr) return false;
    link->live->Send(payload);
    link->live->Send(ready);
    return true;
  };
}

}  // namespace

ServeLoop::ServeLoop(const ServeOptions& options, CurveClientKeys curve, const std::atomic<bool>& stop,
                     const Clock& clock, std::shared_ptr<const Wakeup> wakeup, std::string host)
    : options_(options),
      curve_(std::move(curve)),
      stop_(stop),
      clock_(clock),
      wakeup_(std::move(wakeup)),
      host_(std::move(host)),
      interval_s_(options.heartbeat_ms / 1000.0),
      silence_limit_s_(interval_s_ * options.liveness),
      link_(std::make_shared<SocketLink>()),
      pool_(options.capacity, MakeRun(options, host_), MakeDeliver(link_), [w = wakeup_] { w->Notify(); }),
      backoff_(options.initial_backoff_ms, options.max_backoff_ms) {}

ServeOutcome ServeLoop::Run() {
  State state = State::kConnecting;
  while (state != State::kDone) {
    switch (state) {
      case State::kConnecting: state = Connect(); break;
      case State::kServing: state = ServeOnce(); break;
      case State::kStopping: state = Stop(); break;
      case State::kBackingOff: state = BackOff(); break;
      case State::kDone: break;
    }
  }
  if (stop_.load() || master_left_) LogThreadTimes();
  ServeOutcome outcome{status_, false, timed_out_};
  if (abandon_ || pool_.Running() > 0) {
    // a hung or long simulation cannot be interrupted: leave without it
    pool_.Abandon();
    outcome.abandoned_threads = true;
  }
  return outcome;
}

ServeLoop::State ServeLoop::Connect() {
  if (stop_.load() || master_left_) return State::kDone;
  const ConnectionOptions connection{options_.connect, options_.max_message_bytes, options_.heartbeat_ms,
                                     options_.liveness, curve_};
  StatusOr<std::unique_ptr<MasterConnection>> opened =
      MasterConnection::Open(context_, connection, clock_, &handshake_log_);
  if (!opened.ok()) {
    status_ = opened.status();
    return State::kDone;
  }
  conn_ = std::move(opened).value();
  conn_fd_ = conn_->fd();
  // the master sees capacity + prefetch: that many jobs may be here at once,
  // `prefetch` of them queued behind the running ones; credits are whatever
  // is not busy with jobs from before a reconnect
  const int credits = options_.capacity + options_.prefetch;
  {
    std::lock_guard lock(link_->mu);
    conn_->Send(EncodeHello(host_, credits, options_.capacity, options_.null_evaluator));
    conn_->Send(EncodeReady(static_cast<uint32_t>(std::max(0, credits - pool_.InFlight()))));
    link_->live = conn_.get();
  }
  // the same words as the master's "joined" line, so the two can be read together
  Log()->info("worker {}:{} connecting to {} (capacity {} jobs: {} evaluation thread(s) + {} prefetched{}{})",
              host_, getpid(), options_.connect, credits, options_.capacity, credits - options_.capacity,
              curve_.enabled() ? ", CURVE key " : "", curve_.public_key);
  return State::kServing;
}

ServeLoop::State ServeLoop::ServeOnce() {
  WaitForInput();
  ReceiveAndDispatch();
  SendLeftOutcomes();
  pool_.Sent();
  if (master_left_) {
    Disconnect();
    return State::kDone;
  }
  if (stop_.load()) return State::kStopping;
  if (pool_.Overdue()) return CheckOverdue();
  return CheckLiveness();
}

ServeLoop::State ServeLoop::CheckOverdue() {
  const std::optional<OverdueJob> overdue = pool_.Overdue();
  if (!overdue) return State::kServing;
  Log()->error("job {} attempt {} has run {:.1f} s, past its limit of {:.1f} s: reporting a timeout and exiting "
               "(a running simulation cannot be stopped; the supervisor starts a fresh worker)",
               overdue->job_id, overdue->attempt, overdue->elapsed_s, overdue->limit_s);
  wire::Envelope e;
  wire::Timeout* t = e.mutable_timeout();
  t->set_job_id(overdue->job_id);
  t->set_attempt(overdue->attempt);
  t->set_elapsed_s(overdue->elapsed_s);
  t->set_limit_s(overdue->limit_s);
  pool_.DropQueued();
  {
    std::lock_guard lock(link_->mu);
    conn_->Send(EncodeEnvelope(std::move(e)));
    conn_->Send(EncodeBye());
    conn_->SetLinger(500);  // closing the context flushes both
    link_->live = nullptr;  // nothing more leaves this process
  }
  timed_out_ = true;
  abandon_ = true;
  Disconnect();
  return State::kDone;
}

ServeLoop::State ServeLoop::Stop() {
  // finish what is running (up to the grace period), then say bye; the
  // threads send their own results, the loop keeps beating
  const int dropped = pool_.DropQueued();
  const double give_up = clock_.Now() + options_.stop_grace_s;
  Log()->info("stopping: {} job(s) running, {} queued dropped", pool_.Running(), dropped);
  while (pool_.Running() > 0 && clock_.Now() < give_up) {
    WaitForWakeup(50);
    std::lock_guard lock(link_->mu);
    if (clock_.Now() - conn_->last_sent() >= interval_s_) conn_->Send(EncodeHeartbeat());
  }
  {
    std::lock_guard lock(link_->mu);
    abandon_ = pool_.Running() > 0;
    if (abandon_) Log()->warn("abandoning a job still running after {} s", options_.stop_grace_s);
    conn_->Send(EncodeBye());
    conn_->SetLinger(500);  // closing the context flushes the Bye
    link_->live = nullptr;  // a result that ends after the Bye is not sent
  }
  Disconnect();
  return State::kDone;
}

ServeLoop::State ServeLoop::BackOff() {
  const double wake_at = clock_.Now() + backoff_.delay_ms() / 1000.0;
  while (!stop_.load() && clock_.Now() < wake_at) WaitForWakeup(50);
  backoff_.Grow();
  return State::kConnecting;
}

void ServeLoop::WaitForInput() {
  int timeout_ms = 0;
  {
    std::lock_guard lock(link_->mu);
    if (!conn_->InputWaiting()) {
      const double next_beat = conn_->last_sent() + interval_s_ - clock_.Now();
      timeout_ms = std::clamp(static_cast<int>(next_beat * 1000), 0, 50);
    }
  }
  // an evaluation thread that sends between the check and the poll also
  // notifies the Wakeup, so the poll returns and the check runs again
  zmq::pollitem_t items[3] = {{nullptr, conn_fd_, ZMQ_POLLIN, 0},
                              {nullptr, wakeup_->fd(), ZMQ_POLLIN, 0},
                              {conn_->monitor_handle(), 0, ZMQ_POLLIN, 0}};
  Poll(items, 3, timeout_ms);
  if (items[1].revents & ZMQ_POLLIN) wakeup_->Drain();
  if (items[2].revents & ZMQ_POLLIN) conn_->ReadMonitor();
}

void ServeLoop::ReceiveAndDispatch() {
  std::vector<std::vector<zmq::message_t>> received;
  {
    std::lock_guard lock(link_->mu);
    while (auto frames = conn_->Receive()) received.push_back(std::move(*frames));
  }
  for (const std::vector<zmq::message_t>& frames : received) Dispatch(frames);
}

void ServeLoop::Dispatch(const std::vector<zmq::message_t>& frames) {
  std::vector<std::string_view> views;
  for (const zmq::message_t& f : frames) views.push_back(f.to_string_view());
  StatusOr<wire::Envelope> envelope = DecodeMessage(views);
  if (!envelope.ok()) {
    Log()->warn("bad message from the master: {}", envelope.status().message());
    return;
  }
  backoff_.Reset();
  switch (envelope->body_case()) {
    case wire::Envelope::kJob: {
      const double limit = options_.null_evaluator ? 0 : EvaluationTimeLimit(envelope->job(), options_.eval_time_limit_s);
      pool_.Submit(std::move(*envelope->mutable_job()), limit);
      break;
    }
    case wire::Envelope::kHeartbeat:
      break;
    case wire::Envelope::kBye:
      Log()->info("master said bye");
      master_left_ = true;
      break;
    case wire::Envelope::kError:
      Log()->warn("master refused a message: {}", envelope->error().message());
      break;
    default:
      Log()->warn("unexpected {} from the master", BodyName(*envelope));
      break;
  }
}

// Outcomes finished while there was no connection.
void ServeLoop::SendLeftOutcomes() {
  const std::vector<Outcome> left = pool_.TakeOutcomes();
  if (left.empty()) return;
  std::lock_guard lock(link_->mu);
  for (const Outcome& o : left) {
    conn_->Send(EncodeOutcome(o));
    conn_->Send(EncodeReady(1));
  }
}

ServeLoop::State ServeLoop::CheckLiveness() {
  {
    std::lock_guard lock(link_->mu);
    const double now = clock_.Now();
    if (now - conn_->last_heard() <= silence_limit_s_) {
      if (now - conn_->last_sent() >= interval_s_) conn_->Send(EncodeHeartbeat());
      return State::kServing;
    }
    // Paranoid Pirate: a silent master gets a fresh socket, after a backoff
    Log()->warn("master silent for {:.1f} s; reconnecting in {} ms", now - conn_->last_heard(), backoff_.delay_ms());
  }
  Disconnect();
  return State::kBackingOff;
}

void ServeLoop::Disconnect() {
  std::lock_guard lock(link_->mu);
  link_->live = nullptr;
  conn_.reset();
  conn_fd_ = -1;
}

void ServeLoop::WaitForWakeup(int timeout_ms) {
  zmq::pollitem_t wake{nullptr, wakeup_->fd(), ZMQ_POLLIN, 0};
  Poll(&wake, 1, timeout_ms);
  wakeup_->Drain();
}

void ServeLoop::LogThreadTimes() const {
  const ThreadTimes t = pool_.Times();
  Log()->info("worker {}:{} stopped: {} job(s); evaluation threads ran jobs {:.3f} s, sent results {:.3f} s, "
              "waited {:.3f} s for a job between jobs and {:.3f} s before the first",
              host_, getpid(), t.jobs, t.running, t.delivering, t.between, t.before_first);
}

}  // namespace ercs
