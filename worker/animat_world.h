// The Bullet world of one evaluation: an animat built from a BodyPlan, lying
// in the static scene of a TaskScene (ground plane, probes, slopes, blocks),
// plus the task-3 weight when the scene asks for it.
//
// An AnimatWorld owns every Bullet object it creates (one owner, freed in the
// right order by the destructor) and shares nothing with other worlds, so
// worlds in different threads or processes never interact. Not thread-safe:
// one thread drives one world. Physical constants that are not job settings
// live in WorldOptions; docs/simulation.md explains each of them.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/body_plan.h"
#include "common/spine_controller.h"
#include "common/task.h"

class btBroadphaseInterface;
class btBoxShape;
class btCollisionDispatcher;
class btCollisionShape;
class btDefaultCollisionConfiguration;
class btDiscreteDynamicsWorld;
class btGeneric6DofSpring2Constraint;
class btRigidBody;
class btSequentialImpulseConstraintSolver;
class btTransform;
class btTypedConstraint;

namespace ercs {

// Fixed physical constants of the worker (versioned with the binary, not sent
// with jobs). Defaults are the values the worker uses; tests may vary them.
struct WorldOptions {
  // (density, drive torque and servo speed are SimulationSettings: they travel with every job)
  double part_friction = 1.0;      // Bullet multiplies frictions: ground mu = scene value
  double servo_gain = 40.0;        // 1/s, commanded speed = gain * angle error (then capped)
  double twist_limit_deg = 10;     // |twist| about the child's axis
  double raise_limit_deg = 60;     // |raise|, vertical bending (positive lifts the tip)
  double swing_limit_deg = 45;     // |swing|, horizontal bending (positive turns left)
  double solver_residual = 0;      // stop iterating once the residual is below this (0: never)
  // Bullet's btContactSolverInfo knobs, for benchmarks (ercs-bench-fidelity):
  // -1 keeps Bullet's default mode (SOLVER_USE_WARMSTARTING | SOLVER_SIMD);
  // else the SOLVER_* flags to use. split_impulse true is Bullet's default.
  int solver_mode = -1;
  bool split_impulse = true;
  // Hand an axis's two limit rows to the solver only while the joint could
  // reach that limit within the step (docs/simulation.md, "Limit rows").
  bool lazy_limit_rows = true;
  double limit_row_margin_deg = 2;  // added to the reach of one step
  int collision_pool_size = 256;     // manifolds and algorithms pooled per world (Bullet: 4096)
  double limit_erp = 0.8;          // fraction of a limit violation corrected per step
  double collision_margin = 0.01;  // m, Bullet's convex margin of the boxes
  double spawn_clearance = 0.01;   // m, lowest part corner above the ground at spawn
  double tether_stiffness = 1000;  // N/m, task-3 spring: stiff, so its length stays near the rest length
  double tether_damping = 20;      // N s/m, task-3 damper (along the tether)
  double max_position = 1e4;       // m; beyond this a body counts as exploded
  double max_speed = 1e3;          // m/s
  double max_angular_speed = 1e4;  // rad/s
  // How the spring drive is solved (docs/simulation.md, "Drive"): by
  // backward Euler (ImplicitSpringConstraint: Spring2's spring row, its
  // stiffness and damping set each step from the joint's inverse inertia;
  // the default), or with Bullet's own explicit Spring2 spring, which when
  // limited clamps the stiffness to m / (16 dt^2) of the lighter side
  // (benchmarks).
  enum class SpringModel { kImplicit, kBulletLimited, kBulletUnlimited };
  SpringModel spring_model = SpringModel::kImplicit;
};

// Relative orientation of a joint's child frame in its parent frame, as the
// Bullet XYZ Euler angles of the constraint, signs as in WorldOptions.
struct JointAngles {
  double twist_rad = 0;
  double raise_rad = 0;
  double swing_rad = 0;
};

class AnimatWorld {
 public:
  // Builds the world: `plan` rotated by `spawn_heading_rad` about the vertical
  // axis through the origin and lifted to `spawn_clearance`. `plan` and `scene`
  // are copied where needed; they need not outlive the world. The settings
  // must be valid (ValidateSimulationSettings in evaluate.h).
  // `spawn_offset` (m, a scenario's perturbation) moves the whole animat in
  // the ground plane before the lift.
  AnimatWorld(const BodyPlan& plan, const TaskScene& scene, const SimulationSettings& settings,
              double spawn_heading_rad, const WorldOptions& options = {},
              const Eigen::Vector2d& spawn_offset = Eigen::Vector2d::Zero());
  ~AnimatWorld();
  AnimatWorld(const AnimatWorld&) = delete;
  AnimatWorld& operator=(const AnimatWorld&) = delete;

