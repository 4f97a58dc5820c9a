#include "master/launcher.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cstring>
#include <thread>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

namespace ercs {

namespace {

std::shared_ptr<spdlog::logger> Log() {
  static const std::shared_ptr<spdlog::logger> log = [] {
    if (auto existing = spdlog::get("ercs.launcher")) return existing;
    return spdlog::stderr_color_mt("ercs.launcher");
  }();
  return log;
}

std::string DescribeExit(int wait_status) {
  if (WIFEXITED(wait_status)) return "exited with code " + std::to_string(WEXITSTATUS(wait_status));
  if (WIFSIGNALED(wait_status)) {
    return std::string("killed by signal ") + std::to_string(WTERMSIG(wait_status)) + " (" +
           strsignal(WTERMSIG(wait_status)) + ")";
  }
  return "ended (status " + std::to_string(wait_status) + ")";
}

}  // namespace

std::string LocalWorkerPool::DefaultWorkerBinary() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return "ercs-worker";
  std::string self(buf, static_cast<size_t>(n));
  const size_t slash = self.rfind('/');
  return (slash == std::string::npos ? std::string(".") : self.substr(0, slash)) + "/ercs-worker";
}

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
  // everything the child needs is built before fork: no allocation after it
  std::vector<std::string> args = {binary_, "serve", "--connect", options_.endpoint};
  args.insert(args.end(), options_.extra_args.begin(), options_.extra_args.end());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  // exec failures come back through a close-on-exec pipe
  int pipe_fds[2];
  if (pipe2(pipe_fds, O_CLOEXEC) != 0) return Status::IOError(std::string("pipe: ") + strerror(errno));
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    const int err = errno;
    close(pipe_fds[0]);
    close(pipe_fds[1]);
    return Status::IOError(std::string("fork: ") + strerror(err));
  }
  if (pid == 0) {
    close(pipe_fds[0]);
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    // the master may have died before prctl took effect
    if (getppid() != parent) _exit(127);
    setpgid(0, 0);
    // undo whatever the master blocked or ignored, so SIGTERM works
    sigset_t all;
    sigemptyset(&all);
    sigprocmask(SIG_SETMASK, &all, nullptr);
    for (int sig : {SIGTERM, SIGINT, SIGPIPE, SIGCHLD, SIGHUP}) signal(sig, SIG_DFL);
    execv(argv[0], argv.data());
    const int err = errno;
    (void)!write(pipe_fds[1], &err, sizeof(err));
    _exit(127);
  }
  close(pipe_fds[1]);
  int child_errno = 0;
  ssize_t n;
  do {
    n = read(pipe_fds[0], &child_errno, sizeof(child_errno));
  } while (n < 0 && errno == EINTR);
  close(pipe_fds[0]);
  if (n == static_cast<ssize_t>(sizeof(child_errno))) {
    waitpid(pid, nullptr, 0);
    return Status::IOError("cannot exec " + binary_ + ": " + strerror(child_errno));
  }
  child.pid = pid;
  child.started = clock_.Now();
  return OkStatus();
}

void LocalWorkerPool::Reaped(Child& child, int wait_status) {
  const double now = clock_.Now();
  const double lived = now - child.started;
  Log()->warn("local worker pid {} {} after {:.1f} s", child.pid, DescribeExit(wait_status), lived);
  child.pid = -1;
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
    if (child.pid > 0) {
      int wait_status = 0;
      const pid_t r = waitpid(child.pid, &wait_status, WNOHANG);
      if (r == child.pid) Reaped(child, wait_status);
    }
    if (child.pid < 0 && clock_.Now() >= child.restart_at) {
      if (Status s = Spawn(child); !s.ok()) {
        Log()->error("restarting a local worker: {}", s.message());
        child.backoff = std::min(std::max(2 * child.backoff, options_.restart_backoff_s),
                                 options_.max_restart_backoff_s);
        child.restart_at = clock_.Now() + child.backoff;
        continue;
      }
      ++restarts_;
      Log()->info("restarted local worker as pid {} (restart {})", child.pid, restarts_);
    }
  }
}

void LocalWorkerPool::Stop() {
  if (stopped_) return;
  stopped_ = true;
  for (const Child& child : children_) {
    if (child.pid > 0) kill(child.pid, SIGTERM);
  }
  // the grace period is real time: children do not follow a manual clock
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration<double>(options_.stop_timeout_s);
  for (;;) {
    bool any = false;
    for (Child& child : children_) {
      if (child.pid <= 0) continue;
      int wait_status = 0;
      const pid_t r = waitpid(child.pid, &wait_status, WNOHANG);
      if (r == child.pid || (r < 0 && errno == ECHILD)) {
        child.pid = -1;
      } else {
        any = true;
      }
    }
    if (!any) return;
    if (std::chrono::steady_clock::now() >= deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));  // workers exit within ~10 ms of SIGTERM
  }
  for (Child& child : children_) {
    if (child.pid <= 0) continue;
    Log()->warn("local worker pid {} ignored SIGTERM for {} s; killing it", child.pid,
                options_.stop_timeout_s);
    kill(child.pid, SIGKILL);
    waitpid(child.pid, nullptr, 0);
    child.pid = -1;
  }
}

int LocalWorkerPool::running() const {
  return static_cast<int>(std::count_if(children_.begin(), children_.end(),
                                        [](const Child& c) { return c.pid > 0; }));
}

std::vector<pid_t> LocalWorkerPool::pids() const {
  std::vector<pid_t> out;
  for (const Child& c : children_) {
    if (c.pid > 0) out.push_back(c.pid);
  }
  return out;
}

}  // namespace ercs
