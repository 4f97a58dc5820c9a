// Test and benchmark helpers: body plans of the built-ins, and a loop that
// drives an AnimatWorld with spine controllers exactly as Evaluate does while
// letting the caller inspect the world after every physics step.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "common/body_plan.h"
#include "common/genes.h"
#include "common/morphology.h"
#include "common/spine_controller.h"
#include "common/task.h"
#include "worker/animat_world.h"

namespace ercs::testing {

// The report's 12 built-in instances, in the report's order. kNumBuiltins is
// a constant because benchmark registration runs at static initialisation,
// before BuiltinMorphologyNames() may be called safely.
inline const std::vector<std::string>& Builtins() {
  static const std::vector<std::string> names = BuiltinMorphologyNames();
  return names;
}
constexpr int kNumBuiltins = 12;

// The body plan of a built-in morphology; aborts if it does not build (the
// built-ins are part of the program, not user input).
inline BodyPlan BuiltinPlan(const std::string& name) {
  StatusOr<std::string> text = BuiltinMorphologyText(name);
  if (!text.ok()) std::abort();
  StatusOr<MorphologyGraph> graph = ParseMorphology(*text, name);
  if (!graph.ok()) std::abort();
  StatusOr<BodyPlan> plan = BuildBodyPlan(*graph);
  if (!plan.ok()) std::abort();
  return std::move(plan).value();
}

// The same four genes for every spine.
inline std::vector<double> UniformGenes(const BodyPlan& plan, SpineGenes g) {
  std::vector<double> genes;
  for (size_t s = 0; s < plan.spines.size(); ++s) {
    genes.insert(genes.end(), {g.frequency, g.phase_shift, g.raise_or_swing, g.propagation_delay});
  }
  return genes;
}

// Runs `steps` physics steps, ticking one controller per spine every
// physics_hz / control_hz steps; `after_step` sees the world after each step.
inline void DriveWorld(AnimatWorld& world, const BodyPlan& plan, const std::vector<double>& genes,
                       const SimulationSettings& sim, const ControllerSettings& controller,
                       int64_t steps, const std::function<void(const AnimatWorld&)>& after_step) {
  std::vector<SpineController> controllers;
  for (const Spine& spine : plan.spines)
    controllers.emplace_back(static_cast<int>(spine.joints.size()), controller);
  const int64_t per_tick = std::llround(sim.physics_hz / sim.control_hz);
  std::vector<JointTarget> targets;
  for (int64_t step = 0; step < steps; ++step) {
    if (step % per_tick == 0) {
      for (size_t s = 0; s < controllers.size(); ++s) {
        targets.assign(plan.spines[s].joints.size(), JointTarget{});
        controllers[s].Tick(GenesOfSpine(genes, static_cast<int>(s)), targets);
        for (size_t r = 0; r < targets.size(); ++r)
          world.SetJointTarget(plan.spines[s].joints[r], targets[r]);
      }
    }
    world.Step();
    if (after_step) after_step(world);
  }
}

// The joint targets the spines' controllers give, one vector (indexed by
// joint) per control tick: replaying them (ReplayTargets) steps the same
// world as DriveWorld or Evaluate, without the controllers.
using TargetTicks = std::vector<std::vector<JointTarget>>;
inline TargetTicks RecordTargets(const BodyPlan& plan, const std::vector<double>& genes,
                                 const ControllerSettings& controller, int64_t ticks) {
  std::vector<SpineController> controllers;
  for (const Spine& spine : plan.spines)
    controllers.emplace_back(static_cast<int>(spine.joints.size()), controller);
  TargetTicks out(ticks, std::vector<JointTarget>(plan.joints.size()));
  std::vector<JointTarget> targets;
  for (int64_t t = 0; t < ticks; ++t) {
    for (size_t s = 0; s < controllers.size(); ++s) {
      targets.assign(plan.spines[s].joints.size(), JointTarget{});
      controllers[s].Tick(GenesOfSpine(genes, static_cast<int>(s)), targets);
      for (size_t r = 0; r < targets.size(); ++r) out[t][plan.spines[s].joints[r]] = targets[r];
    }
  }
  return out;
}

// Runs `steps` physics steps, setting tick t's targets every `per_tick` steps.
inline void ReplayTargets(AnimatWorld& world, const TargetTicks& ticks, int64_t per_tick, int64_t steps) {
  for (int64_t i = 0; i < steps; ++i) {
    if (i % per_tick == 0) {
      const std::vector<JointTarget>& tick = ticks[i / per_tick];
      for (int j = 0; j < world.num_joints(); ++j) world.SetJointTarget(j, tick[j]);
    }
    world.Step();
  }
}

// Largest excess in degrees of any joint angle over its limit (0 if none).
inline double LimitExcessDeg(const AnimatWorld& world, const WorldOptions& o = {}) {
  double worst = 0;
  for (int j = 0; j < world.num_joints(); ++j) {
    const JointAngles a = world.MeasureJoint(j);
    const double deg = 180.0 / 3.14159265358979323846;
    worst = std::max({worst, std::abs(a.twist_rad) * deg - o.twist_limit_deg,
                      std::abs(a.raise_rad) * deg - o.raise_limit_deg,
                      std::abs(a.swing_rad) * deg - o.swing_limit_deg});
  }
  return worst;
}

}  // namespace ercs::testing
