// `ercs-master run`: run (or resume) a sweep to the end with a broker and,
// optionally, local worker processes. I/O lives here: the sweep file, the
// database, signals and the terminal.
#pragma once

#include <atomic>
#include <ostream>
#include <string>

#include "master/broker.h"

namespace ercs {

struct RunOptions {
  std::string sweep_path;
  std::string db_path;
  BrokerOptions broker;
  int local_workers = 0;        // ercs-worker serve processes to keep running here
  std::string worker_binary;    // empty: beside ercs-master
  int worker_capacity = 1;      // evaluation threads per local worker
  int worker_prefetch = 1;      // jobs queued per local worker beyond its threads
  // CURVE (docs/security.md): the master's secret key file and the allowed
  // worker public keys (a file, or a folder of *.pub). Both or neither;
  // required when `broker.bind` is not loopback. Local workers then get an
  // ephemeral key pair of their own for this run.
  std::string curve_secret_key_file;
  std::string curve_allow;
  // Test-only fault hook: jobs with exactly these genes carry `fault`.
  std::string fault;
  std::string fault_genes;
};

// Exit status: 0 finished, 1 failed (e.g. disk full), 2 refused (bad input),
// 130 interrupted by `stop` (resumable).
int RunSweep(const RunOptions& options, const std::atomic<bool>& stop, std::ostream& out);

}  // namespace ercs
