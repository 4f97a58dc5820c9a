#include "common/status.h"

#include <gtest/gtest.h>

namespace ercs {
namespace {

TEST(Status, WithContextKeepsTheCode) {
  Status s = Status::IOError("database or disk is full").WithContext("commit batch");
  EXPECT_TRUE(s.IsIOError());
  EXPECT_EQ(s.message(), "commit batch: database or disk is full");
  EXPECT_EQ(s.ToString(), "I/O error: commit batch: database or disk is full");
  EXPECT_TRUE(OkStatus().WithContext("anything").ok());
}

}  // namespace
}  // namespace ercs
