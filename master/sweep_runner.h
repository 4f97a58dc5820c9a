// `ercs-master run`: run (or resume) a sweep to the end with a broker and,
// optionally, local worker processes. I/O lives here: the sweep file, the
// database, signals and the terminal.
#pragma once

#include <atomic>
#include <ostream>
#include <string>

#include "master/broker.h"
#include "master/job_board.h"

namespace ercs {

struct RunOptions {
  std::string sweep_path;
  std::string db_path;
  BrokerOptions broker;
  int local_workers = 0;        // ercs-worker serve processes to keep running here
  // --bind was given: other workers may connect. Not given with local
  // workers: only they are admitted (their per-run token, docs/security.md).
  bool bind_given = true;
  std::string worker_binary;    // empty: beside ercs-master
  int worker_capacity = 1;      // evaluation threads per local worker
  int worker_prefetch = 1;      // jobs queued per local worker beyond its threads
  // CURVE (docs/security.md): the master's secret key file and the allowed
  // worker public keys (a file, or a folder of *.pub). Both or neither;
  // required when `broker.bind` is not loopback. Local workers then get an
  // ephemeral key pair of their own for this run.
  std::string curve_secret_key_file;
  std::string curve_allow;
  // Resume only: refuse (NotFound, nothing written) when the database does
  // not exist or holds no sweep of this name, so that a mistyped path cannot
  // start a second, empty sweep (the Slurm script sets it on a requeue).
  bool resume_only = false;
  // Admit workers whose physics fingerprint differs from the sweep's (the
  // ledger records that the sweep is mixed, and each evaluation's
  // fingerprint); off: they are refused (PROTOCOL.md, "Physics fingerprint").
  bool allow_mixed_physics = false;
  // Results reused across sweeps (SweepBoard::SetReuse); --no-reuse turns it off.
  bool reuse = true;
  // Test-only fault hook: jobs with exactly these genes carry `fault`.
  std::string fault;
  std::string fault_genes;
};

// kQuarantined: finished, but some jobs were given up on (they count as
// invalid), so the results are not those of a fault-free run.
// kUnverified: finished, but results the verification policy asked to check
// stand unchecked (their verifiers were lost, or every worker left had run
// them) or unsettled (two workers differed, no third): only for a sweep whose
// results came from two or more workers; with one worker there is nobody to
// check, which the summary says.
enum class RunEnd { kFinished, kInterrupted, kQuarantined, kUnverified };

// Runs the sweep until it is finished or `stop` is set (then it stays
// resumable). Errors: InvalidArgument/NotFound/Busy when the run is refused
// before anything is written (bad sweep file, missing morphology, a database
// in use or holding a same-named sweep with other settings); IOError,
// Corruption or Internal when it fails on the way (a full disk: the database
// stays intact). main() turns these into exit codes (README).
StatusOr<RunEnd> RunSweep(const RunOptions& options, const std::atomic<bool>& stop, std::ostream& out);

// RunSweep for a sweep resolved already (options.sweep_path is only named
// in messages): one outer generation of a body search is one.
struct ResolvedSweep;
StatusOr<RunEnd> RunResolvedSweep(const RunOptions& options, const ResolvedSweep& sweep,
                                  const std::atomic<bool>& stop, std::ostream& out);

// Runs the broker (and `options.local_workers` local workers) until `board`
// is finished or `stop` is set; `run` and `panel` share it.
struct MasterAccess;
Status RunBroker(const RunOptions& options, const MasterAccess& access, JobBoard& board,
                 const std::atomic<bool>& stop);

// `ercs-master panel` (issue 15): the champions of a finished sweep on M
// held-out scenarios (master/panel_board.h); resumable, exit codes as `run`.
struct PanelRunOptions {
  RunOptions run;            // db_path, broker, local workers (sweep_path unused)
  std::string sweep;         // empty: the ledger's only sweep
  int scenarios = 20;
  std::string tasks = "own";  // "own" | "all"
  uint64_t seed = 0x50414e454cULL;
  std::string perturbation_file;
};
StatusOr<RunEnd> RunPanel(const PanelRunOptions& options, const std::atomic<bool>& stop, std::ostream& out);

// `ercs-master check`: parses the sweep file and every morphology it names,
// and, given a database (opened read-only), says whether `run` would start the
// sweep, resume it or refuse it. Writes nothing. Prints a summary to `out`.
Status CheckSweep(const std::string& sweep_path, const std::string& db_path, std::ostream& out);

}  // namespace ercs
