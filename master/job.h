// Job and JobResult: what a JobBoard hands out and what it takes back, in
// the master's own terms. The broker translates them to and from the wire
// messages (master/job_wire.h, proto/ercs.proto) at its edge, so the board
// and its tests never see protobuf. Plain values.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/perturbation.h"
#include "common/spine_controller.h"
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

}  // namespace ercs
