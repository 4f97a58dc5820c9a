// The body search's fitness rule (master/body_search.h): per task the mean
// best over replicates, divided by the generation's largest; then the mean
// over tasks; NaN for a body without a valid result on a task.
#include "master/body_search.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/morphology.h"

namespace ercs {
namespace {

TEST(BodyFitness, NormalisesEachTaskByTheGenerationsBestAndAveragesTheTasks) {
  // bodies 0 and 1 on tasks 0 (metres) and 1 (degrees), two replicates of task 0
  const std::vector<BodyResult> results = {{0, 0, 2.0, true, {}}, {0, 0, 4.0, true, {}}, {0, 1, 90.0, true, {}},
                                           {1, 0, 6.0, true, {}}, {1, 0, 6.0, true, {}}, {1, 1, 45.0, true, {}}};
  const std::vector<double> f = BodyFitness(2, 2, results);
  EXPECT_DOUBLE_EQ(f[0], (3.0 / 6.0 + 1.0) / 2);
  EXPECT_DOUBLE_EQ(f[1], (1.0 + 0.5) / 2);
}

TEST(BodyFitness, ABodyWithoutAValidResultOnATaskHasNone) {
  const std::vector<BodyResult> results = {{0, 0, 2.0, true, {}}, {1, 0, 5.0, false, {}}};
  const std::vector<double> f = BodyFitness(2, 1, results);
  EXPECT_DOUBLE_EQ(f[0], 1.0);
  EXPECT_TRUE(std::isnan(f[1]));
}

TEST(InheritedGenes, AChildTakesItsFirstParentsBestGenesPerTaskSpineBySpine) {
  auto graph = [](const char* text) {
    auto g = ParseMorphology(text, "test");
    EXPECT_TRUE(g.ok()) << g.status().message();
    return *g;
  };
  // the parents' generation: body 0 (one spine) at tasks 0 and 1, two replicates at task 0
  const std::vector<BodyResult> results = {{0, 0, 2.0, true, {0.1, 0.2, 0.3, 0.4}},
                                           {0, 0, 3.0, true, {0.5, 0.6, 0.7, 0.8}},
                                           {0, 1, 9.0, true, {0.9, 0.9, 0.9, 0.9}},
                                           {1, 0, 7.0, false, {0, 0, 0, 0}}};
  BodyIndividual child;  // two spines (a fan of two): each takes the parent's one spine
  child.graph = graph("name c\nroot A\ndepth 1\nnode A: B B\nnode B\n");
  child.graph.name = "body-child";
  child.operators = {"mirror-edge N0.0"};
  child.parent_a = 0;
  BodyIndividual elite = child;
  elite.graph.name = "body-elite";
  elite.operators = {"elite"};
  BodyIndividual orphan = child;  // its parent had no valid result
  orphan.graph.name = "body-orphan";
  orphan.parent_a = 1;
  const std::vector<SeedGenes> seeds =
      InheritedGenes({child, elite, orphan}, results, {Task::kLevel, Task::kRough});
  ASSERT_EQ(seeds.size(), 2u);  // the child at both tasks; not the elite, not the orphan
  EXPECT_EQ(seeds[0].morphology, "body-child");
  EXPECT_EQ(seeds[0].task, Task::kLevel);
  const size_t genes = seeds[0].genes.size();
  ASSERT_EQ(genes % 4, 0u);
  ASSERT_GE(genes, 8u);
  for (size_t j = 0; j < genes; ++j) EXPECT_EQ(seeds[0].genes[j], (std::vector<double>{0.5, 0.6, 0.7, 0.8})[j % 4]);
  EXPECT_EQ(seeds[1].task, Task::kRough);
  EXPECT_EQ(seeds[1].genes, std::vector<double>(genes, 0.9));
}

}  // namespace
}  // namespace ercs
