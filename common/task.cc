// The six task scenes of report §3.4.
#include "common/task.h"

#include <array>
#include <charconv>
#include <cmath>

namespace ercs {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::array<std::string_view, kNumTasks> kNames = {"level", "rotation", "slippery",
                                                            "weighted", "unlevel", "rough"};

Eigen::Quaterniond AboutAxis(double degrees, const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(degrees * kPi / 180, axis.normalized()));
}

}  // namespace

StatusOr<Task> ParseTask(std::string_view text) {
  for (int i = 0; i < kNumTasks; ++i) {
    if (text == kNames[i]) return static_cast<Task>(i);
  }
  int index = -1;
  auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), index);
  if (ec == std::errc() && p == text.data() + text.size() && index >= 0 && index < kNumTasks)
    return static_cast<Task>(index);
  return Status::InvalidArgument("unknown task '" + std::string(text) +
                       "' (expected 0..5 or level, rotation, slippery, weighted, unlevel, rough)");
}

std::string_view TaskName(Task task) { return kNames[static_cast<int>(task)]; }

TaskScene SceneForTask(Task task, const SimulationSettings& settings) {
  TaskScene scene;
  scene.task = task;
  scene.duration_s = task == Task::kRotation ? settings.rotation_seconds : settings.locomotion_seconds;
  scene.ground_friction = task == Task::kSlippery ? settings.slippery_friction : settings.ground_friction;
  const double friction = scene.ground_friction;
  const double r = settings.box_distance;

  // Four probe boxes in the cardinal directions (1 m cubes on the ground).
  const std::array<Eigen::Vector3d, 4> cardinal = {Eigen::Vector3d(r, 0, 0.5), Eigen::Vector3d(0, r, 0.5),
                                                   Eigen::Vector3d(-r, 0, 0.5), Eigen::Vector3d(0, -r, 0.5)};
  for (const Eigen::Vector3d& c : cardinal) {
    scene.boxes.push_back(SceneBox{c, Eigen::Vector3d(0.5, 0.5, 0.5), Eigen::Quaterniond::Identity(), friction, true});
    scene.probe_positions.push_back(Eigen::Vector3d(c.x(), c.y(), 0));
  }
  // The pen: four walls 5 m beyond the probes.
  const double w = r + 5;
  scene.boxes.push_back(SceneBox{{w, 0, 0.5}, {0.25, w, 0.5}, Eigen::Quaterniond::Identity(), friction, false});
  scene.boxes.push_back(SceneBox{{-w, 0, 0.5}, {0.25, w, 0.5}, Eigen::Quaterniond::Identity(), friction, false});
  scene.boxes.push_back(SceneBox{{0, w, 0.5}, {w, 0.25, 0.5}, Eigen::Quaterniond::Identity(), friction, false});
  scene.boxes.push_back(SceneBox{{0, -w, 0.5}, {w, 0.25, 0.5}, Eigen::Quaterniond::Identity(), friction, false});

  if (task == Task::kWeighted) scene.weighted = true;

  if (task == Task::kUnlevel) {
    // Four 10-degree ramps rising from 1.5 m to 7.5 m out along each cardinal
    // direction; each is a slab whose inner edge meets the ground.
    const double slope = 10, start = 1.5, length = 6, width = 6, thick = 0.2;
    const double s = std::sin(slope * kPi / 180), c = std::cos(slope * kPi / 180);
    for (int k = 0; k < 4; ++k) {
      const double heading = k * kPi / 2;
      const Eigen::Vector3d out(std::cos(heading), std::sin(heading), 0);
      const Eigen::Vector3d side(-out.y(), out.x(), 0);
      // Centre of the slab's top face at half length, then down by half thickness.
      const Eigen::Vector3d top = (start + 0.5 * length * c) * out + Eigen::Vector3d(0, 0, 0.5 * length * s);
      const Eigen::Vector3d normal = c * Eigen::Vector3d::UnitZ() - s * out;
      SceneBox box;
      box.center = top - 0.5 * thick * normal;
      box.half_extents = Eigen::Vector3d(0.5 * length, 0.5 * width, 0.5 * thick);
      // Local x along `out` tilted up by the slope: rotate about `side` by -slope.
      box.rotation = AboutAxis(-slope, side) * AboutAxis(heading * 180 / kPi, Eigen::Vector3d::UnitZ());
      box.friction = friction;
      scene.boxes.push_back(box);
    }
  }

  if (task == Task::kRough) {
    // Nine blocks at uneven positions and orientations, fixed by the task.
    struct Block {
      double x, y, hx, hy, hz, yaw, tilt;
    };
    constexpr std::array<Block, 9> blocks = {{
        {1.8, 0.6, 0.6, 0.4, 0.10, 17, 6},
        {-1.4, 1.9, 0.5, 0.7, 0.12, -32, 9},
        {0.3, -2.2, 0.8, 0.3, 0.08, 64, 4},
        {3.6, -1.7, 0.4, 0.4, 0.15, 5, 12},
        {-3.1, -0.9, 0.7, 0.5, 0.10, 41, 7},
        {2.4, 3.3, 0.5, 0.6, 0.13, -58, 10},
        {-2.6, -3.5, 0.6, 0.4, 0.09, 23, 5},
        {4.9, 1.2, 0.5, 0.8, 0.11, -12, 8},
        {-4.7, 2.8, 0.7, 0.4, 0.14, 77, 11},
    }};
    for (const Block& b : blocks) {
      SceneBox box;
      box.center = Eigen::Vector3d(b.x, b.y, 0.5 * b.hz);
      box.half_extents = Eigen::Vector3d(b.hx, b.hy, b.hz);
      box.rotation = AboutAxis(b.yaw, Eigen::Vector3d::UnitZ()) * AboutAxis(b.tilt, Eigen::Vector3d::UnitX());
      box.friction = friction;
      scene.boxes.push_back(box);
    }
  }
  return scene;
}

}  // namespace ercs
