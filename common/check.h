// ERCS_CHECK: a broken internal invariant ends the process, loudly.
//
// The two tiers of errors (Drake's DRAKE_DEMAND): bad input from a user, a
// file, a peer or the disk is a Status; a condition that only a bug in ERCS
// can break is a CHECK, which prints file, line and the broken condition to
// stderr and aborts (so a core dump or a sanitizer report points at it).
// Checks stay on in release builds. Async-signal-safe enough for a forked
// child: it only formats into a stack buffer and calls write(2).
#pragma once

namespace ercs::internal {
[[noreturn]] void CheckFailed(const char* file, int line, const char* condition, const char* message);
}  // namespace ercs::internal

#define ERCS_CHECK(condition)                                                            \
  do {                                                                                   \
    if (!(condition)) ::ercs::internal::CheckFailed(__FILE__, __LINE__, #condition, ""); \
  } while (0)

#define ERCS_CHECK_MSG(condition, message)                                                    \
  do {                                                                                        \
    if (!(condition)) ::ercs::internal::CheckFailed(__FILE__, __LINE__, #condition, message); \
  } while (0)
