// LeaseTable: the broker's bookkeeping of workers, credits, leases, lease
// deadlines and liveness, with no sockets. Time comes from a Clock, so tests
// drive it with a ManualClock.
//
// Workers are keyed by their ZeroMQ routing id (opaque bytes). A worker exists
// from its Hello until it says Bye, is declared dead (silent for
// liveness * heartbeat_interval_s) or is removed because a send to it failed.
// Credits are granted by Ready and spent by AddLease; a worker never holds
// more than `capacity` jobs (credits + leases <= capacity).
//
// Suspects (PROTOCOL.md, "Crash attribution"): when a worker dies holding
// several jobs, which one killed it is unknown, so none is struck; they
// become suspects, and a suspect is leased only to a worker holding nothing
// else, which is then given nothing more until it is back. A death during
// such a solo lease is that job's doing, so strikes are exact whatever the
// workers' prefetch and threads.
//
// Drained and barred workers (PROTOCOL.md, "Deadlines"; "Plausibility"): a
// worker that let a lease pass its deadline is drained, given nothing until
// it answers (a Result, an Error or a fresh Hello), so a worker that takes
// jobs and never answers costs one deadline, not one per round. A worker
// that sent results no simulation can produce for kBadResultsToBar jobs is
// barred for the rest of the run, by its host:pid (a re-Hello does not lift
// it). The planner (lease_planner.h) leases to neither.
//
// Every method that drops leases returns them: the caller tells the JobBoard.
// Not thread-safe: owned by the broker's single thread.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "common/clock.h"

namespace ercs {

struct LeaseTableOptions {
  double heartbeat_interval_s = 1;  // master sends a Heartbeat after this much send silence
  int liveness = 3;                 // a worker silent for liveness * interval is dead
  double job_deadline_s = 120;      // a lease expires this long after it was granted
  uint32_t max_capacity = 1024;     // Hello capacities are clamped to [1, max_capacity]
};

// Bad results (from distinct jobs) after which a worker is barred. Ours: one
// could be the job's own doing (its strike counts towards its quarantine);
// two from different jobs are the worker's.
inline constexpr int kBadResultsToBar = 2;

struct Lease {
  uint64_t job_id = 0;
  uint32_t attempt = 0;
  std::string peer;    // routing id of the worker holding it
  std::string worker;  // "host:pid", the name given to the JobBoard
  double deadline = 0;
  uint64_t seq = 0;    // grant order across the table
  bool solo = false;   // a suspect's lease: the worker holds nothing else
};

// How a Result or Error relates to the leases the table holds.
enum class LeaseMatch {
  kHeld,          // this peer held exactly this (job, attempt): lease removed
  kNotLeased,     // no live lease for this job (expired, released or unknown id)
  kHeldByOther,   // a live lease exists for another peer or another attempt: kept
};

struct LeaseTableStats {
  int64_t workers_joined = 0;
  int64_t workers_dead = 0;
  int64_t leases_granted = 0;
  int64_t leases_expired = 0;
};

class LeaseTable {
 public:
  LeaseTable(const LeaseTableOptions& options, const Clock& clock);

  // Registers `peer` (or re-registers it: its old leases are returned and its
  // credits reset to 0). `host`/`pid` name it for the board. It holds up to
  // `capacity` jobs and runs `threads` of them at once (0: all of them); the
  // rest wait in its queue (prefetch).
  [[nodiscard]] std::vector<Lease> Hello(std::string_view peer, std::string_view host, uint32_t pid,
                                         uint32_t capacity, uint32_t threads = 0);

  bool Known(std::string_view peer) const;
  // The name Hello(peer, host, pid, ...) gives: "host:pid", or "host:pid#k"
  // when an earlier connection of this run had that name (a connection is a
  // worker: a clone of an honest worker's host:pid is another worker).
  std::string NameFor(std::string_view peer, std::string_view host, uint32_t pid) const;
  // A result of `peer` was accepted by the board. A worker with none is not
  // established: its death or timeout is no evidence against a job (churn,
  // preemption and peers that take a lease and vanish strike nothing).
  void Accepted(std::string_view peer);
  // The worker showed this master's local token: established from the start.
  void Trust(std::string_view peer);
  bool Established(std::string_view peer) const;
  // Results the board accepted from `peer`, and whether it showed the token.
  int64_t AcceptedCount(std::string_view peer) const;
  bool Trusted(std::string_view peer) const;
  // The host and pid of its Hello (empty, 0 for an unknown peer).
  std::string Host(std::string_view peer) const;
  uint32_t Pid(std::string_view peer) const;

  // Drains `peer` (a lease of it passed its deadline); returns true if it was
  // not drained already (the caller logs an episode once).
  bool Drain(std::string_view peer);
  bool Drained(std::string_view peer) const;
  // A Result or Error from `peer`: no longer drained.
  void Answered(std::string_view peer);
  // Counts a bad result of `job_id` from `peer`; true when that bars the
  // worker (kBadResultsToBar distinct jobs), once.
  bool BadResult(std::string_view peer, uint64_t job_id);
  bool Barred(std::string_view peer) const;
  // Bars the worker named `name` (host:pid) for the rest of the run, for a
  // reason of the board's (a result not reproduced); true if it was not
  // barred already.
  bool Bar(std::string_view name);
  // Removes and returns every lease `peer` holds, oldest first, keeping the
  // worker registered (it hung, or is barred).
  [[nodiscard]] std::vector<Lease> TakeLeases(std::string_view peer);
  // "host:pid" of a known peer, or "unknown:<hex routing id>" (first 8 bytes).
  std::string WorkerName(std::string_view peer) const;

