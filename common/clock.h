// Time as an interface, so that heartbeat, lease and timeout logic can be
// driven by a manual clock in tests. Seconds on a monotonic scale.
#pragma once

#include <chrono>

namespace ercs {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual double Now() const = 0;
};

class SteadyClock final : public Clock {
 public:
  double Now() const override {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  }
};

// For tests: time moves only when told.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(double start = 0) : now_(start) {}
  double Now() const override { return now_; }
  void Advance(double seconds) { now_ += seconds; }
  void Set(double t) { now_ = t; }

 private:
  double now_;
};

}  // namespace ercs
