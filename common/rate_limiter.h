// RateLimiter: which of many similar log lines to print.
//
// Hostile or broken peers can make a process want to log the same complaint
// thousands of times a second. A RateLimiter admits at most `per_key_limit`
// lines per key (a peer, a public key) in each `per_key_window_s`, and at most
// `total_limit` lines over all keys in each `total_window_s` (0: no total
// cap). A refused line is counted, and the count is handed to the next line
// of that key that gets through ("... (12 similar suppressed)"). Time is
// passed in (seconds on any monotonic clock), so tests need no sleeping.
// Memory is bounded: keys quiet for six windows are forgotten once the map
// holds more than `max_keys`. Not thread-safe.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>

namespace ercs {

struct RateLimitPolicy {
  double per_key_window_s = 10;
  int per_key_limit = 1;
  double total_window_s = 0;  // 0: no cap over all keys
  int total_limit = 0;
  size_t max_keys = 1000;
};

class RateLimiter {
 public:
  explicit RateLimiter(RateLimitPolicy policy) : policy_(policy) {}

  struct Decision {
    bool admit = false;
    int64_t suppressed_before = 0;  // lines of this key refused since its last admitted one
  };
  // Whether a line for `key` at time `now` may be printed.
  Decision Check(std::string_view key, double now);

  // Forgets keys quiet for six per-key windows.
  void Prune(double now);
  size_t keys() const { return entries_.size(); }

 private:
  struct Entry {
    double window_start = -1e300;
    int admitted = 0;
    int64_t suppressed = 0;
  };
  RateLimitPolicy policy_;
  std::map<std::string, Entry, std::less<>> entries_;
  double total_window_start_ = -1e300;
  int total_admitted_ = 0;
};

}  // namespace ercs
