#include "common/sweep_config.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace ercs {
namespace {

constexpr std::string_view kMinimal = R"(name = "t"
seed = 7
morphologies = ["snake-1"]
tasks = ["level"]
)";

// The error of parsing kMinimal followed by `extra`.
std::string ErrorWith(std::string_view extra) {
  StatusOr<SweepConfig> c = ParseSweepConfig(std::string(kMinimal) + std::string(extra), "t.toml");
  return c.ok() ? "ok" : c.status().message();
}

std::string Error(std::string_view text) {
  StatusOr<SweepConfig> c = ParseSweepConfig(text, "t.toml");
  return c.ok() ? "ok" : c.status().message();
}

TEST(ParseSweepConfig, MinimalFileTakesDefaults) {
  StatusOr<SweepConfig> c = ParseSweepConfig(kMinimal, "t.toml");
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->name, "t");
  EXPECT_EQ(c->seed, 7u);
  EXPECT_EQ(c->morphologies, std::vector<std::string>{"snake-1"});
  EXPECT_EQ(c->tasks, std::vector<Task>{Task::kLevel});
  EXPECT_EQ(c->replicates, 1);
  EXPECT_EQ(c->ga.population, 50);
  EXPECT_EQ(c->ga.generations, 10);
  EXPECT_EQ(c->ga.elitism, 20);
  EXPECT_EQ(c->simulation.physics_hz, SimulationSettings{}.physics_hz);
  EXPECT_EQ(c->controller.raise_amount, 50);
}

TEST(ParseSweepConfig, ExperimentSeedsAreIndexUnlessSaidOtherwise) {
  EXPECT_EQ(ParseSweepConfig(kMinimal, "t.toml")->experiment_seeds, ExperimentSeeds::kIndex);
  StatusOr<SweepConfig> c = ParseSweepConfig(std::string(kMinimal) + "experiment_seeds = \"identity\"\n", "t.toml");
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->experiment_seeds, ExperimentSeeds::kIdentity);
  EXPECT_EQ(ErrorWith("experiment_seeds = \"random\"\n"),
            "t.toml:5: field 'experiment_seeds' must be \"index\" or \"identity\", got \"random\"");
}

TEST(ExperimentSeedKey, IndexForIndexSeedsAndPositionFreeForIdentity) {
  EXPECT_EQ(ExperimentSeedKey(ExperimentSeeds::kIndex, 7, "snake-1", 0, "ga", 2), 7u);
  const uint64_t a = ExperimentSeedKey(ExperimentSeeds::kIdentity, 7, "snake-1", 0, "ga", 2);
  EXPECT_EQ(ExperimentSeedKey(ExperimentSeeds::kIdentity, 99, "snake-1", 0, "ga", 2), a);  // position ignored
  EXPECT_NE(ExperimentSeedKey(ExperimentSeeds::kIdentity, 7, "snake-1", 0, "ga", 3), a);
  EXPECT_NE(ExperimentSeedKey(ExperimentSeeds::kIdentity, 7, "snake-1", 1, "ga", 2), a);
  EXPECT_NE(ExperimentSeedKey(ExperimentSeeds::kIdentity, 7, "snake-2", 0, "ga", 2), a);
  EXPECT_NE(ExperimentSeedKey(ExperimentSeeds::kIdentity, 7, "snake-1", 0, "cmaes", 2), a);
}

