// Sweep files (TOML): which experiments to run and with which settings.
//
//   name = "demo"
//   seed = 42
//   defaults = 2                      # the defaults version (kDefaultsVersion); see below
//   morphologies = ["snake-1", "starfish-0", "my/own.ercs"]
//   tasks = ["level", "rotation"]     # names or indices 0..5
//   replicates = 1
//   experiment_seeds = "identity"     # or "index" (the default); see ExperimentSeeds
//   optimizer = "cmaes"               # or optimizers = ["ga", "cmaes"], an axis
//   [ga]          population = 12, generations = 4, ...   (GaSettings; population x
//                                                          generations is every optimizer's budget)
//   [ga-spine]    anneal = "linear", ...                  (GaSpineSettings)
//   [cmaes]       sigma0 = 0.3, ... ; [sep-cmaes] the same (CmaesSettings)
//   [simulation]  physics_hz = 240, ...                  (SimulationSettings)
//   [controller]  raise_amount = 50, ...                 (ControllerSettings)
//   [limits]      evaluation_seconds = 600               (LimitSettings)
//   [perturbation] friction = 0.2, ...                   (PerturbationSettings, common/perturbation.h)
//   [robustness]  scenarios = 4, aggregate = "mean"      (RobustnessSettings)
//   [verification] fraction = 0.02                       (VerificationSettings)
//   [body_search] population = 8, generations = 3, ...   (BodySearchSettings, common/body_search.h)
//   [[seed_genes]] morphology = "snake-1", task = "level", genes = [...]   (SeedGenes)
//
// Parsing is pure: the caller reads the file and resolves morphology paths.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/ga.h"
#include "common/optimizer.h"
#include "common/perturbation.h"
#include "common/spine_controller.h"
#include "common/status.h"
#include "common/task.h"
#include "common/body_search.h"
#include "common/verification.h"

namespace ercs {

// How workers treat this sweep's jobs; not part of the settings hash (they
// do not change any result), so a resume may change them.
struct LimitSettings {
  // Wall-clock limit of one evaluation (s), sent in every job; 0: each
  // worker's own (--eval-time-limit-s, else derived from the job's size,
  // common/eval_limit.h).
  double evaluation_seconds = 0;
};

// What an experiment's random streams (breeding, job seeds) derive from.
// kIndex: its position in ExpandExperiments order (every sweep before issue
// 16, and the default, so their results stay bit-identical). kIdentity: what
// it is (morphology as written, task, optimizer, replicate), not where it is
// listed, so a sweep can later grow its replicates or tasks: its stored
// experiments keep their seeds while their positions move (docs/usage.md,
// "Extending a sweep").
enum class ExperimentSeeds { kIndex, kIdentity };

// [[seed_genes]]: a chromosome put first in generation 0 of the experiments
// of one (morphology, task), e.g. a body search's child starting from its
// parent's best genes (BodySearchSettings::inherit_genes). Every gene in
// [0, 1]; GA and ga-spine only (a CMA-ES proposes samples of its own
// distribution). In the settings hash when present.
struct SeedGenes {
  std::string morphology;  // as written in `morphologies`
  Task task = Task::kLevel;
  std::vector<double> genes;
};

// The defaults version: which values a field left out of a sweep file takes.
// Defaults change only by a new version, so a stored sweep keeps the values
// it was created with (docs/usage.md, "Defaults versions"):
//   1: every sweep stored before 2026-12-25 (weight 21.6 kg, block scale 4)
//   2: the scene constants picked by the pre-registered calibration
//      (docs/simulation.md, "Calibration of the scene constants"): weight
//      43.2 kg, block scale 1
// A file without `defaults` takes the newest version, or, when it continues a
// stored sweep, that sweep's (RebaseOnStored, master/sweep_board.h). The
// master stores a new sweep's text with the version it took written first.
inline constexpr int kDefaultsVersion = 2;
// What a stored sweep text without `defaults` was created with.
inline constexpr int kDefaultsOfUnmarkedStoredText = 1;

// The simulation settings every field of which is version `defaults`'s
// (1..kDefaultsVersion).
SimulationSettings DefaultSimulation(int defaults);

struct SweepConfig {
  std::string name;
  int defaults = kDefaultsVersion;  // the defaults version in force
  bool defaults_written = false;    // `defaults` is in the file
  uint64_t seed = 1;
  std::vector<std::string> morphologies;  // built-in names or file paths, as written
  std::vector<Task> tasks;
  int replicates = 1;
  ExperimentSeeds experiment_seeds = ExperimentSeeds::kIndex;
  std::vector<OptimizerSpec> optimizers = {OptimizerSpec{}};  // the default: the report's GA
  GaSettings ga;
  SimulationSettings simulation;
  ControllerSettings controller;
  LimitSettings limits;
  PerturbationSettings perturbation;  // ranges of the scenarios' draws (all 0: none)
  RobustnessSettings robustness;      // scenarios = 0: the nominal evaluation
  // Not in the settings hash either: verification never changes a result
  // that is exported (docs/guarantees.md), so a resume may change it.
  VerificationSettings verification;
  // [body_search]: the sweep is an outer GA over bodies (master/body_search.h);
  // each outer generation runs as a sweep of its own without this section.
  BodySearchSettings body_search;
  std::vector<SeedGenes> seed_genes;
};

// The seed genes of (morphology, task), or nullptr.
const std::vector<double>* SeedGenesFor(const SweepConfig& config, std::string_view morphology, Task task);

// The sweep file of outer generation `generation` of the body search in
// `text` (a file with [body_search]): the same file without that section,
// named `name`, with `morphologies` the generation's bodies. Its text is what
// the ledger stores for that sweep.
// `seeds` become its [[seed_genes]] (a child's inherited genes).
// `defaults` > 0 writes that defaults version into it (the later generations
// of a search take its first generation's).
StatusOr<std::string> BodyGenerationSweepText(std::string_view text, std::string_view source, const std::string& name,
                                              const std::vector<std::string>& morphologies,
                                              const std::vector<SeedGenes>& seeds = {}, int defaults = 0);

// Errors name the source, the line and the field: "demo.toml:7: field
// 'ga.population' must be an integer in [2, 100000], got -3". Unknown keys are
// errors too (a typo must not silently fall back to a default).
// `absent_defaults`: the defaults version when the text has no `defaults`.
StatusOr<SweepConfig> ParseSweepConfig(std::string_view text, std::string_view source,
                                       int absent_defaults = kDefaultsVersion);
// A text the ledger stores (absent `defaults` means version 1).
StatusOr<SweepConfig> ParseStoredSweepConfig(std::string_view text, std::string_view source);

// `text` with `defaults = N` written first when it has no `defaults` key:
// what the ledger stores, so that the version stays with the sweep.
std::string WithDefaultsLine(const std::string& text, const SweepConfig& config);

// One experiment per (morphology, task, optimizer, replicate), in that
// nesting order (with one optimizer, the indices are those of a sweep
// without the optimizer axis).
struct ExperimentSpec {
  int index = 0;
  std::string morphology;  // as written in the sweep file
  Task task = Task::kLevel;
  int replicate = 0;
  int optimizer = 0;       // index into SweepConfig::optimizers
};
std::vector<ExperimentSpec> ExpandExperiments(const SweepConfig& config);

// The word an experiment's random streams are seeded with (ExperimentSeeds):
// `index` for kIndex; for kIdentity a mix of the morphology as written, the
// task, the optimizer's name and the replicate.
uint64_t ExperimentSeedKey(ExperimentSeeds seeds, int index, std::string_view morphology, int task,
                           std::string_view optimizer, int replicate);

}  // namespace ercs
