#include "common/check.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace ercs::internal {

void CheckFailed(const char* file, int line, const char* condition, const char* message) {
  char buf[1024];
  int n = std::snprintf(buf, sizeof buf, "%s:%d: CHECK failed: %s%s%s\n", file, line, condition,
                        message[0] ? ": " : "", message);
  if (n > 0) {
    ssize_t ignored = ::write(STDERR_FILENO, buf, static_cast<size_t>(n) < sizeof buf ? n : sizeof buf - 1);
    (void)ignored;
  }
  std::abort();
}

}  // namespace ercs::internal
