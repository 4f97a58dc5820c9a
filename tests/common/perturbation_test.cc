// Perturbation draws and aggregates (common/perturbation.h): pure, keyed,
// one stream per perturbation; nominal settings change nothing.
#include "common/perturbation.h"

#include <gtest/gtest.h>

#include "common/sweep_config.h"

namespace ercs {
namespace {

PerturbationSettings All() {
  PerturbationSettings p;
  p.friction = 0.3;
  p.mass = 0.2;
  p.motor = 0.2;
  p.motor_failure = 1;
  p.heading_degrees = 30;
  p.offset = 1;
  p.ramp_degrees = 5;
  p.block_shift = 0.5;
  p.block_height = 0.5;
  p.servo_noise_degrees = 3;
  return p;
}

TEST(PerturbationTest, ZeroSettingsDrawTheNominalScenario) {
  EXPECT_TRUE(DrawTrainingScenario(PerturbationSettings{}, 7, 1, 2, 3).nominal());
  EXPECT_TRUE(DrawPanelScenario(PerturbationSettings{}, 7, Task::kRough, 3).nominal());
}

TEST(PerturbationTest, DrawIsAPureFunctionOfItsKey) {
  const PerturbationSettings p = All();
  EXPECT_EQ(DrawTrainingScenario(p, 7, 1, 2, 3), DrawTrainingScenario(p, 7, 1, 2, 3));
  EXPECT_FALSE(DrawTrainingScenario(p, 7, 1, 2, 3) == DrawTrainingScenario(p, 7, 1, 2, 4));
  EXPECT_FALSE(DrawTrainingScenario(p, 7, 1, 2, 3) == DrawTrainingScenario(p, 7, 1, 3, 3));
  EXPECT_FALSE(DrawTrainingScenario(p, 7, 1, 2, 3) == DrawTrainingScenario(p, 7, 2, 2, 3));
  EXPECT_FALSE(DrawTrainingScenario(p, 7, 1, 2, 3) == DrawTrainingScenario(p, 8, 1, 2, 3));
}

TEST(PerturbationTest, PanelDrawsDifferFromTrainingDraws) {
  const PerturbationSettings p = All();
  for (int k = 0; k < 20; ++k) {
    for (int g = 0; g < 20; ++g) {
      EXPECT_NE(DrawPanelScenario(p, 7, Task::kLevel, k).friction_scale,
                DrawTrainingScenario(p, 7, 0, g, k).friction_scale);
    }
  }
}

TEST(PerturbationTest, EachPerturbationHasItsOwnStream) {
  PerturbationSettings only_friction;
  only_friction.friction = 0.3;
  const ScenarioDraw a = DrawTrainingScenario(only_friction, 7, 1, 2, 3);
  const ScenarioDraw b = DrawTrainingScenario(All(), 7, 1, 2, 3);
  EXPECT_EQ(a.friction_scale, b.friction_scale);
  EXPECT_EQ(a.mass_scale, 1);
  EXPECT_NE(b.mass_scale, 1);
}

TEST(PerturbationTest, DrawsStayInsideTheirRanges) {
  const PerturbationSettings p = All();
  for (int k = 0; k < 200; ++k) {
    const ScenarioDraw d = DrawTrainingScenario(p, 1, 0, 0, k);
    EXPECT_GE(d.friction_scale, 0.7);
    EXPECT_LE(d.friction_scale, 1.3);
    EXPECT_LE(std::hypot(d.offset_x, d.offset_y), 1 + 1e-12);
    EXPECT_GE(d.disabled_joint, 0);  // motor_failure = 1: always one
    EXPECT_LT(d.disabled_joint, 1);
    EXPECT_GE(DisabledJoint(d, 5), 0);
    EXPECT_LT(DisabledJoint(d, 5), 5);
    for (double x : d.terrain.ramp_delta_degrees) EXPECT_LE(std::abs(x), 5);
  }
}

TEST(PerturbationTest, NominalTerrainLeavesTheSceneUnchanged) {
  const SimulationSettings s;
  for (int t = 0; t < kNumTasks; ++t) {
    const TaskScene a = SceneForTask(static_cast<Task>(t), s);
    const TaskScene b = SceneForTask(static_cast<Task>(t), PerturbedSettings(s, ScenarioDraw{}), TerrainVariant{});
    ASSERT_EQ(a.boxes.size(), b.boxes.size());
    for (size_t i = 0; i < a.boxes.size(); ++i) {
      EXPECT_EQ(a.boxes[i].center, b.boxes[i].center);
      EXPECT_EQ(a.boxes[i].half_extents, b.boxes[i].half_extents);
    }
  }
}

TEST(PerturbationTest, TerrainVariantMovesBlocksAndTiltsRamps) {
  const SimulationSettings s;
  const ScenarioDraw d = DrawTrainingScenario(All(), 3, 0, 0, 0);
  const TaskScene rough = SceneForTask(Task::kRough, s, d.terrain);
  const TaskScene nominal = SceneForTask(Task::kRough, s);
  EXPECT_NE(rough.boxes.back().center, nominal.boxes.back().center);
  const TaskScene unlevel = SceneForTask(Task::kUnlevel, s, d.terrain);
  const TaskScene flat = SceneForTask(Task::kUnlevel, s);
  EXPECT_NE(unlevel.probe_positions[0].z(), flat.probe_positions[0].z());
}

TEST(PerturbationTest, AggregatesOfKnownValues) {
  const std::vector<double> v = {4, 1, 3, 2};
  EXPECT_EQ(AggregateFitness(*ParseAggregate("mean"), v), 2.5);
  EXPECT_EQ(AggregateFitness(*ParseAggregate("median"), v), 2.5);
  EXPECT_EQ(AggregateFitness(*ParseAggregate("min"), v), 1);
  EXPECT_EQ(AggregateFitness(*ParseAggregate("cvar:0.5"), v), 1.5);
  EXPECT_EQ(AggregateFitness(*ParseAggregate("cvar:0.1"), v), 1);
  EXPECT_FALSE(ParseAggregate("cvar:0").ok());
  EXPECT_FALSE(ParseAggregate("cvar:1.5").ok());
  EXPECT_FALSE(ParseAggregate("max").ok());
}

TEST(PerturbationTest, CanonicalRangesReadBackBitForBit) {
  PerturbationSettings p = All();
  p.friction = 0.1 + 0.2;  // not a short decimal
  const std::string text = CanonicalPerturbation(p);
  EXPECT_EQ(text.rfind("friction=0.30000000000000004,mass=0.20000000000000001,", 0), 0u) << text;
  StatusOr<PerturbationSettings> back = ParseCanonicalPerturbation(text);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(CanonicalPerturbation(*back), text);
  EXPECT_EQ(back->friction, p.friction);
  EXPECT_EQ(back->servo_noise_degrees, 3);
  StatusOr<PerturbationSettings> bad = ParseCanonicalPerturbation("friction=0.3,mass=x");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().message(),
            "perturbation ranges 'friction=0.3,mass=x': item 2 is 'mass=x', expected mass=NUMBER");
}

constexpr const char* kHead = "name = \"x\"\nseed = 1\nmorphologies = [\"snake-1\"]\ntasks = [\"level\"]\n";

TEST(PerturbationTest, SweepFileReadsPerturbationAndRobustness) {
  auto c = ParseSweepConfig(std::string(kHead) +
                                "[perturbation]\nfriction = 0.2\nheading_degrees = 10\n"
                                "[robustness]\nscenarios = 4\naggregate = \"cvar:0.25\"\n",
                            "s.toml");
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->perturbation.friction, 0.2);
  EXPECT_EQ(c->robustness.scenarios, 4);
  EXPECT_EQ(AggregateName(c->robustness.aggregate), "cvar:0.25");
}

