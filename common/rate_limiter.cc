#include "common/rate_limiter.h"

#include <iterator>

namespace ercs {

RateLimiter::Decision RateLimiter::Check(std::string_view key, double now) {
  if (entries_.size() > policy_.max_keys) Prune(now);
  auto it = entries_.find(key);
  if (it == entries_.end()) it = entries_.emplace(std::string(key), Entry{}).first;
  Entry& e = it->second;
  if (now - e.window_start >= policy_.per_key_window_s) {
    e.window_start = now;
    e.admitted = 0;
  }
  if (e.admitted >= policy_.per_key_limit) {
    ++e.suppressed;
    return {};
  }
  if (policy_.total_limit > 0) {
    if (now - total_window_start_ >= policy_.total_window_s) {
      total_window_start_ = now;
      total_admitted_ = 0;
    }
    if (total_admitted_ >= policy_.total_limit) {
      ++e.suppressed;
      return {};
    }
    ++total_admitted_;
  }
  ++e.admitted;
  Decision d{true, e.suppressed};
  e.suppressed = 0;
  return d;
}

void RateLimiter::Prune(double now) {
  for (auto it = entries_.begin(); it != entries_.end();) {
    it = now - it->second.window_start > 6 * policy_.per_key_window_s ? entries_.erase(it) : std::next(it);
  }
}

}  // namespace ercs
