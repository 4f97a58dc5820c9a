#include "db/replay_job.h"

#include <algorithm>
#include <cctype>

#include "common/job.h"
#include "common/perturbation.h"
#include "common/sweep_config.h"
#include "common/task.h"
#include "db/seed_key.h"

namespace ercs {
namespace {

Status Bad(std::string message) { return Status::InvalidArgument(std::move(message)); }

// A ledger read that failed, with what was being read in front.
Status In(const Status& s, const std::string& what) { return s.WithContext(what); }

// What the query picked so far.
struct Target {
  SweepRecord sweep;
  SweepConfig config;
  ExperimentRecord experiment;
  IndividualRecord individual;
  JobRecord job;
  EvaluationRecord stored;
  std::optional<ScenarioDraw> draw;  // the scenario's perturbation, for a scenario job
  std::optional<PanelRecord> panel;  // the panel, for a panel's evaluation
};

Status PickSweep(Ledger& ledger, const std::string& db, const std::string& name, SweepRecord& out) {
  StatusOr<std::vector<SweepRecord>> sweeps = ledger.Sweeps();
  if (!sweeps.ok()) return In(sweeps.status(), "reading sweeps of " + db);
  std::string names;
  for (const SweepRecord& s : *sweeps) names += (names.empty() ? "'" : ", '") + s.name + "'";
  if (!name.empty()) {
    for (const SweepRecord& s : *sweeps) {
      if (s.name == name) {
        out = s;
        return OkStatus();
      }
    }
    return Bad("sweep '" + name + "' not found in " + db + " (it holds " +
               (names.empty() ? std::string("none") : names) + ")");
  }
  if (sweeps->empty()) return Bad(db + " holds no sweep");
  if (sweeps->size() > 1) {
    return Bad(db + " holds " + std::to_string(sweeps->size()) + " sweeps (" + names +
               "); pick one with --sweep NAME");
  }
  out = sweeps->front();
  return OkStatus();
}

uint64_t SeedKey(const Target& t) { return StoredSeedKey(t.config.experiment_seeds, t.experiment); }

// A sweep trained on K > 0 scenarios: the individual's scenario --scenario
// (default 0) of its generation's draws, and the draw to apply.
Status PickScenario(Target& t, const std::vector<JobRecord>& jobs, const ReplayQuery& q) {
  if (t.job.scenario < 0) {
    if (q.scenario) {
      return Bad("--scenario " + std::to_string(*q.scenario) + ": sweep '" + t.sweep.name +
                 "' was trained on the nominal evaluation ([robustness] scenarios = 0)");
    }
    return OkStatus();
  }
  const int k = q.scenario.value_or(0);
  const int scenarios = t.config.robustness.scenarios;
  if (k < 0 || k >= scenarios) {
    return Bad("--scenario " + std::to_string(k) + " not found (sweep '" + t.sweep.name + "' has scenarios 0.." +
               std::to_string(scenarios - 1) + ")");
  }
  auto job = std::find_if(jobs.begin(), jobs.end(), [&](const JobRecord& j) {
    return j.experiment == t.experiment.index && j.draw == t.individual.generation && j.panel_id == 0 &&
           j.scenario == k && j.genes == t.individual.genes;
  });
  if (job == jobs.end()) return Bad("scenario " + std::to_string(k) + " of the individual has no job");
  t.job = *job;
  t.draw = DrawTrainingScenario(t.config.perturbation, t.config.seed, SeedKey(t), t.individual.generation, k);
  return OkStatus();
}

// "level" or "0": the task a panel's evaluation scored.
StatusOr<Task> ParseTaskFlag(const std::string& text) {
  if (!text.empty() && std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c); })) {
    const int n = text.size() < 4 ? std::stoi(text) : kNumTasks;
    if (n < kNumTasks) return static_cast<Task>(n);
  }
  StatusOr<Task> task = ParseTask(text);
  if (!task.ok()) return Bad("--task: " + task.status().message());
  return task;
}

