#include "common/os/subprocess.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>

#include "common/os/unique_fd.h"

extern char** environ;

namespace ercs {
namespace {

// What the child was doing when it failed; sent up the pipe with errno.
enum class Stage : int { kStdin, kLog, kChdir, kExec };

struct ChildFailure {
  Stage stage;
  int error;
};

// Everything the child needs, built before fork(): after it, the child
// only reads these and makes async-signal-safe calls.
struct Plan {
  std::vector<std::string> args;
  std::vector<char*> argv;
  std::vector<std::string> env_storage;
  std::vector<char*> envp;           // empty: the parent's environ
  std::vector<std::string> programs; // candidates for execve, in order
};

// execvp's candidates: argv[0] itself when it names a path (or without
// search_path), else each PATH directory (an empty one is the current one).
std::vector<std::string> Programs(const std::string& program, bool search_path) {
  if (!search_path || program.find('/') != std::string::npos) return {program};
  const char* path = std::getenv("PATH");
  const std::string dirs = path && *path ? path : "/bin:/usr/bin";
  std::vector<std::string> out;
  size_t begin = 0;
  for (;;) {
    const size_t end = dirs.find(':', begin);
    const std::string dir = dirs.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
    out.push_back((dir.empty() ? "." : dir) + "/" + program);
    if (end == std::string::npos) return out;
    begin = end + 1;
  }
}

// This process's environment with `additions` set (replacing same names).
std::vector<std::string> Environment(const std::vector<std::pair<std::string, std::string>>& additions) {
  std::vector<std::string> out;
  for (char** e = environ; e && *e; ++e) {
    const std::string entry = *e;
    const std::string name = entry.substr(0, entry.find('='));
    bool replaced = false;
    for (const auto& [n, v] : additions) replaced = replaced || n == name;
    if (!replaced) out.push_back(entry);
  }
  for (const auto& [n, v] : additions) out.push_back(n + "=" + v);
  return out;
}

Plan MakePlan(const SubprocessOptions& options) {
  Plan plan;
  plan.args = options.argv;
  for (std::string& a : plan.args) plan.argv.push_back(a.data());
  plan.argv.push_back(nullptr);
  if (!options.env.empty()) {
    plan.env_storage = Environment(options.env);
    for (std::string& e : plan.env_storage) plan.envp.push_back(e.data());
    plan.envp.push_back(nullptr);
  }
  plan.programs = Programs(options.argv[0], options.search_path);
  return plan;
}

[[noreturn]] void Fail(int pipe_fd, Stage stage) {
  const ChildFailure failure{stage, errno};
  (void)!write(pipe_fd, &failure, sizeof failure);
  _exit(127);
}

// Points `target` at a fresh descriptor of `path`.
bool Redirect(int target, const char* path, int flags) {
  const int fd = open(path, flags, 0644);
  if (fd < 0) return false;
  if (fd != target) {
    if (dup2(fd, target) < 0) return false;
    close(fd);
  }
  return true;
}

// Runs in the child, between fork and exec: async-signal-safe calls only.
[[noreturn]] void RunChild(const SubprocessOptions& options, const Plan& plan, int pipe_fd, pid_t parent) {
  if (options.die_with_parent) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    // the parent may have died before prctl took effect
    if (getppid() != parent) _exit(127);
  }
  if (options.new_process_group) setpgid(0, 0);
  if (options.default_signals) {
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    for (int sig = 1; sig < NSIG; ++sig) sigaction(sig, &dfl, nullptr);  // fails harmlessly for KILL, STOP
  }
  if (options.null_stdin && !Redirect(STDIN_FILENO, "/dev/null", O_RDONLY)) Fail(pipe_fd, Stage::kStdin);
  if (!options.log.empty()) {
    const int flags = O_WRONLY | O_CREAT | (options.append_log ? O_APPEND : O_TRUNC);
    if (!Redirect(STDOUT_FILENO, options.log.c_str(), flags) || dup2(STDOUT_FILENO, STDERR_FILENO) < 0) {
      Fail(pipe_fd, Stage::kLog);
    }
  }
  if (!options.cwd.empty() && chdir(options.cwd.c_str()) != 0) Fail(pipe_fd, Stage::kChdir);
  char* const* envp = plan.envp.empty() ? environ : plan.envp.data();
  // as execvp: go on past directories without the program; EACCES wins over ENOENT
  bool denied = false;
  for (const std::string& program : plan.programs) {
    execve(program.c_str(), plan.argv.data(), envp);
    if (errno == EACCES) {
      denied = true;
    } else if (errno != ENOENT && errno != ENOTDIR && errno != ESTALE && errno != ENODEV) {
      break;
    }
  }
  if (denied && (errno == ENOENT || errno == ENOTDIR || errno == ESTALE || errno == ENODEV)) errno = EACCES;
  Fail(pipe_fd, Stage::kExec);
}

Status Describe(const ChildFailure& failure, const SubprocessOptions& options) {
  const std::string reason = std::strerror(failure.error);
  switch (failure.stage) {
    case Stage::kStdin: return Status::IOError("open /dev/null: " + reason);
    case Stage::kLog: return Status::IOError("open " + options.log + ": " + reason);
    case Stage::kChdir: return Status::IOError("chdir " + options.cwd + ": " + reason);
    case Stage::kExec: break;
  }
  return Status::IOError(reason);
}

ExitStatus Decode(int wait_status) {
  if (WIFEXITED(wait_status)) return {ExitStatus::Kind::kExited, WEXITSTATUS(wait_status)};
  if (WIFSIGNALED(wait_status)) return {ExitStatus::Kind::kSignaled, WTERMSIG(wait_status)};
  return {};
}

}  // namespace

