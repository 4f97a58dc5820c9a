// ercs-bench-physics: physics settings compared side by side.
//
// For each named variant: the mean CPU seconds of one evaluation over the
// report's 72 morphology-task pairs (each pair run --reps times per variant,
// variants interleaved pair by pair so that a shared machine's drift hits all
// of them alike; the median of the runs counts), and the worst joint-limit
// excess of a 15 s maximum-amplitude drive of all 12 built-ins. The first
// variant is the reference of the ratio column. It measures; it asserts
// nothing. A second table compares, at the default settings, Evaluate() of
// each built-in's level task with bare stepping of the same world replaying
// the same joint targets (the same trajectory, bit for bit, without the
// controllers, the fitness bookkeeping and the health checks), interleaved
// the same way. See docs/simulation.md, "Chosen settings and costs".
//
//   ercs-bench-physics [--reps N] [--seconds S] [VARIANT... | overhead]
//     (default: all and the overhead table, 3 reps; --seconds shortens every
//     simulation and the limit drive to S s: the smoke test's, its numbers say
//     nothing about the study)
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/morphology.h"
#include "tests/worker/world_driver.h"
#include "worker/evaluate.h"

namespace ercs {
namespace {

using testing::Builtins;
using testing::kNumBuiltins;

double CpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Variant {
  std::string name;
  int physics_hz;
  int iterations;
  std::function<void(WorldOptions&)> tweak;
  Drive drive = Drive::kServo;
  double drive_ratio = 0;  // spring only
};

std::vector<Variant> AllVariants() {
  auto eager = [](WorldOptions& o) { o.lazy_limit_rows = false; };
  auto lazy = [](double margin) { return [margin](WorldOptions& o) { o.limit_row_margin_deg = margin; }; };
  return {
      {"eager-120/20", 120, 20, eager},  // every limit row every step (the first default)
      {"lazy-120/20", 120, 20, lazy(2)}, // the default until 2026-12-17
      {"lazy-240/20", 240, 20, lazy(2)}, // the default (docs/fidelity-and-sensitivity.md)
      {"lazy-m5-120/20", 120, 20, lazy(5)},
      {"lazy-m10-120/20", 120, 20, lazy(10)},
      {"lazy-120/15", 120, 15, lazy(2)},
      {"eager-120/15", 120, 15, eager},
      {"eager-240/10", 240, 10, eager},
      // the report's drive at the calibrated ratio (docs/results/drive-calibration)
      {"spring-240/20", 240, 20, lazy(2), Drive::kSpring, 3.16},
  };
}

// `seconds`: every simulation's length (--seconds; 0: the tasks' own).
SimulationSettings Settings(const Variant& v, double seconds) {
  SimulationSettings s;
  if (seconds > 0) s.locomotion_seconds = s.rotation_seconds = seconds;
  s.physics_hz = v.physics_hz;
  s.solver_iterations = v.iterations;
  s.control_hz = 60;
  s.drive = v.drive;
  if (v.drive == Drive::kSpring) s.drive_ratio = v.drive_ratio;
  return s;
}

void PrintOverhead(const std::vector<BodyPlan>& plans, SpineGenes spine_genes, int reps) {
  SimulationSettings sim;
  sim.physics_hz = 120;
  sim.solver_iterations = 20;
  sim.control_hz = 60;
  const TaskScene scene = SceneForTask(Task::kLevel, sim);
  const int64_t steps = std::llround(scene.duration_s * sim.physics_hz);
  const int64_t per_tick = std::llround(sim.physics_hz / sim.control_hz);
  double bare_sum = 0, full_sum = 0;
  std::printf("\n%-12s %12s %14s %8s %10s\n", "level task", "bare ms", "Evaluate ms", "ratio", "same bits");
  for (int m = 0; m < kNumBuiltins; ++m) {
    const std::vector<double> genes = testing::UniformGenes(plans[m], spine_genes);
    const testing::TargetTicks ticks =
        testing::RecordTargets(plans[m], genes, ControllerSettings{}, (steps + per_tick - 1) / per_tick);
    EvaluationInput input;
    input.plan = &plans[m];
    input.task = Task::kLevel;
    input.genes = genes;
    input.simulation = sim;
    auto replay = [&] {
      auto world = std::make_unique<AnimatWorld>(plans[m], scene, sim, 0);
      testing::ReplayTargets(*world, ticks, per_tick, steps);
      return world;
    };
    // the replay must be the same trajectory (checked untimed)
    Eigen::Vector3d head = Eigen::Vector3d::Zero();
    (void)Evaluate(input, [&](const Frame& f) { head = f.positions[0]; });
    const bool same = head == replay()->PartPosition(0);
    std::vector<double> bare, full;
    for (int r = 0; r < reps; ++r) {
      double start = CpuSeconds();
      (void)replay();
      bare.push_back(CpuSeconds() - start);
      start = CpuSeconds();
      (void)Evaluate(input);
      full.push_back(CpuSeconds() - start);
    }
    std::sort(bare.begin(), bare.end());
    std::sort(full.begin(), full.end());
    const double b = bare[bare.size() / 2], f = full[full.size() / 2];
    bare_sum += b;
    full_sum += f;
    std::printf("%-12s %12.1f %14.1f %8.3f %10s\n", Builtins()[m].c_str(), 1e3 * b, 1e3 * f, f / b, same ? "yes" : "NO");
  }
  std::printf("%-12s %12.1f %14.1f %8.3f   (Evaluate / bare: the bookkeeping's share)\n", "sum",
              1e3 * bare_sum, 1e3 * full_sum, full_sum / bare_sum);
}

int Main(int argc, char** argv) {
  int reps = 3;
  double seconds = 0;
  std::vector<std::string> wanted;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--reps" && i + 1 < argc) {
      reps = std::atoi(argv[++i]);
      if (reps < 1) {
        std::fprintf(stderr, "ercs-bench-physics: --reps must be at least 1\n");
        return 2;
      }
    } else if (arg == "--seconds" && i + 1 < argc) {
      seconds = std::atof(argv[++i]);
      if (!(seconds > 0) || seconds > 15) {
        std::fprintf(stderr, "ercs-bench-physics: --seconds must be in (0, 15]\n");
        return 2;
      }
    } else {
      wanted.push_back(arg);
    }
  }
  std::vector<BodyPlan> plans;
  for (const std::string& name : Builtins()) plans.push_back(testing::BuiltinPlan(name));
  const SpineGenes genes{1, 0.25, 0.6, 0.5};
  if (wanted.size() == 1 && wanted[0] == "overhead") {
    PrintOverhead(plans, genes, reps);
    return 0;
  }
  std::vector<Variant> variants;
  for (const Variant& v : AllVariants())
    if (wanted.empty() || std::find(wanted.begin(), wanted.end(), v.name) != wanted.end())
      variants.push_back(v);
  if (variants.empty() || (!wanted.empty() && variants.size() != wanted.size())) {
    std::fprintf(stderr, "ercs-bench-physics: unknown variant; known: overhead");
    for (const Variant& v : AllVariants()) std::fprintf(stderr, " %s", v.name.c_str());
    std::fprintf(stderr, "\n");
    return 2;
  }