TEST(PerturbationTest, BadSettingsAreRefusedWithFileLineAndField) {
  auto range = ParseSweepConfig(std::string(kHead) + "[perturbation]\nfriction = 1.5\n", "s.toml");
  ASSERT_FALSE(range.ok());
  EXPECT_EQ(range.status().message(), "s.toml:6: field 'perturbation.friction' must be a number in [0, 0.9], got 1.5");
  auto unknown = ParseSweepConfig(std::string(kHead) + "[perturbation]\nfrction = 0.1\n", "s.toml");
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.status().message(), "s.toml:6: unknown field 'perturbation.frction'");
  auto aggregate = ParseSweepConfig(std::string(kHead) + "[perturbation]\nmass = 0.1\n[robustness]\nscenarios = 2\n"
                                                        "aggregate = \"max\"\n", "s.toml");
  ASSERT_FALSE(aggregate.ok());
  EXPECT_NE(aggregate.status().message().find("s.toml:9: field 'robustness.aggregate': unknown aggregate"),
            std::string::npos) << aggregate.status().message();
  auto nothing = ParseSweepConfig(std::string(kHead) + "[robustness]\nscenarios = 2\n", "s.toml");
  ASSERT_FALSE(nothing.ok());
  EXPECT_NE(nothing.status().message().find("s.toml:6: field 'robustness.scenarios' is 2 but [perturbation] sets no"),
            std::string::npos) << nothing.status().message();
  auto negative = ParseSweepConfig(std::string(kHead) + "[robustness]\nscenarios = -1\n", "s.toml");
  ASSERT_FALSE(negative.ok());
  EXPECT_EQ(negative.status().message(), "s.toml:6: field 'robustness.scenarios' must be an integer in [0, 1000], got -1");
}

}  // namespace
}  // namespace ercs
