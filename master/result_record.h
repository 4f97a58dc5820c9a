// ResultRecord: a worker's JobResult as the ledger's EvaluationRecord, and
// WorkerRecords: the broker's sightings as the ledger's workers rows; the
// translations the sweep board, its verification and the panel share.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "db/ledger.h"
#include "common/job.h"
#include "master/job_board.h"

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

inline std::vector<WorkerRecord> WorkerRecords(const std::vector<JobBoard::WorkerSighting>& workers) {
  std::vector<WorkerRecord> rows;
  rows.reserve(workers.size());
  for (const JobBoard::WorkerSighting& w : workers) {
    WorkerRecord r;
    r.worker = w.name;
    r.own = w.own;
    r.state = w.state;
    r.threads = w.threads;
    r.leases = w.leases;
    r.results = w.results;
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace ercs
