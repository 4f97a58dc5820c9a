#include "db/robustness.h"

#include <map>
#include <utility>

namespace ercs {

StatusOr<SweepRobustness> LoadRobustness(Ledger& ledger, const SweepRecord& sweep) {
  SweepRobustness out;
  StatusOr<std::vector<ScenarioResultRecord>> results = ledger.ScenarioResults(sweep.id);
  if (!results.ok()) return results.status();
  for (const ScenarioResultRecord& r : *results) out.training_results += r.panel_id == 0 && r.scenario >= 0;
  StatusOr<std::vector<PanelRecord>> panels = ledger.Panels(sweep.id);
  if (!panels.ok()) return panels.status();
  if (panels->empty()) return out;
  out.panel = panels->back();
  StatusOr<std::vector<ExperimentRecord>> experiments = ledger.Experiments(sweep.id);
  if (!experiments.ok()) return experiments.status();
  std::map<int, const ExperimentRecord*> experiment_of;
  for (const ExperimentRecord& e : *experiments) experiment_of[e.index] = &e;

  struct Cell {
    std::optional<double> nominal;
    std::vector<double> values;
    int worst_scenario = -1;
    double worst = 0;
  };
  std::map<std::pair<int, int>, Cell> cells;  // (experiment, task)
  for (const ScenarioResultRecord& r : *results) {
    if (r.panel_id != out.panel->id || !r.fitness) continue;
    Cell& c = cells[{r.experiment, r.task}];
    if (r.scenario < 0) {
      c.nominal = *r.fitness;
      continue;
    }
    c.values.push_back(*r.fitness);
    if (c.worst_scenario < 0 || *r.fitness < c.worst || (*r.fitness == c.worst && r.scenario < c.worst_scenario)) {
      c.worst = *r.fitness;
      c.worst_scenario = r.scenario;
    }
  }
  for (auto& [key, c] : cells) {
    auto e = experiment_of.find(key.first);
    if (e == experiment_of.end()) {
      return Status::Corruption("panel " + std::to_string(out.panel->id) + " holds a result of experiment " +
                                std::to_string(key.first) + ", which sweep '" + sweep.name + "' does not have");
    }
    out.rows.push_back({key.first, e->second->morphology, e->second->task, key.second, c.nominal,
                        SummarizeScenarios(std::move(c.values)), c.worst_scenario});
  }
  return out;
}

}  // namespace ercs
