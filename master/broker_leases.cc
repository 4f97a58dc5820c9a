// Leases, liveness, sending, and the record of the workers.
#include "master/broker_impl.h"

namespace ercs {

using broker_internal::Log;
using broker_internal::SendOutcome;
using broker_internal::BoardFailed;

Status Broker::Impl::Housekeeping() {
  const double now = clock_.Now();
  if (Status s = ExpireLeases(); !s.ok()) return s;
  for (const LeaseTable::DeadWorker& dead : table_.ReapDeadWorkers()) {
    ++stats_.workers_lost;
    Log()->warn("worker {} silent for {:.1f} s: dead, releasing {} lease(s)", dead.worker,
                dead.silent_s, dead.leases.size());
    if (Status s = ReleaseOfDead(dead.leases, "worker silent (dead)", dead.established); !s.ok()) return s;
  }
  // the board gives up on what no present worker may do (verification
  // with one worker)
  std::vector<std::string> present;
  for (const std::string& peer : table_.Peers()) {
    // a drained worker has not answered its last lease, and one that never
    // sent Ready takes no work: either may never
    if (!table_.Barred(peer) && !table_.Drained(peer) && table_.EverReady(peer)) {
      present.push_back(table_.WorkerName(peer));
    }
  }
  if (Status s = BoardFailed(board_.WorkersPresent(present, now)); !s.ok()) return s;
  NoWorkerHint(present.empty(), now);
  const bool tick = now - last_tick_ >= 1.0;
  // the dashboard's workers: each second, and at once when one joins or goes
  if (tick || table_.WorkerCount() != recorded_workers_ || table_.stats().workers_joined != recorded_joins_) {
    recorded_workers_ = table_.WorkerCount();
    recorded_joins_ = table_.stats().workers_joined;
    if (Status s = BoardFailed(board_.RecordWorkers(Sightings())); !s.ok()) return s;
  }
  if (tick) {
    last_tick_ = now;
    offences_.Prune(now);
    board_.Tick(now);
  }
  return OkStatus();
}

std::vector<JobBoard::WorkerSighting> Broker::Impl::Sightings() const {
  std::vector<JobBoard::WorkerSighting> out;
  for (const std::string& peer : table_.Peers()) {
    JobBoard::WorkerSighting w;
    w.name = table_.WorkerName(peer);
    w.own = table_.Trusted(peer);
    w.state = table_.Barred(peer)        ? "barred"
              : table_.Drained(peer)     ? "drained"
              : table_.EverReady(peer)   ? "ready"
                                         : "waiting";
    w.threads = static_cast<int>(table_.Threads(peer));
    w.leases = table_.LeaseCount(peer);
    w.results = table_.AcceptedCount(peer);
    out.push_back(std::move(w));
  }
  return out;
}

void Broker::Impl::NoWorkerHint(bool none, double now) {
  if (!none) {
    no_worker_since_ = -1;
    no_worker_hinted_ = -1;
    return;
  }
  if (no_worker_since_ < 0) no_worker_since_ = now;
  if (now - no_worker_since_ < kNoWorkerHintS || board_.Finished()) return;
  const std::vector<std::string> peers = table_.Peers();
  if (peers.empty()) {
    if (no_worker_hinted_ >= 0) return;
    no_worker_hinted_ = now;
    ++stats_.no_worker_hints;
    Log()->warn("no worker for {:.0f} s: start one with `ercs-worker serve --connect {}` (on another host, the "
                "master's address for the host part), or run the master with --local-workers N",
                now - no_worker_since_, endpoint_);
    return;
  }
  if (no_worker_hinted_ >= 0 && now - no_worker_hinted_ < kNoUsableWorkerRepeatS) return;
  no_worker_hinted_ = now;
  ++stats_.no_worker_hints;
  int barred = 0, drained = 0, unready = 0;
  for (const std::string& peer : peers) {
    if (table_.Barred(peer)) ++barred;
    else if (table_.Drained(peer)) ++drained;
    else if (!table_.EverReady(peer)) ++unready;
  }
  Log()->error("no usable worker for {:.0f} s: {} connected, {} barred{}, {} drained (a lease past its deadline, "
               "no answer since), {} never ready; the sweep cannot progress until a worker that can run its jobs "
               "connects (ercs-query stats)",
               now - no_worker_since_, peers.size(), barred,
               last_bar_why_.empty() ? "" : " (last for: " + last_bar_why_ + ")", drained, unready);
}

Status Broker::Impl::ExpireLeases() {
  std::vector<Lease> expired = table_.ExpireLeases();
  std::vector<std::string> peers;  // in the order of their first expired lease
  for (const Lease& lease : expired) {
    if (std::find(peers.begin(), peers.end(), lease.peer) == peers.end()) peers.push_back(lease.peer);
  }
  for (const std::string& peer : peers) {
    std::vector<Lease> leases;
    for (const Lease& lease : expired) {
      if (lease.peer != peer) continue;
      Log()->warn("lease of job {} attempt {} on {} passed its deadline ({} s); releasing", lease.job_id,
                  lease.attempt, lease.worker, options_.job_deadline_s);
      leases.push_back(lease);
    }
    const bool evidence = Evidence(peer);
    if (table_.Known(peer)) {
      for (Lease& rest : table_.TakeLeases(peer)) leases.push_back(std::move(rest));
      if (Status s = Drained(peer, leases.size()); !s.ok()) return s;
    }
    std::sort(leases.begin(), leases.end(), [](const Lease& a, const Lease& b) { return a.seq < b.seq; });
    if (Status s = ReleaseOfDead(leases, "lease deadline passed", evidence); !s.ok()) return s;
  }
  return OkStatus();
}

Status Broker::Impl::Drained(const std::string& peer, size_t leases) {
  const std::string name = table_.WorkerName(peer);
  if (table_.Drain(peer)) {
    ++stats_.workers_drained;
    Log()->warn("worker {} let a lease pass its deadline ({} lease(s) released); it gets no new job until it "
                "answers (a result, an error or a fresh hello)",
                name, leases);
    if (Status s = BoardFailed(board_.RecordWorkerEvent("worker_drained", name)); !s.ok()) return s;
  }
  if (options_.on_hung_worker) options_.on_hung_worker(table_.Host(peer), table_.Pid(peer));
  return OkStatus();
}

Status Broker::Impl::LeaseJobs(std::vector<Outgoing>& outgoing) {
  StatusOr<std::vector<PlannedLease>> planned = LeasePlanner(table_, board_).Plan();
  if (!planned.ok()) return planned.status();
  for (PlannedLease& p : *planned) {
    wire::Envelope envelope;
    *envelope.mutable_job() = JobToWire(p.job);
    outgoing.push_back(Outgoing{std::move(p.peer), p.lease, EncodeEnvelope(std::move(envelope))});
  }
  return OkStatus();
}

Status Broker::Impl::SendJobs(const std::vector<Outgoing>& outgoing) {
  for (const Outgoing& out : outgoing) {
    // a peer found unreachable earlier in this loop had its leases released
    if (!table_.Known(out.peer)) continue;
    const SendOutcome sent = Send(out.peer, out.payload);
    if (sent == SendOutcome::kSent) {
      ++stats_.jobs_sent;
      continue;
    }
    (void)table_.Complete(out.peer, out.lease.job_id, out.lease.attempt);
    if (Status s = Release(out.lease, "job could not be sent", false); !s.ok()) return s;
    if (sent == SendOutcome::kUnreachable) {
      if (Status s = Lost(out.peer, "unreachable"); !s.ok()) return s;
    }
  }
  return OkStatus();
}

Status Broker::Impl::SendHeartbeats() {
  for (const std::string& peer : table_.HeartbeatsDue()) {
    if (Send(peer, EncodeHeartbeat()) != SendOutcome::kUnreachable) continue;
    if (Status s = Lost(peer, "unreachable"); !s.ok()) return s;
  }
  return OkStatus();
}

Status Broker::Impl::Lost(const std::string& peer, std::string_view why) {
  ++stats_.workers_lost;
  const std::string name = table_.WorkerName(peer);
  const bool evidence = Evidence(peer);
  std::vector<Lease> leases = table_.RemoveWorker(peer);
  Log()->warn("worker {} {}: gone, releasing {} lease(s)", name, why, leases.size());
  return ReleaseOfDead(leases, "worker disconnected", evidence);
}

SendOutcome Broker::Impl::Send(const std::string& peer, const std::string& payload) {
  try {
    if (!RetryOnSignal([&] {
          return socket_.send(zmq::buffer(peer), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
        })) {
      return SendOutcome::kWouldBlock;
    }
    // once the routing frame is accepted the rest of the message goes too
    (void)RetryOnSignal([&] { return socket_.send(zmq::buffer(payload), zmq::send_flags::dontwait); });
  } catch (const zmq::error_t& e) {
    if (e.num() == EHOSTUNREACH) return SendOutcome::kUnreachable;
    throw;
  }
  table_.Sent(peer);
  return SendOutcome::kSent;
}

Status Broker::Impl::ReleaseOfDead(const std::vector<Lease>& leases, std::string_view why, bool evidence) {
  if (!evidence) {
    if (!leases.empty()) ++stats_.strikes_withheld;
    const std::string reason = std::string(why) + "; a worker with no accepted result: no strike";
    for (const Lease& lease : leases) {
      if (Status s = Release(lease, reason, false); !s.ok()) return s;
    }
    return OkStatus();
  }
  if (leases.size() == 1) return Release(leases[0], why, true);
  const std::string reason =
      std::string(why) + "; it held " + std::to_string(leases.size()) + " jobs: no strike, each runs alone next";
  for (const Lease& lease : leases) {
    table_.AddSuspect(lease.job_id);
    if (Status s = Release(lease, reason, false); !s.ok()) return s;
  }
  return OkStatus();
}

Status Broker::Impl::Release(const Lease& lease, std::string_view reason, bool died) {
  return BoardFailed(board_.ReleaseJob(lease.job_id, lease.attempt, reason, died));
}

void Broker::Impl::SafeRelease(const Lease& lease, std::string_view reason, bool died) {
  if (Status s = board_.ReleaseJob(lease.job_id, lease.attempt, reason, died); !s.ok()) {
    Log()->error("releasing job {}: {}", lease.job_id, s.message());
  }
}

void Broker::Impl::Unheld(const std::string& peer, std::string_view what) {
  LogLimited(peer, spdlog::level::info, table_.WorkerName(peer) + ": " + std::string(what));
}

void Broker::Impl::Offence(const std::string& peer, std::string_view what) {
  ++stats_.bad_messages;
  LogLimited(peer, spdlog::level::warn, "bad message from " + table_.WorkerName(peer) + ": " + std::string(what));
}

void Broker::Impl::LogLimited(const std::string& peer, spdlog::level::level_enum level, const std::string& line) {
  const RateLimiter::Decision d = offences_.Check(table_.WorkerName(peer), clock_.Now());
  if (!d.admit) return;
  if (d.suppressed_before > 0) {
    Log()->log(level, "{} ({} similar suppressed)", line, d.suppressed_before);
  } else {
    Log()->log(level, "{}", line);
  }
}

}  // namespace ercs