  // Drives the raise and swing axes of `joint` towards `target` (degrees) and
  // twist towards 0: servos with a torque limit of force * torque_per_force,
  // or springs of stiffness force * SpringStiffnessPerForce (common/task.h).
  void SetJointTarget(int joint, const JointTarget& target);

  // One fixed physics step of 1/physics_hz with exactly one internal substep.
  void Step();

  int num_parts() const { return static_cast<int>(parts_.size()); }
  int num_joints() const { return static_cast<int>(joints_.size()); }
  int64_t steps() const { return steps_; }
  bool has_weight() const { return weight_ != nullptr; }

  Eigen::Vector3d PartPosition(int part) const;
  Eigen::Quaterniond PartRotation(int part) const;
  Eigen::Vector3d WeightPosition() const;  // only if has_weight()
  double PartMass(int part) const;
  // Mass-weighted mean of the parts' centres (the weight is not included).
  Eigen::Vector3d CenterOfMass() const;
  // The point eq. 3.1 measures: the head box's centre, or the centre of mass.
  Eigen::Vector3d MeasuredPosition(MeasuredPoint point) const;
  // World direction of the head part's axis (part 0).
  Eigen::Vector3d HeadDirection() const;
  // Angles measured from the two bodies' transforms, not from the solver.
  JointAngles MeasureJoint(int joint) const;

  // Empty if every body is finite and within the absurdity bounds, else a
  // sentence naming the first offending body and quantity.
  std::optional<std::string> CheckHealth() const;

  // Escape hatches for benchmarks and tests (fault injection).
  btDiscreteDynamicsWorld& dynamics() { return *world_; }
  btRigidBody& part_body(int part) { return *parts_[part]; }

  // Angular limit rows currently handed to the solver (2 per armed axis).
  int armed_limit_axes() const;

 private:
  struct SpawnPose;  // where each part starts (animat_world.cc)

  // The constructor's build steps, in the order they run.
  void CreateDynamicsWorld(const SimulationSettings& settings);
  void AddScene(const TaskScene& scene);
  void AddStatic(std::unique_ptr<btCollisionShape> shape, const btTransform& pose, double friction);
  SpawnPose PlanSpawn(const BodyPlan& plan, const TaskScene& scene, MeasuredPoint measured,
                      double spawn_heading_rad, const Eigen::Vector2d& spawn_offset) const;
  void AddParts(const BodyPlan& plan, const SpawnPose& spawn);
  void AddJoints(const BodyPlan& plan, const SpawnPose& spawn);
  void ConfigureMotors(btGeneric6DofSpring2Constraint& c) const;
  void AddWeight(const BodyPlan& plan, const TaskScene& scene, const SpawnPose& spawn);

  void SetSpringTarget(int joint, const JointTarget& target);
  void ApplyTetherForce();
  void ArmLimitRows();

  WorldOptions options_;
  double dt_;
  double density_;           // SimulationSettings::density
  double torque_per_force_;  // SimulationSettings::torque_per_force
  double servo_speed_;       // SimulationSettings::servo_speed
  Drive drive_;              // SimulationSettings::drive
  double stiffness_per_force_;  // spring: N m/rad per unit force
  double spring_damping_;       // spring: s (damping = stiffness x this)
  double spring_force_limit_;   // spring: N m, 0 none
  int64_t steps_ = 0;

  // Declaration order is destruction order reversed: the world goes before
  // its solver, broadphase, dispatcher and configuration; constraints and
  // bodies are removed from the world by the destructor first.
  std::unique_ptr<btDefaultCollisionConfiguration> config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver_;
  std::unique_ptr<btDiscreteDynamicsWorld> world_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btRigidBody>> statics_;
  std::vector<std::unique_ptr<btRigidBody>> parts_;
  std::unique_ptr<btRigidBody> weight_;
  std::vector<std::unique_ptr<btGeneric6DofSpring2Constraint>> joints_;

  std::vector<double> part_half_length_;
  std::vector<char> limit_armed_;  // per joint and angular axis (3 per joint)
  // spring: each joint's stiffness now (N m/rad), its bodies' largest inverse
  // principal inertia summed (for the limit rows' reach), and its targets (rad)
  std::vector<double> joint_stiffness_;
  std::vector<double> joint_inv_inertia_;
  std::vector<std::array<double, 3>> joint_target_;
  int tail_part_ = -1;
  double tether_rest_ = 0;
};

}  // namespace ercs
