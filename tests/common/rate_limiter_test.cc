#include "common/rate_limiter.h"

#include <gtest/gtest.h>

#include "common/format.h"
#include "common/os/file.h"

namespace ercs {
namespace {

TEST(RateLimiter, AdmitsPerKeyLimitThenCountsTheRestUntilTheWindowEnds) {
  RateLimiter limiter({.per_key_window_s = 10, .per_key_limit = 2});
  EXPECT_TRUE(limiter.Check("peer-a", 0).admit);
  EXPECT_TRUE(limiter.Check("peer-a", 1).admit);
  EXPECT_FALSE(limiter.Check("peer-a", 2).admit);
  EXPECT_FALSE(limiter.Check("peer-a", 9.9).admit);
  EXPECT_TRUE(limiter.Check("peer-b", 3).admit);  // keys are independent
  RateLimiter::Decision next = limiter.Check("peer-a", 10);
  EXPECT_TRUE(next.admit);
  EXPECT_EQ(next.suppressed_before, 2);
  EXPECT_EQ(limiter.Check("peer-a", 11).suppressed_before, 0);
}

TEST(RateLimiter, TotalCapRefusesNewKeysOnceTheWindowIsFull) {
  RateLimiter limiter({.per_key_window_s = 60, .per_key_limit = 1, .total_window_s = 10, .total_limit = 2});
  EXPECT_TRUE(limiter.Check("k1", 0).admit);
  EXPECT_TRUE(limiter.Check("k2", 0).admit);
  EXPECT_FALSE(limiter.Check("k3", 5).admit);
  RateLimiter::Decision later = limiter.Check("k3", 10);
  EXPECT_TRUE(later.admit);
  EXPECT_EQ(later.suppressed_before, 1);
}

TEST(RateLimiter, ForgetsQuietKeysSoChurnCannotGrowIt) {
  RateLimiter limiter({.per_key_window_s = 1, .per_key_limit = 1, .max_keys = 10});
  for (int i = 0; i < 100; ++i) (void)limiter.Check("key-" + std::to_string(i), i * 10.0);
  EXPECT_LE(limiter.keys(), 11u);
}

TEST(Format, ExactRoundTripsEveryBit) {
  for (double v : {0.1, 1.0 / 3.0, -1000.0, 1e-300, 8.190000000000001}) {
    EXPECT_EQ(std::stod(FormatExact(v)), v) << FormatExact(v);
  }
  EXPECT_EQ(FormatExact(0.5), "0.5");
  EXPECT_EQ(FormatShort(1.0 / 3.0), "0.333333");
}

TEST(ReadFile, MissingFileIsNotFoundAndNamesThePath) {
  StatusOr<std::string> text = ReadFile("/nonexistent/ercs-sweep.toml");
  ASSERT_FALSE(text.ok());
  EXPECT_TRUE(text.status().IsNotFound());
  EXPECT_EQ(text.status().message(), "cannot read '/nonexistent/ercs-sweep.toml': No such file or directory");
}

TEST(ReadFile, DirectoryIsInvalidArgument) {
  StatusOr<std::string> text = ReadFile("/tmp");
  ASSERT_FALSE(text.ok());
  EXPECT_TRUE(text.status().IsInvalidArgument());
}

TEST(Status, WithContextKeepsTheCode) {
  Status s = Status::IOError("database or disk is full").WithContext("commit batch");
  EXPECT_TRUE(s.IsIOError());
  EXPECT_EQ(s.message(), "commit batch: database or disk is full");
  EXPECT_EQ(s.ToString(), "I/O error: commit batch: database or disk is full");
  EXPECT_TRUE(OkStatus().WithContext("anything").ok());
}

TEST(CheckDeathTest, PrintsFileLineAndTheBrokenCondition) {
  EXPECT_DEATH(ERCS_CHECK_MSG(1 + 1 == 3, "arithmetic"), "rate_limiter_test.cc:[0-9]+: CHECK failed: 1 \\+ 1 == 3: arithmetic");
}

}  // namespace
}  // namespace ercs
