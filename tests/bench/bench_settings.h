// Helpers shared by ercs-bench-fidelity and ercs-bench-sensitivity: physics
// and world settings written as a change to a base (so the benches follow
// whatever SimulationSettings and WorldOptions default to), per-thread CPU
// time, a two-thread work loop and the built-in (instance, task) pairs.
//
// A setting is "NAME:key=value,key=value" (or "key=value,..." named after
// itself; "default" is the base unchanged). A value "xF" multiplies the base
// value by F. Keys (SimulationSettings / WorldOptions fields):
//   hz physics_hz, iters solver_iterations, control control_hz (physics_hz is
//   raised to the next multiple unless hz is given too), residual
//   solver_residual, lazy lazy_limit_rows (0/1), margin limit_row_margin_deg,
//   erp limit_erp, split split_impulse (0/1), mode solver_mode ("bullet" for
//   Bullet's default, or flags joined by '+': warm simd 2fric fcache nvdf
//   cache interleave separate random, or an integer), torque
//   torque_per_force, density, servo servo_speed, gain servo_gain, drive
//   (servo | spring), ratio drive_ratio, damping spring_damping, flimit
//   spring_force_limit, spring spring_model (implicit | bullet | bullet-unlimited),
//   weight weight_mass, blocks block_scale, clearance spawn_clearance.
#pragma once

#include <time.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include "common/status.h"
#include "common/task.h"
#include "worker/animat_world.h"
#include "worker/evaluate.h"