  std::vector<double> total(variants.size(), 0);
  for (int m = 0; m < kNumBuiltins; ++m) {
    for (int t = 0; t < kNumTasks; ++t) {
      std::vector<std::vector<double>> runs(variants.size());
      for (int r = 0; r < reps; ++r) {
        for (size_t k = 0; k < variants.size(); ++k) {
          EvaluationInput input;
          input.plan = &plans[m];
          input.task = static_cast<Task>(t);
          input.genes = testing::UniformGenes(plans[m], genes);
          input.simulation = Settings(variants[k], seconds);
          variants[k].tweak(input.world);
          const double start = CpuSeconds();
          const EvaluationResult result = Evaluate(input);
          runs[k].push_back(CpuSeconds() - start);
          if (!result.valid)
            std::fprintf(stderr, "%s: %s task %d invalid: %s\n", variants[k].name.c_str(),
                         Builtins()[m].c_str(), t, result.invalid_reason.c_str());
        }
      }
      for (size_t k = 0; k < variants.size(); ++k) {
        std::sort(runs[k].begin(), runs[k].end());
        total[k] += runs[k][runs[k].size() / 2];
      }
    }
  }

  std::printf("%-18s %14s %8s %18s %10s\n", "variant", "mean s/eval", "ratio", "worst excess deg", "unhealthy");
  for (size_t k = 0; k < variants.size(); ++k) {
    const SimulationSettings sim = Settings(variants[k], seconds);
    WorldOptions options;
    variants[k].tweak(options);
    double excess = 0;
    int unhealthy = 0;
    for (int m = 0; m < kNumBuiltins; ++m) {
      for (double raise_or_swing : {1.0, 0.5}) {
        AnimatWorld world(plans[m], SceneForTask(Task::kLevel, sim), sim, 0, options);
        testing::DriveWorld(world, plans[m], testing::UniformGenes(plans[m], {1, 0.25, raise_or_swing, 1}), sim,
                            ControllerSettings{}, std::llround((seconds > 0 ? seconds : 15) * sim.physics_hz),
                            [&](const AnimatWorld& w) { excess = std::max(excess, testing::LimitExcessDeg(w, options)); });
        unhealthy += world.CheckHealth().has_value();
      }
    }
    std::printf("%-18s %14.4f %8.3f %18.1f %10d\n", variants[k].name.c_str(), total[k] / 72,
                total[k] / total[0], excess, unhealthy);
  }
  if (wanted.empty()) PrintOverhead(plans, genes, reps);
  return 0;
}

}  // namespace
}  // namespace ercs

int main(int argc, char** argv) { return ercs::Main(argc, argv); }
