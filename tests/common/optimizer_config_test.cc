// Sweep files choosing optimizers: `optimizer`, the `optimizers` axis, the
// [ga-spine], [cmaes] and [sep-cmaes] sections, and their refusals.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "common/sweep_config.h"

namespace ercs {
namespace {

constexpr std::string_view kMinimal = R"(name = "t"
seed = 7
morphologies = ["snake-1", "starfish-0"]
tasks = ["level", "rotation"]
)";

StatusOr<SweepConfig> ParseWith(std::string_view extra) {
  return ParseSweepConfig(std::string(kMinimal) + std::string(extra), "t.toml");
}

std::string ErrorWith(std::string_view extra) {
  StatusOr<SweepConfig> c = ParseWith(extra);
  return c.ok() ? "ok" : c.status().message();
}

TEST(OptimizerConfig, DefaultIsTheReportsGa) {
  StatusOr<SweepConfig> c = ParseWith("");
  ASSERT_TRUE(c.ok()) << c.status().message();
  ASSERT_EQ(c->optimizers.size(), 1u);
  EXPECT_EQ(c->optimizers[0].kind, OptimizerKind::kGa);
}

TEST(OptimizerConfig, ReadsOneOptimizerAndItsSection) {
  StatusOr<SweepConfig> c = ParseWith(R"(optimizer = "cmaes"
[ga]
population = 10
generations = 50
[cmaes]
sigma0 = 0.2
lambda = 12
ipop = true
tol_fun = 1e-9
tol_x = 1e-8
)");
  ASSERT_TRUE(c.ok()) << c.status().message();
  ASSERT_EQ(c->optimizers.size(), 1u);
  const OptimizerSpec& o = c->optimizers[0];
  EXPECT_EQ(o.kind, OptimizerKind::kCmaes);
  EXPECT_EQ(o.cmaes.sigma0, 0.2);
  EXPECT_EQ(o.cmaes.lambda, 12);
  EXPECT_TRUE(o.cmaes.ipop);
  EXPECT_EQ(o.cmaes.tol_fun, 1e-9);
  EXPECT_EQ(o.cmaes.tol_x, 1e-8);
}

TEST(OptimizerConfig, ReadsGaSpineSchedule) {
  StatusOr<SweepConfig> c = ParseWith(R"(optimizer = "ga-spine"
[ga-spine]
anneal = "exponential"
mutation_rate_end = 0.05
mutation_scale_end = 0.01
)");
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->optimizers[0].spine.anneal, Anneal::kExponential);
  EXPECT_EQ(c->optimizers[0].spine.mutation_rate_end, 0.05);
  EXPECT_EQ(c->optimizers[0].spine.mutation_scale_end, 0.01);
}

TEST(OptimizerConfig, AxisNestsOptimizersInsideTasksOutsideReplicates) {
  StatusOr<SweepConfig> c = ParseWith(R"(optimizers = ["ga", "sep-cmaes"]
replicates = 2
[sep-cmaes]
sigma0 = 0.1
)");
  ASSERT_TRUE(c.ok()) << c.status().message();
  ASSERT_EQ(c->optimizers.size(), 2u);
  EXPECT_EQ(c->optimizers[1].kind, OptimizerKind::kSepCmaes);
  EXPECT_EQ(c->optimizers[1].cmaes.sigma0, 0.1);
  const std::vector<ExperimentSpec> e = ExpandExperiments(*c);
  ASSERT_EQ(e.size(), 16u);
  // snake-1/level: ga r0, ga r1, sep r0, sep r1, then snake-1/rotation
  EXPECT_EQ(e[1].optimizer, 0);
  EXPECT_EQ(e[1].replicate, 1);
  EXPECT_EQ(e[2].optimizer, 1);
  EXPECT_EQ(e[2].replicate, 0);
  EXPECT_EQ(e[4].task, Task::kRotation);
  EXPECT_EQ(e[4].optimizer, 0);
  EXPECT_EQ(e[8].morphology, "starfish-0");
}

TEST(OptimizerConfig, OneOptimizerKeepsTheIndicesOfASweepWithout) {
  StatusOr<SweepConfig> a = ParseWith("replicates = 2\n");
  StatusOr<SweepConfig> b = ParseWith("replicates = 2\noptimizer = \"cmaes\"\n");
  ASSERT_TRUE(a.ok() && b.ok());
  const std::vector<ExperimentSpec> ea = ExpandExperiments(*a), eb = ExpandExperiments(*b);
  ASSERT_EQ(ea.size(), eb.size());
  for (size_t i = 0; i < ea.size(); ++i) {
    EXPECT_EQ(ea[i].morphology, eb[i].morphology);
    EXPECT_EQ(ea[i].task, eb[i].task);
    EXPECT_EQ(ea[i].replicate, eb[i].replicate);
  }
}

