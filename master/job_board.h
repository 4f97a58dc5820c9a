// JobBoard: what the broker (ZeroMQ side) needs from the sweep (GA + ledger).
//
// The broker owns sockets, worker liveness, credits and lease deadlines; the
// board owns which jobs exist, their payloads and their durable outcome. The
// board speaks common/job.h (no protobuf: the broker translates at its
// edge). A board reports a failure to make something durable (a full disk)
// as a non-ok Status and never throws; the broker then stops with that
// Status and the master exits. All calls come from the broker's single
// thread.
#pragma once

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"
#include "common/job.h"

namespace ercs {

enum class ResultDisposition {
  kAccepted,   // committed durably; first result for this job
  kDuplicate,  // job was already done; recorded as a duplicate, ignored
  kUnknown,    // no such job id (logged and dropped)
  kRejected,   // malformed (e.g. NaN fitness); logged, job stays leased/requeued
};

// Which pending job LeaseJob may choose. The broker uses it to run the
// suspects of an ambiguous worker death alone (PROTOCOL.md, "Crash
// attribution"): the board keeps its own order, the broker only filters.
struct JobChoice {
  // Set: exactly this job, and only if it is pending.
  std::optional<uint64_t> only;
  // Otherwise the first pending job in the board's order not in `skip`
  // (null: any); skipped jobs stay pending, in place.
  const std::set<uint64_t>* skip = nullptr;
};

class JobBoard {
 public:
  virtual ~JobBoard() = default;

  // A pending job to lease to `worker` (host:pid identity for the record),
  // picked as `choice` says, with its attempt number filled in, or nullopt
  // if none is ready. The board marks it leased until `lease_deadline`
  // (seconds on the broker's clock). Error if the lease cannot be recorded.
  [[nodiscard]] virtual StatusOr<std::optional<Job>> LeaseJob(std::string_view worker, double lease_deadline,
                                                              const JobChoice& choice) = 0;

  // Commits `result` durably before returning (the broker acknowledges and
  // acts only afterwards). Error if it cannot be committed (disk full): the
  // master must stop.
  [[nodiscard]] virtual StatusOr<ResultDisposition> CommitResult(const JobResult& result,
                                                                 std::string_view worker) = 0;

  // The lease of (job_id, attempt) was lost: the worker died, disconnected or
  // the deadline passed. `worker_died` counts towards quarantine (3 strikes).
  [[nodiscard]] virtual Status ReleaseJob(uint64_t job_id, uint32_t attempt, std::string_view reason,
                                          bool worker_died) = 0;

  // The worker reported it cannot run this job (bad job): quarantine it.
  [[nodiscard]] virtual Status FailJob(uint64_t job_id, uint32_t attempt, std::string_view message) = 0;

  // Batching: the broker brackets each loop iteration's board calls with
  // BeginBatch/CommitBatch, so that the board may make all their writes
  // durable at once in CommitBatch (one fsync). Until CommitBatch returns,
  // the broker sends nothing that depends on them (no job leased in the
  // batch leaves the process); "commits durably before returning" above
  // then means "before CommitBatch returns". CommitBatch fails if the batch
  // cannot be made durable: the master must stop. After any failed call the
  // broker makes no further call but the releases of its shutdown. Calls
  // outside a batch are durable on return.
  [[nodiscard]] virtual Status BeginBatch() { return OkStatus(); }
  [[nodiscard]] virtual Status CommitBatch() { return OkStatus(); }

  // A worker said Hello with this physics fingerprint: "" admits it, else
  // the reason it is refused (another physics than the sweep's). Error if
  // the ledger fails.
  [[nodiscard]] virtual StatusOr<std::string> AdmitWorker(std::string_view worker, std::string_view fingerprint) {
    (void)worker;
    (void)fingerprint;
    return std::string();
  }

  // `worker` (admitted) is one of the master's own workers: it showed the
  // master's local token, so it runs the master's binary on its host.
  virtual void OwnWorker(std::string_view worker) { (void)worker; }

  // `worker` (admitted) authenticated with CURVE public key `key` (Z85):
  // every connection holding that key speaks with one voice in verification.
  virtual void KeyedWorker(std::string_view worker, std::string_view key) {
    (void)worker;
    (void)key;
  }

  // Why the last CommitResult answered kRejected (for the broker's log).
  virtual std::string LastRejection() const { return {}; }

  // Records something about a worker, not a job (a worker drained or
  // barred), for `ercs-query stats`; `kind` is the event kind.
  [[nodiscard]] virtual Status RecordWorkerEvent(std::string_view kind, std::string_view detail) {
    (void)kind;
    (void)detail;
    return OkStatus();
  }

  // Workers (host:pid) the board quarantined since the last call, because
  // a result of theirs was not reproduced by other workers (docs/guarantees.md,
  // "Results are verified"): the broker bars them for the rest of the run
  // and releases their leases. Each name is returned once.
  virtual std::vector<std::string> TakeQuarantinedWorkers() { return {}; }

  // The workers that may be leased jobs now (registered, not barred), once
  // per broker iteration, on the broker's clock: the board gives up on
  // what none of them may do (a verification with one worker). Error if
  // the ledger fails.
  [[nodiscard]] virtual Status WorkersPresent(const std::vector<std::string>& workers, double now) {
    (void)workers;
    (void)now;
    return OkStatus();
  }

  // The worker connections present now, about once a second, and an empty
  // list when the broker stops: the board records them for the dashboard
  // (schema 8's workers). Error if the ledger fails.
  struct WorkerSighting {
    std::string name;  // host:pid, or host:pid#k
    bool own = false;  // showed the master's token
    std::string state;  // waiting, ready, drained, barred
    int threads = 1;
    int leases = 0;
    int64_t results = 0;  // accepted from this connection
  };
  [[nodiscard]] virtual Status RecordWorkers(const std::vector<WorkerSighting>& workers) {
    (void)workers;
    return OkStatus();
  }

  // True when every experiment is finished: the broker stops.
  virtual bool Finished() const = 0;

  // Called about once a second for progress display and housekeeping.
  virtual void Tick(double now) { (void)now; }
};

}  // namespace ercs
