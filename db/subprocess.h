// Child processes of ercs-query's report: gnuplot and `ercs-worker replay`.
//
// A child gets /dev/null as stdin and a log file as stdout and stderr; it is
// started with posix_spawn, so nothing runs between fork and exec in this
// process. Not thread-safe with respect to other code that reaps children
// with waitpid(-1): every wait here names its pid.
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

#include "common/status.h"

namespace ercs {

struct ChildOptions {
  std::vector<std::string> argv;  // argv[0] is the program
  bool search_path = false;       // look argv[0] up in PATH (posix_spawnp)
  std::string log;                // stdout and stderr go here
  bool append_log = false;        // append to `log` rather than truncate it
  std::string cwd;                // empty: this process's working directory
};

// The child's pid, or why it could not be started (e.g. "No such file or
// directory"; with search_path a missing program may instead exit with 127).
[[nodiscard]] StatusOr<pid_t> StartChild(const ChildOptions& options);

// Blocks until `pid` ends: its exit status, 128 + the signal that killed it,
// or -1 if it cannot be waited for.
int WaitChild(pid_t pid);

// Without blocking: the exit status as WaitChild gives it, or nothing if the
// child is still running.
std::optional<int> PollChild(pid_t pid);

}  // namespace ercs
