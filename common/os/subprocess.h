// Subprocess: the one way ERCS starts a child process (gnuplot and
// `ercs-worker replay` for ercs-query's report, the master's local workers).
//
// Start() builds everything before fork() and runs only async-signal-safe
// calls between fork and exec, so it is safe in a multi-threaded process.
// A program that cannot be started (missing, not executable, a log file that
// cannot be opened) is an IOError from Start(), not a child that exits 127:
// the child reports exec's errno through a close-on-exec pipe.
//
// A Subprocess owns its child: the destructor SIGKILLs and reaps a child
// still running, so no error path leaves a zombie or an orphan (Release()
// gives the child up). Every wait names its own pid, so this coexists with
// other code that reaps its own children, but not with waitpid(-1) or a
// SIGCHLD handler that reaps everything. Not thread-safe: one owner.
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"

namespace ercs {

struct SubprocessOptions {
  std::vector<std::string> argv;  // argv[0] is the program
  bool search_path = false;       // a program without '/' is looked up in PATH
  // Added to this process's environment ("NAME", "value"); a name that is
  // already set is replaced.
  std::vector<std::pair<std::string, std::string>> env;
  bool null_stdin = false;        // /dev/null as stdin; else inherited
  // Non-empty: stdout and stderr both go to this file (created 0644,
  // truncated unless append_log). Empty: both are inherited.
  std::string log;
  bool append_log = false;
  std::string cwd;                // empty: this process's working directory
  bool new_process_group = false; // the child leads its own group (a terminal's Ctrl-C skips it)
  bool default_signals = false;   // empty signal mask, default dispositions (undoes what the parent blocked or ignored)
  // Linux: SIGKILL the child when the thread that started it exits, even on
  // kill -9 of this process (PR_SET_PDEATHSIG). Start from a thread that
  // lives as long as the child should.
  bool die_with_parent = false;
};

// How a child ended.
struct ExitStatus {
  enum class Kind {
    kExited,    // value: the exit code
    kSignaled,  // value: the signal that killed it
    kLost,      // it could not be waited for (reaped by someone else)
  };
  Kind kind = Kind::kLost;
  int value = 0;

  bool Success() const { return kind == Kind::kExited && value == 0; }
  // As a shell's $? gives it: the code, 128 + the signal, or -1 when lost.
  int ShellCode() const;
  // "exited with code 3", "killed by signal 9 (Killed)", "could not be waited for".
  std::string ToString() const;
};

class Subprocess {
 public:
  // Starts the child. Errors (all IOError but the first): no argv
  // (InvalidArgument); pipe or fork failed ("fork: ..."); the log file or
  // the working directory could not be opened ("open LOG: ...", "chdir DIR:
  // ..."); exec failed (the bare reason, e.g. "No such file or directory",
  // for the caller to put in context).
  [[nodiscard]] static StatusOr<Subprocess> Start(const SubprocessOptions& options);

  Subprocess() = default;  // no child
  ~Subprocess();           // Kill(SIGKILL) and reap, if still running
  Subprocess(Subprocess&& other) noexcept;
  Subprocess& operator=(Subprocess&& other) noexcept;
  Subprocess(const Subprocess&) = delete;
  Subprocess& operator=(const Subprocess&) = delete;

  // The child's pid while it has not been reaped; -1 otherwise.
  pid_t pid() const { return pid_; }
  bool running() const { return pid_ > 0; }

  // Blocks until the child ends (retrying on EINTR) and reaps it.
  ExitStatus Wait();
  // Without blocking: how it ended (and reaped), or nothing while it runs.
  std::optional<ExitStatus> Poll();
  // Sends `signal`; false if there is no child or kill() failed.
  bool Kill(int signal);
  // Gives up ownership: the child is left running and must be reaped by the caller.
  [[nodiscard]] pid_t Release() { return std::exchange(pid_, -1); }

 private:
  explicit Subprocess(pid_t pid) : pid_(pid) {}
  pid_t pid_ = -1;
};

// `name` in the directory of this process's executable (/proc/self/exe): how
// ERCS's binaries find each other (the master its workers, ercs-query its
// replays, the worker's replay ercs-query). `name` itself when that
// directory cannot be told.
std::string ExecutableBeside(const std::string& name);

}  // namespace ercs
