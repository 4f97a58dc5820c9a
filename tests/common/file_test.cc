#include "common/os/file.h"

#include <gtest/gtest.h>

namespace ercs {
namespace {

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

}  // namespace
}  // namespace ercs
