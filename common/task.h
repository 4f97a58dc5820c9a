// The six tasks of report §3.4 and the static scenes they are run in.
//
// A TaskScene is pure data (boxes, friction, durations) so that the worker's
// physics, the fitness bookkeeping and any viewer draw the same scene.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/status.h"

namespace ercs {

enum class Task : int {
  kLevel = 0,
  kRotation = 1,
  kSlippery = 2,
  kWeighted = 3,
  kUnlevel = 4,
  kRough = 5,
};
inline constexpr int kNumTasks = 6;

// Accepts "0".."5" or a name ("level", "rotation", "slippery", "weighted",
// "unlevel", "rough"); the error names the bad value and the accepted ones.
StatusOr<Task> ParseTask(std::string_view text);
std::string_view TaskName(Task task);

// Settings of the simulation and of the fitness functions: values that travel
// with every job so that any worker computes the same bits.
struct SimulationSettings {
  double physics_hz = 120;        // fixed physics step rate (docs/simulation.md)
  int solver_iterations = 20;     // constraint solver iterations per step
  double control_hz = 60;         // spine controller tick rate
  double locomotion_seconds = 15; // tasks 0, 2, 3, 4, 5
  double rotation_seconds = 5;    // task 1
  double box_distance = 10;       // probe boxes' distance from the origin (m)
  double alpha = 1.0;             // eq. 3.1 weight of the distance to the nearest box
  double beta = 0.05;             // eq. 3.1 weight of cumulative heading rotation (per rad)
  double ground_friction = 0.5;   // level ground; slippery uses 0.1
  double slippery_friction = 0.1;
  double spawn_jitter = 0;        // seeded random offset of the spawn heading (rad); 0 = none
};

// A static, axis-aligned-then-rotated box in the scene.
struct SceneBox {
  Eigen::Vector3d center;
  Eigen::Vector3d half_extents;
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  double friction = 0.5;
  bool probe = false;  // one of the four probe boxes
};

struct TaskScene {
  Task task = Task::kLevel;
  double duration_s = 15;
  double ground_friction = 0.5;
  std::vector<SceneBox> boxes;  // probes, pen walls, slopes, rough blocks
  std::vector<Eigen::Vector3d> probe_positions;  // b0..b3 (for eq. 3.2)
  bool weighted = false;        // task 3: a cube tied to the tail
  double weight_edge = 0.4;     // edge of the weight cube (m)
  double weight_mass = 2.0;     // kg
  double weight_tether = 1.0;   // spring rest length (m)
};

// The scene of `task`, fixed by the task definition and the settings.
TaskScene SceneForTask(Task task, const SimulationSettings& settings);

}  // namespace ercs