TEST(ParseSweepConfig, ReadsEverySection) {
  StatusOr<SweepConfig> c = ParseSweepConfig(R"(
name = "full"
seed = 9007199254740993
morphologies = ["snake-1", "my/own.ercs"]
tasks = ["rotation", 5, "0"]
replicates = 3

[ga]
population = 12
generations = 4
selection_power = 2.5
elitism = 3
mutation_rate = 0.25
mutation_scale = 0.2
crossover_rate = 0.9

[simulation]
physics_hz = 480
solver_iterations = 20
control_hz = 30
locomotion_seconds = 10
rotation_seconds = 4.5
box_distance = 12
alpha = 2
beta = 0.1
ground_friction = 0.6
slippery_friction = 0.05
spawn_jitter = 0.3
measured_point = "com"
rotation_metric = "angle"
weight_mass = 5
weight_edge = 0.4
ramp_degrees = 12
block_scale = 1.5
density = 80
torque_per_force = 3
servo_speed = 6

[controller]
raise_amount = 40
swing_amount = 20
spring = 15
max_frequency = 2
)",
                                             "full.toml");
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->seed, 9007199254740993u);
  EXPECT_EQ(c->morphologies, (std::vector<std::string>{"snake-1", "my/own.ercs"}));
  EXPECT_EQ(c->tasks, (std::vector<Task>{Task::kRotation, Task::kRough, Task::kLevel}));
  EXPECT_EQ(c->replicates, 3);
  EXPECT_EQ(c->ga.population, 12);
  EXPECT_EQ(c->ga.generations, 4);
  EXPECT_EQ(c->ga.selection_power, 2.5);
  EXPECT_EQ(c->ga.elitism, 3);
  EXPECT_EQ(c->ga.mutation_rate, 0.25);
  EXPECT_EQ(c->ga.mutation_scale, 0.2);
  EXPECT_EQ(c->ga.crossover_rate, 0.9);
  EXPECT_EQ(c->simulation.physics_hz, 480);
  EXPECT_EQ(c->simulation.solver_iterations, 20);
  EXPECT_EQ(c->simulation.control_hz, 30);
  EXPECT_EQ(c->simulation.locomotion_seconds, 10);
  EXPECT_EQ(c->simulation.rotation_seconds, 4.5);
  EXPECT_EQ(c->simulation.box_distance, 12);
  EXPECT_EQ(c->simulation.measured_point, MeasuredPoint::kCenterOfMass);
  EXPECT_EQ(c->simulation.rotation_metric, RotationMetric::kAngle);
  EXPECT_EQ(c->simulation.weight_mass, 5);
  EXPECT_EQ(c->simulation.weight_edge, 0.4);
  EXPECT_EQ(c->simulation.ramp_degrees, 12);
  EXPECT_EQ(c->simulation.block_scale, 1.5);
  EXPECT_EQ(c->simulation.density, 80);
  EXPECT_EQ(c->simulation.torque_per_force, 3);
  EXPECT_EQ(c->simulation.servo_speed, 6);
  EXPECT_EQ(c->simulation.alpha, 2);
  EXPECT_EQ(c->simulation.beta, 0.1);
  EXPECT_EQ(c->simulation.ground_friction, 0.6);
  EXPECT_EQ(c->simulation.slippery_friction, 0.05);
  EXPECT_EQ(c->simulation.spawn_jitter, 0.3);
  EXPECT_EQ(c->controller.raise_amount, 40);
  EXPECT_EQ(c->controller.swing_amount, 20);
  EXPECT_EQ(c->controller.spring, 15);
  EXPECT_EQ(c->controller.max_frequency, 2);
}

TEST(ParseSweepConfig, RejectsOutOfRangeIntegerWithLine) {
  EXPECT_EQ(Error(R"(name = "demo"
seed = 1
morphologies = ["snake-1"]
tasks = ["level"]

[ga]
population = -3
)"),
            "t.toml:7: field 'ga.population' must be an integer in [2, 100000], got -3");
}

TEST(ParseSweepConfig, RejectsWrongTypes) {
  EXPECT_EQ(ErrorWith("[ga]\npopulation = 12.5\n"),
            "t.toml:6: field 'ga.population' must be an integer in [2, 100000], got 12.5");
  EXPECT_EQ(ErrorWith("[simulation]\nphysics_hz = \"fast\"\n"),
            "t.toml:6: field 'simulation.physics_hz' must be a number in (0, 100000], got \"fast\"");
  EXPECT_EQ(ErrorWith("[controller]\nspring = true\n"),
            "t.toml:6: field 'controller.spring' must be a number in [0, 1000000], got true");
  EXPECT_EQ(ErrorWith("ga = 3\n"), "t.toml:5: field 'ga' must be a table, got 3");
  EXPECT_EQ(Error("name = 3\n"), "t.toml:1: field 'name' must be a non-empty string, got 3");
}

