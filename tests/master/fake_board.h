// An in-memory JobBoard for broker tests: a fixed set of jobs, the JobBoard
// rules of PROTOCOL.md (re-lease after release, quarantine after 3 worker
// deaths, duplicates), and a record of every call.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/job.h"
#include "master/job_board.h"

namespace ercs::testing {

class FakeBoard : public JobBoard {
 public:
  struct Commit {
    JobResult result;
    std::string worker;
    ResultDisposition disposition;
  };
  struct Release {
    uint64_t job_id;
    uint32_t attempt;
    std::string reason;
    bool worker_died;
  };
  struct Leased {
    uint64_t job_id;
    uint32_t attempt;
    std::string worker;
    double deadline;
  };

  // Adds a job; job.fault = `fault` for attempts 1..fault_until_attempt.
  void Add(Job job, uint32_t fault_until_attempt = 0, std::string fault = "") {
    const uint64_t id = job.id;
    jobs_[id] = State{std::move(job), 0, 0, false, false, fault_until_attempt, std::move(fault)};
    pending_.push_back(id);
  }

  StatusOr<std::optional<Job>> LeaseJob(std::string_view worker, double lease_deadline,
                                        const JobChoice& choice) override {
    auto it = pending_.begin();
    while (it != pending_.end() && !Eligible(*it, choice)) ++it;
    if (it == pending_.end()) return std::optional<Job>();
    const uint64_t id = *it;
    pending_.erase(it);
    State& s = jobs_.at(id);
    Job job = s.job;
    job.attempt = ++s.attempts;
    if (s.attempts <= s.fault_until_attempt) job.fault = s.fault;
    leases.push_back({id, job.attempt, std::string(worker), lease_deadline});
    return std::optional<Job>(std::move(job));
  }

  StatusOr<ResultDisposition> CommitResult(const JobResult& result, std::string_view worker) override {
    ResultDisposition d;
    auto it = jobs_.find(result.job_id);
    if (it == jobs_.end()) {
      d = ResultDisposition::kUnknown;
    } else if (it->second.done) {
      d = ResultDisposition::kDuplicate;
    } else {
      d = ResultDisposition::kAccepted;
      it->second.done = true;
      RemovePending(result.job_id);
    }
    commits.push_back({result, std::string(worker), d});
    return d;
  }

  Status ReleaseJob(uint64_t job_id, uint32_t attempt, std::string_view reason, bool worker_died) override {
    releases.push_back({job_id, attempt, std::string(reason), worker_died});
    auto it = jobs_.find(job_id);
    if (it == jobs_.end() || it->second.done || it->second.quarantined) return OkStatus();
    if (worker_died && ++it->second.deaths >= 3) {
      it->second.quarantined = true;
      return OkStatus();
    }
    pending_.push_back(job_id);
    return OkStatus();
  }

  Status FailJob(uint64_t job_id, uint32_t attempt, std::string_view message) override {
    fails.push_back({job_id, attempt, std::string(message), false});
    auto it = jobs_.find(job_id);
    if (it != jobs_.end()) it->second.quarantined = true;
    return OkStatus();
  }

  bool Finished() const override { return finish_when_done && Done(); }
  void Tick(double) override { ++ticks; }

  // Every job is done or quarantined.
  bool Done() const {
    for (const auto& [id, s] : jobs_) {
      if (!s.done && !s.quarantined) return false;
    }
    return true;
  }
  bool IsDone(uint64_t id) const { return jobs_.at(id).done; }
  bool IsQuarantined(uint64_t id) const { return jobs_.at(id).quarantined; }
  int Accepted() const {
    int n = 0;
    for (const Commit& c : commits) n += c.disposition == ResultDisposition::kAccepted;
    return n;
  }

  std::vector<Commit> commits;
  std::vector<Release> releases;
  std::vector<Release> fails;
  std::vector<Leased> leases;
  int ticks = 0;
  bool finish_when_done = false;

 private:
  struct State {
    Job job;
    uint32_t attempts;
    int deaths;
    bool done;
    bool quarantined;
    uint32_t fault_until_attempt;
    std::string fault;
  };
  static bool Eligible(uint64_t id, const JobChoice& choice) {
    if (choice.only) return id == *choice.only;
    return choice.skip == nullptr || choice.skip->count(id) == 0;
  }
  void RemovePending(uint64_t id) {
    for (auto it = pending_.begin(); it != pending_.end();) {
      it = *it == id ? pending_.erase(it) : std::next(it);
    }
  }
  std::map<uint64_t, State> jobs_;
  std::deque<uint64_t> pending_;
};

}  // namespace ercs::testing
