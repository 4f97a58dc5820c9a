// What `ercs-worker replay` re-runs, read from the ledger: the sweep, the
// experiment, the individual (its best, a generation's best, or G/I), the
// job (a training scenario's, or a panel's with --panel) and its stored result.
#include "worker/replay_target.h"

#include <algorithm>
#include <cctype>

#include "common/task.h"
#include "db/seed_key.h"

namespace ercs::replay {
namespace {

SweepRecord PickSweep(Ledger& ledger, const std::string& db, const std::string& name) {
  std::vector<SweepRecord> sweeps = Unwrap(ledger.Sweeps(), "reading sweeps of " + db);
  std::string names;
  for (const SweepRecord& s : sweeps) names += (names.empty() ? "'" : ", '") + s.name + "'";
  if (!name.empty()) {
    for (const SweepRecord& s : sweeps)
      if (s.name == name) return s;
    throw BadInput{"sweep '" + name + "' not found in " + db + " (it holds " +
                   (names.empty() ? std::string("none") : names) + ")"};
  }
  if (sweeps.empty()) throw BadInput{db + " holds no sweep"};
  if (sweeps.size() > 1)
    throw BadInput{db + " holds " + std::to_string(sweeps.size()) + " sweeps (" + names +
                   "); pick one with --sweep NAME"};
  return sweeps.front();
}

// A sweep trained on K > 0 scenarios: the individual's scenario --scenario
// (default 0) of its generation's draws, and the draw to apply.
void PickScenario(Target& t, const std::vector<JobRecord>& jobs, const ReplayFlags& f) {
  if (t.job.scenario < 0) {
    if (f.scenario) {
      throw BadInput{"--scenario " + std::to_string(*f.scenario) + ": sweep '" + t.sweep.name +
                     "' was trained on the nominal evaluation ([robustness] scenarios = 0)"};
    }
    return;
  }
  const int k = f.scenario.value_or(0);
  const int scenarios = t.config.robustness.scenarios;
  if (k < 0 || k >= scenarios) {
    throw BadInput{"--scenario " + std::to_string(k) + " not found (sweep '" + t.sweep.name + "' has scenarios 0.." +
                   std::to_string(scenarios - 1) + ")"};
  }
  auto job = std::find_if(jobs.begin(), jobs.end(), [&](const JobRecord& j) {
    return j.experiment == t.experiment.index && j.draw == t.individual.generation && j.panel_id == 0 &&
           j.scenario == k && j.genes == t.individual.genes;
  });
  if (job == jobs.end()) throw BadInput{"scenario " + std::to_string(k) + " of the individual has no job"};
  t.job = *job;
  t.draw = DrawTrainingScenario(t.config.perturbation, t.config.seed, TargetSeedKey(t), t.individual.generation, k);
}

// "level" or "0": the task a panel's evaluation scored.
Task ParseTaskFlag(const std::string& text) {
  if (!text.empty() && std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c); })) {
    const int n = text.size() < 4 ? std::stoi(text) : kNumTasks;
    if (n < kNumTasks) return static_cast<Task>(n);
  }
  return Unwrap(ParseTask(text), "--task");
}

// A held-out panel's evaluation of the champion (ercs-master panel): --panel
// P --task T, and --scenario N (without it, the panel's nominal evaluation
// on T), with the panel's own ranges and seed.
void PickPanelJob(Ledger& ledger, Target& t, const std::vector<JobRecord>& jobs, const ReplayFlags& f) {
  const std::string p = "panel " + std::to_string(*f.panel);
  if (f.generation) throw BadInput{"--panel replays the champion the panel scored: drop --generation and --index"};
  if (f.task.empty()) throw BadInput{"--panel needs --task (the task the panel scored)"};
  std::vector<PanelRecord> panels = Unwrap(ledger.Panels(t.sweep.id), "reading panels");
  auto panel = std::find_if(panels.begin(), panels.end(), [&](const PanelRecord& r) { return r.id == *f.panel; });
  if (panel == panels.end()) {
    std::string ids;
    for (const PanelRecord& r : panels) ids += (ids.empty() ? "" : ", ") + std::to_string(r.id);
    throw BadInput{p + " not found in sweep '" + t.sweep.name + "' (" +
                   (ids.empty() ? std::string("it has none") : "it has " + ids) + ")"};
  }
  const Task task = ParseTaskFlag(f.task);
  const int k = f.scenario.value_or(-1);
  if (k < -1 || k >= panel->scenarios) {
    throw BadInput{"--scenario " + std::to_string(k) + " not found (" + p + " has scenarios 0.." +
                   std::to_string(panel->scenarios - 1) + ")"};
  }
  auto job = std::find_if(jobs.begin(), jobs.end(), [&](const JobRecord& j) {
    return j.experiment == t.experiment.index && j.panel_id == panel->id && j.task == static_cast<int>(task) &&
           j.scenario == k;
  });
  if (job == jobs.end()) {
    throw BadInput{p + " has no evaluation of experiment " + std::to_string(t.experiment.index) + " on " +
                   std::string(TaskName(task)) + (panel->tasks == "own" ? " (it scored each champion on its own task only)" : "")};
  }
  t.job = *job;
  t.panel = *panel;
  if (k >= 0) {
    const PerturbationSettings ranges =
        Unwrap(ParseCanonicalPerturbation(panel->perturbation), "ranges of " + p + " (in the ledger)");
    t.draw = DrawPanelScenario(ranges, panel->seed, task, k);
  }
}

}  // namespace

