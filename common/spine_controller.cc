// Spine::tick of report Appendix D, with doubles for the report's floats.
#include "common/spine_controller.h"

#include <cassert>
#include <cmath>

namespace ercs {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

SpineController::SpineController(int num_motors, const ControllerSettings& settings)
    : num_motors_(num_motors), settings_(settings) {
  assert(num_motors > 0);
}

void SpineController::Tick(SpineGenes g, std::span<JointTarget> out) {
  assert(static_cast<int>(out.size()) == num_motors_);
  double k = 1;
  if (g.frequency == 0) {
    k = 0;
  } else if (g.frequency == -1) {
    counter_ = kPi / 2;
    g = SpineGenes{};
  }
  counter_ += (g.frequency * settings_.max_frequency / num_motors_) / kPi;
  for (int i = 0; i < num_motors_; ++i) {
    const double wave = counter_ + i * g.propagation_delay * kPi / 2;
    out[i].raise_deg = settings_.raise_amount * g.raise_or_swing * std::sin(wave);
    out[i].swing_deg = settings_.swing_amount * (1 - g.raise_or_swing) * std::cos(wave + g.phase_shift * 2 * kPi);
    out[i].force = settings_.spring * k;
    energy_used_ += g.frequency / 100 / num_motors_;
  }
}

}  // namespace ercs