TEST(ParseSweepConfig, RejectsOutOfRangeNumbers) {
  EXPECT_EQ(ErrorWith("[simulation]\nphysics_hz = 0\n"),
            "t.toml:6: field 'simulation.physics_hz' must be a number in (0, 100000], got 0");
  EXPECT_EQ(ErrorWith("[ga]\nmutation_rate = 1.5\n"),
            "t.toml:6: field 'ga.mutation_rate' must be a number in [0, 1], got 1.5");
  EXPECT_EQ(ErrorWith("[ga]\nselection_power = nan\n"),
            "t.toml:6: field 'ga.selection_power' must be a number in [0, 100], got nan");
  EXPECT_EQ(ErrorWith("replicates = 0\n"),
            "t.toml:5: field 'replicates' must be an integer in [1, 10000], got 0");
}

TEST(ParseSweepConfig, VerificationFractionDefaultsAndIsRead) {
  StatusOr<SweepConfig> d = ParseSweepConfig(kMinimal, "t.toml");
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->verification.fraction, 0.02);
  StatusOr<SweepConfig> c = ParseSweepConfig(std::string(kMinimal) + "[verification]\nfraction = 0.25\n", "t.toml");
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->verification.fraction, 0.25);
}

TEST(ParseSweepConfig, RejectsVerificationFractionOutsideZeroOne) {
  EXPECT_EQ(ErrorWith("[verification]\nfraction = 1.5\n"),
            "t.toml:6: field 'verification.fraction' must be a number in [0, 1], got 1.5");
  EXPECT_EQ(ErrorWith("[verification]\nfraction = -0.1\n"),
            "t.toml:6: field 'verification.fraction' must be a number in [0, 1], got -0.1");
  EXPECT_EQ(ErrorWith("[verification]\nshare = 0.1\n"), "t.toml:6: unknown field 'verification.share'");
}

TEST(ParseSweepConfig, RejectsNegativeSeed) {
  EXPECT_EQ(Error("seed = -1\n"),
            "t.toml:1: field 'seed' must be an integer in [0, 9223372036854775807], got -1");
}

TEST(ParseSweepConfig, RejectsBadSceneSettingsNamingTheLine) {
  EXPECT_EQ(ErrorWith("[simulation]\nmeasured_point = \"tail\"\n"),
            "t.toml:6: field 'simulation.measured_point': unknown measured point 'tail' (expected head or com)");
  EXPECT_EQ(ErrorWith("[simulation]\nrotation_metric = 3\n"),
            "t.toml:6: field 'simulation.rotation_metric' must be a string, got 3");
  EXPECT_NE(ErrorWith("[simulation]\nramp_degrees = 45\n").find("t.toml:6: field 'simulation.ramp_degrees'"),
            std::string::npos);
}

TEST(ParseSweepConfig, RejectsUnknownFields) {
  EXPECT_EQ(ErrorWith("[ga]\npopulaton = 12\n"), "t.toml:6: unknown field 'ga.populaton'");
  EXPECT_EQ(ErrorWith("seeds = 3\n"), "t.toml:5: unknown field 'seeds'");
  EXPECT_EQ(ErrorWith("[gaa]\npopulation = 12\n"), "t.toml:5: unknown field 'gaa'");
  EXPECT_EQ(ErrorWith("[ga.extra]\nx = 1\n"), "t.toml:5: unknown field 'ga.extra'");
}

