#include "common/check.h"
#include "master/lease_table.h"

#include <algorithm>
#include <cstdlib>
#include <tuple>

namespace ercs {

namespace {

std::string Hex(std::string_view bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out;
  out.reserve(2 * bytes.size());
  for (unsigned char c : bytes) {
    out.push_back(kDigits[c >> 4]);
    out.push_back(kDigits[c & 15]);
  }
  return out;
}

}  // namespace

LeaseTable::LeaseTable(const LeaseTableOptions& options, const Clock& clock)
    : options_(options), clock_(clock) {}

std::vector<Lease> LeaseTable::Hello(std::string_view peer, std::string_view host, uint32_t pid,
                                     uint32_t capacity, uint32_t threads) {
  // a second Hello on the same connection means the worker lost its state
  std::vector<Lease> old = TakeLeasesOf(peer);
  const double now = clock_.Now();
  // the name the board knows it by (NameFor); a re-Hello on the same
  // connection keeps its name and its record
  const std::string claim = Claim(host, pid);
  auto known = workers_.find(peer);
  const bool same = known != workers_.end() && known->second.claim == claim;
  const std::string name = NameFor(peer, host, pid);
  Worker& w = workers_[std::string(peer)];
  if (!same) {
    w.claim = claim;
    w.name = name;
    names_.insert(name);
    w.accepted = 0;
    w.trusted = false;
  }
  w.capacity = std::clamp<uint32_t>(capacity, 1, options_.max_capacity);
  w.threads = threads == 0 ? w.capacity : std::min(threads, w.capacity);
  w.credits = 0;
  w.ready = false;
  w.leases = 0;
  w.solo = false;
  w.host = std::string(host);
  w.pid = pid;
  w.drained = false;
  w.last_heard = now;
  w.last_sent = now;
  w.last_leased = 0;
  w.order = next_order_++;
  ++stats_.workers_joined;
  return old;
}

bool LeaseTable::Known(std::string_view peer) const { return workers_.find(peer) != workers_.end(); }

std::string LeaseTable::Claim(std::string_view host, uint32_t pid) {
  return std::string(host.empty() ? "unknown" : host) + ":" + std::to_string(pid);
}

// Its host:pid, made unique over the run, so that two connections claiming
// one host:pid are two workers.
std::string LeaseTable::NameFor(std::string_view peer, std::string_view host, uint32_t pid) const {
  const std::string claim = Claim(host, pid);
  auto known = workers_.find(peer);
  if (known != workers_.end() && known->second.claim == claim) return known->second.name;
  std::string name = claim;
  for (int k = 2; names_.count(name) != 0; ++k) name = claim + "#" + std::to_string(k);
  return name;
}

void LeaseTable::Accepted(std::string_view peer) {
  auto it = workers_.find(peer);
  if (it != workers_.end()) ++it->second.accepted;
}

void LeaseTable::Trust(std::string_view peer) {
  auto it = workers_.find(peer);
  if (it != workers_.end()) it->second.trusted = true;
}

bool LeaseTable::Established(std::string_view peer) const {
  auto it = workers_.find(peer);
  return it != workers_.end() && it->second.established();
}

int64_t LeaseTable::AcceptedCount(std::string_view peer) const {
  auto it = workers_.find(peer);
  return it == workers_.end() ? 0 : it->second.accepted;
}

bool LeaseTable::Trusted(std::string_view peer) const {
  auto it = workers_.find(peer);
  return it != workers_.end() && it->second.trusted;
}

std::string LeaseTable::Host(std::string_view peer) const {
  auto it = workers_.find(peer);
  return it == workers_.end() ? std::string() : it->second.host;
}

uint32_t LeaseTable::Pid(std::string_view peer) const {
  auto it = workers_.find(peer);
  return it == workers_.end() ? 0 : it->second.pid;
}

bool LeaseTable::Drain(std::string_view peer) {
  auto it = workers_.find(peer);
  if (it == workers_.end() || it->second.drained) return false;
  it->second.drained = true;
  return true;
}

bool LeaseTable::Drained(std::string_view peer) const {
  auto it = workers_.find(peer);
  return it != workers_.end() && it->second.drained;
}

void LeaseTable::Answered(std::string_view peer) {
  auto it = workers_.find(peer);
  if (it != workers_.end()) it->second.drained = false;
}

bool LeaseTable::BadResult(std::string_view peer, uint64_t job_id) {
  const std::string name = WorkerName(peer);
  if (barred_.count(name) != 0) return false;
  std::set<uint64_t>& jobs = bad_results_[name];
  jobs.insert(job_id);
  if (static_cast<int>(jobs.size()) < kBadResultsToBar) return false;
  barred_.insert(name);
  return true;
}

bool LeaseTable::Bar(std::string_view name) { return barred_.insert(std::string(name)).second; }

bool LeaseTable::Barred(std::string_view peer) const { return barred_.count(WorkerName(peer)) != 0; }

std::vector<Lease> LeaseTable::TakeLeases(std::string_view peer) {
  std::vector<Lease> leases = TakeLeasesOf(peer);
  std::sort(leases.begin(), leases.end(), [](const Lease& a, const Lease& b) { return a.seq < b.seq; });
  return leases;
}

std::string LeaseTable::WorkerName(std::string_view peer) const {
  auto it = workers_.find(peer);
  if (it != workers_.end()) return it->second.name;
  // hostile peers can choose long identities: keep log lines short
  if (peer.size() > 8) return "unknown:" + Hex(peer.substr(0, 8)) + "...";
  return "unknown:" + Hex(peer);
}

void LeaseTable::Heard(std::string_view peer) {
  auto it = workers_.find(peer);
  if (it != workers_.end()) it->second.last_heard = clock_.Now();
}

void LeaseTable::Sent(std::string_view peer) {
  auto it = workers_.find(peer);
  if (it != workers_.end()) it->second.last_sent = clock_.Now();
}

uint32_t LeaseTable::Grant(std::string_view peer, uint32_t credits) {
  auto it = workers_.find(peer);
  if (it == workers_.end()) return 0;
  Worker& w = it->second;
  if (credits > 0) w.ready = true;
  const uint64_t room = w.capacity - std::min<uint64_t>(w.capacity, w.leases);
  w.credits = static_cast<uint32_t>(std::min<uint64_t>(uint64_t{w.credits} + credits, room));
  return w.credits;
}

bool LeaseTable::EverReady(std::string_view peer) const {
  auto it = workers_.find(peer);
  return it != workers_.end() && it->second.ready;
}

uint32_t LeaseTable::Credits(std::string_view peer) const {
  auto it = workers_.find(peer);
  return it == workers_.end() ? 0 : it->second.credits;
}

int LeaseTable::LeaseCount(std::string_view peer) const {
  auto it = workers_.find(peer);
  return it == workers_.end() ? 0 : it->second.leases;
}

uint32_t LeaseTable::Threads(std::string_view peer) const {
  auto it = workers_.find(peer);
  return it == workers_.end() ? 0 : it->second.threads;
}

std::vector<std::string> LeaseTable::WorkersWithCredit() const {
  std::vector<std::pair<std::tuple<double, uint64_t>, std::string>> ready;
  for (const auto& [peer, w] : workers_) {
    if (w.credits > 0 && !w.solo) ready.push_back({{w.last_leased, w.order}, peer});
  }
  std::sort(ready.begin(), ready.end());
  std::vector<std::string> out;
  out.reserve(ready.size());
  for (auto& r : ready) out.push_back(std::move(r.second));
  return out;
}

bool LeaseTable::HoldsSolo(std::string_view peer) const {
  auto it = workers_.find(peer);
  return it != workers_.end() && it->second.solo;
}

const Lease& LeaseTable::AddLease(std::string_view peer, uint64_t job_id, uint32_t attempt) {
  auto it = workers_.find(peer);
  ERCS_CHECK_MSG(it != workers_.end(), "lease to an unknown worker");
  ERCS_CHECK_MSG(it->second.credits > 0, "lease to a worker without credit");
  ERCS_CHECK_MSG(!it->second.solo, "lease to a worker running a suspect alone");
  ERCS_CHECK_MSG(leases_.count(job_id) == 0, "job leased twice");
  Worker& w = it->second;
  const bool solo = IsSuspect(job_id);
  ERCS_CHECK_MSG(!solo || w.leases == 0, "suspect leased to a worker holding other jobs");
  --w.credits;
  ++w.leases;
  w.solo = solo;
  w.last_leased = clock_.Now();
  ++stats_.leases_granted;
  Lease lease{job_id, attempt, std::string(peer), w.name, NextDeadline(), next_seq_++, solo};
  return leases_.emplace(job_id, std::move(lease)).first->second;
}

bool LeaseTable::SuspectWaiting() const {
  for (uint64_t job : suspects_) {
    if (leases_.count(job) == 0) return true;
  }
  return false;
}

std::vector<uint64_t> LeaseTable::WaitingSuspects() const {
  std::vector<uint64_t> waiting;
  for (uint64_t job : suspects_) {
    if (leases_.count(job) == 0) waiting.push_back(job);
  }
  return waiting;
}

LeaseMatch LeaseTable::Complete(std::string_view peer, uint64_t job_id, uint32_t attempt) {
  auto it = leases_.find(job_id);
  if (it == leases_.end()) return LeaseMatch::kNotLeased;
  if (it->second.peer != peer || it->second.attempt != attempt) return LeaseMatch::kHeldByOther;
  Drop(it);
  return LeaseMatch::kHeld;
}

std::optional<Lease> LeaseTable::Find(uint64_t job_id) const {
  auto it = leases_.find(job_id);
  if (it == leases_.end()) return std::nullopt;
  return it->second;
}

std::vector<Lease> LeaseTable::ExpireLeases() {
  const double now = clock_.Now();
  std::vector<Lease> expired;
  for (auto it = leases_.begin(); it != leases_.end();) {
    if (it->second.deadline <= now) {
      expired.push_back(it->second);
      it = Drop(it);
    } else {
      ++it;
    }
  }
  stats_.leases_expired += static_cast<int64_t>(expired.size());
  return expired;
}

std::vector<LeaseTable::DeadWorker> LeaseTable::ReapDeadWorkers() {
  const double now = clock_.Now();
  const double limit = options_.liveness * options_.heartbeat_interval_s;
  std::vector<std::string> dead_peers;
  for (const auto& [peer, w] : workers_) {
    if (now - w.last_heard > limit) dead_peers.push_back(peer);
  }
  std::vector<DeadWorker> dead;
  for (const std::string& peer : dead_peers) {
    const Worker& w = workers_.find(peer)->second;
    DeadWorker d{peer, w.name, now - w.last_heard, {}, w.established()};
    d.leases = RemoveWorker(peer);
    dead.push_back(std::move(d));
  }
  stats_.workers_dead += static_cast<int64_t>(dead.size());
  return dead;
}

std::vector<Lease> LeaseTable::RemoveWorker(std::string_view peer) {
  std::vector<Lease> leases = TakeLeasesOf(peer);
  std::sort(leases.begin(), leases.end(), [](const Lease& a, const Lease& b) { return a.seq < b.seq; });
  if (auto it = workers_.find(peer); it != workers_.end()) workers_.erase(it);
  return leases;
}

std::vector<std::string> LeaseTable::HeartbeatsDue() const {
  const double now = clock_.Now();
  std::vector<std::string> due;
  for (const auto& [peer, w] : workers_) {
    if (now - w.last_sent >= options_.heartbeat_interval_s) due.push_back(peer);
  }
  return due;
}

std::vector<std::string> LeaseTable::Peers() const {
  std::vector<std::string> out;
  for (const auto& [peer, w] : workers_) out.push_back(peer);
  return out;
}

std::vector<Lease> LeaseTable::TakeLeasesOf(std::string_view peer) {
  std::vector<Lease> taken;
  for (auto it = leases_.begin(); it != leases_.end();) {
    if (it->second.peer == peer) {
      taken.push_back(std::move(it->second));
      it = leases_.erase(it);
    } else {
      ++it;
    }
  }
  auto w = workers_.find(peer);
  if (w != workers_.end()) {
    w->second.leases = 0;
    w->second.solo = false;
  }
  return taken;
}

std::map<uint64_t, Lease>::iterator LeaseTable::Drop(std::map<uint64_t, Lease>::iterator it) {
  auto w = workers_.find(it->second.peer);
  if (w != workers_.end()) {
    --w->second.leases;
    if (it->second.solo) w->second.solo = false;
  }
  return leases_.erase(it);
}

}  // namespace ercs
