// Fitness bookkeeping (report eqs. 3.1-3.3).
#include "common/fitness.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "common/format.h"

namespace ercs {
namespace {
constexpr double kPi = 3.14159265358979323846;

}  // namespace

double HeadingOf(const Eigen::Vector3d& direction) { return std::atan2(direction.y(), direction.x()); }

double AngleDifference(double a, double b) {
  double d = std::remainder(b - a, 2 * kPi);  // in [-pi, pi]
  if (d <= -kPi) d += 2 * kPi;
  return d;
}

// Eq. 3.1 measures "the Euclidean distance ... in three dimensional space"
// (report §3.4.1), to the probe boxes' centres.
double LocomotionFitness(const Eigen::Vector3d& position, std::span<const Eigen::Vector3d> probes,
                         double cumulative_rotation_rad, double alpha, double beta) {
  if (probes.empty()) return 0;
  double nearest = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& b : probes) nearest = std::min(nearest, (position - b).norm());
  return probes[0].norm() - alpha * nearest - beta * cumulative_rotation_rad;
}

double RotationFitness(double initial_heading_rad, double final_heading_rad, RotationMetric metric) {
  const double turn = std::abs(AngleDifference(initial_heading_rad, final_heading_rad));  // [0, pi]
  if (metric == RotationMetric::kAsinCross) return std::asin(std::min(1.0, std::sin(turn))) * 180.0 / kPi;
  return turn * 180.0 / kPi;
}

FitnessTracker::FitnessTracker(Task task, const TaskScene& scene, const SimulationSettings& settings)
    : task_(task), probes_(scene.probe_positions), settings_(settings) {}

void FitnessTracker::Sample(const Eigen::Vector3d& measured_point, const Eigen::Vector3d& head_direction) {
  const double heading = HeadingOf(head_direction);
  if (samples_ == 0) {
    initial_heading_ = heading;
  } else {
    cumulative_rad_ += std::abs(AngleDifference(last_heading_, heading));
  }
  last_heading_ = heading;
  last_point_ = measured_point;
  ++samples_;
}

double FitnessTracker::net_rotation_deg() const {
  return RotationFitness(initial_heading_, last_heading_, settings_.rotation_metric);
}

double FitnessTracker::Fitness() const {
  if (task_ == Task::kRotation) return net_rotation_deg();
  return LocomotionFitness(last_point_, probes_, cumulative_rad_, settings_.alpha, settings_.beta);
}

FitnessRange FitnessBounds(Task task, const SimulationSettings& settings) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (task == Task::kRotation) {
    const double most = settings.rotation_metric == RotationMetric::kAsinCross ? 90.0 : 180.0;
    return {-kFitnessBoundEpsilon, most + kFitnessBoundEpsilon};
  }
  if (!(settings.alpha >= 0 && settings.beta >= 0)) return {-kInf, kInf};
  // eq. 3.1's first term, d(0, b_k), is the probes' 3-D distance (raised on
  // the unlevel plateaus); the animat can do no better than standing on it
  const TaskScene scene = SceneForTask(task, settings);
  double reach = settings.box_distance;
  for (const Eigen::Vector3d& b : scene.probe_positions) reach = std::max(reach, b.norm());
  const double d0 = reach + kFitnessBoundMarginM;
  const double duration = scene.duration_s;
  const double farthest = d0 + kMaxSpeedBoundMps * duration;
  // samples: one per control tick plus the first (worker/evaluate.cc)
  const double samples = std::ceil(duration * settings.control_hz) + 2;
  return {d0 - settings.alpha * farthest - settings.beta * kPi * samples - 1, d0};
}

Status CheckResultPlausible(Task task, const SimulationSettings& settings, int64_t expected_steps, double fitness,
                            bool valid, double energy, int64_t steps) {
  const auto num = FormatShortestExact;  // 1e+300, not 301 digits
  auto bad = [&](const std::string& what) {
    return Status::InvalidArgument(std::string(valid ? "valid" : "invalid") + " result for task " +
                                   std::string(TaskName(task)) + ": " + what);
  };
  if (!std::isfinite(fitness)) return bad("fitness " + num(fitness) + " is not finite");
  if (!valid) {
    if (fitness != kInvalidFitness) {
      return bad("fitness " + num(fitness) + " is not the invalid fitness " +
                 num(kInvalidFitness));
    }
    return OkStatus();
  }
  const FitnessRange range = FitnessBounds(task, settings);
  if (!(fitness >= range.lo && fitness <= range.hi)) {
    return bad("fitness " + num(fitness) + " is outside [" + num(range.lo) + ", " +
               num(range.hi) + "], what the task can score");
  }
  if (steps != expected_steps) {
    return bad(std::to_string(steps) + " steps, not the job's " + std::to_string(expected_steps));
  }
  if (!std::isfinite(energy)) return bad("energy " + num(energy) + " is not finite");
  return OkStatus();
}

}  // namespace ercs