TEST(ParseSweepConfig, RejectsMissingRequiredFields) {
  EXPECT_EQ(Error("seed = 1\nmorphologies = [\"a\"]\ntasks = [0]\n"), "t.toml: missing field 'name'");
  EXPECT_EQ(Error("name = \"x\"\nmorphologies = [\"a\"]\ntasks = [0]\n"), "t.toml: missing field 'seed'");
  EXPECT_EQ(Error("name = \"x\"\nseed = 1\ntasks = [0]\n"), "t.toml: missing field 'morphologies'");
  EXPECT_EQ(Error("name = \"x\"\nseed = 1\nmorphologies = [\"a\"]\n"), "t.toml: missing field 'tasks'");
}

TEST(ParseSweepConfig, RejectsElitismAbovePopulation) {
  EXPECT_EQ(ErrorWith("[ga]\npopulation = 12\nelitism = 13\n"),
            "t.toml:7: field 'ga.elitism' is 13 but 'ga.population' is 12; elitism must not exceed "
            "the population");
  // the default elitism (20) against a small population points at the population
  EXPECT_EQ(ErrorWith("[ga]\npopulation = 12\n"),
            "t.toml:6: field 'ga.elitism' is 20 but 'ga.population' is 12; elitism must not exceed "
            "the population");
  EXPECT_EQ(ErrorWith("[ga]\npopulation = 12\nelitism = 12\n"), "ok");
}

TEST(ParseSweepConfig, RejectsControlFasterThanPhysics) {
  EXPECT_EQ(ErrorWith("[simulation]\ncontrol_hz = 300\n"),
            "t.toml:6: field 'simulation.control_hz' is 300 but 'simulation.physics_hz' is 240; "
            "control must not tick faster than physics");
}

TEST(ParseSweepConfig, RejectsBadMorphologyLists) {
  const std::string head = "name = \"x\"\nseed = 1\ntasks = [0]\n";
  EXPECT_EQ(Error(head + "morphologies = []\n"),
            "t.toml:4: field 'morphologies' must be a non-empty array of strings, got an empty array");
  EXPECT_EQ(Error(head + "morphologies = \"snake-1\"\n"),
            "t.toml:4: field 'morphologies' must be a non-empty array of strings, got \"snake-1\"");
  EXPECT_EQ(Error(head + "morphologies = [\"a\",\n  3]\n"),
            "t.toml:5: field 'morphologies[1]' must be a non-empty string, got 3");
  EXPECT_EQ(Error(head + "morphologies = [\"a\", \"\"]\n"),
            "t.toml:4: field 'morphologies[1]' must be a non-empty string, got \"\"");
  EXPECT_EQ(Error(head + "morphologies = [\"snake-1\", \"insect-0\", \"snake-1\"]\n"),
            "t.toml:4: duplicate morphology 'snake-1' in 'morphologies'");
}

TEST(ParseSweepConfig, RejectsBadTaskLists) {
  const std::string head = "name = \"x\"\nseed = 1\nmorphologies = [\"a\"]\n";
  EXPECT_EQ(Error(head + "tasks = []\n"),
            "t.toml:4: field 'tasks' must be a non-empty array of task names or indices, got an "
            "empty array");
  EXPECT_EQ(Error(head + "tasks = [\"level\", 1.5]\n"),
            "t.toml:4: field 'tasks[1]' must be a task name or index, got 1.5");
  EXPECT_EQ(Error(head + "tasks = [\"level\", \"bogus\"]\n"),
            "t.toml:4: field 'tasks[1]': " + ParseTask("bogus").status().message());
  EXPECT_EQ(Error(head + "tasks = [7]\n"),
            "t.toml:4: field 'tasks[0]': " + ParseTask("7").status().message());
  EXPECT_EQ(Error(head + "tasks = [\"level\", \"rough\", 0]\n"),
            "t.toml:4: duplicate task 'level' in 'tasks'");
}

TEST(ParseSweepConfig, ReportsTomlSyntaxErrorsWithLineAndColumn) {
  const std::string message = Error("name = \"x\"\nseed = \n");
  EXPECT_EQ(message.rfind("t.toml:2:", 0), 0u) << message;
  EXPECT_GT(message.size(), std::string("t.toml:2:8: ").size()) << message;
}

