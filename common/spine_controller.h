// The spine controller of report Appendix D (Spine::tick), formula for formula.
//
// Each tick advances a phase counter and gives every joint of the spine a
// raise and a swing target (sinusoids phase-shifted by the joint's rank) and a
// drive force. Pure and single-threaded: one controller per spine per world.
#pragma once

#include <span>

namespace ercs {

// The report's settings file values (Appendix D: spineRaiseAmount etc.).
struct ControllerSettings {
  double raise_amount = 50;  // amplitude of the raise target, degrees
  double swing_amount = 30;  // amplitude of the swing target, degrees
  double spring = 20;        // drive force when the frequency is non-zero
  double max_frequency = 1;  // scales the frequency gene
};

// The four genes of one spine, in chromosome order.
struct SpineGenes {
  double frequency = 0;          // [0, 1]; 0 leaves the spine limp
  double phase_shift = 0;        // [0, 1], times 2*pi between raise and swing
  double raise_or_swing = 0;     // [0, 1]: 1 all raise, 0 all swing
  double propagation_delay = 0;  // [0, 1], times pi/2 per rank
};

struct JointTarget {
  double raise_deg = 0;
  double swing_deg = 0;
  double force = 0;
};

class SpineController {
 public:
  SpineController(int num_motors, const ControllerSettings& settings);

  // One control tick: writes targets for ranks 0..num_motors-1 into `out`
  // (out.size() must equal num_motors) and accumulates energy. A frequency of
  // exactly -1 resets the counter to pi/2 and zeroes the genes, as the report.
  void Tick(SpineGenes genes, std::span<JointTarget> out);

  double counter() const { return counter_; }
  double energy_used() const { return energy_used_; }
  int num_motors() const { return num_motors_; }

 private:
  int num_motors_;
  ControllerSettings settings_;
  double counter_ = 0;
  double energy_used_ = 0;
};

}  // namespace ercs
