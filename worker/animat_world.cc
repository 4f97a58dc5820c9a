#include "worker/animat_world.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <btBulletDynamicsCommon.h>

namespace ercs {
namespace {

// Collision groups: an animat's parts never touch each other, everything
// else touches everything.
constexpr int kGroupStatic = btBroadphaseProxy::StaticFilter;
constexpr int kGroupAnimat = 1 << 6;
constexpr int kGroupWeight = 1 << 7;
constexpr int kMaskStatic = kGroupAnimat | kGroupWeight;
constexpr int kMaskAnimat = kGroupStatic | kGroupWeight;
constexpr int kMaskWeight = kGroupStatic | kGroupAnimat;

// Bullet's Generic6DofSpring2 angular axes.
constexpr int kTwistAxis = 3;
constexpr int kRaiseAxis = 4;
constexpr int kSwingAxis = 5;

btVector3 ToBt(const Eigen::Vector3d& v) {
  return btVector3(btScalar(v.x()), btScalar(v.y()), btScalar(v.z()));
}
Eigen::Vector3d FromBt(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

double Radians(double degrees) { return degrees * std::numbers::pi / 180.0; }

// Orthonormal frame with X along `axis` and Z as close to world up as
// possible, so that raise (about Y) is vertical bending and swing (about Z)
// horizontal bending.
Eigen::Matrix3d FrameAlong(const Eigen::Vector3d& axis) {
  const Eigen::Vector3d x = axis.normalized();
  Eigen::Vector3d y = Eigen::Vector3d::UnitZ().cross(x);
  if (y.norm() < 1e-9) y = Eigen::Vector3d::UnitY();  // vertical part: any horizontal Y
  y.normalize();
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = x.cross(y);
  return r;
}

btTransform ToBtTransform(const Eigen::Matrix3d& r, const Eigen::Vector3d& origin) {
  btMatrix3x3 basis(btScalar(r(0, 0)), btScalar(r(0, 1)), btScalar(r(0, 2)),  //
                    btScalar(r(1, 0)), btScalar(r(1, 1)), btScalar(r(1, 2)),  //
                    btScalar(r(2, 0)), btScalar(r(2, 1)), btScalar(r(2, 2)));
  return btTransform(basis, ToBt(origin));
}

Eigen::Matrix3d FromBtBasis(const btMatrix3x3& m) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m[i][j];
  return r;
}

bool Finite(const btVector3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

// The part at the end of the longest spine (ties: the first), else the last.
int TailPart(const BodyPlan& plan) {
  const Spine* longest = nullptr;
  for (const Spine& spine : plan.spines) {
    if (!spine.joints.empty() && (longest == nullptr || spine.joints.size() > longest->joints.size()))
      longest = &spine;
  }
  if (longest != nullptr) return plan.joints[longest->joints.back()].child;
  return static_cast<int>(plan.parts.size()) - 1;
}

// The spring drive solved implicitly, as PhysX solves its D6 drive. Each
// angular axis gets Spring2's spring row with Bullet's infinite-error flag,
// which makes the row apply exactly the impulse -h (k' x + c' v) of the
// stiffness and damping it holds (x the angle error, v the joint's speed).
// Before each step those are set so that the impulse is backward Euler's,
// lambda = -h (k (x + h v+) + c v+) with v+ = v + a lambda:
//   k' = k / D,  c' = (h k + c) / D,  D = 1 + h (h k + c) a,
// where a is the axis's inverse inertia (both bodies about their centres of
// mass: the largest the joint can see, so the step stays stable). At any
// stiffness v+ stays bounded, where Spring2's own explicit spring must clamp
// k to m / (16 h^2) (docs/simulation.md, "Drive"). A force limit scales the
// impulse down to limit x h.
class ImplicitSpringConstraint final : public btGeneric6DofSpring2Constraint {
 public:
  ImplicitSpringConstraint(btRigidBody& a, btRigidBody& b, const btTransform& fa, const btTransform& fb,
                           double damping_s, double force_limit)
      : btGeneric6DofSpring2Constraint(a, b, fa, fb, RO_YXZ), damping_s_(damping_s), force_limit_(force_limit) {
    m_flags |= BT_6DOF_FLAGS_USE_INFINITE_ERROR;
  }

  void set_stiffness(double k) { stiffness_ = k; }

  void getInfo2(btConstraintInfo2* info) override {
    // getInfo1 has just computed this step's axes and angles
    if (stiffness_ > 0) {
      const double h = 1.0 / info->fps;
      const double k = stiffness_;
      const double c = stiffness_ * damping_s_;
      const btRigidBody& ra = getRigidBodyA();
      const btRigidBody& rb = getRigidBodyB();
      for (int i = 0; i < 3; ++i) {
        const btVector3 ax = getAxis(i);
        const double inv_inertia = double(ax.dot(ra.getInvInertiaTensorWorld() * ax)) +
                                   double(ax.dot(rb.getInvInertiaTensorWorld() * ax));
        const double d = 1 + h * (h * k + c) * inv_inertia;
        double ks = k / d, kd = (h * k + c) / d;
        btRotationalLimitMotor2& m = m_angularLimits[i];
        if (force_limit_ > 0) {
          const double x = double(m.m_currentPosition) - double(m.m_equilibriumPoint);
          const double v = double(ra.getAngularVelocity().dot(ax)) - double(rb.getAngularVelocity().dot(ax));
          const double torque = std::abs(ks * x + kd * v);
          if (torque > force_limit_) {
            ks *= force_limit_ / torque;
            kd *= force_limit_ / torque;
          }
        }
        m.m_springStiffness = btScalar(ks);
        m.m_springDamping = btScalar(kd);
        m.m_springStiffnessLimited = false;
        m.m_springDampingLimited = false;
      }
    }
    btGeneric6DofSpring2Constraint::getInfo2(info);
  }

 private:
  double damping_s_;
  double force_limit_;
  double stiffness_ = 0;
};

}  // namespace

// Where the animat starts: the plan moved so that the pivot (the head's front
// end, or the centre of mass the plan is built around) is over the origin,
// turned about it by the spawn heading, then lifted so that its lowest corner
// clears the ground and any scene box under it.
struct AnimatWorld::SpawnPose {
  Eigen::Matrix3d heading;               // rotation about the vertical
  Eigen::Vector3d pivot;                 // plan point put over the origin (turned about it)
  std::vector<Eigen::Matrix3d> frames;   // per part: X along the part's axis
  std::vector<Eigen::Vector3d> centers;  // per part, before the lift
  Eigen::Vector3d lift;                  // added to every position
  Eigen::Vector3d offset;                // the scenario's move, in `centers` already
};

namespace {

// Each part's axis-aligned bounding box at spawn, before the lift.
std::vector<Eigen::AlignedBox3d> PartBoxes(const BodyPlan& plan, const std::vector<Eigen::Matrix3d>& frames,
                                           const std::vector<Eigen::Vector3d>& centers) {
  std::vector<Eigen::AlignedBox3d> boxes(plan.parts.size());
  for (size_t i = 0; i < plan.parts.size(); ++i) {
    const Part& part = plan.parts[i];
    const Eigen::Vector3d half(0.5 * (part.end - part.start).norm(), 0.5 * part.thickness, 0.5 * part.thickness);
    const Eigen::Vector3d reach = frames[i].cwiseAbs() * half;
    boxes[i] = Eigen::AlignedBox3d(centers[i] - reach, centers[i] + reach);
  }
  return boxes;
}

// The lift that puts the lowest corner at spawn_clearance above the ground,
// or above any scene box under a part (bounding boxes, so conservative: the
// animat may drop a bit).
double LiftAboveScene(const std::vector<Eigen::AlignedBox3d>& part_boxes, const TaskScene& scene,
                      double spawn_clearance) {
  double lift_z = -INFINITY;
  for (const Eigen::AlignedBox3d& part : part_boxes) {
    lift_z = std::max(lift_z, spawn_clearance - part.min().z());
    for (const SceneBox& box : scene.boxes) {
      const Eigen::Vector3d reach = box.rotation.normalized().toRotationMatrix().cwiseAbs() * box.half_extents;
      const Eigen::AlignedBox3d aabb(box.center - reach, box.center + reach);
      const bool under = part.min().x() < aabb.max().x() && aabb.min().x() < part.max().x() &&
                         part.min().y() < aabb.max().y() && aabb.min().y() < part.max().y();
      if (under) lift_z = std::max(lift_z, aabb.max().z() + spawn_clearance - part.min().z());
    }
  }
  return lift_z;
}

}  // namespace

// The build steps run in this order; each adds its Bullet objects in a fixed
// order, which the results depend on bit for bit.
AnimatWorld::AnimatWorld(const BodyPlan& plan, const TaskScene& scene,
                         const SimulationSettings& settings, double spawn_heading_rad,
                         const WorldOptions& options, const Eigen::Vector2d& spawn_offset)
    : options_(options),
      dt_(1.0 / settings.physics_hz),
      density_(settings.density),
      torque_per_force_(settings.torque_per_force),
      servo_speed_(settings.servo_speed),
      drive_(settings.drive),
      stiffness_per_force_(SpringStiffnessPerForce(settings)),
      spring_damping_(settings.spring_damping),
      spring_force_limit_(settings.spring_force_limit) {
  CreateDynamicsWorld(settings);
  AddScene(scene);
  const SpawnPose spawn = PlanSpawn(plan, scene, settings.measured_point, spawn_heading_rad, spawn_offset);
  AddParts(plan, spawn);
  AddJoints(plan, spawn);
  if (scene.weighted && !plan.parts.empty()) AddWeight(plan, scene, spawn);
}

void AnimatWorld::CreateDynamicsWorld(const SimulationSettings& settings) {
  // Bullet's default pools hold 4096 manifolds and 4096 collision algorithms
  // (about 4 MB, zeroed on construction): most of the cost of building a
  // world. An animat needs a few hundred at most; beyond the pool Bullet
  // allocates from the heap, which changes nothing but where they live.
  btDefaultCollisionConstructionInfo pools;
  pools.m_defaultMaxPersistentManifoldPoolSize = options_.collision_pool_size;
  pools.m_defaultMaxCollisionAlgorithmPoolSize = options_.collision_pool_size;
  config_ = std::make_unique<btDefaultCollisionConfiguration>(pools);
  dispatcher_ = std::make_unique<btCollisionDispatcher>(config_.get());
  broadphase_ = std::make_unique<btDbvtBroadphase>();
  solver_ = std::make_unique<btSequentialImpulseConstraintSolver>();
  world_ = std::make_unique<btDiscreteDynamicsWorld>(dispatcher_.get(), broadphase_.get(),
                                                     solver_.get(), config_.get());
  world_->setGravity(btVector3(0, 0, btScalar(-9.81)));
  world_->getSolverInfo().m_numIterations = settings.solver_iterations;
  world_->getSolverInfo().m_leastSquaresResidualThreshold = btScalar(options_.solver_residual);
  world_->getSolverInfo().m_splitImpulse = options_.split_impulse ? 1 : 0;
  if (options_.solver_mode >= 0) world_->getSolverInfo().m_solverMode = options_.solver_mode;
}

void AnimatWorld::AddStatic(std::unique_ptr<btCollisionShape> shape, const btTransform& pose, double friction) {
  btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, shape.get());
  info.m_startWorldTransform = pose;
  info.m_friction = btScalar(friction);
  auto body = std::make_unique<btRigidBody>(info);
  world_->addRigidBody(body.get(), kGroupStatic, kMaskStatic);
  shapes_.push_back(std::move(shape));
  statics_.push_back(std::move(body));
}

// The ground plane z = 0 and the scene's static boxes.
void AnimatWorld::AddScene(const TaskScene& scene) {
  btTransform identity;
  identity.setIdentity();
  AddStatic(std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0), identity, scene.ground_friction);
  for (const SceneBox& box : scene.boxes) {
    const Eigen::Matrix3d r = box.rotation.normalized().toRotationMatrix();
    AddStatic(std::make_unique<btBoxShape>(ToBt(box.half_extents)), ToBtTransform(r, box.center), box.friction);
  }
}

