// Evaluate one control strategy of one morphology at one task in Bullet.
//
// Each call builds a fresh physics world from the body plan and the task scene
// and destroys it before returning: no state survives between calls, so the
// same inputs give bit-identical results in any process. Thread-compatible
// (no shared mutable state); ERCS scales out with processes.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/body_plan.h"
#include "common/fitness.h"
#include "common/perturbation.h"
#include "common/spine_controller.h"
#include "common/status.h"
#include "common/task.h"
#include "worker/animat_world.h"

namespace ercs {

struct EvaluationResult {
  double fitness = 0;
  bool valid = true;           // false: non-finite or exploding bodies
  double energy = 0;           // sum of the spine controllers' energy accounts
  int64_t steps = 0;           // physics steps taken
  double wall_s = 0;           // wall-clock seconds spent
  std::string invalid_reason;  // why, when !valid
};

// kInvalidFitness (common/fitness.h) is what an invalid evaluation scores.

// One frame of motion, for replay/export: every part's pose at time t (and
// the task-3 weight's, when the scene has one).
struct Frame {
  double t = 0;
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Quaterniond> rotations;
  std::optional<Eigen::Vector3d> weight_position;  // set iff TaskScene::weighted
  Eigen::Quaterniond weight_rotation = Eigen::Quaterniond::Identity();
};
using FrameObserver = std::function<void(const Frame&)>;

struct EvaluationInput {
  const BodyPlan* plan = nullptr;
  Task task = Task::kLevel;
  std::vector<double> genes;  // 4 per spine, validated by the caller
  uint64_t seed = 0;
  SimulationSettings simulation;
  ControllerSettings controller;
  WorldOptions world;  // the worker's physical constants; tests may vary them
  // A scenario's draw (common/perturbation.h); the default is the nominal
  // evaluation, bit for bit.
  ScenarioDraw perturbation;
};

// Checks what Evaluate needs of the settings: positive finite rates,
// physics_hz an integer multiple of control_hz, solver_iterations >= 1 and a
// bounded number of steps per evaluation. The error names the field.
Status ValidateSimulationSettings(const SimulationSettings& settings);

// Runs the evaluation. `observer`, if set, is called once per control tick.
// Genes must already be valid (ValidateGenes); bad physics never throws, it
// ends the evaluation as invalid with kInvalidFitness.
EvaluationResult Evaluate(const EvaluationInput& input, const FrameObserver& observer = nullptr);

}  // namespace ercs