uint64_t TargetSeedKey(const Target& t) {
  return StoredSeedKey(t.config.experiment_seeds, t.experiment);
}

Target LoadTarget(Ledger& ledger, const ReplayFlags& f) {
  Target t;
  t.sweep = PickSweep(ledger, f.db, f.sweep);
  const std::string sweep_name = "sweep '" + t.sweep.name + "'";
  t.config = Unwrap(ParseStoredSweepConfig(t.sweep.config_text, t.sweep.name + ".toml (stored in the ledger)"),
                    "settings of " + sweep_name);

  std::vector<ExperimentRecord> experiments = Unwrap(ledger.Experiments(t.sweep.id), "reading experiments");
  auto exp = std::find_if(experiments.begin(), experiments.end(),
                          [&](const ExperimentRecord& e) { return e.index == f.experiment; });
  if (exp == experiments.end()) {
    throw BadInput{"experiment " + std::to_string(f.experiment) + " not found in " + sweep_name +
                   (experiments.empty()
                        ? std::string(" (it has none)")
                        : " (experiments 0.." + std::to_string(experiments.size() - 1) + ")")};
  }
  t.experiment = *exp;
  const std::string exp_name = "experiment " + std::to_string(f.experiment);

  // the individual: the experiment's best, the best of a generation, or G/I
  int generation = 0, index = 0;
  if (!f.generation) {
    std::vector<BestRecord> best = Unwrap(ledger.BestPerExperiment(t.sweep.id), "reading best individuals");
    auto b = std::find_if(best.begin(), best.end(),
                          [&](const BestRecord& r) { return r.experiment == f.experiment; });
    if (b == best.end()) throw BadInput{exp_name + " has no evaluated individual yet"};
    generation = b->generation;
    index = b->index;
  } else {
    generation = *f.generation;
    const int newest = t.experiment.generation;
    const std::string range =
        newest < 0 ? " (it has none yet)" : " (generations 0.." + std::to_string(newest) + ")";
    if (generation < 0 || generation > newest)
      throw BadInput{"generation " + std::to_string(generation) + " not found in " + exp_name + range};
  }
  std::vector<IndividualRecord> population =
      Unwrap(ledger.Individuals(t.sweep.id, f.experiment, generation), "reading generation");
  if (population.empty())
    throw BadInput{"generation " + std::to_string(generation) + " not found in " + exp_name};
  const std::string gen_name = "generation " + std::to_string(generation) + " of " + exp_name;
  if (f.generation && f.index) {
    index = *f.index;
    if (index < 0 || index >= static_cast<int>(population.size()))
      throw BadInput{"individual " + std::to_string(index) + " not found in " + gen_name + " (indices 0.." +
                     std::to_string(population.size() - 1) + ")"};
  } else if (f.generation) {
    // best evaluated individual of the generation; ties to the lowest index
    std::optional<double> best;
    for (const IndividualRecord& ind : population) {
      std::optional<EvaluationRecord> ev = Unwrap(ledger.Evaluation(ind.job_id), "reading evaluations");
      if (ev && (!best || ev->fitness > *best)) {
        best = ev->fitness;
        index = ind.index;
      }
    }
    if (!best) throw BadInput{gen_name + " has no evaluated individual yet"};
  }
  auto ind = std::find_if(population.begin(), population.end(),
                          [&](const IndividualRecord& r) { return r.index == index; });
  if (ind == population.end())
    throw BadInput{"individual " + std::to_string(index) + " not found in " + gen_name};
  t.individual = *ind;

  std::vector<JobRecord> jobs = Unwrap(ledger.Jobs(t.sweep.id), "reading jobs");
  auto job =
      std::find_if(jobs.begin(), jobs.end(), [&](const JobRecord& j) { return j.id == t.individual.job_id; });
  if (job == jobs.end())
    throw BadInput{"individual " + std::to_string(generation) + "/" + std::to_string(index) +
                   " refers to job " + std::to_string(t.individual.job_id) + ", which is not in the ledger"};
  t.job = *job;
  if (f.panel) {
    PickPanelJob(ledger, t, jobs, f);
  } else {
    PickScenario(t, jobs, f);
  }
  std::optional<EvaluationRecord> ev = Unwrap(ledger.Evaluation(t.job.id), "reading the evaluation");
  if (!ev) {
    throw BadInput{"individual " + std::to_string(generation) + "/" + std::to_string(index) + " (job " +
                   std::to_string(t.job.id) + ") has no stored evaluation (job " + ToString(t.job.state) +
                   (t.job.failure.empty() ? std::string() : ": " + t.job.failure) + ")"};
  }
  t.stored = *ev;
  return t;
}

}  // namespace ercs::replay