TEST(ExpandExperiments, NestsMorphologyThenTaskThenReplicate) {
  SweepConfig c;
  c.morphologies = {"a", "b"};
  c.tasks = {Task::kLevel, Task::kRough};
  c.replicates = 2;
  const std::vector<ExperimentSpec> e = ExpandExperiments(c);
  ASSERT_EQ(e.size(), 8u);
  const struct {
    const char* morphology;
    Task task;
    int replicate;
  } want[] = {{"a", Task::kLevel, 0}, {"a", Task::kLevel, 1}, {"a", Task::kRough, 0}, {"a", Task::kRough, 1},
              {"b", Task::kLevel, 0}, {"b", Task::kLevel, 1}, {"b", Task::kRough, 0}, {"b", Task::kRough, 1}};
  for (size_t i = 0; i < e.size(); ++i) {
    EXPECT_EQ(e[i].index, static_cast<int>(i));
    EXPECT_EQ(e[i].morphology, want[i].morphology);
    EXPECT_EQ(e[i].task, want[i].task);
    EXPECT_EQ(e[i].replicate, want[i].replicate);
  }
}

std::filesystem::path ShippedDir() {
  const char* dir = std::getenv("ERCS_SOURCE_DIR");
  return std::filesystem::path(dir != nullptr ? dir : ERCS_TEST_SOURCE_DIR) / "deploy" / "sweeps";
}

std::string ReadShipped(const std::string& name) {
  std::ifstream in(ShippedDir() / name);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(ShippedSweeps, PaperSweepIsTheReportsSeventyTwoExperiments) {
  const std::string text = ReadShipped("paper.toml");
  ASSERT_FALSE(text.empty()) << "deploy/sweeps not found; set ERCS_SOURCE_DIR";
  StatusOr<SweepConfig> c = ParseSweepConfig(text, "paper.toml");
  ASSERT_TRUE(c.ok()) << c.status().message();
  const std::vector<ExperimentSpec> e = ExpandExperiments(*c);
  ASSERT_EQ(e.size(), 72u);
  // run.py's numbering: count = task + 6 * instance + 24 * type
  EXPECT_EQ(e[0].morphology, "snake-0");
  EXPECT_EQ(e[0].task, Task::kLevel);
  EXPECT_EQ(e[6 + 4].morphology, "snake-1");
  EXPECT_EQ(e[6 + 4].task, Task::kUnlevel);
  EXPECT_EQ(e[24 * 2 + 6 * 3 + 5].morphology, "insect-3");
  EXPECT_EQ(e[24 * 2 + 6 * 3 + 5].task, Task::kRough);
  EXPECT_EQ(c->ga.population, 50);
  EXPECT_EQ(c->ga.generations, 10);
  EXPECT_EQ(c->ga.selection_power, 5);
  EXPECT_EQ(c->ga.elitism, 20);
  EXPECT_EQ(c->ga.mutation_rate, 0.5);
  EXPECT_EQ(c->ga.mutation_scale, 0.1);
  EXPECT_EQ(c->controller.raise_amount, 50);
  EXPECT_EQ(c->controller.swing_amount, 30);
  EXPECT_EQ(c->controller.spring, 20);
  EXPECT_EQ(c->controller.max_frequency, 1);
}

TEST(ShippedSweeps, DemoSweepParses) {
  const std::string text = ReadShipped("demo.toml");
  ASSERT_FALSE(text.empty()) << "deploy/sweeps not found; set ERCS_SOURCE_DIR";
  StatusOr<SweepConfig> c = ParseSweepConfig(text, "demo.toml");
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_FALSE(ExpandExperiments(*c).empty());
  EXPECT_LE(c->ga.elitism, c->ga.population);
}

TEST(ShippedSweeps, EveryShippedFileParses) {
  const std::filesystem::path sweeps = ShippedDir();
  ASSERT_TRUE(std::filesystem::is_directory(sweeps)) << sweeps << " not found; set ERCS_SOURCE_DIR";
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(sweeps)) {
    if (entry.path().extension() != ".toml") continue;
    ++files;
    const std::string name = entry.path().filename().string();
    StatusOr<SweepConfig> c = ParseSweepConfig(ReadShipped(name), name);
    ASSERT_TRUE(c.ok()) << c.status().message();
    EXPECT_FALSE(ExpandExperiments(*c).empty()) << name;
  }
  EXPECT_GE(files, 10);
}

