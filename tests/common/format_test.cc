#include "common/format.h"

#include <gtest/gtest.h>

#include <string>

namespace ercs {
namespace {

TEST(Format, ExactRoundTripsEveryBit) {
  for (double v : {0.1, 1.0 / 3.0, -1000.0, 1e-300, 8.190000000000001}) {
    EXPECT_EQ(std::stod(FormatExact(v)), v) << FormatExact(v);
  }
  EXPECT_EQ(FormatExact(0.5), "0.5");
  EXPECT_EQ(FormatShort(1.0 / 3.0), "0.333333");
}

}  // namespace
}  // namespace ercs