// A held-out panel's evaluation of the champion (ercs-master panel): --panel
// P --task T, and --scenario N (without it, the panel's nominal evaluation
// on T), with the panel's own ranges and seed.
Status PickPanelJob(Ledger& ledger, Target& t, const std::vector<JobRecord>& jobs, const ReplayQuery& q) {
  const std::string p = "panel " + std::to_string(*q.panel);
  if (q.generation) return Bad("--panel replays the champion the panel scored: drop --generation and --index");
  if (q.task.empty()) return Bad("--panel needs --task (the task the panel scored)");
  StatusOr<std::vector<PanelRecord>> panels = ledger.Panels(t.sweep.id);
  if (!panels.ok()) return In(panels.status(), "reading panels");
  auto panel = std::find_if(panels->begin(), panels->end(), [&](const PanelRecord& r) { return r.id == *q.panel; });
  if (panel == panels->end()) {
    std::string ids;
    for (const PanelRecord& r : *panels) ids += (ids.empty() ? "" : ", ") + std::to_string(r.id);
    return Bad(p + " not found in sweep '" + t.sweep.name + "' (" +
               (ids.empty() ? std::string("it has none") : "it has " + ids) + ")");
  }
  StatusOr<Task> task = ParseTaskFlag(q.task);
  if (!task.ok()) return task.status();
  const int k = q.scenario.value_or(-1);
  if (k < -1 || k >= panel->scenarios) {
    return Bad("--scenario " + std::to_string(k) + " not found (" + p + " has scenarios 0.." +
               std::to_string(panel->scenarios - 1) + ")");
  }
  auto job = std::find_if(jobs.begin(), jobs.end(), [&](const JobRecord& j) {
    return j.experiment == t.experiment.index && j.panel_id == panel->id && j.task == static_cast<int>(*task) &&
           j.scenario == k;
  });
  if (job == jobs.end()) {
    return Bad(p + " has no evaluation of experiment " + std::to_string(t.experiment.index) + " on " +
               std::string(TaskName(*task)) +
               (panel->tasks == "own" ? " (it scored each champion on its own task only)" : ""));
  }
  t.job = *job;
  t.panel = *panel;
  if (k >= 0) {
    StatusOr<PerturbationSettings> ranges = ParseCanonicalPerturbation(panel->perturbation);
    if (!ranges.ok()) return Bad("ranges of " + p + " (in the ledger): " + ranges.status().message());
    t.draw = DrawPanelScenario(*ranges, panel->seed, *task, k);
  }
  return OkStatus();
}

// The individual's generation and index: the experiment's best, the best of
// a generation, or G/I; with its population.
Status PickIndividual(Ledger& ledger, Target& t, const ReplayQuery& q) {
  const std::string exp_name = "experiment " + std::to_string(q.experiment);
  int generation = 0, index = 0;
  if (!q.generation) {
    StatusOr<std::vector<BestRecord>> best = ledger.BestPerExperiment(t.sweep.id);
    if (!best.ok()) return In(best.status(), "reading best individuals");
    auto b = std::find_if(best->begin(), best->end(), [&](const BestRecord& r) { return r.experiment == q.experiment; });
    if (b == best->end()) return Bad(exp_name + " has no evaluated individual yet");
    generation = b->generation;
    index = b->index;
  } else {
    generation = *q.generation;
    const int newest = t.experiment.generation;
    const std::string range = newest < 0 ? " (it has none yet)" : " (generations 0.." + std::to_string(newest) + ")";
    if (generation < 0 || generation > newest) {
      return Bad("generation " + std::to_string(generation) + " not found in " + exp_name + range);
    }
  }
  StatusOr<std::vector<IndividualRecord>> population = ledger.Individuals(t.sweep.id, q.experiment, generation);
  if (!population.ok()) return In(population.status(), "reading generation");
  if (population->empty()) return Bad("generation " + std::to_string(generation) + " not found in " + exp_name);
  const std::string gen_name = "generation " + std::to_string(generation) + " of " + exp_name;
  if (q.generation && q.index) {
    index = *q.index;
    if (index < 0 || index >= static_cast<int>(population->size())) {
      return Bad("individual " + std::to_string(index) + " not found in " + gen_name + " (indices 0.." +
                 std::to_string(population->size() - 1) + ")");
    }
  } else if (q.generation) {
    // best evaluated individual of the generation; ties to the lowest index
    std::optional<double> best;
    for (const IndividualRecord& ind : *population) {
      StatusOr<std::optional<EvaluationRecord>> ev = ledger.Evaluation(ind.job_id);
      if (!ev.ok()) return In(ev.status(), "reading evaluations");
      if (*ev && (!best || (*ev)->fitness > *best)) {
        best = (*ev)->fitness;
        index = ind.index;
      }
    }
    if (!best) return Bad(gen_name + " has no evaluated individual yet");
  }
  auto ind = std::find_if(population->begin(), population->end(),
                          [&](const IndividualRecord& r) { return r.index == index; });
  if (ind == population->end()) return Bad("individual " + std::to_string(index) + " not found in " + gen_name);
  t.individual = *ind;
  return OkStatus();
}

