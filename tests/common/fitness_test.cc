#include <gtest/gtest.h>

#include <cmath>

#include "common/eval_limit.h"
#include "common/fitness.h"

namespace ercs {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d Dir(double rad) { return Eigen::Vector3d(std::cos(rad), std::sin(rad), 0); }

TEST(Fitness, MotionlessHeadScoresAboutOneHalfLikeTheReport) {
  // Appendix D's head spans (0, 2, 0) to (-1, 2, 0): resting, its centre is
  // 0.5 m from the origin towards a probe, 0.15 m up (head 0.30 m thick).
  SimulationSettings s;
  TaskScene scene = SceneForTask(Task::kLevel, s);
  FitnessTracker f(Task::kLevel, scene, s);
  const Eigen::Vector3d head(-0.5, 0, 0.15);
  for (int i = 0; i < 10; ++i) f.Sample(head, Dir(0.3));
  const Eigen::Vector3d box(-s.box_distance, 0, 0.5);
  EXPECT_NEAR(f.Fitness(), box.norm() - (head - box).norm(), 1e-12);
  EXPECT_NEAR(f.Fitness(), 0.5, 0.01);  // the report's floor: snake-1 0.45643, snake-0 0.47172
  EXPECT_EQ(f.cumulative_rotation(), 0);
}

TEST(Fitness, LocomotionRewardsApproachingAnyProbeEqually) {
  SimulationSettings s;
  TaskScene scene = SceneForTask(Task::kLevel, s);
  for (const Eigen::Vector3d& target : scene.probe_positions) {
    FitnessTracker f(Task::kLevel, scene, s);
    // Walk straight 40% of the way to this probe's centre, heading fixed.
    for (int i = 0; i <= 10; ++i) f.Sample(0.04 * i * target, Dir(1.0));
    EXPECT_NEAR(f.Fitness(), 0.4 * target.norm(), 1e-9);
  }
}

TEST(Fitness, TheBestScoresOfTheReportAreReachable) {
  // Table A.2: starfish-2 weighted 13.4732. Eq. 3.1 is at most |b| minus the
  // nearest the head's centre can come to a box's centre (half a box plus half
  // a head, about 0.65 m).
  SimulationSettings s;
  TaskScene scene = SceneForTask(Task::kWeighted, s);
  const Eigen::Vector3d b = scene.probe_positions[0];
  const Eigen::Vector3d touching = b - Eigen::Vector3d(0.65, 0, b.z() - 0.15);
  EXPECT_GT(LocomotionFitness(touching, scene.probe_positions, 0, s.alpha, s.beta), 13.4732);
}

TEST(Fitness, CumulativeHeadingRotationIsPenalisedByBeta) {
  SimulationSettings s;
  s.beta = 0.5;
  TaskScene scene = SceneForTask(Task::kLevel, s);
  FitnessTracker f(Task::kLevel, scene, s);
  // Wobble +-0.1 rad ten times: R_C = 0.1 + 9 * 0.2 + ... computed directly.
  double expected = 0;
  double last = 0;
  for (int i = 0; i < 11; ++i) {
    const double h = (i % 2 == 0) ? 0.0 : 0.1;
    f.Sample(Eigen::Vector3d(2, 0, 0.5), Dir(h));
    if (i > 0) expected += std::abs(h - last);
    last = h;
  }
  EXPECT_NEAR(f.cumulative_rotation(), expected, 1e-12);
  const Eigen::Vector3d box(s.box_distance, 0, 0.5);
  EXPECT_NEAR(f.Fitness(), box.norm() - (s.box_distance - 2) - 0.5 * expected, 1e-12);
}

TEST(Fitness, CumulativeRotationUnwrapsAcrossPi) {
  SimulationSettings s;
  TaskScene scene = SceneForTask(Task::kLevel, s);
  FitnessTracker f(Task::kLevel, scene, s);
  f.Sample(Eigen::Vector3d::Zero(), Dir(kPi - 0.05));
  f.Sample(Eigen::Vector3d::Zero(), Dir(-kPi + 0.05));
  EXPECT_NEAR(f.cumulative_rotation(), 0.1, 1e-12);
}

TEST(Fitness, RotationIsTheFinalHeadingChangeInDegrees) {
  SimulationSettings s;
  TaskScene scene = SceneForTask(Task::kRotation, s);
  FitnessTracker f(Task::kRotation, scene, s);
  // Turn 30 degrees one way and back 10: final change 20 degrees.
  for (int i = 0; i <= 30; ++i) f.Sample(Eigen::Vector3d::Zero(), Dir(i * kPi / 180));
  for (int i = 29; i >= 20; --i) f.Sample(Eigen::Vector3d::Zero(), Dir(i * kPi / 180));
  EXPECT_NEAR(f.Fitness(), 20.0, 1e-9);
  EXPECT_NEAR(f.cumulative_rotation(), 40 * kPi / 180, 1e-9);
}

TEST(Fitness, RotationAngleIsSymmetricInDirectionAndBoundedBy180) {
  const RotationMetric m = RotationMetric::kAngle;
  EXPECT_NEAR(RotationFitness(0.2, 0.2 - 1.0, m), RotationFitness(0.2, 0.2 + 1.0, m), 1e-12);
  EXPECT_NEAR(RotationFitness(0, kPi, m), 180, 1e-9);
  EXPECT_NEAR(RotationFitness(0, 2 * kPi + 0.5, m), 0.5 * 180 / kPi, 1e-9);
}

TEST(Fitness, RotationAsinCrossSaturatesAtNinetyDegrees) {
  // asin |h0 x h1|: a quarter turn scores most, a half turn nothing.
  const RotationMetric m = RotationMetric::kAsinCross;
  EXPECT_NEAR(RotationFitness(0, 0.5, m), 0.5 * 180 / kPi, 1e-9);
  EXPECT_NEAR(RotationFitness(0, kPi / 2, m), 90, 1e-6);
  EXPECT_NEAR(RotationFitness(0, 2 * kPi / 3, m), 60, 1e-9);
  EXPECT_NEAR(RotationFitness(0, -2 * kPi / 3, m), 60, 1e-9);
  EXPECT_NEAR(RotationFitness(0, kPi, m), 0, 1e-9);
}

TEST(Fitness, RotationMetricIsASetting) {
  SimulationSettings s;
  EXPECT_EQ(s.rotation_metric, RotationMetric::kAsinCross);
  for (RotationMetric m : {RotationMetric::kAsinCross, RotationMetric::kAngle}) {
    s.rotation_metric = m;
    TaskScene scene = SceneForTask(Task::kRotation, s);
    FitnessTracker f(Task::kRotation, scene, s);
    for (int i = 0; i <= 120; ++i) f.Sample(Eigen::Vector3d::Zero(), Dir(i * kPi / 180));
    EXPECT_NEAR(f.Fitness(), m == RotationMetric::kAngle ? 120 : 60, 1e-9);
  }
}

TEST(Fitness, LocomotionFormulaMatchesEquation31) {
  std::vector<Eigen::Vector3d> probes = {{10, 0, 0}, {0, 10, 0}, {-10, 0, 0}, {0, -10, 0}};
  // Nearest box is b1, at the 3-D distance |(1, -7, 0.4)| (report §3.4.1).
  const double f = LocomotionFitness(Eigen::Vector3d(1, 3, 0.4), probes, 2.0, 0.8, 0.1);
  EXPECT_NEAR(f, 10 - 0.8 * std::sqrt(1.0 + 49.0 + 0.16) - 0.2, 1e-12);
}

TEST(Fitness, AngleDifferenceIsTheShortestSignedTurn) {
  EXPECT_NEAR(AngleDifference(0.1, 0.3), 0.2, 1e-15);
  EXPECT_NEAR(AngleDifference(3.0, -3.0), 2 * kPi - 6.0, 1e-12);
  EXPECT_NEAR(AngleDifference(0, kPi), kPi, 1e-15);
}

TEST(FitnessBounds, FollowTheProbeDistanceAndTheRotationRange) {
  SimulationSettings s;
  s.box_distance = 7;
  const FitnessRange level = FitnessBounds(Task::kLevel, s);
  // the probe boxes' centres are 0.5 m up: d(0, b_k) = |(7, 0, 0.5)|
  EXPECT_EQ(level.hi, std::hypot(7.0, 0.5) + kFitnessBoundMarginM);
  EXPECT_LT(level.lo, -50 * s.locomotion_seconds);
  EXPECT_GT(level.lo, -1e6);
  // on the unlevel plateaus the boxes stand higher, and so does the bound
  EXPECT_GT(FitnessBounds(Task::kUnlevel, s).hi, level.hi);
  const FitnessRange rotation = FitnessBounds(Task::kRotation, s);
  EXPECT_LE(rotation.lo, 0);
  EXPECT_GE(rotation.hi, 90);  // asin |h0 x h1|
  EXPECT_LT(rotation.hi, 90.001);
  s.rotation_metric = RotationMetric::kAngle;
  EXPECT_GE(FitnessBounds(Task::kRotation, s).hi, 180);
  EXPECT_LT(FitnessBounds(Task::kRotation, s).hi, 180.001);
  s.beta = -1;  // a negative weight: eq. 3.1 has no upper bound
  EXPECT_TRUE(std::isinf(FitnessBounds(Task::kRough, s).hi));
}

TEST(FitnessBounds, AStationaryAnimatIsInsideAndAnImpossibleScoreIsNot) {
  SimulationSettings s;
  const int64_t steps = ExpectedSteps(Task::kLevel, s);
  EXPECT_EQ(steps, 15 * 240);
  EXPECT_TRUE(CheckResultPlausible(Task::kLevel, s, steps, 0.0, true, 3.5, steps).ok());
  EXPECT_FALSE(CheckResultPlausible(Task::kLevel, s, steps, -1e300, true, 3.5, steps).ok());
  const Status far = CheckResultPlausible(Task::kLevel, s, steps, 1e300, true, 3.5, steps);
  EXPECT_FALSE(far.ok());
  EXPECT_NE(far.message().find("outside"), std::string::npos) << far.message();
  EXPECT_FALSE(CheckResultPlausible(Task::kRotation, s, steps, 180.5, true, 1, steps).ok());
  EXPECT_FALSE(CheckResultPlausible(Task::kRotation, s, steps, -0.5, true, 1, steps).ok());
  // the job's exact step count, a finite energy
  EXPECT_FALSE(CheckResultPlausible(Task::kLevel, s, steps, 1, true, 1, steps - 1).ok());
  EXPECT_FALSE(CheckResultPlausible(Task::kLevel, s, steps, 1, true, std::nan(""), steps).ok());
  // invalid: exactly kInvalidFitness, any step count (it may stop early)
  EXPECT_TRUE(CheckResultPlausible(Task::kLevel, s, steps, kInvalidFitness, false, 0, 12).ok());
  EXPECT_FALSE(CheckResultPlausible(Task::kLevel, s, steps, 2.0, false, 0, 12).ok());
}

TEST(EvaluationTimeLimit, HasAFloorAndGrowsWithStepsAndParts) {
  EXPECT_EQ(DefaultEvaluationTimeLimit(1800, 5), kEvaluationLimitFloorS);
  const double big = DefaultEvaluationTimeLimit(1800, 1000);
  EXPECT_GT(big, kEvaluationLimitFloorS);
  EXPECT_DOUBLE_EQ(DefaultEvaluationTimeLimit(3600, 1000), 2 * big);
  EXPECT_EQ(DefaultEvaluationTimeLimit(-5, -1), kEvaluationLimitFloorS);
}

}  // namespace
}  // namespace ercs
