#include "common/rate_limiter.h"

#include <gtest/gtest.h>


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

}  // namespace
}  // namespace ercs
