// LeasePlanner: which pending jobs go to which workers, this turn. The
// leasing policy of the broker, without sockets or time of its own, so that
// it is unit-tested against a FakeBoard and a LeaseTable on a manual clock.
//
// Policy (proto/PROTOCOL.md, "Credits" and "Crash attribution"): the first
// pass fills the workers' evaluation threads, the second their queues
// (prefetch), so that when jobs run short an idle worker gets one before a
// busy worker queues it. A worker holding nothing takes a waiting suspect
// first, and then nothing more. While a suspect waits, busy workers get
// nothing (prefetch pauses) so that one empties for it soon; other jobs go
// around the suspects. Drained workers (a lease of theirs passed its
// deadline, and they have not answered since) and barred ones (bad results)
// get nothing, so a worker that hoards jobs costs one deadline. Trust is
// earned: established workers (an accepted result, or the master's own) are
// served first, and connections without a record share what is left, at
// most max(kUnprovenLeaseFloor, leases of established workers) leases in
// all, so that peers that take jobs and vanish (churn, preemption, a
// forger changing identity) hold a bounded share of the work. Each lease is recorded in the table (and, through
// the board, in the current batch); the caller sends the jobs once that is
// durable. Single-threaded, like the broker.
#pragma once

#include <string>
#include <vector>

#include "common/status.h"
#include "common/job.h"
#include "master/job_board.h"
#include "master/lease_table.h"

namespace ercs {

struct PlannedLease {
  std::string peer;
  Lease lease;
  Job job;
};

// Ours: the least number of leases connections without a record may hold
// in all (the cap grows with the established workers' leases). Enough for
// a cluster of new workers to start; each that answers becomes established,
// so a fresh cluster reaches full width in about log2(width / 4) job times.
inline constexpr int kUnprovenLeaseFloor = 4;

class LeasePlanner {
 public:
  LeasePlanner(LeaseTable& table, JobBoard& board) : table_(table), board_(board) {}

  // Leases jobs to every worker with credit. A board failure is returned
  // with the board's code and "job board failed: " before its message.
  [[nodiscard]] StatusOr<std::vector<PlannedLease>> Plan();

 private:
  // One pass over the established (`proven`) or the other workers
  // (threads, or with `queues` also the queues), leasing at most `*budget`
  // jobs if set; false once nothing is left to lease to anyone.
  StatusOr<bool> Pass(bool queues, bool proven, int* budget, std::vector<PlannedLease>& out);
  // A waiting suspect leased to `peer`, which holds nothing. Suspects the
  // board no longer has pending (done, quarantined) are dropped.
  StatusOr<std::optional<Job>> LeaseSuspect(const std::string& peer);

  LeaseTable& table_;
  JobBoard& board_;
};

}  // namespace ercs
