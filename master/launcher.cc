#include "master/launcher.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cstring>
#include <thread>

#include "common/log.h"

namespace ercs {

namespace {

// looked up once: Logger() takes a lock
std::shared_ptr<spdlog::logger> Log() {
  static const std::shared_ptr<spdlog::logger> log = Logger("ercs.launcher");
  return log;
}

}  // namespace

std::string LocalWorkerPool::DefaultWorkerBinary() { return ExecutableBeside("ercs-worker"); }

StatusOr<std::unique_ptr<LocalWorkerPool>> LocalWorkerPool::Start(
    const LocalWorkerPoolOptions& options, const Clock& clock) {
  if (options.count < 0) return Status::InvalidArgument("worker count is negative");
  if (options.endpoint.empty()) return Status::InvalidArgument("no endpoint for the local workers");
  std::string binary = options.worker_binary.empty() ? DefaultWorkerBinary() : options.worker_binary;
  if (access(binary.c_str(), X_OK) != 0) {
    return Status::InvalidArgument("worker binary " + binary + " is not executable: " + std::strerror(errno));
  }
  std::unique_ptr<LocalWorkerPool> pool(new LocalWorkerPool(options, clock, std::move(binary)));
  for (Child& child : pool->children_) {
    if (Status s = pool->Spawn(child); !s.ok()) return s;  // the destructor stops the rest
  }
  Log()->info("started {} local worker(s): {} serve --connect {}", options.count, pool->binary_,
              options.endpoint);
  return pool;
}

LocalWorkerPool::LocalWorkerPool(const LocalWorkerPoolOptions& options, const Clock& clock,
                                 std::string binary)
    : options_(options), clock_(clock), binary_(std::move(binary)), children_(options.count) {}

LocalWorkerPool::~LocalWorkerPool() { Stop(); }

Status LocalWorkerPool::Spawn(Child& child) {
  SubprocessOptions o;
  o.argv = {binary_, "serve", "--connect", options_.endpoint};
  o.argv.insert(o.argv.end(), options_.extra_args.begin(), options_.extra_args.end());
  o.env = options_.env;
  o.die_with_parent = true;    // even on kill -9 of the master
  o.new_process_group = true;  // a terminal's Ctrl-C reaches only the master
  o.default_signals = true;    // undo what the master blocked or ignored, so SIGTERM works
  StatusOr<Subprocess> started = Subprocess::Start(o);
  if (!started.ok()) return started.status().WithContext("cannot exec " + binary_);
  child.process = std::move(started).value();
  child.started = clock_.Now();
  return OkStatus();
}

void LocalWorkerPool::Reaped(Child& child, pid_t pid, const ExitStatus& how) {
  const double now = clock_.Now();
  const double lived = now - child.started;
  Log()->warn("local worker pid {} {} after {:.1f} s", pid, how.ToString(), lived);
  // a child that keeps dying young is restarted ever more slowly
  if (lived >= options_.healthy_after_s || child.backoff <= 0) {
    child.backoff = options_.restart_backoff_s;
  } else {
    child.backoff = std::min(2 * child.backoff, options_.max_restart_backoff_s);
  }
  child.restart_at = now + child.backoff;
}

void LocalWorkerPool::Poll() {
  if (stopped_) return;
  for (Child& child : children_) {
    if (child.process.running()) {
      const pid_t pid = child.process.pid();
      if (std::optional<ExitStatus> how = child.process.Poll()) Reaped(child, pid, *how);
    }
    if (!child.process.running() && clock_.Now() >= child.restart_at) {
      if (Status s = Spawn(child); !s.ok()) {
        Log()->error("restarting a local worker: {}", s.message());
        child.backoff = std::min(std::max(2 * child.backoff, options_.restart_backoff_s),
                                 options_.max_restart_backoff_s);
        child.restart_at = clock_.Now() + child.backoff;
        continue;
      }
      ++restarts_;
      Log()->info("restarted local worker as pid {} (restart {})", child.process.pid(), restarts_);
    }
  }
}

void LocalWorkerPool::Stop() {
  if (stopped_) return;
  stopped_ = true;
  for (Child& child : children_) child.process.Kill(SIGTERM);
  // the grace period is real time: children do not follow a manual clock
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration<double>(options_.stop_timeout_s);
  for (;;) {
    bool any = false;
    for (Child& child : children_) {
      if (child.process.running() && !child.process.Poll()) any = true;
    }
    if (!any) return;
    if (std::chrono::steady_clock::now() >= deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));  // workers exit within ~10 ms of SIGTERM
  }
  for (Child& child : children_) {
    if (!child.process.running()) continue;
    Log()->warn("local worker pid {} ignored SIGTERM for {} s; killing it", child.process.pid(),
                options_.stop_timeout_s);
    child.process.Kill(SIGKILL);
    (void)child.process.Wait();
  }
}

bool LocalWorkerPool::KillHung(pid_t pid) {
  if (stopped_) return false;
  for (Child& child : children_) {
    if (!child.process.running() || child.process.pid() != pid) continue;
    Log()->warn("local worker pid {} holds a lease past its deadline: killing it (a fresh one starts)", pid);
    child.process.Kill(SIGKILL);
    return true;
  }
  return false;
}

int LocalWorkerPool::running() const {
  return static_cast<int>(std::count_if(children_.begin(), children_.end(),
                                        [](const Child& c) { return c.process.running(); }));
}

std::vector<pid_t> LocalWorkerPool::pids() const {
  std::vector<pid_t> out;
  for (const Child& c : children_) {
    if (c.process.running()) out.push_back(c.process.pid());
  }
  return out;
}

}  // namespace ercs
