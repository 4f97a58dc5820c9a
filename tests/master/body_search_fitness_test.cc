// The body search's fitness rule (master/body_search.h): per task the mean
// best over replicates, divided by the generation's largest; then the mean
// over tasks; NaN for a body without a valid result on a task.
#include "master/body_search.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ercs {
namespace {

TEST(BodyFitness, NormalisesEachTaskByTheGenerationsBestAndAveragesTheTasks) {
  // bodies 0 and 1 on tasks 0 (metres) and 1 (degrees), two replicates of task 0
  const std::vector<BodyResult> results = {{0, 0, 2.0, true}, {0, 0, 4.0, true}, {0, 1, 90.0, true},
                                           {1, 0, 6.0, true}, {1, 0, 6.0, true}, {1, 1, 45.0, true}};
  const std::vector<double> f = BodyFitness(2, 2, results);
  EXPECT_DOUBLE_EQ(f[0], (3.0 / 6.0 + 1.0) / 2);
  EXPECT_DOUBLE_EQ(f[1], (1.0 + 0.5) / 2);
}

TEST(BodyFitness, ABodyWithoutAValidResultOnATaskHasNone) {
  const std::vector<BodyResult> results = {{0, 0, 2.0, true}, {1, 0, 5.0, false}};
  const std::vector<double> f = BodyFitness(2, 1, results);
  EXPECT_DOUBLE_EQ(f[0], 1.0);
  EXPECT_TRUE(std::isnan(f[1]));
}

}  // namespace
}  // namespace ercs
