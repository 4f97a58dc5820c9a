// The six task scenes of report §3.4.
#include "common/task.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <numbers>

namespace ercs {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::array<std::string_view, kNumTasks> kNames = {"level", "rotation", "slippery",
                                                            "weighted", "unlevel", "rough"};

Eigen::Quaterniond AboutAxis(double degrees, const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(degrees * kPi / 180, axis.normalized()));
}

// Ramps of task 4 (ours, docs/simulation.md): each rises from kRampStart m out
// to a plateau of kPlateau m that carries the probe box; kRampWidth m wide, so
// that neighbouring ramps do not overlap and the diagonals stay level ground.
constexpr double kRampStart = 2, kRampWidth = 4, kPlateau = 3, kSlabThickness = 0.2;

// Ramp k's slope: the settings' plus the terrain variant's change.
double RampDegrees(const SimulationSettings& s, const TerrainVariant& terrain, int k) {
  return std::clamp(s.ramp_degrees + terrain.ramp_delta_degrees[k], 0.0, 30.0);
}

double RampHeight(const SimulationSettings& s, double degrees) {
  const double run = s.box_distance - 0.5 * kPlateau - kRampStart;
  return run > 0 ? run * std::tan(degrees * kPi / 180) : 0;
}

// Four probe boxes, 1 m cubes in the cardinal directions (on the plateaus in
// task 4), and the pen's walls 5 m beyond them.
void AddProbesAndPen(const SimulationSettings& settings, const TerrainVariant& terrain, double friction,
                     bool on_plateaus, TaskScene& scene) {
  const double r = settings.box_distance;
  std::array<double, kRamps> z;
  for (int k = 0; k < kRamps; ++k) z[k] = 0.5 + (on_plateaus ? RampHeight(settings, RampDegrees(settings, terrain, k)) : 0);
  const std::array<Eigen::Vector3d, 4> cardinal = {Eigen::Vector3d(r, 0, z[0]), Eigen::Vector3d(0, r, z[1]),
                                                   Eigen::Vector3d(-r, 0, z[2]), Eigen::Vector3d(0, -r, z[3])};
  for (const Eigen::Vector3d& c : cardinal) {
    scene.boxes.push_back(SceneBox{c, Eigen::Vector3d(0.5, 0.5, 0.5), Eigen::Quaterniond::Identity(), friction, true});
    scene.probe_positions.push_back(c);  // eq. 3.1 measures to the box centres
  }
  const double w = r + 5;
  scene.boxes.push_back(SceneBox{{w, 0, 0.5}, {0.25, w, 0.5}, Eigen::Quaterniond::Identity(), friction, false});
  scene.boxes.push_back(SceneBox{{-w, 0, 0.5}, {0.25, w, 0.5}, Eigen::Quaterniond::Identity(), friction, false});
  scene.boxes.push_back(SceneBox{{0, w, 0.5}, {w, 0.25, 0.5}, Eigen::Quaterniond::Identity(), friction, false});
  scene.boxes.push_back(SceneBox{{0, -w, 0.5}, {w, 0.25, 0.5}, Eigen::Quaterniond::Identity(), friction, false});
}

// Task 4: "4 slight inclinations (10 degree uphill) ... between the centre of
// origin and the target boxes" (report §3.4.5): a tilted slab from kRampStart
// out to the plateau, whose top meets the ground at its inner edge.
void AddRamps(const SimulationSettings& settings, const TerrainVariant& terrain, double friction, TaskScene& scene) {
  for (int k = 0; k < kRamps; ++k) {
    const double height = RampHeight(settings, RampDegrees(settings, terrain, k));
    if (!(height > 0)) continue;
    const double slope = std::atan2(height, settings.box_distance - 0.5 * kPlateau - kRampStart);
    const double length = std::hypot(height, settings.box_distance - 0.5 * kPlateau - kRampStart);
    const double s = std::sin(slope), c = std::cos(slope);
    const double heading = k * kPi / 2;
    const Eigen::Vector3d out(std::cos(heading), std::sin(heading), 0);
    const Eigen::Vector3d side(-out.y(), out.x(), 0);
    const Eigen::Vector3d top = (kRampStart + 0.5 * length * c) * out + Eigen::Vector3d(0, 0, 0.5 * length * s);
    const Eigen::Vector3d normal = c * Eigen::Vector3d::UnitZ() - s * out;
    SceneBox ramp;
    ramp.center = top - 0.5 * kSlabThickness * normal;
    ramp.half_extents = Eigen::Vector3d(0.5 * length, 0.5 * kRampWidth, 0.5 * kSlabThickness);
    // Local x along `out` tilted up by the slope: rotate about `side` by -slope.
    ramp.rotation = AboutAxis(-slope * 180 / kPi, side) * AboutAxis(heading * 180 / kPi, Eigen::Vector3d::UnitZ());
    ramp.friction = friction;
    scene.boxes.push_back(ramp);
    // The plateau: a block from the ground up to the ramp's top, under the box.
    SceneBox plateau;
    plateau.center = (settings.box_distance) * out + Eigen::Vector3d(0, 0, 0.5 * height);
    plateau.half_extents = Eigen::Vector3d(0.5 * kPlateau, 0.5 * kRampWidth, 0.5 * height);
    plateau.rotation = AboutAxis(heading * 180 / kPi, Eigen::Vector3d::UnitZ());
    plateau.friction = friction;
    scene.boxes.push_back(plateau);
  }
}