AnimatWorld::SpawnPose AnimatWorld::PlanSpawn(const BodyPlan& plan, const TaskScene& scene,
                                              MeasuredPoint measured, double spawn_heading_rad,
                                              const Eigen::Vector2d& spawn_offset) const {
  SpawnPose spawn;
  spawn.heading = Eigen::AngleAxisd(spawn_heading_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  // Appendix D's CliqueMorphology::start creates the head from the origin
  // backwards, (0, 2, 0) to (-1, 2, 0) in PhysX's Y-up frame; the plan itself
  // is built around its centre of mass (common/body_plan.h).
  spawn.pivot = Eigen::Vector3d::Zero();
  if (measured == MeasuredPoint::kHead && !plan.parts.empty())
    spawn.pivot = Eigen::Vector3d(plan.parts[0].start.x(), plan.parts[0].start.y(), 0);
  const int n = static_cast<int>(plan.parts.size());
  spawn.frames.resize(n);
  spawn.centers.resize(n);
  for (int i = 0; i < n; ++i) {
    const Part& part = plan.parts[i];
    spawn.frames[i] = FrameAlong(spawn.heading * part.Axis());
    spawn.centers[i] = spawn.heading * (part.Center() - spawn.pivot);
    spawn.centers[i].x() += spawn_offset.x();  // + 0.0 when nominal: no bit changes
    spawn.centers[i].y() += spawn_offset.y();
  }
  const double lift_z = LiftAboveScene(PartBoxes(plan, spawn.frames, spawn.centers), scene, options_.spawn_clearance);
  spawn.lift = Eigen::Vector3d(0, 0, n > 0 ? lift_z : 0);
  spawn.offset = Eigen::Vector3d(spawn_offset.x(), spawn_offset.y(), 0);
  return spawn;
}

// Parts: boxes along their axis, mass from volume.
void AnimatWorld::AddParts(const BodyPlan& plan, const SpawnPose& spawn) {
  const int n = static_cast<int>(plan.parts.size());
  part_half_length_.resize(n);
  for (int i = 0; i < n; ++i) {
    const Part& part = plan.parts[i];
    const double length = (part.end - part.start).norm();
    part_half_length_[i] = 0.5 * length;
    auto shape = std::make_unique<btBoxShape>(
        btVector3(btScalar(0.5 * length), btScalar(0.5 * part.thickness),
                  btScalar(0.5 * part.thickness)));
    const double min_half = 0.5 * std::min(length, part.thickness);
    shape->setMargin(btScalar(std::min(options_.collision_margin, 0.25 * min_half)));
    const btScalar mass = btScalar(density_ * length * part.thickness * part.thickness);
    btVector3 inertia(0, 0, 0);
    shape->calculateLocalInertia(mass, inertia);
    btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, shape.get(), inertia);
    info.m_startWorldTransform = ToBtTransform(spawn.frames[i], spawn.centers[i] + spawn.lift);
    info.m_friction = btScalar(options_.part_friction);
    auto body = std::make_unique<btRigidBody>(info);
    body->setActivationState(DISABLE_DEACTIVATION);
    world_->addRigidBody(body.get(), kGroupAnimat, kMaskAnimat);
    shapes_.push_back(std::move(shape));
    parts_.push_back(std::move(body));
  }
}

