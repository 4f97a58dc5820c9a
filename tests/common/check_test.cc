#include "common/check.h"

#include <gtest/gtest.h>

namespace ercs {
namespace {

TEST(CheckDeathTest, PrintsFileLineAndTheBrokenCondition) {
  EXPECT_DEATH(ERCS_CHECK_MSG(1 + 1 == 3, "arithmetic"), "check_test.cc:[0-9]+: CHECK failed: 1 \\+ 1 == 3: arithmetic");
}

}  // namespace
}  // namespace ercs
