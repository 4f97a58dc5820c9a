#include "worker/evaluate.h"

#include <cmath>
#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "tests/worker/world_driver.h"

namespace ercs {
namespace {

using testing::BuiltinPlan;
using testing::UniformGenes;

const char* const kBuiltins[] = {"snake-0",    "snake-1",    "snake-2",    "snake-3",
                                 "starfish-0", "starfish-1", "starfish-2", "starfish-3",
                                 "insect-0",   "insect-1",   "insect-2",   "insect-3"};

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

EvaluationInput Input(const BodyPlan& plan, Task task, SpineGenes genes, double seconds) {
  EvaluationInput input;
  input.plan = &plan;
  input.task = task;
  input.genes = UniformGenes(plan, genes);
  input.simulation.locomotion_seconds = seconds;
  input.simulation.rotation_seconds = seconds;
  return input;
}

TEST(Evaluate, EveryTaskRunsForEveryBuiltinWithoutNaN) {
  for (const char* name : kBuiltins) {
    const BodyPlan plan = BuiltinPlan(name);
    for (int t = 0; t < kNumTasks; ++t) {
      const EvaluationInput input = Input(plan, static_cast<Task>(t), {1, 0.3, 0.6, 0.8}, 1.5);
      const EvaluationResult r = Evaluate(input);
      SCOPED_TRACE(std::string(name) + " task " + std::to_string(t));
      EXPECT_TRUE(r.valid) << r.invalid_reason;
      EXPECT_TRUE(std::isfinite(r.fitness));
      EXPECT_TRUE(std::isfinite(r.energy));
      EXPECT_EQ(r.steps, std::llround(1.5 * input.simulation.physics_hz));
    }
  }
}

TEST(Evaluate, FullLengthLevelRunTakesDurationTimesRateSteps) {
  const BodyPlan plan = BuiltinPlan("starfish-1");
  EvaluationInput input = Input(plan, Task::kLevel, {1, 0.5, 0.5, 0.5}, 15);
  const EvaluationResult r = Evaluate(input);
  EXPECT_TRUE(r.valid) << r.invalid_reason;
  EXPECT_EQ(r.steps, std::llround(15 * input.simulation.physics_hz));
  EXPECT_GT(r.wall_s, 0);
}

TEST(Evaluate, StepCountIsExactWhenDurationIsNotAWholeNumberOfTicks) {
  const BodyPlan plan = BuiltinPlan("snake-1");
  EvaluationInput input = Input(plan, Task::kLevel, {1, 0.5, 0.5, 0.5}, 0.5);
  input.simulation.physics_hz = 240;
  input.simulation.control_hz = 60;
  input.simulation.locomotion_seconds = 0.5 + 1.0 / 240;  // 121 steps: 30 ticks and one step
  const EvaluationResult r = Evaluate(input);
  EXPECT_EQ(r.steps, 121);
}

TEST(Evaluate, SameInputsGiveBitIdenticalResults) {
  const BodyPlan plan = BuiltinPlan("starfish-2");
  const EvaluationInput input = Input(plan, Task::kWeighted, {0.9, 0.2, 0.7, 0.4}, 3);
  const EvaluationResult a = Evaluate(input);
  const EvaluationResult b = Evaluate(input);
  EXPECT_TRUE(SameBits(a.fitness, b.fitness)) << a.fitness << " vs " << b.fitness;
  EXPECT_TRUE(SameBits(a.energy, b.energy));
  EXPECT_EQ(a.steps, b.steps);
}

TEST(Evaluate, CollisionPoolSizeDoesNotChangeTheBits) {
  // A pool too small for the world makes Bullet allocate from the heap: the
  // memory moves, the physics does not.
  const BodyPlan plan = BuiltinPlan("insect-1");
  for (Task task : {Task::kLevel, Task::kRough}) {
    EvaluationInput input = Input(plan, task, {0.9, 0.2, 0.7, 0.4}, 3);
    input.world.collision_pool_size = 4096;  // Bullet's default
    const EvaluationResult a = Evaluate(input);
    input.world.collision_pool_size = 2;
    const EvaluationResult b = Evaluate(input);
    EXPECT_TRUE(SameBits(a.fitness, b.fitness)) << a.fitness << " vs " << b.fitness;
    EXPECT_EQ(a.steps, b.steps);
  }
}

TEST(Evaluate, SeedHasNoEffectWithoutSpawnJitter) {
  const BodyPlan plan = BuiltinPlan("snake-2");
  EvaluationInput input = Input(plan, Task::kLevel, {1, 0.5, 0.5, 0.5}, 1);
  input.seed = 1;
  const EvaluationResult a = Evaluate(input);
  input.seed = 2;
  const EvaluationResult b = Evaluate(input);
  EXPECT_TRUE(SameBits(a.fitness, b.fitness));
}

TEST(Evaluate, SpawnJitterTurnsTheSpawnBySeed) {
  const BodyPlan plan = BuiltinPlan("snake-2");
  EvaluationInput input = Input(plan, Task::kLevel, {1, 0.5, 0.5, 0.5}, 0.1);
  input.simulation.spawn_jitter = 1.0;
  auto first_head = [&](uint64_t seed) {
    input.seed = seed;
    Eigen::Vector3d head;
    bool first = true;
    Evaluate(input, [&](const Frame& f) {
      if (first) head = f.rotations[0] * Eigen::Vector3d::UnitX();
      first = false;
    });
    return head;
  };
  const Eigen::Vector3d a = first_head(7), again = first_head(7), b = first_head(8);
  EXPECT_EQ(a, again);
  EXPECT_GT((a - b).norm(), 1e-3);
  EXPECT_LE(std::abs(std::atan2(a.y(), a.x())), 1.0 + 1e-9);
}

TEST(Evaluate, ObserverSeesTheSpawnAndEveryControlTick) {
  const BodyPlan plan = BuiltinPlan("snake-1");
  const EvaluationInput input = Input(plan, Task::kLevel, {1, 0.5, 0.5, 0.5}, 1);
  int frames = 0;
  double last_t = -1;
  Evaluate(input, [&](const Frame& f) {
    ++frames;
    EXPECT_GT(f.t, last_t);
    EXPECT_EQ(f.positions.size(), plan.parts.size());
    last_t = f.t;
  });
  EXPECT_EQ(frames, 1 + static_cast<int>(input.simulation.control_hz));
  EXPECT_NEAR(last_t, 1.0, 1e-9);
}

TEST(Evaluate, ZeroFrequencyUsesNoEnergy) {
  const BodyPlan plan = BuiltinPlan("starfish-0");
  const EvaluationResult r = Evaluate(Input(plan, Task::kLevel, {0, 0.5, 0.5, 0.5}, 1));
  EXPECT_TRUE(r.valid);
  EXPECT_EQ(r.energy, 0);
}

TEST(Evaluate, SettingsThatAreNotAMultipleAreInvalid) {
  const BodyPlan plan = BuiltinPlan("snake-0");
  EvaluationInput input = Input(plan, Task::kLevel, {1, 0.5, 0.5, 0.5}, 1);
  input.simulation.physics_hz = 250;
  const EvaluationResult r = Evaluate(input);
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.fitness, kInvalidFitness);
  EXPECT_EQ(r.steps, 0);
  EXPECT_EQ(r.invalid_reason, "physics_hz (250) is not a multiple of control_hz (60)");
}

TEST(Evaluate, WrongGeneCountIsInvalidNotACrash) {
  const BodyPlan plan = BuiltinPlan("starfish-0");
  EvaluationInput input = Input(plan, Task::kLevel, {1, 0.5, 0.5, 0.5}, 1);
  input.genes.resize(4);
  const EvaluationResult r = Evaluate(input);
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.fitness, kInvalidFitness);
  EXPECT_FALSE(r.invalid_reason.empty());
}