// Joints: X along the child (twist), Y raise, Z swing; linear DOFs locked.
void AnimatWorld::AddJoints(const BodyPlan& plan, const SpawnPose& spawn) {
  for (const Joint& joint : plan.joints) {
    const Eigen::Matrix3d frame = FrameAlong(spawn.heading * joint.axis);
    const btTransform pose =
        ToBtTransform(frame, spawn.heading * (joint.anchor - spawn.pivot) + spawn.offset + spawn.lift);
    btRigidBody& a = *parts_[joint.parent];
    btRigidBody& b = *parts_[joint.child];
    const btTransform frame_a = a.getWorldTransform().inverse() * pose;
    const btTransform frame_b = b.getWorldTransform().inverse() * pose;
    std::unique_ptr<btGeneric6DofSpring2Constraint> c;
    if (drive_ == Drive::kSpring && options_.spring_model == WorldOptions::SpringModel::kImplicit)
      c = std::make_unique<ImplicitSpringConstraint>(a, b, frame_a, frame_b, spring_damping_, spring_force_limit_);
    else
      c = std::make_unique<btGeneric6DofSpring2Constraint>(a, b, frame_a, frame_b, RO_YXZ);
    c->setLinearLowerLimit(btVector3(0, 0, 0));
    c->setLinearUpperLimit(btVector3(0, 0, 0));
    const btVector3 limit(btScalar(Radians(options_.twist_limit_deg)),
                          btScalar(Radians(options_.raise_limit_deg)),
                          btScalar(Radians(options_.swing_limit_deg)));
    c->setAngularLowerLimit(-limit);
    c->setAngularUpperLimit(limit);
    ConfigureMotors(*c);
    world_->addConstraint(c.get(), /*disableCollisionsBetweenLinkedBodies=*/true);
    joints_.push_back(std::move(c));
  }
  limit_armed_.assign(3 * joints_.size(), 1);  // as built: every limit set
  if (drive_ == Drive::kSpring) {
    joint_stiffness_.assign(joints_.size(), 0);
    joint_target_.assign(joints_.size(), {0, 0, 0});
    joint_inv_inertia_.resize(joints_.size());
    for (size_t j = 0; j < joints_.size(); ++j) {
      const btGeneric6DofSpring2Constraint& c = *joints_[j];
      const btVector3& ia = c.getRigidBodyA().getInvInertiaDiagLocal();
      const btVector3& ib = c.getRigidBodyB().getInvInertiaDiagLocal();
      joint_inv_inertia_[j] = double(ia[ia.maxAxis()]) + double(ib[ib.maxAxis()]);
    }
  }
}

