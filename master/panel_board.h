// PanelBoard: the JobBoard of `ercs-master panel` (issue 15). Every finished
// experiment's champion is evaluated on M held-out scenarios (draws disjoint
// from training, common/perturbation.h DrawPanelScenario) and once nominally,
// on its own task or on every task of the sweep. The jobs are stored in the
// ledger before any is leased (one per champion, task and scenario; a rerun
// finds them), so a panel killed at any point resumes with nothing evaluated
// twice, and its results do not depend on which worker ran what.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <unordered_map>

#include "common/perturbation.h"
#include "common/sweep_config.h"
#include "db/ledger.h"
#include "master/job_board.h"

namespace ercs {

struct PanelOptions {
  std::string sweep;         // empty: the ledger's only sweep
  int scenarios = 20;        // M
  bool all_tasks = false;    // --tasks all
  uint64_t seed = 0x50414e454cULL;  // the panel's draws ("PANEL"); the same for every sweep by default
  std::string perturbation_file;    // a sweep file whose [perturbation] ranges to use; empty: the sweep's
  std::string perturbation_text;    // its text (read by the caller)
};

class PanelBoard final : public JobBoard {
 public:
  // Refuses (InvalidArgument/NotFound, nothing written) a ledger without the
  // sweep, without a finished experiment, or without perturbation ranges.
  static StatusOr<std::unique_ptr<PanelBoard>> Open(Ledger& ledger, const PanelOptions& options);

  StatusOr<std::optional<Job>> LeaseJob(std::string_view worker, double lease_deadline,
                                        const JobChoice& choice) override;
  StatusOr<ResultDisposition> CommitResult(const JobResult& result, std::string_view worker) override;
  Status ReleaseJob(uint64_t job_id, uint32_t attempt, std::string_view reason, bool worker_died) override;
  Status FailJob(uint64_t job_id, uint32_t attempt, std::string_view message) override;
  Status BeginBatch() override { return ledger_.BeginBatch(); }
  Status CommitBatch() override { return ledger_.CommitBatch(); }
  StatusOr<std::string> AdmitWorker(std::string_view worker, std::string_view fingerprint) override;
  std::string LastRejection() const override { return last_rejection_; }
  bool Finished() const override { return resolved_ == static_cast<int64_t>(jobs_.size()); }
  void Tick(double now) override;
  // under the panel's sweep: the dashboard shows a panel's workers with the sweep's
  Status RecordWorkers(const std::vector<WorkerSighting>& workers) override;

  const PanelRecord& panel() const { return panel_; }
  int64_t jobs() const { return static_cast<int64_t>(jobs_.size()); }
  int64_t resolved() const { return resolved_; }
  int64_t evaluations() const { return evaluations_; }
  const std::string& sweep_name() const { return sweep_.name; }
  Status MarkFinished() { return ledger_.MarkPanelFinished(panel_.id); }

 private:
  struct JobInfo {
    JobRecord record;
    std::optional<ScenarioDraw> draw;
  };
  explicit PanelBoard(Ledger& ledger) : ledger_(ledger) {}
  Status Load(const PanelOptions& options);
  Status CreateJobs(const std::vector<ExperimentRecord>& experiments);
  Job MakeJob(const JobInfo& info) const;
  void Resolve() { ++resolved_; }

  Ledger& ledger_;
  SweepRecord sweep_;
  SweepConfig config_;
  PerturbationSettings ranges_;
  PanelRecord panel_;
  std::vector<ExperimentRecord> experiments_;
  std::unordered_map<int64_t, JobInfo> jobs_;
  std::deque<int64_t> pending_;
  int64_t resolved_ = 0;
  int64_t evaluations_ = 0;
  std::string last_rejection_;
  double last_progress_ = 0;
};

}  // namespace ercs