  // Any message from `peer` proves it alive. Unknown peers are ignored.
  void Heard(std::string_view peer);
  // Anything sent to `peer` postpones its next heartbeat.
  void Sent(std::string_view peer);

  // Adds `credits` (Ready), clamped so that credits + leases <= capacity.
  // Returns the credits the worker now has; 0 for an unknown peer.
  uint32_t Grant(std::string_view peer, uint32_t credits);
  uint32_t Credits(std::string_view peer) const;
  // It has granted credit since its Hello: it takes work (a worker that
  // never sends Ready does not).
  bool EverReady(std::string_view peer) const;
  int LeaseCount(std::string_view peer) const;
  // Jobs the peer runs at once; leases beyond them are queued there.
  uint32_t Threads(std::string_view peer) const;

  // Known workers that may be leased a job now (a credit, and no solo lease),
  // least recently leased first so that work spreads over the workers.
  std::vector<std::string> WorkersWithCredit() const;
  // The peer holds a suspect's solo lease: it gets nothing more until then.
  bool HoldsSolo(std::string_view peer) const;

  // Records that `peer` was sent (job_id, attempt); spends one credit. The
  // deadline is now + job_deadline_s (also what to tell the board). A
  // suspect's lease is solo. Requires Credits(peer) > 0, no solo lease held
  // by the peer, no live lease of job_id, and for a suspect no other lease
  // held by the peer (aborts otherwise: a broken invariant of the broker, not
  // bad input).
  const Lease& AddLease(std::string_view peer, uint64_t job_id, uint32_t attempt);

  void AddSuspect(uint64_t job_id) { suspects_.insert(job_id); }
  // The job is done, failed or no longer pending: no longer suspect.
  void DropSuspect(uint64_t job_id) { suspects_.erase(job_id); }
  bool IsSuspect(uint64_t job_id) const { return suspects_.count(job_id) != 0; }
  const std::set<uint64_t>& suspects() const { return suspects_; }
  // Suspects not leased now, in id order.
  std::vector<uint64_t> WaitingSuspects() const;
  bool SuspectWaiting() const;
  double NextDeadline() const { return clock_.Now() + options_.job_deadline_s; }

  // A Result or Error for (job_id, attempt) arrived from `peer`.
  LeaseMatch Complete(std::string_view peer, uint64_t job_id, uint32_t attempt);
  // The live lease of `job_id`, if any.
  std::optional<Lease> Find(uint64_t job_id) const;

  // Removes and returns leases whose deadline has passed.
  [[nodiscard]] std::vector<Lease> ExpireLeases();

  struct DeadWorker {
    std::string peer;
    std::string worker;
    double silent_s = 0;
    std::vector<Lease> leases;
    bool established = false;
  };
  // Removes workers silent for more than liveness * heartbeat_interval_s.
  [[nodiscard]] std::vector<DeadWorker> ReapDeadWorkers();

  // Forgets `peer` (Bye, or a send to it failed) and returns its leases,
  // oldest first.
  [[nodiscard]] std::vector<Lease> RemoveWorker(std::string_view peer);

  // Known workers nothing was sent to for heartbeat_interval_s.
  std::vector<std::string> HeartbeatsDue() const;

  std::vector<std::string> Peers() const;
  size_t WorkerCount() const { return workers_.size(); }
  size_t LeaseCount() const { return leases_.size(); }
  const LeaseTableStats& stats() const { return stats_; }

 private:
  struct Worker {
    std::string name;
    std::string claim;  // "host:pid" of its Hello
    int64_t accepted = 0;  // results the board accepted from this connection
    bool trusted = false;  // one of the master's own workers (its token)
    bool established() const { return accepted > 0 || trusted; }
    std::string host;
    uint32_t pid = 0;
    bool drained = false;
    uint32_t capacity = 1;
    uint32_t threads = 1;
    uint32_t credits = 0;
    bool ready = false;  // granted credit since its Hello
    int leases = 0;
    bool solo = false;  // holds a suspect's solo lease
    double last_heard = 0;
    double last_sent = 0;
    double last_leased = 0;
    uint64_t order = 0;  // registration order, breaks ties deterministically
  };

  static std::string Claim(std::string_view host, uint32_t pid);  // "host:pid"
  std::vector<Lease> TakeLeasesOf(std::string_view peer);
  // Removes one lease, keeping its worker's counts.
  std::map<uint64_t, Lease>::iterator Drop(std::map<uint64_t, Lease>::iterator it);

  LeaseTableOptions options_;
  const Clock& clock_;
  std::map<std::string, Worker, std::less<>> workers_;
  std::map<uint64_t, Lease> leases_;  // by job id: at most one live lease per job
  std::set<uint64_t> suspects_;
  // bad results' job ids by worker name (host:pid), and the names barred
  std::map<std::string, std::set<uint64_t>, std::less<>> bad_results_;
  std::set<std::string, std::less<>> barred_;
  std::set<std::string, std::less<>> names_;  // every name given this run
  uint64_t next_order_ = 0;
  uint64_t next_seq_ = 0;
  LeaseTableStats stats_;
};

}  // namespace ercs