// Motors: a servo per angular axis, off (no torque) until the first target;
// for the spring drive Spring2's spring row, off until the first target
// (its stiffness set per step by ImplicitSpringConstraint, or Bullet's own).
void AnimatWorld::ConfigureMotors(btGeneric6DofSpring2Constraint& c) const {
  if (drive_ == Drive::kSpring) {
    const bool limited = options_.spring_model == WorldOptions::SpringModel::kBulletLimited;
    for (int axis = kTwistAxis; axis <= kSwingAxis; ++axis) {
      c.enableSpring(axis, false);
      c.setStiffness(axis, 0, limited);
      c.setDamping(axis, 0, limited);
      c.setEquilibriumPoint(axis, 0);
      c.setParam(BT_CONSTRAINT_STOP_ERP, btScalar(options_.limit_erp), axis);
    }
    return;
  }
  for (int axis = kTwistAxis; axis <= kSwingAxis; ++axis) {
    c.setServo(axis, true);
    c.setServoTarget(axis, 0);
    c.setTargetVelocity(axis, btScalar(servo_speed_));
    c.setMaxMotorForce(axis, 0);
    c.enableMotor(axis, false);
    c.setParam(BT_CONSTRAINT_ERP, btScalar(std::min(1.0, options_.servo_gain * dt_)), axis);
    c.setParam(BT_CONSTRAINT_STOP_ERP, btScalar(options_.limit_erp), axis);
  }
}

