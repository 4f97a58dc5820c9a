// The held-out panel's statistics of a sweep (issue 15), computed once for
// `ercs-query robustness` and for the report's Robustness section: per
// (experiment, task) of the newest panel, the champion's nominal score and
// the summary of its held-out scenarios (common/perturbation.h
// SummarizeScenarios). Reads the ledger only; not thread-safe (one Ledger).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/perturbation.h"
#include "common/status.h"
#include "db/ledger.h"

namespace ercs {

struct RobustnessRow {
  int experiment = 0;
  std::string morphology;
  int trained_task = 0;
  int task = 0;                   // the task scored
  std::optional<double> nominal;  // the champion unperturbed on `task`; empty until evaluated
  ScenarioSummary summary;        // over the held-out scenarios evaluated so far
  int worst_scenario = -1;        // the scenario of `summary.worst` (lowest index among ties); -1: none yet
};

struct SweepRobustness {
  std::optional<PanelRecord> panel;  // the newest panel; empty: none
  std::vector<RobustnessRow> rows;   // by (experiment, task)
  int training_results = 0;          // per-scenario training results (a sweep trained on K > 0 scenarios)
};

// Errors: reading the ledger.
StatusOr<SweepRobustness> LoadRobustness(Ledger& ledger, const SweepRecord& sweep);

}  // namespace ercs
