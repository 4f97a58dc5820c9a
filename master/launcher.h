// LocalWorkerPool: N `ercs-worker serve --connect ENDPOINT` child processes on
// this machine, kept running while the master runs.
//
// Children are started by Subprocess (common/os) with PR_SET_PDEATHSIG = SIGKILL, so they die with the
// master even on kill -9. Linux delivers that signal when the *thread* that
// forked exits: create the pool and call Poll from the master's main thread.
// Each child gets its own process group, so a terminal's Ctrl-C reaches only
// the master, which then stops the pool. A child that exits is restarted
// after a backoff (doubling while it keeps dying young). Stop (and the
// destructor) sends SIGTERM, waits, then SIGKILLs and reaps every child.
//
// Not thread-safe; Poll is driven by the master's loop (no SIGCHLD handler:
// waitpid(WNOHANG) on our own pids only).
#pragma once

#include <sys/types.h>

#include <memory>
#include <string>
#include <vector>

#include "common/clock.h"
#include "common/os/subprocess.h"
#include "common/status.h"

namespace ercs {

struct LocalWorkerPoolOptions {
  int count = 1;                    // worker processes to keep running
  std::string endpoint;             // passed as --connect
  // Binary to run; empty: "ercs-worker" in the directory of /proc/self/exe.
  std::string worker_binary;
  // Extra arguments after "serve --connect ENDPOINT" (e.g. "--capacity", "2").
  std::vector<std::string> extra_args;
  // Added to each child's environment (the run's worker token).
  std::vector<std::pair<std::string, std::string>> env;
  double restart_backoff_s = 1;     // first delay before restarting a dead child
  double max_restart_backoff_s = 30;
  double healthy_after_s = 10;      // a child that lived this long resets its backoff
  double stop_timeout_s = 5;        // SIGTERM grace before SIGKILL
};

class LocalWorkerPool {
 public:
  // Starts `options.count` children. Error if the binary is missing or not
  // executable, or exec fails (reported by the child through a pipe).
  [[nodiscard]] static StatusOr<std::unique_ptr<LocalWorkerPool>> Start(
      const LocalWorkerPoolOptions& options, const Clock& clock);
  ~LocalWorkerPool();  // Stop()
  LocalWorkerPool(const LocalWorkerPool&) = delete;
  LocalWorkerPool& operator=(const LocalWorkerPool&) = delete;

  // Reaps children that exited (logging how) and restarts those whose
  // backoff has passed. Cheap; call every loop iteration.
  void Poll();

  // SIGTERM to all, up to stop_timeout_s for them to exit, SIGKILL to the
  // rest, reap all. Idempotent; no restarts afterwards.
  void Stop();

  // Kills child `pid` (SIGKILL) if it is one of ours, for a hung worker
  // (a running simulation cannot be stopped); Poll restarts it. False if
  // `pid` is not a running child.
  bool KillHung(pid_t pid);

  int restarts() const { return restarts_; }
  int running() const;                  // children alive right now
  std::vector<pid_t> pids() const;      // pids of the children alive
  const std::string& binary() const { return binary_; }

  // "ercs-worker" beside the running executable.
  static std::string DefaultWorkerBinary();

 private:
  struct Child {
    Subprocess process;     // no child: not running
    double started = 0;
    double restart_at = 0;  // when to restart, if not running
    double backoff = 0;
  };

  LocalWorkerPool(const LocalWorkerPoolOptions& options, const Clock& clock, std::string binary);
  [[nodiscard]] Status Spawn(Child& child);
  void Reaped(Child& child, pid_t pid, const ExitStatus& how);

  LocalWorkerPoolOptions options_;
  const Clock& clock_;
  std::string binary_;
  std::vector<Child> children_;
  int restarts_ = 0;
  bool stopped_ = false;
};

}  // namespace ercs