// Task 3: a cube behind the tail, tied to the tail's end by a damped spring
// of fixed rest length (report §3.4.4: "a fixed-length damper spring joint").
void AnimatWorld::AddWeight(const BodyPlan& plan, const TaskScene& scene, const SpawnPose& spawn) {
  tail_part_ = TailPart(plan);
  tether_rest_ = scene.weight_tether;
  const btTransform& tail = parts_[tail_part_]->getWorldTransform();
  const Eigen::Vector3d tail_end = FromBt(tail * btVector3(btScalar(part_half_length_[tail_part_]), 0, 0));
  Eigen::Vector3d out = spawn.frames[tail_part_].col(0);
  out.z() = 0;
  if (out.norm() < 1e-9) out = -Eigen::Vector3d::UnitX();
  out.normalize();
  Eigen::Vector3d at = tail_end + scene.weight_tether * out;
  at.z() = 0.5 * scene.weight_edge + options_.spawn_clearance;
  const double half = 0.5 * scene.weight_edge;
  auto shape = std::make_unique<btBoxShape>(btVector3(btScalar(half), btScalar(half), btScalar(half)));
  shape->setMargin(btScalar(std::min(options_.collision_margin, 0.25 * half)));
  const btScalar mass = btScalar(scene.weight_mass);
  btVector3 inertia(0, 0, 0);
  shape->calculateLocalInertia(mass, inertia);
  btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, shape.get(), inertia);
  info.m_startWorldTransform = ToBtTransform(Eigen::Matrix3d::Identity(), at);
  info.m_friction = btScalar(options_.part_friction);
  weight_ = std::make_unique<btRigidBody>(info);
  weight_->setActivationState(DISABLE_DEACTIVATION);
  world_->addRigidBody(weight_.get(), kGroupWeight, kMaskWeight);
  shapes_.push_back(std::move(shape));
}