int ExitStatus::ShellCode() const {
  switch (kind) {
    case Kind::kExited: return value;
    case Kind::kSignaled: return 128 + value;
    case Kind::kLost: break;
  }
  return -1;
}

std::string ExitStatus::ToString() const {
  switch (kind) {
    case Kind::kExited: return "exited with code " + std::to_string(value);
    case Kind::kSignaled:
      return "killed by signal " + std::to_string(value) + " (" + strsignal(value) + ")";
    case Kind::kLost: break;
  }
  return "could not be waited for";
}

StatusOr<Subprocess> Subprocess::Start(const SubprocessOptions& options) {
  if (options.argv.empty()) return Status::InvalidArgument("no program to start");
  const Plan plan = MakePlan(options);
  int pipe_fds[2];
  if (pipe2(pipe_fds, O_CLOEXEC) != 0) return Status::IOError(std::string("pipe: ") + std::strerror(errno));
  UniqueFd read_end(pipe_fds[0]);
  UniqueFd write_end(pipe_fds[1]);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) return Status::IOError(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    // the child never returns (exec or _exit), so no destructor runs here
    close(read_end.get());
    RunChild(options, plan, write_end.get(), parent);
  }
  write_end.Reset();
  // the pipe closes on a successful exec: nothing to read
  ChildFailure failure{};
  ssize_t n;
  do {
    n = read(read_end.get(), &failure, sizeof failure);
  } while (n < 0 && errno == EINTR);
  read_end.Reset();
  Subprocess child(pid);
  if (n == static_cast<ssize_t>(sizeof failure)) {
    (void)child.Wait();
    return Describe(failure, options);
  }
  return child;
}

Subprocess::~Subprocess() {
  if (pid_ <= 0) return;
  Kill(SIGKILL);
  (void)Wait();
}

Subprocess::Subprocess(Subprocess&& other) noexcept : pid_(std::exchange(other.pid_, -1)) {}

Subprocess& Subprocess::operator=(Subprocess&& other) noexcept {
  if (this != &other) {
    if (pid_ > 0) {
      Kill(SIGKILL);
      (void)Wait();
    }
    pid_ = std::exchange(other.pid_, -1);
  }
  return *this;
}

ExitStatus Subprocess::Wait() {
  if (pid_ <= 0) return {};
  int wait_status = 0;
  pid_t done;
  do {
    done = waitpid(pid_, &wait_status, 0);
  } while (done < 0 && errno == EINTR);
  pid_ = -1;
  return done < 0 ? ExitStatus{} : Decode(wait_status);
}

std::optional<ExitStatus> Subprocess::Poll() {
  if (pid_ <= 0) return ExitStatus{};
  int wait_status = 0;
  pid_t done;
  do {
    done = waitpid(pid_, &wait_status, WNOHANG);
  } while (done < 0 && errno == EINTR);
  if (done == 0) return std::nullopt;
  pid_ = -1;
  return done < 0 ? ExitStatus{} : Decode(wait_status);
}

bool Subprocess::Kill(int signal) { return pid_ > 0 && kill(pid_, signal) == 0; }

std::string ExecutableBeside(const std::string& name) {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return name;
  const std::string self(buf, static_cast<size_t>(n));
  const size_t slash = self.rfind('/');
  return (slash == std::string::npos ? std::string(".") : self.substr(0, slash)) + "/" + name;
}

}  // namespace ercs