namespace ercs::bench {

struct Setting {
  std::string name;
  std::string spec;  // as written, after the name
  SimulationSettings sim;
  WorldOptions world;
};

inline std::vector<std::string> SplitOn(std::string_view text, char sep) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t end = std::min(text.find(sep, start), text.size());
    out.emplace_back(text.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

inline std::optional<double> ParseNumber(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

inline StatusOr<int> ParseSolverMode(const std::string& text) {
  if (text == "bullet") return -1;
  if (std::optional<double> v = ParseNumber(text); v && *v >= 0 && *v == std::floor(*v)) return static_cast<int>(*v);
  static const std::map<std::string, int> kFlags = {
      {"random", 1}, {"separate", 2}, {"warm", 4}, {"2fric", 16}, {"fcache", 32},
      {"nvdf", 64}, {"cache", 128}, {"simd", 256}, {"interleave", 512}, {"none", 0}};
  int mode = 0;
  for (const std::string& flag : SplitOn(text, '+')) {
    auto it = kFlags.find(flag);
    if (it == kFlags.end())
      return Status::InvalidArgument("solver mode flag '" + flag +
                                     "' unknown (known: bullet, none, random, separate, warm, 2fric, fcache, nvdf, "
                                     "cache, simd, interleave, or an integer)");
    mode |= it->second;
  }
  return mode;
}

// Applies one key=value to `s`; `base` supplies the value an "xF" scales.
inline Status ApplyKey(const std::string& key, const std::string& value, const Setting& base, Setting& s) {
  const bool scaled = !value.empty() && value[0] == 'x';
  const std::optional<double> v = ParseNumber(scaled ? value.substr(1) : value);
  auto number = [&](double base_value, double& field, double lo) -> Status {
    if (!v) return Status::InvalidArgument("'" + key + "=" + value + "': not a number (or xFACTOR)");
    field = scaled ? base_value * *v : *v;
    if (!(field >= lo)) return Status::InvalidArgument("'" + key + "=" + value + "': out of range");
    return OkStatus();
  };
  auto flag = [&](bool& field) -> Status {
    if (value != "0" && value != "1") return Status::InvalidArgument("'" + key + "=" + value + "': must be 0 or 1");
    field = value == "1";
    return OkStatus();
  };
  if (key == "hz") return number(base.sim.physics_hz, s.sim.physics_hz, 1e-9);
  if (key == "control") return number(base.sim.control_hz, s.sim.control_hz, 1e-9);
  if (key == "iters") {
    double it = 0;
    if (Status st = number(base.sim.solver_iterations, it, 1); !st.ok()) return st;
    if (it != std::floor(it)) return Status::InvalidArgument("'" + key + "=" + value + "': not an integer");
    s.sim.solver_iterations = static_cast<int>(it);
    return OkStatus();
  }
  if (key == "residual") return number(base.world.solver_residual, s.world.solver_residual, 0);
  if (key == "margin") return number(base.world.limit_row_margin_deg, s.world.limit_row_margin_deg, 0);
  if (key == "erp") return number(base.world.limit_erp, s.world.limit_erp, 0);
  if (key == "torque") return number(base.sim.torque_per_force, s.sim.torque_per_force, 0);
  if (key == "density") return number(base.sim.density, s.sim.density, 1e-9);
  if (key == "servo") return number(base.sim.servo_speed, s.sim.servo_speed, 0);
  if (key == "gain") return number(base.world.servo_gain, s.world.servo_gain, 0);
  if (key == "ratio") return number(base.sim.drive_ratio, s.sim.drive_ratio, 1e-9);
  if (key == "damping") return number(base.sim.spring_damping, s.sim.spring_damping, 0);
  if (key == "flimit") return number(base.sim.spring_force_limit, s.sim.spring_force_limit, 0);
  if (key == "weight") return number(base.sim.weight_mass, s.sim.weight_mass, 1e-9);
  if (key == "blocks") return number(base.sim.block_scale, s.sim.block_scale, 0);
  if (key == "clearance") return number(base.world.spawn_clearance, s.world.spawn_clearance, 0);
  if (key == "drive") {
    StatusOr<Drive> d = ParseDrive(value);
    if (!d.ok()) return d.status();
    s.sim.drive = *d;
    return OkStatus();
  }
  if (key == "spring") {
    using M = WorldOptions::SpringModel;
    static const std::map<std::string, M> kModels = {
        {"implicit", M::kImplicit}, {"bullet", M::kBulletLimited}, {"bullet-unlimited", M::kBulletUnlimited}};
    auto it = kModels.find(value);
    if (it == kModels.end())
      return Status::InvalidArgument("'spring=" + value + "': expected implicit, bullet or bullet-unlimited");
    s.world.spring_model = it->second;
    return OkStatus();
  }
  if (key == "lazy") return flag(s.world.lazy_limit_rows);
  if (key == "split") return flag(s.world.split_impulse);
  if (key == "mode") {
    StatusOr<int> mode = ParseSolverMode(value);
    if (!mode.ok()) return mode.status();
    s.world.solver_mode = *mode;
    return OkStatus();
  }
  return Status::InvalidArgument("unknown key '" + key +
                                 "' (known: hz iters control residual lazy margin erp split mode torque density "
                                 "servo gain drive ratio damping flimit spring weight blocks clearance)");
}

// "NAME:k=v,..." | "k=v,..." | "default", over `base`. The error names the setting.
inline StatusOr<Setting> ParseSetting(std::string_view text, const Setting& base) {
  Setting s = base;
  const size_t colon = text.find(':');
  s.name = std::string(colon == std::string_view::npos ? text : text.substr(0, colon));
  s.spec = colon == std::string_view::npos ? std::string(text) : std::string(text.substr(colon + 1));
  auto fail = [&](const Status& st) { return Status::InvalidArgument("setting '" + std::string(text) + "': " + st.message()); };
  if (s.name.empty()) return fail(Status::InvalidArgument("empty name"));
  if (s.spec == "default" || s.spec.empty()) {
    s.spec = "default";
    return s;
  }
  bool hz_given = false, control_given = false;
  for (const std::string& item : SplitOn(s.spec, ',')) {
    const size_t eq = item.find('=');
    if (eq == std::string::npos) return fail(Status::InvalidArgument("'" + item + "' is not key=value"));
    const std::string key = item.substr(0, eq);
    hz_given |= key == "hz";
    control_given |= key == "control";
    if (Status st = ApplyKey(key, item.substr(eq + 1), base, s); !st.ok()) return fail(st);
  }
  if (control_given && !hz_given) {  // the next multiple of the control rate
    const double k = std::ceil(s.sim.physics_hz / s.sim.control_hz - 1e-9);
    s.sim.physics_hz = std::max(1.0, k) * s.sim.control_hz;
  }
  if (Status st = ValidateSimulationSettings(s.sim); !st.ok()) return fail(st);
  return s;
}

// "120/20 c60": physics rate, solver iterations, control rate.
inline std::string Describe(const Setting& s) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g/%d c%g", s.sim.physics_hz, s.sim.solver_iterations, s.sim.control_hz);
  return buf;
}

inline double ThreadCpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Runs work(i) for i in [0, n) on `threads` threads, items taken in order.
inline void ParallelFor(int n, int threads, const std::function<void(int)>& work) {
  std::atomic<int> next{0};
  auto loop = [&] {
    for (int i = next++; i < n; i = next++) work(i);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(loop);
  loop();
  for (std::thread& t : pool) t.join();
}

// A positive integer argument, or an error naming the option.
inline StatusOr<int> ParsePositive(const std::string& option, const std::string& text, int lo = 1) {
  const std::optional<double> v = ParseNumber(text);
  if (!v || *v != std::floor(*v) || *v < lo || *v > 1e9)
    return Status::InvalidArgument(option + " must be an integer >= " + std::to_string(lo) + ", got '" + text + "'");
  return static_cast<int>(*v);
}

}  // namespace ercs::bench
