// What each message from a worker does to the leases and the board.
#include "master/broker_impl.h"

namespace ercs {

using broker_internal::Log;
using broker_internal::BoardFailed;

Status Broker::Impl::Handle(const std::string& peer, const wire::Envelope& envelope) {
  using E = wire::Envelope;
  if (envelope.body_case() == E::kHello) return OnHello(peer, envelope.hello());
  const bool known = table_.Known(peer);
  if (known) table_.Heard(peer);
  switch (envelope.body_case()) {
    case E::kResult:
      if (known) return OnResult(peer, envelope.result());
      // only leased work is stored: a peer that never said Hello holds nothing
      ++stats_.results_unknown_peer;
      Offence(peer, "result from a peer that has not said hello; dropped");
      return OkStatus();
    case E::kReady:
      if (known) {
        table_.Grant(peer, envelope.ready().credits());
        return OkStatus();
      }
      break;
    case E::kHeartbeat:
      if (known) return OkStatus();
      break;
    case E::kError:
      return OnError(peer, envelope.error());
    case E::kTimeout:
      if (known) return OnTimeout(peer, envelope.timeout());
      break;
    case E::kBye:
      if (known) return OnBye(peer);
      break;
    case E::kJob:
      Offence(peer, "a worker may not send a job");
      return OkStatus();
    default:
      break;
  }
  // a peer we do not know (never said Hello, or was declared dead): it will
  // notice our silence, reconnect and say Hello again
  Offence(peer, std::string(BodyName(envelope)) + " from a peer that has not said hello");
  return OkStatus();
}

Status Broker::Impl::OnHello(const std::string& peer, const wire::Hello& hello) {
  const bool again = table_.Known(peer);
  // its name is its connection's (two peers claiming one host:pid are two
  // workers); the physics first: a worker with another one is never registered
  const std::string name = table_.NameFor(peer, hello.host(), hello.pid());
  const bool trusted = !options_.local_token.empty() && hello.token() == options_.local_token;
  if (options_.require_local_token && !trusted) {
    return Refuse(peer, name,
                  "this master admits only the workers it started (--local-workers without --bind); bind an "
                  "endpoint to admit others (docs/security.md)");
  }
  if (options_.require_spring_drive && hello.drives() < 1) {
    return Refuse(peer, name,
                  "this sweep uses the spring drive and this worker knows only the servo (it would run the jobs "
                  "with the wrong physics); run a worker built since the drive setting");
  }
  StatusOr<std::string> refusal = board_.AdmitWorker(name, hello.fingerprint());
  if (!refusal.ok()) return BoardFailed(refusal.status());
  if (!refusal->empty()) return Refuse(peer, name, *refusal);
  for (const Lease& lease : table_.Hello(peer, hello.host(), hello.pid(), hello.capacity(), hello.threads())) {
    if (Status s = Release(lease, "worker said hello again", false); !s.ok()) return s;
  }
  if (trusted) {
    table_.Trust(peer);
    board_.OwnWorker(table_.WorkerName(peer));
  } else if (!current_key_.empty()) {
    board_.KeyedWorker(table_.WorkerName(peer), current_key_);
  }
  // the same words as the worker's "connecting" line (threads 0: all of capacity)
  const uint32_t threads = hello.threads() == 0 ? hello.capacity() : std::min(hello.threads(), hello.capacity());
  Log()->info("worker {} {} (capacity {} jobs: {} evaluation thread(s) + {} prefetched, version {}{}{})",
              table_.WorkerName(peer), again ? "re-registered" : "joined", hello.capacity(), threads,
              hello.capacity() - threads,
              hello.version().empty() ? "?" : hello.version(), current_key_.empty() ? "" : ", key ",
              current_key_);
  return OkStatus();
}

Status Broker::Impl::Refuse(const std::string& peer, const std::string& name, const std::string& why) {
  ++stats_.workers_refused;
  const RateLimiter::Decision d = offences_.Check(name, clock_.Now());
  if (d.admit) Log()->error("refused worker {}: {}", name, why);
  (void)Send(peer, EncodeError(0, 0, why));
  (void)Send(peer, EncodeBye());
  for (const Lease& lease : table_.RemoveWorker(peer)) {
    if (Status s = Release(lease, "worker refused", false); !s.ok()) return s;
  }
  return OkStatus();
}

Status Broker::Impl::OnResult(const std::string& peer, const wire::Result& result) {
  ++stats_.results_received;
  const std::string name = table_.WorkerName(peer);
  table_.Answered(peer);
  const LeaseMatch match = table_.Complete(peer, result.job_id(), result.attempt());
  if (Status valid = ValidateResult(result); !valid.ok()) {
    ++stats_.results_rejected;
    Offence(peer, valid.message() + "; not committed");
    // a strike, so that a job that always yields garbage ends quarantined
    if (match != LeaseMatch::kHeld) return OkStatus();
    return BoardFailed(
        board_.ReleaseJob(result.job_id(), result.attempt(), "result rejected: non-finite", Evidence(peer)));
  }
  if (match != LeaseMatch::kHeld) {
    // only leased work is stored: a late answer (its lease expired or was
    // released), a replay or a result for a lease held by another worker
    // is dropped and counted, and never reaches the board or the GA
    ++stats_.results_unheld;
    Unheld(peer, "result for job " + std::to_string(result.job_id()) + " attempt " +
                     std::to_string(result.attempt()) + " it does not hold; dropped");
    return OkStatus();
  }
  // commit first: nothing else happens before the board returns
  ++stats_.results_committed;
  const StatusOr<ResultDisposition> d = board_.CommitResult(JobResultFromWire(result), name);
  if (!d.ok()) return BoardFailed(d.status());
  if (Status s = BarQuarantined(); !s.ok()) return s;
  switch (*d) {
    case ResultDisposition::kAccepted:
      table_.DropSuspect(result.job_id());
      table_.Accepted(peer);
      break;
    case ResultDisposition::kDuplicate:
      table_.DropSuspect(result.job_id());
      Log()->info("result for job {} attempt {} from {} is a duplicate", result.job_id(),
                  result.attempt(), name);
      break;
    case ResultDisposition::kUnknown:
      Offence(peer, "result for unknown job " + std::to_string(result.job_id()));
      break;
    case ResultDisposition::kRejected:
      return OnRejected(peer, result, match == LeaseMatch::kHeld);
  }
  return OkStatus();
}

Status Broker::Impl::OnRejected(const std::string& peer, const wire::Result& result, bool held) {
  ++stats_.results_implausible;
  const std::string name = table_.WorkerName(peer);
  const std::string why = board_.LastRejection();
  Offence(peer, "result for job " + std::to_string(result.job_id()) + " attempt " +
                    std::to_string(result.attempt()) + " rejected by the board" + (why.empty() ? "" : ": " + why) +
                    "; not committed");
  if (held) {
    if (Status s = Release(Lease{result.job_id(), result.attempt(), peer, name}, "result rejected by the board",
                           Evidence(peer));
        !s.ok()) {
      return s;
    }
  }
  if (!table_.Known(peer) || !table_.BadResult(peer, result.job_id())) return OkStatus();
  ++stats_.workers_barred;
  last_bar_why_ = why.empty() ? "results rejected by the board" : why;
  std::vector<Lease> leases = table_.TakeLeases(peer);
  Log()->error("worker {} is barred for the rest of this run: {} of its results were outside what their tasks can "
               "produce (last: {}); {} lease(s) it held go to other workers",
               name, kBadResultsToBar, why.empty() ? "rejected by the board" : why, leases.size());
  if (Status s = BoardFailed(board_.RecordWorkerEvent("worker_barred", name + ": " + why)); !s.ok()) return s;
  for (const Lease& lease : leases) {
    if (Status s = Release(lease, "its worker was barred for bad results", false); !s.ok()) return s;
  }
  return OkStatus();
}

Status Broker::Impl::BarQuarantined() {
  for (const std::string& name : board_.TakeQuarantinedWorkers()) {
    if (!table_.Bar(name)) continue;
    ++stats_.workers_quarantined;
    last_bar_why_ = "quarantined by verification";
    for (const std::string& peer : table_.Peers()) {
      if (table_.WorkerName(peer) != name) continue;
      std::vector<Lease> leases = table_.TakeLeases(peer);
      Log()->error("worker {} is barred for the rest of this run: quarantined by verification; {} lease(s) it "
                   "held go to other workers",
                   name, leases.size());
      for (const Lease& lease : leases) {
        if (Status s = Release(lease, "its worker was quarantined by verification", false); !s.ok()) return s;
      }
    }
  }
  return OkStatus();
}

Status Broker::Impl::OnTimeout(const std::string& peer, const wire::Timeout& timeout) {
  const std::optional<Lease> lease = table_.Find(timeout.job_id());
  if (!lease || lease->peer != peer || lease->attempt != timeout.attempt()) {
    Offence(peer, "timeout for job " + std::to_string(timeout.job_id()) + " attempt " +
                      std::to_string(timeout.attempt()) + " it does not hold");
    return OkStatus();
  }
  ++stats_.timeouts_received;
  const std::string name = table_.WorkerName(peer);
  char why[160];
  std::snprintf(why, sizeof why, "evaluation timed out after %.1f s (limit %.1f s) on %s", timeout.elapsed_s(),
                timeout.limit_s(), name.c_str());
  Log()->warn("job {} attempt {}: {}", timeout.job_id(), timeout.attempt(), why);
  return ReleaseOfDead(table_.TakeLeases(peer), why, Evidence(peer));
}

Status Broker::Impl::OnError(const std::string& peer, const wire::Error& error) {
  ++stats_.errors_received;
  const std::string name = table_.WorkerName(peer);
  if (error.job_id() == 0) {
    Log()->warn("error from {}: {}", name, error.message());
    return OkStatus();
  }
  table_.Answered(peer);
  // only the holder of a lease may fail its job: a stray Error cannot
  // quarantine work somebody else is doing
  if (table_.Complete(peer, error.job_id(), error.attempt()) != LeaseMatch::kHeld) {
    Offence(peer, "error for job " + std::to_string(error.job_id()) + " attempt " +
                      std::to_string(error.attempt()) + " it does not hold: " + error.message());
    return OkStatus();
  }
  Log()->warn("worker {} cannot run job {} attempt {}: {}", name, error.job_id(), error.attempt(),
              error.message());
  table_.DropSuspect(error.job_id());
  if (!Evidence(peer)) {
    // a worker with no record may not quarantine a job: it goes to another
    return Release(Lease{error.job_id(), error.attempt(), peer, name},
                   "worker with no accepted result cannot run it: " + error.message(), false);
  }
  return BoardFailed(board_.FailJob(error.job_id(), error.attempt(), error.message()));
}

Status Broker::Impl::OnBye(const std::string& peer) {
  ++stats_.workers_left;
  Log()->info("worker {} said bye", table_.WorkerName(peer));
  for (const Lease& lease : table_.RemoveWorker(peer)) {
    if (Status s = Release(lease, "worker left", false); !s.ok()) return s;
  }
  return OkStatus();
}

}  // namespace ercs