TEST(ShippedSweeps, LargerOptimizerBudgetsKeepTheComparisonsShape) {
  // the six parts at 1,500 individuals: one task each, 3 bodies x 3 optimizers x 5 replicates
  for (const char* task : {"level", "rotation", "slippery", "weighted", "unlevel", "rough"}) {
    const std::string name = std::string("optimizers-1500-") + task + ".toml";
    StatusOr<SweepConfig> c = ParseSweepConfig(ReadShipped(name), name);
    ASSERT_TRUE(c.ok()) << c.status().message();
    EXPECT_EQ(c->name, "optimizers-1500-" + std::string(task));
    EXPECT_EQ(c->ga.population * c->ga.generations, 1500) << name;
    EXPECT_EQ(ExpandExperiments(*c).size(), 3u * 3 * 5) << name;
  }
  StatusOr<SweepConfig> c = ParseSweepConfig(ReadShipped("optimizers-5000.toml"), "optimizers-5000.toml");
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->ga.population * c->ga.generations, 5000);
  EXPECT_EQ(ExpandExperiments(*c).size(), 3u * 6 * 3 * 5);
}

}  // namespace
}  // namespace ercs

namespace ercs {
namespace {

TEST(ParseSweepConfig, TheDriveIsASettingAndServoIsTheDefault) {
  StatusOr<SweepConfig> c = ParseSweepConfig(kMinimal, "t.toml");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->simulation.drive, Drive::kServo);
  c = ParseSweepConfig(std::string(kMinimal) +
                           "[simulation]\ndrive = \"spring\"\ndrive_ratio = 3.16\nspring_damping = 0.01\n"
                           "spring_force_limit = 500\n",
                       "t.toml");
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->simulation.drive, Drive::kSpring);
  EXPECT_EQ(c->simulation.drive_ratio, 3.16);
  EXPECT_EQ(c->simulation.spring_damping, 0.01);
  EXPECT_EQ(c->simulation.spring_force_limit, 500);
  EXPECT_NE(ErrorWith("[simulation]\ndrive = \"pd\"\n").find("unknown drive 'pd' (expected servo or spring)"),
            std::string::npos)
      << ErrorWith("[simulation]\ndrive = \"pd\"\n");
  EXPECT_NE(ErrorWith("[simulation]\ndrive_ratio = 0\n").find("drive_ratio"), std::string::npos);
}

TEST(ParseSweepConfig, TheDefaultsVersionDecidesWhatAFieldLeftOutTakes) {
  StatusOr<SweepConfig> newest = ParseSweepConfig(kMinimal, "t.toml");
  ASSERT_TRUE(newest.ok()) << newest.status().message();
  EXPECT_EQ(newest->defaults, kDefaultsVersion);
  EXPECT_FALSE(newest->defaults_written);
  EXPECT_EQ(newest->simulation.weight_mass, 43.2);
  EXPECT_EQ(newest->simulation.block_scale, 1);

  StatusOr<SweepConfig> first = ParseSweepConfig("defaults = 1\n" + std::string(kMinimal), "t.toml");
  ASSERT_TRUE(first.ok()) << first.status().message();
  EXPECT_EQ(first->defaults, 1);
  EXPECT_TRUE(first->defaults_written);
  EXPECT_EQ(first->simulation.weight_mass, 21.6);
  EXPECT_EQ(first->simulation.block_scale, 4);
  EXPECT_EQ(first->simulation.physics_hz, newest->simulation.physics_hz);

  // a field written wins over its version's default
  StatusOr<SweepConfig> set =
      ParseSweepConfig("defaults = 1\n" + std::string(kMinimal) + "[simulation]\nblock_scale = 2\n", "t.toml");
  ASSERT_TRUE(set.ok()) << set.status().message();
  EXPECT_EQ(set->simulation.block_scale, 2);
  EXPECT_EQ(set->simulation.weight_mass, 21.6);

  EXPECT_NE(Error("defaults = 3\n" + std::string(kMinimal)).find("t.toml:1"), std::string::npos);
  EXPECT_NE(Error("defaults = 3\n" + std::string(kMinimal)).find("field 'defaults' must be an integer in [1, 2]"),
            std::string::npos)
      << Error("defaults = 3\n" + std::string(kMinimal));
  EXPECT_NE(Error("defaults = \"new\"\n" + std::string(kMinimal)).find("defaults"), std::string::npos);
}

