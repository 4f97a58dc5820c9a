// Perturbations and scenarios (issue 15): a scenario is a task plus one
// perturbation draw. The ranges are sweep settings ([perturbation]); a draw
// is a pure function of (sweep seed, experiment, generation, scenario index)
// for training, or of (panel seed, task, scenario index) for the held-out
// panel, so the same bits come out in any process, on any worker, after any
// crash. Each perturbation has its own random stream: switching one on does
// not change the values of the others. Pure: no I/O.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"
#include "common/task.h"

namespace ercs {

// Ranges of the perturbations (docs/simulation.md, "Perturbations"). Every
// default is 0: no perturbation. The bounds are ours, chosen so that no draw
// makes a scene meaningless (a friction or mass of zero, a wall in the pen).
struct PerturbationSettings {
  double friction = 0;             // relative +-: every surface's friction x (1 + U(-f, f)); [0, 0.9]
  double mass = 0;                 // relative +-: every part's density x (1 + U(-m, m)); [0, 0.9]
  double motor = 0;                // relative +-: every servo's torque limit x (1 + U(-m, m)); [0, 0.9]
  double motor_failure = 0;        // probability that one joint (uniformly chosen) has no motor; [0, 1]
  double heading_degrees = 0;      // spawn heading + U(-h, h) degrees; [0, 180]
  double offset = 0;               // spawn moved by U(0, o) m in a uniform direction; [0, 5]
  double ramp_degrees = 0;         // unlevel: every ramp's slope + U(-r, r) degrees (own draw per ramp); [0, 10]
  double block_shift = 0;          // rough: each block moved by U(-s, s) m in x and in y; [0, 2]
  double block_height = 0;         // rough: each block's height x (1 + U(-b, b)); [0, 0.9]
  double servo_noise_degrees = 0;  // every servo target + U(-n, n) degrees, each control tick; [0, 30]

  bool any() const;
};

// The canonical text of a set of ranges ("friction=0.3,mass=0.2,...", every
// field, %.17g): part of a panel's identity in the ledger (panels.perturbation).
std::string CanonicalPerturbation(const PerturbationSettings& p);
// Its inverse, for a replay of a panel's scenario. InvalidArgument naming the
// item for text that CanonicalPerturbation did not write.
StatusOr<PerturbationSettings> ParseCanonicalPerturbation(std::string_view text);

// One draw: concrete values, carried to the worker in the job. The defaults
// are the nominal evaluation (every factor neutral, so applying it changes
// no bit).
struct ScenarioDraw {
  double friction_scale = 1;
  double mass_scale = 1;
  double motor_scale = 1;
  double disabled_joint = -1;  // in [0, 1): joint floor(u * joints) has no motor; < 0: none
  double heading_rad = 0;
  double offset_x = 0, offset_y = 0;  // m
  TerrainVariant terrain;  // per-ramp slopes, per-block moves and heights
  double servo_noise_degrees = 0;
  uint64_t noise_seed = 0;  // the servo noise's stream (used only when servo_noise_degrees > 0)

  bool nominal() const;  // equal to the default draw
  bool operator==(const ScenarioDraw&) const = default;
};

// Training draw `scenario` of `generation`: every individual of that
// generation meets the same draws; each generation draws anew. The
// experiment is named by its seed key (ExperimentSeedKey, as JobSeed is), so
// the draws follow an experiment when an extended sweep renumbers it.
ScenarioDraw DrawTrainingScenario(const PerturbationSettings& settings, uint64_t sweep_seed,
                                  uint64_t experiment_key, int generation, int scenario);
// Held-out draw `scenario` of a panel: independent of the sweep seed and of
// the experiment (so two sweeps meet the same panel) and drawn from streams
// no training draw uses (another salt), hence disjoint from them.
ScenarioDraw DrawPanelScenario(const PerturbationSettings& settings, uint64_t panel_seed, Task task, int scenario);

// What the worker runs: `settings` with the draw's scalar changes applied
// (frictions, density). The scene is SceneForTask(task, PerturbedSettings,
// draw.terrain); motors, spawn and servo noise are applied by the worker
// (worker/evaluate.cc). With the nominal draw, every value is unchanged.
SimulationSettings PerturbedSettings(const SimulationSettings& settings, const ScenarioDraw& draw);
// For the master's plausibility check (common/fitness.h FitnessBounds):
// PerturbedSettings with the steepest of the draw's ramps for all four.
SimulationSettings BoundingSettings(const SimulationSettings& settings, const ScenarioDraw& draw);

// The joint without motor, or -1.
int DisabledJoint(const ScenarioDraw& draw, int num_joints);

// One line of JSON saying what the draw is (for eval, replay and the ledger).
std::string DescribeDraw(const ScenarioDraw& draw);

// How an individual's K scenario fitnesses become its fitness.
struct Aggregate {
  enum class Kind { kMean, kMedian, kMin, kCvar } kind = Kind::kMean;
  double alpha = 0.25;  // kCvar: the mean of the worst ceil(alpha * K) (alpha in (0, 1])
};
// "mean" | "median" | "min" | "cvar:ALPHA"; the error names the accepted forms.
StatusOr<Aggregate> ParseAggregate(const std::string& text);
std::string AggregateName(const Aggregate& aggregate);
// Over `values` (non-empty); invalid evaluations enter with kInvalidFitness.
double AggregateFitness(const Aggregate& aggregate, std::vector<double> values);

// A panel's statistics of one champion on one task over its M held-out
// scenarios: mean, interquartile mean (the middle half after dropping
// floor(M/4) at each end), worst, CVaR at 10 % (the mean of the worst
// ceil(M/10)), and a 95 % percentile-bootstrap interval of the mean
// (kBootstrapResamples resamples from a fixed seed: the same numbers every
// time).
inline constexpr int kBootstrapResamples = 2000;  // ours: the interval's ends move < 1 % of its width beyond it
struct ScenarioSummary {
  int scenarios = 0;
  double mean = 0, iqm = 0, worst = 0, cvar10 = 0, ci_low = 0, ci_high = 0;
};
ScenarioSummary SummarizeScenarios(std::vector<double> values);

// [robustness] of a sweep file: scenarios = 0 is today's nominal evaluation.
struct RobustnessSettings {
  int scenarios = 0;
  Aggregate aggregate;
};

}  // namespace ercs
