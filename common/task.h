// The six tasks of report §3.4 and the static scenes they are run in.
//
// A TaskScene is pure data (boxes, friction, durations) so that the worker's
// physics, the fitness bookkeeping and any viewer draw the same scene.
#pragma once

#include <array>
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

// The point whose distance to the probe boxes eq. 3.1 measures.
enum class MeasuredPoint : int {
  kHead = 0,          // the head box's centre; the head's front end spawns at the origin (report)
  kCenterOfMass = 1,  // the parts' centre of mass, spawned over the origin (ERCS before scenes v2)
};
// How eq. 3.3's "amount in degrees the heading has rotated" is computed.
enum class RotationMetric : int {
  kAsinCross = 0,  // asin |h0 x h1| of the ground-plane headings: [0, 90] (fits the report's values)
  kAngle = 1,      // the angle between them: [0, 180]
};
StatusOr<MeasuredPoint> ParseMeasuredPoint(std::string_view text);  // "head" | "com"
std::string_view MeasuredPointName(MeasuredPoint point);
StatusOr<RotationMetric> ParseRotationMetric(std::string_view text);  // "asin-cross" | "angle"
std::string_view RotationMetricName(RotationMetric metric);

// How a joint follows the controller's targets (docs/simulation.md, "Drive").
enum class Drive : int {
  kServo = 0,   // ours until 2026-12-24: a velocity servo with a torque cap of force x torque_per_force
  kSpring = 1,  // the report's PhysX D6 position drive: an implicit spring of stiffness force x k_f
};
StatusOr<Drive> ParseDrive(std::string_view text);  // "servo" | "spring"
// The drives a worker implements, sent in its Hello (1: servo and spring).
inline constexpr uint32_t kDrivesVersion = 1;
std::string_view DriveName(Drive drive);

// Version of the scene definitions (geometry and fitness rules not carried by
// SimulationSettings). It travels with every job and is part of a sweep's
// identity, so no result computed under other scenes is mixed in.
//   1: the scenes up to 2026-12-17 (probes at 10 m, centre of mass, gentle ramps)
//   2: calibrated to the report (docs/simulation.md, "Scene constants")
inline constexpr int kSceneVersion = 2;

// Settings of the simulation and of the fitness functions: values that travel
// with every job so that any worker computes the same bits. The sources of
// the defaults are in docs/simulation.md, "Scene constants".
struct SimulationSettings {
  double physics_hz = 240;        // ours: fixed step rate; the cheapest rate with mean fidelity rho >= 0.95 (docs/fidelity-and-sensitivity.md)
  int solver_iterations = 20;     // constraint solver iterations per step
  double control_hz = 60;         // spine controller tick rate
  double locomotion_seconds = 15; // tasks 0, 2, 3, 4, 5
  double rotation_seconds = 5;    // task 1
  double box_distance = 15;       // probe boxes' distance from the origin (m)
  double alpha = 1.0;             // eq. 3.1 weight of the distance to the nearest box
  double beta = 0.05;             // eq. 3.1 weight of cumulative heading rotation (per rad)
  double ground_friction = 0.5;   // level ground; slippery uses 0.1
  double slippery_friction = 0.1;
  double spawn_jitter = 0;        // seeded random offset of the spawn heading (rad); 0 = none
  MeasuredPoint measured_point = MeasuredPoint::kHead;
  RotationMetric rotation_metric = RotationMetric::kAsinCross;
  double weight_mass = 21.6;      // task 3: kg of the cube tied to the tail (0.6 m at the parts' density)
  double weight_edge = 0.6;       // task 3: edge of the cube (m)
  double ramp_degrees = 10;       // task 4: slope of the four ramps (report §3.4.5)
  double block_scale = 4;         // task 5: multiplies the rough blocks' sizes and heights
  // The body and its motors (the worker's physics; sources in docs/simulation.md).
  double density = 100;           // kg/m^3 of every part
  double torque_per_force = 2;    // N m of servo torque limit per unit of controller force (spring 20)
  double servo_speed = 4;         // rad/s, the servos' top speed
  // The drive (docs/simulation.md, "Drive"). The spring's fields travel with
  // a job only when drive is spring, so a servo job's bytes (and keys) are
  // those of the sweeps stored before the drive was a setting.
  Drive drive = Drive::kServo;
  // Spring only: the drive's strength relative to the body's weight, the one
  // free parameter the report leaves open (its spineSpring 20 has no units):
  // the spring torque at the controller's full raise amplitude (50 deg) and
  // force (spring 20), over the gravity torque of the reference head (1 m x
  // 0.30 m x 0.30 m at `density`) about its joint (half its length). The
  // report read as PhysX's density 1 gives 39.5.
  double drive_ratio = 39.5;
  double spring_damping = 0;      // s: damping = stiffness x this; PhysX's D6 drive default 0
  double spring_force_limit = 0;  // N m per axis; 0: none (PhysX's default)
};

// Appendix D's settings that the drive ratio is defined at: spineSpring and
// spineRaiseAmount; and the reference head (BodyPlanOptions' root part).
inline constexpr double kReferenceSpring = 20;
inline constexpr double kReferenceRaiseDegrees = 50;
inline constexpr double kReferenceHeadLength = 1.0;
inline constexpr double kReferenceHeadThickness = 0.30;
inline constexpr double kGravity = 9.81;

// The gravity torque about its joint (half its length) of a part of this
// length and square thickness at `density` (N m).
double PartGravityTorque(double density, double length, double thickness);
// The gravity torque of the reference head about its joint (N m).
double ReferenceHeadTorque(const SimulationSettings& s);
// Spring stiffness (N m/rad) per unit of the controller's force.
double SpringStiffnessPerForce(const SimulationSettings& s);
// The drive ratio of either drive: for the servo, its torque cap at the
// reference force over the reference head torque (0.906 at the defaults).
double DriveRatio(const SimulationSettings& s);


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
  double weight_edge = 0.6;     // edge of the weight cube (m)
  double weight_mass = 21.6;    // kg
  double weight_tether = 1.0;   // spring rest length (m)
};

// A scenario's terrain variant (common/perturbation.h): each ramp's slope
// change (task 4) and each rough block's move and height factor (task 5).
// The default changes no bit of the scene.
inline constexpr int kRamps = 4;
inline constexpr int kRoughBlocks = 9;
struct TerrainVariant {
  std::array<double, kRamps> ramp_delta_degrees{};  // added to ramp_degrees, result clamped to [0, 30]
  std::array<double, kRoughBlocks> block_dx{}, block_dy{};  // m
  std::array<double, kRoughBlocks> block_height_scale{1, 1, 1, 1, 1, 1, 1, 1, 1};
  bool operator==(const TerrainVariant&) const = default;
};

// The scene of `task`, fixed by the task definition, the settings and the
// terrain variant (default: none).
TaskScene SceneForTask(Task task, const SimulationSettings& settings, const TerrainVariant& terrain = {});

}  // namespace ercs