Status LoadTarget(Ledger& ledger, const std::string& db, const ReplayQuery& q, Target& t) {
  if (Status s = PickSweep(ledger, db, q.sweep, t.sweep); !s.ok()) return s;
  const std::string sweep_name = "sweep '" + t.sweep.name + "'";
  StatusOr<SweepConfig> config =
      ParseStoredSweepConfig(t.sweep.config_text, t.sweep.name + ".toml (stored in the ledger)");
  if (!config.ok()) return Bad("settings of " + sweep_name + ": " + config.status().message());
  t.config = std::move(*config);

  StatusOr<std::vector<ExperimentRecord>> experiments = ledger.Experiments(t.sweep.id);
  if (!experiments.ok()) return In(experiments.status(), "reading experiments");
  auto exp = std::find_if(experiments->begin(), experiments->end(),
                          [&](const ExperimentRecord& e) { return e.index == q.experiment; });
  if (exp == experiments->end()) {
    return Bad("experiment " + std::to_string(q.experiment) + " not found in " + sweep_name +
               (experiments->empty() ? std::string(" (it has none)")
                                     : " (experiments 0.." + std::to_string(experiments->size() - 1) + ")"));
  }
  t.experiment = *exp;
  if (Status s = PickIndividual(ledger, t, q); !s.ok()) return s;
  const std::string who = "individual " + std::to_string(t.individual.generation) + "/" +
                          std::to_string(t.individual.index);

  StatusOr<std::vector<JobRecord>> jobs = ledger.Jobs(t.sweep.id);
  if (!jobs.ok()) return In(jobs.status(), "reading jobs");
  auto job = std::find_if(jobs->begin(), jobs->end(), [&](const JobRecord& j) { return j.id == t.individual.job_id; });
  if (job == jobs->end()) {
    return Bad(who + " refers to job " + std::to_string(t.individual.job_id) + ", which is not in the ledger");
  }
  t.job = *job;
  if (Status s = q.panel ? PickPanelJob(ledger, t, *jobs, q) : PickScenario(t, *jobs, q); !s.ok()) return s;
  StatusOr<std::optional<EvaluationRecord>> ev = ledger.Evaluation(t.job.id);
  if (!ev.ok()) return In(ev.status(), "reading the evaluation");
  if (!*ev) {
    return Bad(who + " (job " + std::to_string(t.job.id) + ") has no stored evaluation (job " +
               ToString(t.job.state) + (t.job.failure.empty() ? std::string() : ": " + t.job.failure) + ")");
  }
  t.stored = **ev;
  return OkStatus();
}

// The job exactly as the master sent it (a panel's job names its task), and
// where it came from.
StatusOr<JobFile> ToJobFile(const Target& t) {
  const ExperimentRecord& e = t.experiment;
  const int task = t.panel ? t.job.task : e.task;
  if (task < 0 || task >= kNumTasks) {
    return Bad("experiment " + std::to_string(e.index) + " has task " + std::to_string(task) + ", not one of 0.." +
               std::to_string(kNumTasks - 1));
  }
  JobFile file;
  file.job = BuildJob(t.config, JobSpec{e.morphology_text, static_cast<Task>(task), SeedKey(t), t.job.generation,
                                        t.job.genes, t.draw});
  file.job.id = static_cast<uint64_t>(t.job.id);
  file.stored.job_id = static_cast<uint64_t>(t.job.id);
  file.stored.attempt = static_cast<uint32_t>(t.stored.attempt);
  file.stored.fitness = t.stored.fitness;
  file.stored.valid = t.stored.valid;
  file.stored.energy = t.stored.energy;
  file.stored.steps = static_cast<uint64_t>(std::max<int64_t>(0, t.stored.steps));
  file.stored.wall_s = t.stored.wall_s;
  file.stored.host = t.stored.worker;
  file.stored.invalid_reason = t.stored.invalid_reason;
  JobOrigin& o = file.origin;
  o.sweep = t.sweep.name;
  o.experiment = e.index;
  o.morphology = e.morphology;
  o.replicate = e.replicate;
  o.generation = t.individual.generation;
  o.index = t.individual.index;
  o.first_generation = t.job.generation;
  o.scenario = t.draw ? t.job.scenario : -1;
  o.draw_generation = t.job.draw;
  o.panel = t.panel ? t.panel->id : 0;
  o.panel_seed = t.panel ? t.panel->seed : 0;
  o.earlier_champion = t.panel && t.job.genes != t.individual.genes;
  o.ercs_version = t.sweep.ercs_version;
  o.git_revision = t.sweep.git_revision;
  o.bullet_version = t.sweep.bullet_version;
  return file;
}

}  // namespace

StatusOr<JobFile> LoadReplayJob(Ledger& ledger, const std::string& db, const ReplayQuery& q) {
  Target t;
  if (Status s = LoadTarget(ledger, db, q, t); !s.ok()) return s;
  return ToJobFile(t);
}

StatusOr<std::string> ReplayJobText(Ledger& ledger, const std::string& db, const ReplayQuery& q) {
  StatusOr<JobFile> file = LoadReplayJob(ledger, db, q);
  if (!file.ok()) return file.status();
  return FormatJobFile(*file);
}

}  // namespace ercs
