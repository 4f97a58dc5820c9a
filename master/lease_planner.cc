#include "master/lease_planner.h"

#include <algorithm>
#include <optional>
#include <utility>

#include "common/log.h"

namespace ercs {

namespace {

// looked up once: Logger() takes a lock
std::shared_ptr<spdlog::logger> Log() {
  static const std::shared_ptr<spdlog::logger> log = Logger("ercs.broker");
  return log;
}

Status BoardFailed(const Status& s) { return s.WithContext("job board failed"); }

}  // namespace

StatusOr<std::vector<PlannedLease>> LeasePlanner::Plan() {
  std::vector<PlannedLease> out;
  // established workers first, threads then queues; connections without a
  // record get what is left, within their budget
  int budget = 0;
  for (const bool proven : {true, false}) {
    if (!proven) {
      int established = 0, unproven = 0;
      for (const std::string& peer : table_.Peers()) {
        (table_.Established(peer) ? established : unproven) += table_.LeaseCount(peer);
      }
      budget = std::max(kUnprovenLeaseFloor, established) - unproven;
    }
    for (const bool queues : {false, true}) {
      StatusOr<bool> more = Pass(queues, proven, proven ? nullptr : &budget, out);
      if (!more.ok()) return more.status();
      if (!*more) return out;
    }
  }
  return out;
}

StatusOr<bool> LeasePlanner::Pass(bool queues, bool proven, int* budget, std::vector<PlannedLease>& out) {
  for (const std::string& peer : table_.WorkersWithCredit()) {
    if (table_.Established(peer) != proven) continue;
    // a worker that let a lease expire gets nothing until it answers; a
    // barred one nothing at all (lease_table.h)
    if (table_.Drained(peer) || table_.Barred(peer)) continue;
    while (table_.Known(peer) && table_.Credits(peer) > 0 && !table_.HoldsSolo(peer)) {
      if (budget != nullptr && *budget <= 0) return true;
      if (!queues && table_.LeaseCount(peer) >= static_cast<int>(table_.Threads(peer))) break;
      const bool empty = table_.LeaseCount(peer) == 0;
      std::optional<Job> job;
      if (empty) {
        StatusOr<std::optional<Job>> suspect = LeaseSuspect(peer);
        if (!suspect.ok()) return suspect.status();
        job = std::move(suspect).value();
      }
      if (!job) {
        if (!empty && table_.SuspectWaiting()) break;
        JobChoice choice;
        if (!table_.suspects().empty()) choice.skip = &table_.suspects();
        StatusOr<std::optional<Job>> leased = board_.LeaseJob(table_.WorkerName(peer), table_.NextDeadline(), choice);
        if (!leased.ok()) return BoardFailed(leased.status());
        job = std::move(leased).value();
      }
      if (!job) {
        // nothing for this worker; another may still get something (a
        // verification is never leased to a worker that ran the job)
        break;
      }
      if (table_.Find(job->id)) {
        Log()->error("board leased job {} which is still leased; not sent", job->id);
        return false;
      }
      const Lease lease = table_.AddLease(peer, job->id, job->attempt);
      out.push_back(PlannedLease{peer, lease, std::move(*job)});
      if (budget != nullptr) --*budget;
    }
  }
  return true;
}

StatusOr<std::optional<Job>> LeasePlanner::LeaseSuspect(const std::string& peer) {
  for (uint64_t id : table_.WaitingSuspects()) {
    StatusOr<std::optional<Job>> job = board_.LeaseJob(table_.WorkerName(peer), table_.NextDeadline(), JobChoice{id});
    if (!job.ok()) return BoardFailed(job.status());
    if (job->has_value()) {
      Log()->info("suspect job {} attempt {} runs alone on {}", id, (*job)->attempt, table_.WorkerName(peer));
      return job;
    }
    table_.DropSuspect(id);
  }
  return std::optional<Job>();
}

}  // namespace ercs