// Task 5: "9 additional boxes set up in uneven positions and orientations"
// (report §3.4.6); positions, sizes and tilts ours, sizes times block_scale.
void AddRoughBlocks(const SimulationSettings& settings, const TerrainVariant& terrain, double friction,
                    TaskScene& scene) {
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
  const double k = settings.block_scale;
  for (int i = 0; i < kRoughBlocks; ++i) {
    const Block& b = blocks[i];
    const double hs = terrain.block_height_scale[i];
    SceneBox box;
    box.center = Eigen::Vector3d(b.x + terrain.block_dx[i], b.y + terrain.block_dy[i], 0.5 * k * b.hz * hs);
    box.half_extents = k * Eigen::Vector3d(b.hx, b.hy, b.hz * hs);
    box.rotation = AboutAxis(b.yaw, Eigen::Vector3d::UnitZ()) * AboutAxis(b.tilt, Eigen::Vector3d::UnitX());
    box.friction = friction;
    scene.boxes.push_back(box);
  }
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

StatusOr<MeasuredPoint> ParseMeasuredPoint(std::string_view text) {
  if (text == "head") return MeasuredPoint::kHead;
  if (text == "com") return MeasuredPoint::kCenterOfMass;
  return Status::InvalidArgument("unknown measured point '" + std::string(text) + "' (expected head or com)");
}

std::string_view MeasuredPointName(MeasuredPoint point) {
  return point == MeasuredPoint::kHead ? "head" : "com";
}

StatusOr<RotationMetric> ParseRotationMetric(std::string_view text) {
  if (text == "asin-cross") return RotationMetric::kAsinCross;
  if (text == "angle") return RotationMetric::kAngle;
  return Status::InvalidArgument("unknown rotation metric '" + std::string(text) +
                                 "' (expected asin-cross or angle)");
}

std::string_view RotationMetricName(RotationMetric metric) {
  return metric == RotationMetric::kAsinCross ? "asin-cross" : "angle";
}

StatusOr<Drive> ParseDrive(std::string_view text) {
  if (text == "servo") return Drive::kServo;
  if (text == "spring") return Drive::kSpring;
  return Status::InvalidArgument("unknown drive '" + std::string(text) + "' (expected servo or spring)");
}

std::string_view DriveName(Drive drive) { return drive == Drive::kSpring ? "spring" : "servo"; }

double PartGravityTorque(double density, double length, double thickness) {
  return density * length * thickness * thickness * kGravity * 0.5 * length;
}

double ReferenceHeadTorque(const SimulationSettings& s) {
  return PartGravityTorque(s.density, kReferenceHeadLength, kReferenceHeadThickness);
}

double SpringStiffnessPerForce(const SimulationSettings& s) {
  const double raise_rad = kReferenceRaiseDegrees * std::numbers::pi / 180;
  return s.drive_ratio * ReferenceHeadTorque(s) / (kReferenceSpring * raise_rad);
}

double DriveRatio(const SimulationSettings& s) {
  if (s.drive == Drive::kSpring) return s.drive_ratio;
  return s.torque_per_force * kReferenceSpring / ReferenceHeadTorque(s);
}

TaskScene SceneForTask(Task task, const SimulationSettings& settings, const TerrainVariant& terrain) {
  TaskScene scene;
  scene.task = task;
  scene.duration_s = task == Task::kRotation ? settings.rotation_seconds : settings.locomotion_seconds;
  scene.ground_friction = task == Task::kSlippery ? settings.slippery_friction : settings.ground_friction;
  const double friction = scene.ground_friction;

  AddProbesAndPen(settings, terrain, friction, task == Task::kUnlevel, scene);
  if (task == Task::kWeighted) {
    scene.weighted = true;
    scene.weight_mass = settings.weight_mass;
    scene.weight_edge = settings.weight_edge;
  }
  if (task == Task::kUnlevel) AddRamps(settings, terrain, friction, scene);
  if (task == Task::kRough) AddRoughBlocks(settings, terrain, friction, scene);
  return scene;
}

}  // namespace ercs
