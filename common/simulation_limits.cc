#include "common/simulation_limits.h"

#include <cmath>
#include <string>
#include <tuple>
#include <utility>

#include "common/format.h"

namespace ercs {
namespace {

Status CheckRange(const char* field, double v, double lo, double hi) {
  if (std::isfinite(v) && v >= lo && v <= hi) return OkStatus();
  return Status::InvalidArgument(std::string(field) + " is " + FormatShort(v) + ", outside [" + FormatShort(lo) +
                                 ", " + FormatShort(hi) + "]");
}

}  // namespace

Status CheckSimulationSettings(const SimulationSettings& s) {
  if (!(std::isfinite(s.physics_hz) && s.physics_hz > 0 && s.physics_hz <= kMaxPhysicsHz))
    return Status::InvalidArgument("physics_hz is " + FormatShort(s.physics_hz) + ", outside (0, " +
                                   FormatShort(kMaxPhysicsHz) + "]");
  if (!(std::isfinite(s.control_hz) && s.control_hz > 0 && s.control_hz <= s.physics_hz))
    return Status::InvalidArgument("control_hz is " + FormatShort(s.control_hz) + ", outside (0, physics_hz]");
  const double ratio = s.physics_hz / s.control_hz;
  if (std::abs(ratio - std::round(ratio)) > 1e-9 * ratio)
    return Status::InvalidArgument("physics_hz (" + FormatShort(s.physics_hz) + ") is not a multiple of control_hz (" +
                                   FormatShort(s.control_hz) + ")");
  if (s.solver_iterations < 1 || s.solver_iterations > kMaxSolverIterations)
    return Status::InvalidArgument("solver_iterations is " + std::to_string(s.solver_iterations) + ", outside [1, " +
                                   std::to_string(kMaxSolverIterations) + "]");
  for (auto [name, value] : {std::pair{"locomotion_seconds", s.locomotion_seconds},
                             std::pair{"rotation_seconds", s.rotation_seconds}}) {
    if (!(std::isfinite(value) && value > 0 && value <= kMaxDurationS))
      return Status::InvalidArgument(std::string(name) + " is " + FormatShort(value) + ", outside (0, " +
                                     FormatShort(kMaxDurationS) + "]");
  }
  if (!(std::isfinite(s.spawn_jitter) && s.spawn_jitter >= 0))
    return Status::InvalidArgument("spawn_jitter is " + FormatShort(s.spawn_jitter) + ", must be >= 0");
  if (s.drive != Drive::kServo && s.drive != Drive::kSpring)
    return Status::InvalidArgument("drive is " + std::to_string(static_cast<int>(s.drive)) +
                                   ", not 0 (servo) or 1 (spring)");
  if (s.drive == Drive::kSpring) {
    if (!(std::isfinite(s.drive_ratio) && s.drive_ratio > 0 && s.drive_ratio <= 1e6))
      return Status::InvalidArgument("drive_ratio is " + FormatShort(s.drive_ratio) + ", outside (0, 1e6]");
    if (!(std::isfinite(s.spring_damping) && s.spring_damping >= 0 && s.spring_damping <= 1e3))
      return Status::InvalidArgument("spring_damping is " + FormatShort(s.spring_damping) + ", outside [0, 1e3]");
    if (!(std::isfinite(s.spring_force_limit) && s.spring_force_limit >= 0))
      return Status::InvalidArgument("spring_force_limit is " + FormatShort(s.spring_force_limit) +
                                     ", must be >= 0 (0: none)");
  }
  return OkStatus();
}

Status CheckJobSettings(const SimulationSettings& s, const ControllerSettings& c) {
  const std::pair<const char*, std::tuple<double, double, double>> checks[] = {
      {"simulation.physics_hz", {s.physics_hz, 1, kMaxPhysicsHz}},
      {"simulation.solver_iterations", {static_cast<double>(s.solver_iterations), 1, kMaxSolverIterations}},
      {"simulation.control_hz", {s.control_hz, 1e-3, kMaxPhysicsHz}},
      {"simulation.locomotion_seconds", {s.locomotion_seconds, 1e-3, kMaxDurationS}},
      {"simulation.rotation_seconds", {s.rotation_seconds, 1e-3, kMaxDurationS}},
      {"simulation.box_distance", {s.box_distance, 0, 1e6}},
      {"simulation.alpha", {s.alpha, -1e9, 1e9}},
      {"simulation.beta", {s.beta, -1e9, 1e9}},
      {"simulation.ground_friction", {s.ground_friction, 0, 1e3}},
      {"simulation.slippery_friction", {s.slippery_friction, 0, 1e3}},
      {"simulation.spawn_jitter", {s.spawn_jitter, 0, 1e3}},
      {"simulation.measured_point", {static_cast<double>(s.measured_point), 0, 1}},
      {"simulation.rotation_metric", {static_cast<double>(s.rotation_metric), 0, 1}},
      {"simulation.weight_mass", {s.weight_mass, 1e-6, 1e4}},
      {"simulation.weight_edge", {s.weight_edge, 1e-3, 10}},
      {"simulation.ramp_degrees", {s.ramp_degrees, 0, 30}},
      {"simulation.block_scale", {s.block_scale, 0, 10}},
      {"simulation.density", {s.density, 1e-6, 1e5}},
      {"simulation.torque_per_force", {s.torque_per_force, 1e-9, 1e6}},
      {"simulation.servo_speed", {s.servo_speed, 1e-9, 1e4}},
      {"simulation.drive", {static_cast<double>(s.drive), 0, 1}},
      {"simulation.drive_ratio", {s.drive_ratio, 1e-6, 1e6}},
      {"simulation.spring_damping", {s.spring_damping, 0, 1e3}},
      {"simulation.spring_force_limit", {s.spring_force_limit, 0, 1e9}},
      {"controller.raise_amount", {c.raise_amount, -1e6, 1e6}},
      {"controller.swing_amount", {c.swing_amount, -1e6, 1e6}},
      {"controller.spring", {c.spring, 0, 1e9}},
      {"controller.max_frequency", {c.max_frequency, 0, 1e6}},
  };
  for (const auto& [field, range] : checks) {
    const auto& [v, lo, hi] = range;
    if (Status st = CheckRange(field, v, lo, hi); !st.ok()) return st;
  }
  if (Status st = CheckSimulationSettings(s); !st.ok()) return Status::InvalidArgument("simulation." + st.message());
  return OkStatus();
}

}  // namespace ercs