AnimatWorld::~AnimatWorld() {
  for (auto& c : joints_) world_->removeConstraint(c.get());
  if (weight_) world_->removeRigidBody(weight_.get());
  for (auto& b : parts_) world_->removeRigidBody(b.get());
  for (auto& b : statics_) world_->removeRigidBody(b.get());
}

void AnimatWorld::SetJointTarget(int joint, const JointTarget& target) {
  if (drive_ == Drive::kSpring) return SetSpringTarget(joint, target);
  btGeneric6DofSpring2Constraint& c = *joints_[joint];
  const double force = std::isfinite(target.force) ? std::max(0.0, target.force) : 0.0;
  // Spring2 (Bullet 3.24) takes the limit as a torque and divides it by the
  // step rate itself, so the motors do not depend on physics_hz
  const btScalar torque = btScalar(force * torque_per_force_);
  const bool on = torque > 0;
  const double raise = std::isfinite(target.raise_deg) ? target.raise_deg : 0.0;
  const double swing = std::isfinite(target.swing_deg) ? target.swing_deg : 0.0;
  // Bullet's angles are those of the parent frame seen from the child: a
  // positive Y angle lifts the child's tip, a positive Z angle turns it right
  c.setServoTarget(kTwistAxis, 0);
  c.setServoTarget(kRaiseAxis, btScalar(Radians(raise)));
  c.setServoTarget(kSwingAxis, btScalar(-Radians(swing)));
  for (int axis = kTwistAxis; axis <= kSwingAxis; ++axis) {
    c.enableMotor(axis, on);
    c.setMaxMotorForce(axis, torque);
  }
}

void AnimatWorld::SetSpringTarget(int joint, const JointTarget& target) {
  btGeneric6DofSpring2Constraint& c = *joints_[joint];
  const double force = std::isfinite(target.force) ? std::max(0.0, target.force) : 0.0;
  const double k = force * stiffness_per_force_;
  const bool on = k > 0;
  const double raise = std::isfinite(target.raise_deg) ? target.raise_deg : 0.0;
  const double swing = std::isfinite(target.swing_deg) ? target.swing_deg : 0.0;
  // the signs of the servo's (SetJointTarget)
  const std::array<double, 3> aim = {0, Radians(raise), -Radians(swing)};
  joint_stiffness_[joint] = k;
  joint_target_[joint] = aim;
  const bool implicit = options_.spring_model == WorldOptions::SpringModel::kImplicit;
  if (implicit) static_cast<ImplicitSpringConstraint&>(c).set_stiffness(k);
  const bool limited = options_.spring_model == WorldOptions::SpringModel::kBulletLimited;
  for (int axis = kTwistAxis; axis <= kSwingAxis; ++axis) {
    c.setEquilibriumPoint(axis, btScalar(aim[axis - kTwistAxis]));
    c.setStiffness(axis, btScalar(k), limited);
    c.setDamping(axis, btScalar(k * spring_damping_), limited);
    c.enableSpring(axis, on);
  }
}