TEST(ValidateSimulationSettings, NamesTheBadField) {
  SimulationSettings s;
  EXPECT_TRUE(ValidateSimulationSettings(s).ok());
  s.solver_iterations = 0;
  EXPECT_EQ(ValidateSimulationSettings(s).message(), "solver_iterations is 0, outside [1, 1000]");
  s = {};
  s.control_hz = 0;
  EXPECT_EQ(ValidateSimulationSettings(s).message(), "control_hz is 0, outside (0, physics_hz]");
  s = {};
  s.locomotion_seconds = NAN;
  EXPECT_EQ(ValidateSimulationSettings(s).message(), "locomotion_seconds is nan, outside (0, 3600]");
  s = {};
  s.physics_hz = -1;
  EXPECT_EQ(ValidateSimulationSettings(s).message(), "physics_hz is -1, outside (0, 100000]");
}

// Max-amplitude genes (frequency 1, all raise or raise and swing, full
// propagation) for a full 15 s at the chosen step rate (docs/simulation.md):
// the joints, measured from the bodies, stay within their limits.
TEST(JointLimits, HoldOverAFullEvaluationWithMaxAmplitudeGenes) {
  SimulationSettings sim;
  sim.physics_hz = 120;
  sim.solver_iterations = 20;
  for (const char* name : {"snake-3", "starfish-3", "insect-1", "insect-3"}) {
    const BodyPlan plan = BuiltinPlan(name);
    for (double raise_or_swing : {1.0, 0.5}) {
      const std::vector<double> genes = UniformGenes(plan, {1, 0.25, raise_or_swing, 1});
      AnimatWorld world(plan, SceneForTask(Task::kLevel, sim), sim, 0);
      double worst = 0;
      testing::DriveWorld(world, plan, genes, sim, ControllerSettings{},
                          std::llround(15 * sim.physics_hz), [&](const AnimatWorld& w) {
                            worst = std::max(worst, testing::LimitExcessDeg(w));
                          });
      EXPECT_LT(worst, 2.0) << name << " raise_or_swing " << raise_or_swing;
      EXPECT_FALSE(world.CheckHealth().has_value());
    }
  }
}

}  // namespace
}  // namespace ercs
