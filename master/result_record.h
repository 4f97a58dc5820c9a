// ResultRecord: a worker's JobResult as the ledger's EvaluationRecord, the
// one translation the sweep board, its verification and the panel share.
#pragma once

#include <cstdint>
#include <string>
#include <utility>

#include "db/ledger.h"
#include "common/job.h"

namespace ercs {

// `worker` is the name the record carries (the registered host:pid); the
// physics id is left to the caller, which knows the worker's fingerprint.
inline EvaluationRecord ResultRecord(int64_t job_id, const JobResult& result, std::string worker) {
  EvaluationRecord ev;
  ev.job_id = job_id;
  ev.fitness = result.fitness;
  ev.valid = result.valid;
  ev.energy = result.energy;
  ev.steps = static_cast<int64_t>(result.steps);
  ev.wall_s = result.wall_s;
  ev.worker = std::move(worker);
  ev.attempt = static_cast<int>(result.attempt);
  ev.invalid_reason = result.invalid_reason;
  return ev;
}

}  // namespace ercs
