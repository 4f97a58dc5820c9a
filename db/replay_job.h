// The job a replay re-runs, picked from the ledger: the sweep, the
// experiment, the individual (its best, a generation's best, or G/I), its
// job (a training scenario's, or a held-out panel's) and the stored result,
// built into a job file (proto/job_file.h) by the function both boards build
// their jobs with (common/job.h BuildJob). `ercs-query job` writes it, the
// report hands it to the ercs-worker replays it spawns, and `ercs-worker
// replay --db` asks `ercs-query job` for it: the worker never opens a ledger.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "common/status.h"
#include "db/ledger.h"
#include "proto/job_file.h"

namespace ercs {

// Which stored job: the flags of `ercs-query job` and `ercs-worker replay`.
struct ReplayQuery {
  std::string sweep;             // empty: the ledger's only sweep
  int experiment = -1;
  std::optional<int> generation;  // without it, the experiment's best
  std::optional<int> index;       // with generation: that individual, else the generation's best
  std::optional<int> scenario;    // a robust sweep's training scenario (default 0), or a panel's
  std::optional<int64_t> panel;   // a held-out panel's evaluation of the champion
  std::string task;               // with panel: the task scored (name or number)
};

// The job file of the job `q` names. `db` names the ledger in errors.
// InvalidArgument naming what is missing (an unknown sweep, experiment,
// generation, individual, scenario or panel; no stored result yet); the
// ledger's own errors otherwise.
[[nodiscard]] StatusOr<JobFile> LoadReplayJob(Ledger& ledger, const std::string& db, const ReplayQuery& q);
// The same as the job file's text (FormatJobFile).
[[nodiscard]] StatusOr<std::string> ReplayJobText(Ledger& ledger, const std::string& db, const ReplayQuery& q);

}  // namespace ercs