void AnimatWorld::ApplyTetherForce() {
  if (!weight_) return;
  btRigidBody& tail = *parts_[tail_part_];
  const btVector3 local_end(btScalar(part_half_length_[tail_part_]), 0, 0);
  const btVector3 anchor = tail.getWorldTransform() * local_end;
  const btVector3 rel_anchor = anchor - tail.getCenterOfMassPosition();
  const btVector3 d = weight_->getCenterOfMassPosition() - anchor;
  const btScalar length = d.length();
  if (!(length > btScalar(1e-6))) return;
  const btVector3 dir = d / length;
  const btVector3 v_anchor = tail.getVelocityInLocalPoint(rel_anchor);
  const btScalar stretch_rate = (weight_->getLinearVelocity() - v_anchor).dot(dir);
  // force on the tail, towards the weight when stretched
  const btScalar pull = btScalar(options_.tether_stiffness) * (length - btScalar(tether_rest_)) +
                        btScalar(options_.tether_damping) * stretch_rate;
  tail.applyForce(pull * dir, rel_anchor);
  weight_->applyCentralForce(-pull * dir);
}

namespace {
double AxisLimitRad(const WorldOptions& o, int axis) {
  switch (axis) {
    case kTwistAxis: return Radians(o.twist_limit_deg);
    case kRaiseAxis: return Radians(o.raise_limit_deg);
    default: return Radians(o.swing_limit_deg);
  }
}
}  // namespace

// Spring2 gives an axis with lower < upper limit two solver rows every step,
// one per limit, even far inside the range, where both stay slack (impulse 0).
// A slack row applies no impulse, so an axis is armed only while its angle
// could come within reach of a limit: Bullet lets a joint approach a limit
// at up to stop_erp * distance / dt, so a row can bind only if the relative
// speed exceeds that (an active-set approximation: intermediate solver
// iterates may overshoot; docs/simulation.md, "Limit rows"). The test uses the angle Bullet computed at the start
// of the previous step, the relative angular speed now and the servo's top
// speed, doubled, plus a margin. Disarmed axes are free (lower > upper);
// the servo rows do not depend on the limits while targets lie inside them.
void AnimatWorld::ArmLimitRows() {
  const double stop_erp = std::max(options_.limit_erp, 1e-3);
  const double margin = Radians(options_.limit_row_margin_deg);
  for (size_t j = 0; j < joints_.size(); ++j) {
    btGeneric6DofSpring2Constraint& c = *joints_[j];
    const double speed =
        (c.getRigidBodyB().getAngularVelocity() - c.getRigidBodyA().getAngularVelocity()).length();
    for (int axis = kTwistAxis; axis <= kSwingAxis; ++axis) {
      const double limit = AxisLimitRad(options_, axis);
      const double angle = double(c.getAngle(axis - kTwistAxis));
      // the most the drive can add to the joint's speed within the step: the
      // servo's top speed, or the spring's impulse over the smallest inertia
      const double drive_speed = drive_ == Drive::kServo
                                     ? servo_speed_
                                     : dt_ * joint_stiffness_[j] * joint_inv_inertia_[j] *
                                           std::abs(angle - joint_target_[j][axis - kTwistAxis]);
      // one step of the previous angle's age, then one step of approach
      const double reach = 2 * (speed + drive_speed) * dt_ / stop_erp + speed * dt_ + margin;
      const double distance = limit - std::abs(angle);
      const char armed = distance < reach;
      char& state = limit_armed_[3 * j + (axis - kTwistAxis)];
      if (armed == state) continue;
      state = armed;
      if (armed)
        c.setLimit(axis, btScalar(-limit), btScalar(limit));
      else
        c.setLimit(axis, 1, -1);
    }
  }
}

int AnimatWorld::armed_limit_axes() const {
  int n = 0;
  for (char a : limit_armed_) n += a;
  return n;
}

void AnimatWorld::Step() {
  if (options_.lazy_limit_rows) ArmLimitRows();
  ApplyTetherForce();
  // maxSubSteps = 0: exactly one internal step of dt, no interpolation
  world_->stepSimulation(btScalar(dt_), 0);
  ++steps_;
}

