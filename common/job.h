// Job and JobResult: what a JobBoard hands out and what it takes back, in
// the master's own terms, and BuildJob, the one definition of what a sweep's
// job holds (the sweep board, the panel board and replay all build theirs
// with it). The broker translates them to and from the wire messages
// (proto/wire_codec.h, proto/ercs.proto) at its edge, so the board and its
// tests never see protobuf. Plain values; BuildJob is pure.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/perturbation.h"
#include "common/spine_controller.h"
#include "common/sweep_config.h"
#include "common/task.h"

namespace ercs {

// One evaluation to run: self-contained, any worker can run it.
struct Job {
  uint64_t id = 0;
  uint32_t attempt = 0;         // 1 for the first lease, +1 per re-lease
  std::string morphology_text;  // canonical morphology file text
  uint32_t task = 0;            // a Task, 0..5
  std::vector<double> genes;
  uint64_t seed = 0;
  SimulationSettings simulation;
  ControllerSettings controller;
  std::string fault;  // test-only fault hook ("" in production)
  double time_limit_s = 0;  // wall-clock limit of the evaluation; 0: the worker's
  std::optional<ScenarioDraw> perturbation;  // a scenario's draw; none: the nominal evaluation
};

// What a worker reported for one attempt of a job.
struct JobResult {
  uint64_t job_id = 0;
  uint32_t attempt = 0;
  double fitness = 0;
  bool valid = false;
  double energy = 0;
  uint64_t steps = 0;
  double wall_s = 0;
  std::string host;  // as the worker says; the board prefers the registered name
  std::string invalid_reason;
};

// Where a job sits in its sweep: everything but the sweep's settings that
// decides what a worker runs.
struct JobSpec {
  std::string morphology_text;      // canonical, as the experiment stores it
  Task task = Task::kLevel;
  uint64_t experiment_key = 0;      // ExperimentSeedKey: what the job's seed derives from
  int generation = 0;               // the generation that first needed these genes
  std::vector<double> genes;
  std::optional<ScenarioDraw> perturbation;  // a training or panel scenario; none: nominal
};

// The job `spec` is under `config`: its seed (common/job_seed.h), the
// sweep's simulation and controller settings and its evaluation time limit.
// id, attempt and fault are the caller's.
Job BuildJob(const SweepConfig& config, const JobSpec& spec);

}  // namespace ercs
