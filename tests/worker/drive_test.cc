// The drive (issue 28): the servo is the physics every stored sweep ran, bit
// for bit; the spring is the report's drive, its strength the drive ratio.
#include <cmath>
#include <string>
#include <vector>

#include <btBulletDynamicsCommon.h>
#include <gtest/gtest.h>

#include "common/task.h"
#include "tests/worker/world_driver.h"
#include "worker/animat_world.h"
#include "worker/evaluate.h"

namespace ercs {
namespace {

using testing::BuiltinPlan;

struct Golden {
  const char* morphology;
  Task task;
  double seconds;  // 0: the task's own duration
  std::vector<double> genes;
  double fitness;
};

// Genes drawn once (Python's random.Random(28), frequency genes in [0.3, 1]);
// fitness as printed (shortest round trip) by `ercs-worker eval` built at
// d1bdf1b, the last commit before the drive was a setting.
const std::vector<Golden>& Goldens() {
  static const std::vector<Golden> g = {
    {"snake-0", Task::kLevel, 3, {0.37907, 0.130852, 0.597261, 0.178045}, 0.4332612530926418},
    {"snake-1", Task::kRotation, 3, {0.392748, 0.464099, 0.417568, 0.213329}, 3.1321180707115412},
    {"snake-1", Task::kLevel, 0, {0.392748, 0.464099, 0.417568, 0.213329}, 1.7705555196430005},
    {"snake-1", Task::kRotation, 0, {0.392748, 0.464099, 0.417568, 0.213329}, 5.551499981774964},
    {"snake-1", Task::kSlippery, 0, {0.392748, 0.464099, 0.417568, 0.213329}, 3.0976187225610032},
    {"snake-1", Task::kWeighted, 0, {0.392748, 0.464099, 0.417568, 0.213329}, 2.260057645215643},
    {"snake-1", Task::kUnlevel, 0, {0.392748, 0.464099, 0.417568, 0.213329}, 0.5858788478849507},
    {"snake-1", Task::kRough, 0, {0.392748, 0.464099, 0.417568, 0.213329}, 0.10766488573544886},
    {"snake-2", Task::kSlippery, 3, {0.574174, 0.842264, 0.131102, 0.187586}, 0.2990175759646368},
    {"snake-3", Task::kWeighted, 3, {0.319457, 0.239887, 0.094985, 0.98474}, 0.6766717379515468},
    {"starfish-0", Task::kUnlevel, 3, {0.520188, 0.98901, 0.129438, 0.904, 0.654518, 0.690574, 0.662218, 0.270688, 0.462788, 0.679459, 0.131426, 0.013234}, 0.31180085986719713},
    {"starfish-1", Task::kRough, 3, {0.839736, 0.633039, 0.260113, 0.520341, 0.936939, 0.278909, 0.123819, 0.417237, 0.417277, 0.368108, 0.032622, 0.763741, 0.864532, 0.373649, 0.377531, 0.257503}, -0.004761772244931961},
    {"starfish-2", Task::kLevel, 3, {0.967716, 0.877739, 0.662395, 0.174953, 0.420655, 0.767302, 0.189754, 0.688545, 0.594726, 0.031054, 0.197673, 0.913342, 0.525655, 0.674641, 0.761624, 0.39858, 0.649388, 0.860179, 0.727017, 0.520954}, 0.4208404182546804},
    {"starfish-3", Task::kRotation, 3, {0.681263, 0.448244, 0.426528, 0.671031, 0.47053, 0.865503, 0.294359, 0.231325, 0.974581, 0.015111, 0.40711, 0.552571}, 27.782530504732037},
    {"insect-0", Task::kSlippery, 3, {0.607898, 0.829505, 0.673525, 0.504262, 0.30249, 0.98465, 0.36548, 0.359823, 0.453712, 0.196451, 0.102626, 0.131365, 0.770749, 0.296268, 0.510853, 0.652582, 0.350473, 0.760013, 0.194244, 0.80484, 0.921519, 0.451048, 0.319511, 0.505936, 0.930059, 0.978675, 0.715946, 0.400906}, 0.3902109158762373},
    {"insect-1", Task::kWeighted, 3, {0.580093, 0.697082, 0.329888, 0.789353, 0.539415, 0.57585, 0.519989, 0.525331, 0.889112, 0.890398, 0.780806, 0.644072, 0.577669, 0.391958, 0.460957, 0.84943, 0.815011, 0.091061, 0.243705, 0.061878, 0.512939, 0.827412, 0.626592, 0.021926, 0.825085, 0.616577, 0.476159, 0.030839, 0.31175, 0.07113, 0.876196, 0.408968, 0.340384, 0.812982, 0.483555, 0.342305, 0.575072, 0.20709, 0.034818, 0.788281, 0.918354, 0.350642, 0.575721, 0.868842, 0.317116, 0.998543, 0.115745, 0.37283, 0.343909, 0.201363, 0.159731, 0.25602}, 0.575257098365973},
    {"insect-2", Task::kUnlevel, 3, {0.616082, 0.636671, 0.496371, 0.739243, 0.961837, 0.221458, 0.359292, 0.584556, 0.442896, 0.038509, 0.830732, 0.510099, 0.560514, 0.64657, 0.276478, 0.371673, 0.404449, 0.42798, 0.318271, 0.550048, 0.912498, 0.784808, 0.66011, 0.585658, 0.904046, 0.165666, 0.951118, 0.160636, 0.915943, 0.494322, 0.703901, 0.977249, 0.324545, 0.318149, 0.124757, 0.310983, 0.475988, 0.659802, 0.837203, 0.258826, 0.586168, 0.117498, 0.082238, 0.16197}, 0.19568809709728352},
    {"insect-3", Task::kRough, 3, {0.344363, 0.841138, 0.2937, 0.684289, 0.836315, 0.241043, 0.455422, 0.628314, 0.617537, 0.621422, 0.076743, 0.859944, 0.994583, 0.9656, 0.796104, 0.593897, 0.451673, 0.105901, 0.438575, 0.197542, 0.730385, 0.932717, 0.271923, 0.58618, 0.45706, 0.966413, 0.650743, 0.598749, 0.65921, 0.235057, 0.940764, 0.485026, 0.97125, 0.773424, 0.891269, 0.323203}, 0.20131234201808834},
  };
  return g;
}

TEST(Drive, ServoReproducesTheResultsOfTheBinaryBeforeTheDriveWasASettingBitForBit) {
  for (const Golden& c : Goldens()) {
    const BodyPlan plan = BuiltinPlan(c.morphology);
    EvaluationInput input;
    input.plan = &plan;
    input.task = c.task;
    input.genes = c.genes;
    if (c.seconds > 0) input.simulation.locomotion_seconds = input.simulation.rotation_seconds = c.seconds;
    ASSERT_EQ(input.simulation.drive, Drive::kServo);
    const EvaluationResult r = Evaluate(input);
    EXPECT_TRUE(r.valid) << r.invalid_reason;
    EXPECT_EQ(r.fitness, c.fitness) << c.morphology << " " << TaskName(c.task);
  }
}

TEST(Drive, AMotionlessSnakeScoresTheReportsFloorUnderTheSpring) {
  const BodyPlan plan = BuiltinPlan("snake-1");
  for (Task task : {Task::kLevel, Task::kWeighted}) {
    EvaluationInput input;
    input.plan = &plan;
    input.task = task;
    input.genes = {0, 0.5, 0.5, 0.5};
    input.simulation.drive = Drive::kSpring;
    const EvaluationResult r = Evaluate(input);
    ASSERT_TRUE(r.valid) << r.invalid_reason;
    EXPECT_GE(r.fitness, 0.35) << TaskName(task);
    EXPECT_LE(r.fitness, 0.6) << TaskName(task);
  }
}

TEST(Drive, TheDriveRatioIsTheSpringTorqueAtFullAmplitudeOverTheHeadsGravityTorque) {
  SimulationSettings s;
  // the servo: its 40 N m cap over the 9 kg head's 44.1 N m
  EXPECT_NEAR(DriveRatio(s), 40 / 44.145, 1e-12);
  s.drive = Drive::kSpring;
  s.drive_ratio = 39.5;
  const double k = 20 * SpringStiffnessPerForce(s);  // at the reference force
  EXPECT_NEAR(k * 50 * M_PI / 180, 39.5 * 44.145, 1e-9);
  s.density = 1;  // the ratio, not the density, sets the drive relative to weight
  EXPECT_NEAR(20 * SpringStiffnessPerForce(s) * 50 * M_PI / 180, 39.5 * 0.44145, 1e-9);
}

// A tail hinged to a head held still in the air droops until the spring
// holds its weight: k' |theta| = m g (L / 2) cos theta, with k' the
// backward-Euler step's static stiffness k / (1 + h^2 k a) (a the axis's
// inverse inertia; docs/simulation.md, "Drive").
TEST(Drive, TheSpringHoldsAHangingPartWhereItsStiffnessSays) {
  const BodyPlan plan = BuiltinPlan("snake-0");
  ASSERT_EQ(plan.parts.size(), 2u);
  SimulationSettings s;
  s.drive = Drive::kSpring;
  s.drive_ratio = 3.16;
  // damping 0, as the report's: it swings about the equilibrium, whose
  // angle is the mean over whole periods (2 pi sqrt(I / k) = 0.74 s)
  AnimatWorld world(plan, SceneForTask(Task::kLevel, s), s, 0);
  for (int i = 0; i < 2; ++i) {  // up in the air
    btRigidBody& b = world.part_body(i);
    btTransform t = b.getWorldTransform();
    t.getOrigin() += btVector3(0, 0, 3);
    b.setWorldTransform(t);
  }
  btRigidBody& head = world.part_body(0);  // held still
  world.dynamics().removeRigidBody(&head);
  head.setMassProps(0, btVector3(0, 0, 0));
  head.updateInertiaTensor();
  world.dynamics().addRigidBody(&head);
  const double k = 20 * SpringStiffnessPerForce(s);
  const Part& tail = plan.parts[1];
  const double length = (tail.end - tail.start).norm();
  const double mass = s.density * length * tail.thickness * tail.thickness;
  double sum = 0;
  int n = 0;
  const int period = static_cast<int>(std::lround(240 * 2 * M_PI * std::sqrt(mass * length * length / 3 / k)));
  for (int step = 0; step < 6 * period; ++step) {
    if (step % 4 == 0) world.SetJointTarget(0, JointTarget{0, 0, 20});
    world.Step();
    if (step >= 3 * period) {
      sum += world.MeasureJoint(0).raise_rad;
      ++n;
    }
  }
  const double torque = mass * 9.81 * 0.5 * length;
  double theta = torque / k;  // k theta = torque cos theta, by fixed point
  for (int i = 0; i < 50; ++i) theta = torque * std::cos(theta) / k;
  const double h = 1 / s.physics_hz;
  const double inertia = mass / 12 * (length * length + tail.thickness * tail.thickness);  // about its centre
  const double k_static = k / (1 + h * h * k / inertia);
  theta = torque / k_static;
  for (int i = 0; i < 50; ++i) theta = torque * std::cos(theta) / k_static;
  const double measured = sum / n;
  EXPECT_LT(measured, 0);  // the tip droops
  EXPECT_NEAR(-measured, theta, 0.02 * theta) << "k " << k << " N m/rad";
}

TEST(Drive, TheImplicitSpringStaysFiniteAtAnyStiffness) {
  const BodyPlan plan = BuiltinPlan("insect-3");
  EvaluationInput input;
  input.plan = &plan;
  input.task = Task::kRough;
  for (size_t i = 0; i < plan.spines.size(); ++i) input.genes.insert(input.genes.end(), {1, 0.25, 1, 1});
  input.simulation.drive = Drive::kSpring;
  input.simulation.locomotion_seconds = 3;
  for (double ratio : {0.1, 100.0, 1e4}) {
    input.simulation.drive_ratio = ratio;
    const EvaluationResult r = Evaluate(input);
    EXPECT_TRUE(r.valid) << "ratio " << ratio << ": " << r.invalid_reason;
  }
}

TEST(Drive, SpringSettingsChangeNothingUnderTheServo) {
  const BodyPlan plan = BuiltinPlan("starfish-1");
  EvaluationInput input;
  input.plan = &plan;
  input.task = Task::kLevel;
  for (size_t i = 0; i < plan.spines.size(); ++i) input.genes.insert(input.genes.end(), {0.8, 0.3, 0.6, 0.5});
  input.simulation.locomotion_seconds = 2;
  const double servo = Evaluate(input).fitness;
  input.simulation.drive_ratio = 7;
  input.simulation.spring_damping = 0.5;
  input.simulation.spring_force_limit = 3;
  EXPECT_EQ(Evaluate(input).fitness, servo);
}

}  // namespace
}  // namespace ercs