Eigen::Vector3d AnimatWorld::PartPosition(int part) const {
  return FromBt(parts_[part]->getCenterOfMassPosition());
}

Eigen::Quaterniond AnimatWorld::PartRotation(int part) const {
  const btQuaternion q = parts_[part]->getOrientation();
  return Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z());
}

Eigen::Vector3d AnimatWorld::WeightPosition() const {
  return FromBt(weight_->getCenterOfMassPosition());
}

double AnimatWorld::PartMass(int part) const {
  const btScalar inv = parts_[part]->getInvMass();
  return inv > 0 ? 1.0 / inv : 0.0;
}

Eigen::Vector3d AnimatWorld::MeasuredPosition(MeasuredPoint point) const {
  if (point == MeasuredPoint::kHead && num_parts() > 0) return PartPosition(0);
  return CenterOfMass();
}

Eigen::Vector3d AnimatWorld::CenterOfMass() const {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double mass = 0;
  for (int i = 0; i < num_parts(); ++i) {
    const double m = PartMass(i);
    sum += m * PartPosition(i);
    mass += m;
  }
  return mass > 0 ? Eigen::Vector3d(sum / mass) : sum;
}

Eigen::Vector3d AnimatWorld::HeadDirection() const {
  if (parts_.empty()) return Eigen::Vector3d::UnitX();
  return FromBt(parts_[0]->getWorldTransform().getBasis().getColumn(0));
}

JointAngles AnimatWorld::MeasureJoint(int joint) const {
  const btGeneric6DofSpring2Constraint& c = *joints_[joint];
  const btTransform a = c.getRigidBodyA().getWorldTransform() * c.getFrameOffsetA();
  const btTransform b = c.getRigidBodyB().getWorldTransform() * c.getFrameOffsetB();
  // Bullet limits the YXZ Euler angles of the parent frame seen from the
  // child: m = Ry(y) Rx(x) Rz(z) with m = child^-1 * parent. Twist (X) is the
  // middle angle, and it stays small, so the decomposition never nears
  // gimbal lock.
  const Eigen::Matrix3d m = FromBtBasis(b.getBasis()).transpose() * FromBtBasis(a.getBasis());
  const double x = std::asin(std::clamp(-m(1, 2), -1.0, 1.0));
  const double y = std::atan2(m(0, 2), m(2, 2));
  const double z = std::atan2(m(1, 0), m(1, 1));
  // signs as documented: raise lifts the tip, swing turns it left
  JointAngles angles;
  angles.twist_rad = -x;
  angles.raise_rad = y;
  angles.swing_rad = -z;
  return angles;
}

std::optional<std::string> AnimatWorld::CheckHealth() const {
  auto check = [&](const btRigidBody& body, const std::string& name) -> std::optional<std::string> {
    const btVector3 p = body.getCenterOfMassPosition();
    const btVector3 v = body.getLinearVelocity();
    const btVector3 w = body.getAngularVelocity();
    const btQuaternion q = body.getOrientation();
    const bool finite_q = std::isfinite(q.x()) && std::isfinite(q.y()) && std::isfinite(q.z()) &&
                          std::isfinite(q.w());
    if (!Finite(p) || !Finite(v) || !Finite(w) || !finite_q)
      return name + " has a non-finite position or velocity";
    if (p.length() > options_.max_position)
      return name + " is " + std::to_string(p.length()) + " m from the origin";
    if (v.length() > options_.max_speed)
      return name + " moves at " + std::to_string(v.length()) + " m/s";
    if (w.length() > options_.max_angular_speed)
      return name + " spins at " + std::to_string(w.length()) + " rad/s";
    return std::nullopt;
  };
  for (int i = 0; i < num_parts(); ++i) {
    if (auto bad = check(*parts_[i], "part " + std::to_string(i))) return bad;
  }
  if (weight_) {
    if (auto bad = check(*weight_, "the weight")) return bad;
  }
  return std::nullopt;
}

}  // namespace ercs