TEST(OptimizerConfig, RefusesUnknownOptimizerWithLine) {
  EXPECT_EQ(ErrorWith("optimizer = \"cma\"\n"),
            "t.toml:5: field 'optimizer': unknown optimizer \"cma\" (known: ga, ga-spine, cmaes, sep-cmaes)");
  EXPECT_EQ(ErrorWith("optimizers = [\"ga\", 3]\n"),
            "t.toml:5: field 'optimizers[1]': unknown optimizer 3 (known: ga, ga-spine, cmaes, sep-cmaes)");
  EXPECT_EQ(ErrorWith("optimizers = []\n"),
            "t.toml:5: field 'optimizers' must be a non-empty array of optimizer names, got an empty array");
  EXPECT_EQ(ErrorWith("optimizers = [\"ga\", \"ga\"]\n"), "t.toml:5: duplicate optimizer 'ga' in 'optimizers'");
}

TEST(OptimizerConfig, RefusesBothOptimizerAndOptimizers) {
  EXPECT_EQ(ErrorWith("optimizer = \"ga\"\noptimizers = [\"cmaes\"]\n"),
            "t.toml:6: fields 'optimizer' and 'optimizers' exclude each other; write one");
}

TEST(OptimizerConfig, RefusesSettingsThatDoNotBelong) {
  // a section of an optimizer the sweep does not run
  EXPECT_EQ(ErrorWith("[cmaes]\nsigma0 = 0.2\n"),
            "t.toml:5: section 'cmaes' sets an optimizer this sweep does not run (optimizers: ga)");
  // a key of another optimizer
  EXPECT_EQ(ErrorWith("optimizer = \"ga-spine\"\n[ga-spine]\nsigma0 = 0.2\n"),
            "t.toml:7: unknown field 'ga-spine.sigma0'");
  // GA operators with CMA-ES only
  EXPECT_EQ(ErrorWith("optimizer = \"cmaes\"\n[ga]\npopulation = 10\nelitism = 2\n"),
            "t.toml:8: field 'ga.elitism' does not apply to optimizer cmaes (of [ga], only 'population' and "
            "'generations', the budget, do)");
  // but the budget applies, and the GA's default elitism 20 is no error then
  EXPECT_EQ(ErrorWith("optimizer = \"cmaes\"\n[ga]\npopulation = 10\n"), "ok");
}

TEST(OptimizerConfig, RefusesOutOfRangeValuesWithLineAndField) {
  EXPECT_EQ(ErrorWith("optimizer = \"cmaes\"\n[cmaes]\nsigma0 = 0\n"),
            "t.toml:7: field 'cmaes.sigma0' must be a number in (0, 1000], got 0");
  EXPECT_EQ(ErrorWith("optimizer = \"cmaes\"\n[cmaes]\nlambda = 1\n"),
            "t.toml:7: field 'cmaes.lambda' must be an integer in [2, 100000], got 1");
  EXPECT_EQ(ErrorWith("optimizer = \"cmaes\"\n[cmaes]\nipop = 1\n"),
            "t.toml:7: field 'cmaes.ipop' must be true or false, got 1");
  EXPECT_EQ(ErrorWith("optimizer = \"ga-spine\"\n[ga-spine]\nanneal = \"cosine\"\n"),
            "t.toml:7: field 'ga-spine.anneal' must be \"none\", \"linear\" or \"exponential\", got \"cosine\"");
  EXPECT_EQ(ErrorWith("optimizer = \"ga-spine\"\n[ga-spine]\nmutation_rate_end = 1.5\n"),
            "t.toml:7: field 'ga-spine.mutation_rate_end' must be a number in [0, 1], got 1.5");
  EXPECT_EQ(ErrorWith("optimizer = \"ga-spine\"\n[ga-spine]\nanneal = \"exponential\"\nmutation_scale_end = 0\n"),
            "t.toml:6: section 'ga-spine': exponential annealing needs 'ga.mutation_rate', 'ga.mutation_scale' "
            "and both '_end' values above 0");
}

TEST(OptimizerConfig, ShippedComparisonSweepParses) {
  const char* dir = std::getenv("ERCS_SOURCE_DIR");
  if (dir == nullptr) dir = ERCS_TEST_SOURCE_DIR;
  std::ifstream in(std::string(dir) + "/deploy/sweeps/optimizers.toml");
  std::stringstream text;
  text << in.rdbuf();
  ASSERT_FALSE(text.str().empty());
  StatusOr<SweepConfig> c = ParseSweepConfig(text.str(), "optimizers.toml");
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(ExpandExperiments(*c).size(), 3u * 6 * 3 * 5);
  EXPECT_EQ(c->optimizers[2].kind, OptimizerKind::kCmaes);
  // the study's seed and identity seeds, so its `ga` arm is the pilot's
  EXPECT_EQ(c->seed, 2016u);
  EXPECT_EQ(c->experiment_seeds, ExperimentSeeds::kIdentity);
}

}  // namespace
}  // namespace ercs
