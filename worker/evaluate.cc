#include "worker/evaluate.h"

#include <chrono>
#include <cmath>
#include <exception>
#include <optional>
#include <string>

#include <btBulletDynamicsCommon.h>

#include "common/fitness.h"
#include "common/format.h"
#include "common/genes.h"
#include "common/rng.h"
#include "common/simulation_limits.h"
#include "worker/animat_world.h"

namespace ercs {
namespace {

// Physics steps per control tick; settings already validated.
int64_t StepsPerTick(const SimulationSettings& s) {
  return std::llround(s.physics_hz / s.control_hz);
}

EvaluationResult Invalid(EvaluationResult result, std::string reason) {
  result.valid = false;
  result.fitness = kInvalidFitness;
  result.invalid_reason = std::move(reason);
  return result;
}

// The task-3 weight's body: AnimatWorld exposes only its position, so look
// it up among the world's bodies (the one dynamic body that is not a part).
// Read-only, for observers; nullptr without a weight.
const btRigidBody* FindWeightBody(AnimatWorld& world) {
  if (!world.has_weight()) return nullptr;
  const btCollisionObjectArray& objects = world.dynamics().getCollisionObjectArray();
  for (int i = objects.size() - 1; i >= 0; --i) {
    const btRigidBody* body = btRigidBody::upcast(objects[i]);
    if (body == nullptr || body->getInvMass() == 0) continue;
    bool is_part = false;
    for (int p = 0; p < world.num_parts() && !is_part; ++p) is_part = body == &world.part_body(p);
    if (!is_part) return body;
  }
  return nullptr;
}

Frame Snapshot(const AnimatWorld& world, const btRigidBody* weight, double t) {
  Frame frame;
  frame.t = t;
  frame.positions.reserve(world.num_parts());
  frame.rotations.reserve(world.num_parts());
  for (int i = 0; i < world.num_parts(); ++i) {
    frame.positions.push_back(world.PartPosition(i));
    frame.rotations.push_back(world.PartRotation(i));
  }
  if (world.has_weight()) {
    frame.weight_position = world.WeightPosition();
    if (weight != nullptr) {
      const btQuaternion q = weight->getOrientation();
      frame.weight_rotation = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z());
    }
  }
  return frame;
}

// Spawn heading: zero unless spawn_jitter asks for a seeded random turn.
double SpawnHeading(const SimulationSettings& s, uint64_t seed) {
  if (!(s.spawn_jitter > 0)) return 0;
  Rng rng(MixSeed({seed, 0x5350'4157'4e00ULL /* "SPAWN" */}));
  return rng.Uniform(-s.spawn_jitter, s.spawn_jitter);
}

EvaluationResult Run(const EvaluationInput& input, const FrameObserver& observer,
                     EvaluationResult result) {
  const BodyPlan& plan = *input.plan;
  const ScenarioDraw& draw = input.perturbation;
  // nominal draw: every factor 1 and every shift 0, so these are today's values
  const SimulationSettings sim = PerturbedSettings(input.simulation, draw);
  const TaskScene scene = SceneForTask(input.task, sim, draw.terrain);
  AnimatWorld world(plan, scene, sim, SpawnHeading(sim, input.seed) + draw.heading_rad, input.world,
                    Eigen::Vector2d(draw.offset_x, draw.offset_y));
  const int disabled = DisabledJoint(draw, static_cast<int>(plan.joints.size()));
  std::optional<Rng> noise;
  if (draw.servo_noise_degrees > 0) noise.emplace(draw.noise_seed);

  std::vector<SpineController> controllers;
  controllers.reserve(plan.spines.size());
  for (const Spine& spine : plan.spines)
    controllers.emplace_back(static_cast<int>(spine.joints.size()), input.controller);
  std::vector<JointTarget> targets;

  FitnessTracker tracker(input.task, scene, sim);
  tracker.Sample(world.MeasuredPosition(sim.measured_point), world.HeadDirection());
  const btRigidBody* weight = observer ? FindWeightBody(world) : nullptr;
  if (observer) observer(Snapshot(world, weight, 0));

  // exactly duration * physics_hz steps, in ticks of physics_hz / control_hz
  const int64_t total = std::llround(scene.duration_s * sim.physics_hz);
  const int64_t per_tick = StepsPerTick(sim);
  const double dt = 1.0 / sim.physics_hz;
  while (world.steps() < total) {
    for (size_t s = 0; s < controllers.size(); ++s) {
      const Spine& spine = plan.spines[s];
      targets.assign(spine.joints.size(), JointTarget{});
      controllers[s].Tick(GenesOfSpine(input.genes, static_cast<int>(s)), targets);
      for (size_t r = 0; r < spine.joints.size(); ++r) {
        if (noise) {  // one stream, drawn in spine, joint, raise-then-swing order
          const double n = draw.servo_noise_degrees;
          targets[r].raise_deg += noise->Uniform(-n, n);
          targets[r].swing_deg += noise->Uniform(-n, n);
        }
        if (spine.joints[r] == disabled) targets[r].force = 0;  // no torque: the joint hangs limp
        world.SetJointTarget(spine.joints[r], targets[r]);
      }
    }
    const int64_t n = std::min(per_tick, total - world.steps());
    for (int64_t i = 0; i < n; ++i) world.Step();

    result.steps = world.steps();
    if (auto bad = world.CheckHealth()) {
      return Invalid(std::move(result), *bad + " at t=" + FormatShort(world.steps() * dt) + " s");
    }
    tracker.Sample(world.MeasuredPosition(sim.measured_point), world.HeadDirection());
    if (observer) observer(Snapshot(world, weight, world.steps() * dt));
  }

  for (const SpineController& c : controllers) result.energy += c.energy_used();
  result.fitness = tracker.Fitness();
  if (!std::isfinite(result.fitness)) return Invalid(std::move(result), "fitness is not finite");
  return result;
}

}  // namespace

Status ValidateSimulationSettings(const SimulationSettings& s) { return CheckSimulationSettings(s); }

EvaluationResult Evaluate(const EvaluationInput& input, const FrameObserver& observer) {
  const auto start = std::chrono::steady_clock::now();
  EvaluationResult result;
  auto finish = [&](EvaluationResult r) {
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return r;
  };

  // defensive checks: callers validate, but a worker must never crash
  if (input.plan == nullptr) return finish(Invalid(result, "no body plan"));
  if (Status s = ValidateSimulationSettings(input.simulation); !s.ok())
    return finish(Invalid(result, s.message()));
  if (Status s = ValidateGenes(input.genes, static_cast<int>(input.plan->spines.size())); !s.ok())
    return finish(Invalid(result, s.message()));
  try {
    return finish(Run(input, observer, result));
  } catch (const std::exception& e) {
    return finish(Invalid(result, std::string("simulation failed: ") + e.what()));
  }
}

}  // namespace ercs