TEST(ParseSweepConfig, AStoredTextWithoutDefaultsIsVersionOneAndTheStoredFormSaysItsVersion) {
  StatusOr<SweepConfig> old = ParseStoredSweepConfig(kMinimal, "t.toml (stored)");
  ASSERT_TRUE(old.ok());
  EXPECT_EQ(old->defaults, 1);
  EXPECT_EQ(old->simulation.weight_mass, 21.6);

  StatusOr<SweepConfig> file = ParseSweepConfig(kMinimal, "t.toml");
  ASSERT_TRUE(file.ok());
  const std::string stored = WithDefaultsLine(std::string(kMinimal), *file);
  EXPECT_EQ(stored.rfind("defaults = 2", 0), 0u) << stored;
  StatusOr<SweepConfig> back = ParseStoredSweepConfig(stored, "t.toml (stored)");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->defaults, 2);
  EXPECT_EQ(back->simulation.weight_mass, file->simulation.weight_mass);
  EXPECT_EQ(back->simulation.block_scale, file->simulation.block_scale);
  // a file that says its version is stored as written
  StatusOr<SweepConfig> said = ParseSweepConfig("defaults = 1\n" + std::string(kMinimal), "t.toml");
  ASSERT_TRUE(said.ok());
  EXPECT_EQ(WithDefaultsLine("defaults = 1\n" + std::string(kMinimal), *said), "defaults = 1\n" + std::string(kMinimal));
}

TEST(BodyGenerationSweepText, WritesTheDefaultsVersionItIsGiven) {
  const std::string base = std::string(kMinimal) + "experiment_seeds = \"identity\"\n";
  StatusOr<std::string> forced = BodyGenerationSweepText(base, "b.toml", "b.g1", {"snake-2"}, {}, 1);
  ASSERT_TRUE(forced.ok()) << forced.status().message();
  StatusOr<SweepConfig> c = ParseStoredSweepConfig(*forced, "b.g1");
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->defaults, 1);
  EXPECT_TRUE(c->defaults_written);
  StatusOr<std::string> free = BodyGenerationSweepText(base, "b.toml", "b.g0", {"snake-2"});
  ASSERT_TRUE(free.ok());
  StatusOr<SweepConfig> f = ParseSweepConfig(*free, "b.g0");
  ASSERT_TRUE(f.ok());
  EXPECT_FALSE(f->defaults_written);
}

TEST(ParseSweepConfig, RefusesWhatEveryWorkerWouldRefuseNamingTheField) {
  EXPECT_EQ(ErrorWith("[simulation]\nlocomotion_seconds = 4000\n"),
            "t.toml: simulation.locomotion_seconds is 4000, outside [0.001, 3600]: a worker refuses such a job");
  EXPECT_EQ(ErrorWith("[simulation]\nphysics_hz = 100\ncontrol_hz = 30\n"),
            "t.toml: simulation.physics_hz (100) is not a multiple of control_hz (30): a worker refuses such a job");
  EXPECT_EQ(ErrorWith("[simulation]\nsolver_iterations = 5000\n"),
            "t.toml: simulation.solver_iterations is 5000, outside [1, 1000]: a worker refuses such a job");
}

}  // namespace
}  // namespace ercs
