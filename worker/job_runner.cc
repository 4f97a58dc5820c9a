#include "worker/job_runner.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <tuple>
#include <utility>

#include "common/body_plan.h"
#include "common/eval_limit.h"
#include "common/fitness.h"
#include "common/genes.h"
#include "common/morphology.h"
#include "common/rng.h"
#include "common/simulation_limits.h"
#include "common/task.h"
#include "proto/wire_codec.h"
#include "worker/evaluate.h"

namespace ercs {
namespace {

Status CheckRange(const char* field, double v, double lo, double hi) {
  if (std::isfinite(v) && v >= lo && v <= hi) return OkStatus();
  return Status::InvalidArgument(std::string(field) + " is " + std::to_string(v) + ", outside [" +
                                 std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

// A draw no range of [perturbation] can produce (common/perturbation.h).
Status CheckDraw(const ScenarioDraw& d) {
  const std::pair<const char*, std::array<double, 3>> checks[] = {
      {"perturbation.friction_scale", {d.friction_scale, 0.1, 1.9}},
      {"perturbation.mass_scale", {d.mass_scale, 0.1, 1.9}},
      {"perturbation.motor_scale", {d.motor_scale, 0.1, 1.9}},
      {"perturbation.disabled_joint", {d.disabled_joint, -1, 1}},
      {"perturbation.heading_rad", {d.heading_rad, -3.15, 3.15}},
      {"perturbation.offset_x", {d.offset_x, -5, 5}},
      {"perturbation.offset_y", {d.offset_y, -5, 5}},
      {"perturbation.servo_noise_degrees", {d.servo_noise_degrees, 0, 30}},
  };
  for (const auto& [field, v] : checks) {
    if (Status s = CheckRange(field, v[0], v[1], v[2]); !s.ok()) return s;
  }
  for (double x : d.terrain.ramp_delta_degrees) {
    if (Status s = CheckRange("perturbation.ramp_delta_degrees", x, -10, 10); !s.ok()) return s;
  }
  for (int i = 0; i < kRoughBlocks; ++i) {
    if (Status s = CheckRange("perturbation.block_dx", d.terrain.block_dx[i], -2, 2); !s.ok()) return s;
    if (Status s = CheckRange("perturbation.block_dy", d.terrain.block_dy[i], -2, 2); !s.ok()) return s;
    if (Status s = CheckRange("perturbation.block_height_scale", d.terrain.block_height_scale[i], 0.1, 1.9); !s.ok())
      return s;
  }
  return OkStatus();
}

// The test-only hooks of the quarantine and deadline tests. Returns only if
// the job may be evaluated.
Status ApplyFaultHook(const std::string& fault, const JobRunOptions& options) {
  if (fault.empty()) return OkStatus();
  if (!options.enable_test_faults) {
    return Status::InvalidArgument("job asks for the test-only fault hook '" + fault +
                                   "', and this worker was not started with --enable-test-faults");
  }
  if (fault == "crash") std::abort();
  if (fault == "hang") {
    for (;;) std::this_thread::sleep_for(std::chrono::hours(1));
  }
  return Status::InvalidArgument("unknown fault hook '" + fault + "'");
}

wire::Result ToWireResult(const wire::Job& job, const EvaluationResult& r, std::string_view host) {
  wire::Result result;
  result.set_job_id(job.job_id());
  result.set_attempt(job.attempt());
  result.set_fitness(r.fitness);
  result.set_valid(r.valid);
  result.set_energy(r.energy);
  result.set_steps(static_cast<uint64_t>(std::max<int64_t>(0, r.steps)));
  result.set_wall_s(r.wall_s);
  result.set_host(std::string(host));
  result.set_invalid_reason(r.invalid_reason);
  return result;
}

}  // namespace

StatusOr<PreparedJob> PrepareJob(const wire::Job& job) {
  StatusOr<MorphologyGraph> graph = ParseMorphology(job.morphology_text(), "job " + std::to_string(job.job_id()));
  if (!graph.ok()) return graph.status();
  StatusOr<BodyPlan> plan = BuildBodyPlan(*graph);
  if (!plan.ok()) return plan.status();
  if (job.task() >= static_cast<uint32_t>(kNumTasks)) {
    return Status::InvalidArgument("task " + std::to_string(job.task()) + " is not one of 0.." +
                                   std::to_string(kNumTasks - 1));
  }
  if (job.simulation().scene_version() != kSceneVersion) {
    return Status::InvalidArgument("job asks for scene version " + std::to_string(job.simulation().scene_version()) +
                                   ", this worker implements scene version " + std::to_string(kSceneVersion));
  }
  PreparedJob prepared;
  prepared.plan = std::make_unique<BodyPlan>(std::move(*plan));
  EvaluationInput& input = prepared.input;
  input.plan = prepared.plan.get();
  input.task = static_cast<Task>(job.task());
  input.genes.assign(job.genes().begin(), job.genes().end());
  input.seed = job.seed();
  input.simulation = FromWire(job.simulation());
  input.controller = FromWire(job.controller());
  if (job.has_perturbation()) {
    StatusOr<ScenarioDraw> draw = FromWire(job.perturbation());
    if (!draw.ok()) return draw.status();
    if (Status s = CheckDraw(*draw); !s.ok()) return s;
    input.perturbation = *draw;
  }
  if (Status s = ValidateGenes(input.genes, static_cast<int>(prepared.plan->spines.size())); !s.ok()) return s;
  // settings that would make the simulation meaningless or endless: the one
  // definition the sweep-file parser applies too (common/simulation_limits.h)
  if (Status s = CheckJobSettings(input.simulation, input.controller); !s.ok()) return s;
  return prepared;
}

StatusOr<wire::Result> RunJob(const wire::Job& job, std::string_view host, const JobRunOptions& options) {
  StatusOr<PreparedJob> prepared = PrepareJob(job);
  if (!prepared.ok()) return prepared.status();
  if (Status s = ApplyFaultHook(job.fault(), options); !s.ok()) return s;
  wire::Result result = ToWireResult(job, Evaluate(prepared->input), host);
  if (options.enable_test_faults && options.perturb_fitness && result.valid()) {
    result.set_fitness(std::nextafter(result.fitness(), std::numeric_limits<double>::infinity()));
  }
  if (options.enable_test_faults && options.scale_fitness != 1 && result.valid() &&
      MixSeed({options.lie_seed, job.job_id()}) % options.lie_one_in == 0) {
    result.set_fitness(result.fitness() * options.scale_fitness);
  }
  return result;
}

wire::Result RunNullJob(const wire::Job& job, std::string_view host) {
  double distance = 0;
  for (double g : job.genes()) distance += (g - 0.5) * (g - 0.5);
  const Task task = static_cast<Task>(std::min<uint32_t>(job.task(), kNumTasks - 1));
  // inside what the task can score, from the one definition the master
  // checks results against (FitnessBounds), so that it can never drift
  const FitnessRange bounds = FitnessBounds(task, FromWire(job.simulation()));
  const double fitness = bounds.lo + (bounds.hi - bounds.lo) / (1 + distance);
  wire::Result result;
  result.set_job_id(job.job_id());
  result.set_attempt(job.attempt());
  result.set_fitness(fitness);
  result.set_valid(true);
  result.set_steps(static_cast<uint64_t>(std::max<int64_t>(0, ExpectedSteps(task, FromWire(job.simulation())))));
  result.set_host(std::string(host));
  return result;
}

double EvaluationTimeLimit(const wire::Job& job, double worker_limit_s) {
  if (job.time_limit_s() > 0) return job.time_limit_s();
  if (worker_limit_s > 0) return worker_limit_s;
  // a bad job is refused by RunJob at once; the floor is enough for it
  if (job.task() >= static_cast<uint32_t>(kNumTasks)) return kEvaluationLimitFloorS;
  StatusOr<MorphologyGraph> graph = ParseMorphology(job.morphology_text(), "job " + std::to_string(job.job_id()));
  if (!graph.ok()) return kEvaluationLimitFloorS;
  StatusOr<BodyPlan> plan = BuildBodyPlan(*graph);
  if (!plan.ok()) return kEvaluationLimitFloorS;
  const int64_t steps = ExpectedSteps(static_cast<Task>(job.task()), FromWire(job.simulation()));
  return DefaultEvaluationTimeLimit(steps, static_cast<int>(plan->parts.size()));
}

}  // namespace ercs
