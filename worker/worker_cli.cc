#include "worker/worker_cli.h"

#include <algorithm>
#include <charconv>
#include <optional>
#include <sstream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "common/body_plan.h"
#include "common/genes.h"
#include "common/perturbation.h"
#include "common/sweep_config.h"
#include "common/os/file.h"
#include "common/task.h"
#include "worker/evaluate.h"

namespace ercs {
namespace {

using Json = nlohmann::ordered_json;

std::string JoinedBuiltins() {
  std::string names;
  for (const std::string& name : BuiltinMorphologyNames()) {
    if (!names.empty()) names += ", ";
    names += name;
  }
  return names;
}

// A morphology file's text. The messages are the command's own (tests and
// users match them): a path that is missing or not a regular file is
// neither a built-in nor a file; any other failure is a read error.
StatusOr<std::string> ReadMorphologyFile(const std::string& path) {
  StatusOr<std::string> text = ReadFile(path);
  if (text.ok()) return text;
  if (text.status().IsNotFound() || text.status().IsInvalidArgument()) {
    return Status::InvalidArgument("--morphology '" + path + "' is neither a built-in morphology (" +
                                   JoinedBuiltins() + ") nor a readable file");
  }
  return Status::IOError("cannot read morphology file '" + path + "'");
}

StatusOr<BodyPlan> LoadPlan(const std::string& name_or_path, std::string* name) {
  StatusOr<MorphologyGraph> graph = ResolveMorphology(name_or_path);
  if (!graph.ok()) return graph.status();
  *name = graph->name;
  return BuildBodyPlan(*graph);
}

// Runs `app` over args[1..]; empty when the command should go on, else the
// exit status (help printed, or the parse error reported).
std::optional<int> Parse(CLI::App& app, const std::vector<std::string>& args, std::ostream& out,
                         std::ostream& err) {
  std::vector<std::string> reversed(args.rbegin(), args.rend() - 1);  // CLI11 wants them reversed
  try {
    app.parse(reversed);
  } catch (const CLI::CallForHelp&) {
    out << app.help();
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    err << app.get_name() << ": " << e.what() << "\n";
    return kExitBadInput;
  }
  return std::nullopt;
}

int Fail(const CLI::App& app, const std::string& message, std::ostream& err) {
  err << app.get_name() << ": " << message << "\n";
  return kExitBadInput;
}

// --sweep/--experiment/--generation/--scenario (or --panel-seed): one
// scenario of a sweep (common/perturbation.h).
struct ScenarioFlags {
  std::string sweep;
  int experiment = 0;
  int generation = 0;
  std::optional<int> scenario;
  std::optional<uint64_t> panel_seed;
};

void AddScenarioFlags(CLI::App& app, ScenarioFlags& f) {
  app.add_option("--sweep", f.sweep, "sweep file whose [perturbation], [simulation] and [controller] apply");
  app.add_option("--experiment", f.experiment, "experiment index of the training draw")->check(CLI::NonNegativeNumber);
  app.add_option("--generation", f.generation, "generation of the training draw")->check(CLI::NonNegativeNumber);
  app.add_option("--scenario", f.scenario, "scenario index: evaluate under this perturbation draw")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--panel-seed", f.panel_seed, "a held-out panel's draw (ercs-master panel --seed) instead");
}

struct Scenario {
  SweepConfig config;
  std::string kind;  // "training" or "panel"
  ScenarioDraw draw;
  int experiment = 0, generation = 0, index = 0;
  uint64_t panel_seed = 0;
};

StatusOr<std::optional<Scenario>> ResolveScenario(const ScenarioFlags& f, Task task) {
  if (!f.scenario) {
    if (!f.sweep.empty()) return Status::InvalidArgument("--sweep needs --scenario");
    return std::optional<Scenario>();
  }
  if (f.sweep.empty()) return Status::InvalidArgument("--scenario needs --sweep FILE (its [perturbation] ranges)");
  StatusOr<std::string> text = ReadFile(f.sweep);
  if (!text.ok()) return Status::InvalidArgument("cannot read --sweep '" + f.sweep + "': " + text.status().message());
  StatusOr<SweepConfig> config = ParseSweepConfig(*text, f.sweep);
  if (!config.ok()) return config.status();
  Scenario s;
  s.config = *config;
  s.index = *f.scenario;
  s.experiment = f.experiment;
  s.generation = f.generation;
  if (f.panel_seed) {
    s.kind = "panel";
    s.panel_seed = *f.panel_seed;
    s.draw = DrawPanelScenario(s.config.perturbation, s.panel_seed, task, s.index);
  } else {
    s.kind = "training";
    // The draw is keyed as the master keys it (ExperimentSeedKey of the
    // sweep file's experiment `--experiment`).
    const std::vector<ExperimentSpec> specs = ExpandExperiments(s.config);
    if (s.experiment >= static_cast<int>(specs.size()))
      return Status::InvalidArgument("--experiment " + std::to_string(s.experiment) + " not found (sweep file '" +
                                     f.sweep + "' has experiments 0.." + std::to_string(specs.size() - 1) + ")");
    const ExperimentSpec& e = specs[static_cast<size_t>(s.experiment)];
    const uint64_t key =
        ExperimentSeedKey(s.config.experiment_seeds, e.index, e.morphology, static_cast<int>(e.task),
                          OptimizerName(s.config.optimizers[static_cast<size_t>(e.optimizer)].kind), e.replicate);
    s.draw = DrawTrainingScenario(s.config.perturbation, s.config.seed, key, s.generation, s.index);
  }
  return std::optional<Scenario>(std::move(s));
}

Json ScenarioJson(const Scenario& s) {
  Json j;
  j["kind"] = s.kind;
  if (s.kind == "panel") {
    j["panel_seed"] = std::to_string(s.panel_seed);
  } else {
    j["sweep_seed"] = std::to_string(s.config.seed);
    j["experiment"] = s.experiment;
    j["generation"] = s.generation;
  }
  j["scenario"] = s.index;
  j["draw"] = Json::parse(DescribeDraw(s.draw));
  return j;
}

// --drive, --drive-ratio, --density: the drive and its strength.
void AddDriveFlags(CLI::App& app, SimulationSettings& sim) {
  app.add_option_function<std::string>(
         "--drive",
         [&sim](const std::string& v) {
           StatusOr<Drive> d = ParseDrive(v);
           if (!d.ok()) throw CLI::ValidationError("--drive", d.status().message());
           sim.drive = *d;
         },
         "servo (the default) or spring");
  app.add_option("--drive-ratio", sim.drive_ratio, "spring: torque at full amplitude over the reference head's "
                                                   "gravity torque")
      ->capture_default_str();
  app.add_option("--density", sim.density, "kg/m^3 of every part")->capture_default_str();
}

int Describe(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CLI::App app("Prints the parts, joints, spines and gene count of a morphology.",
               "ercs-worker describe");
  std::string morphology;
  SimulationSettings sim;
  app.add_option("--morphology", morphology, "built-in name or path of a .ercs file")->required();
  AddDriveFlags(app, sim);
  if (auto exit = Parse(app, args, out, err)) return *exit;
  if (Status s = ValidateSimulationSettings(sim); !s.ok()) return Fail(app, s.message(), err);

  std::string name;
  StatusOr<BodyPlan> plan = LoadPlan(morphology, &name);
  if (!plan.ok()) return Fail(app, plan.status().message(), err);
  Json j;
  j["name"] = name;
  j["parts"] = plan->parts.size();
  j["joints"] = plan->joints.size();
  j["spines"] = plan->spines.size();
  j["length"] = plan->Length();
  j["genes"] = plan->GeneCount();
  // the drive's one free parameter (common/task.h DriveRatio), and what it
  // means for this body: the torque at full raise amplitude and reference
  // force over this head's own gravity torque about its joint
  j["drive"] = DriveName(sim.drive);
  j["drive_ratio"] = DriveRatio(sim);
  if (!plan->parts.empty()) {
    const Part& head = plan->parts[0];
    const double length = (head.end - head.start).norm();
    const double torque = PartGravityTorque(sim.density, length, head.thickness);
    j["head_gravity_torque_nm"] = torque;
    j["drive_ratio_of_this_head"] = DriveRatio(sim) * ReferenceHeadTorque(sim) / torque;
  }
  if (sim.drive == Drive::kSpring) j["spring_stiffness_per_force"] = SpringStiffnessPerForce(sim);
  out << j.dump() << "\n";
  return kExitOk;
}

int Eval(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CLI::App app("Evaluates one control strategy of a morphology at a task.", "ercs-worker eval");
  std::string morphology, task_text, genes_text, seed_text = "0";
  SimulationSettings sim;
  std::optional<double> duration;
  app.add_option("--morphology", morphology, "built-in name or path of a .ercs file")->required();
  app.add_option("--task", task_text, "0..5 or level|rotation|slippery|weighted|unlevel|rough")
      ->required();
  app.add_option("--genes", genes_text, "comma-separated genes, 4 per spine")->required();
  app.add_option("--seed", seed_text, "job seed, 0..2^64-1 (only used when spawn_jitter > 0)");
  app.add_option("--physics-hz", sim.physics_hz, "physics step rate")->capture_default_str();
  app.add_option("--control-hz", sim.control_hz, "controller tick rate")->capture_default_str();
  app.add_option("--solver-iterations", sim.solver_iterations, "constraint solver iterations")
      ->capture_default_str();
  app.add_option("--duration", duration, "simulated seconds (overrides the task's duration)");
  AddDriveFlags(app, sim);
  ScenarioFlags scenario_flags;
  AddScenarioFlags(app, scenario_flags);
  if (auto exit = Parse(app, args, out, err)) return *exit;

  uint64_t seed = 0;
  const auto [end, ec] = std::from_chars(seed_text.data(), seed_text.data() + seed_text.size(), seed);
  if (ec != std::errc() || end != seed_text.data() + seed_text.size() || seed_text.empty())
    return Fail(app, "--seed '" + seed_text + "' is not an integer in [0, 2^64-1]", err);
  StatusOr<Task> task = ParseTask(task_text);
  if (!task.ok()) return Fail(app, task.status().message(), err);
  std::string name;
  StatusOr<BodyPlan> plan = LoadPlan(morphology, &name);
  if (!plan.ok()) return Fail(app, plan.status().message(), err);
  StatusOr<std::vector<double>> genes = ParseGeneList(genes_text);
  if (!genes.ok()) return Fail(app, genes.status().message(), err);
  if (Status s = ValidateGenes(*genes, static_cast<int>(plan->spines.size())); !s.ok())
    return Fail(app, s.message(), err);
  StatusOr<std::optional<Scenario>> scenario = ResolveScenario(scenario_flags, *task);
  if (!scenario.ok()) return Fail(app, scenario.status().message(), err);
  ControllerSettings controller;
  if (*scenario) {  // the sweep's settings, as its jobs carry them
    sim = (*scenario)->config.simulation;
    controller = (*scenario)->config.controller;
  }
  if (duration) sim.locomotion_seconds = sim.rotation_seconds = *duration;
  if (Status s = ValidateSimulationSettings(sim); !s.ok()) return Fail(app, s.message(), err);

  EvaluationInput input;
  input.controller = controller;
  if (*scenario) input.perturbation = (*scenario)->draw;
  input.plan = &*plan;
  input.task = *task;
  input.genes = *genes;
  input.seed = seed;
  input.simulation = sim;
  const EvaluationResult result = Evaluate(input);
  Json j;
  j["fitness"] = result.fitness;
  j["valid"] = result.valid;
  j["energy"] = result.energy;
  j["steps"] = result.steps;
  j["wall_s"] = result.wall_s;
  if (!result.valid) j["invalid_reason"] = result.invalid_reason;
  if (*scenario) j["scenario"] = ScenarioJson(**scenario);
  out << j.dump() << "\n";
  return kExitOk;
}

// `ercs-worker scenario`: what a scenario's draw is, without simulating.
int DescribeScenario(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CLI::App app("Prints a scenario's perturbation draw as JSON.", "ercs-worker scenario");
  std::string task_text = "level";
  app.add_option("--task", task_text, "the task (panel draws depend on it)");
  ScenarioFlags flags;
  AddScenarioFlags(app, flags);
  if (auto exit = Parse(app, args, out, err)) return *exit;
  StatusOr<Task> task = ParseTask(task_text);
  if (!task.ok()) return Fail(app, task.status().message(), err);
  if (!flags.scenario) return Fail(app, "--scenario is required", err);
  StatusOr<std::optional<Scenario>> scenario = ResolveScenario(flags, *task);
  if (!scenario.ok()) return Fail(app, scenario.status().message(), err);
  out << ScenarioJson(**scenario).dump() << "\n";
  return kExitOk;
}

}  // namespace

StatusOr<MorphologyGraph> ResolveMorphology(const std::string& name_or_path) {
  const std::vector<std::string> builtins = BuiltinMorphologyNames();
  if (std::find(builtins.begin(), builtins.end(), name_or_path) != builtins.end()) {
    StatusOr<std::string> text = BuiltinMorphologyText(name_or_path);
    if (!text.ok()) return text.status();
    return ParseMorphology(*text, name_or_path + ".ercs");
  }
  StatusOr<std::string> text = ReadMorphologyFile(name_or_path);
  if (!text.ok()) return text.status();
  return ParseMorphology(*text, name_or_path);
}

int RunWorkerCommand(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  // Output is buffered so that a failing command leaves `out` empty.
  std::ostringstream buffer;
  int status = kExitBadInput;
  try {
    if (args.empty()) {
      err << "ercs-worker: missing command (describe, eval or serve)\n";
      return kExitBadInput;
    }
    if (args[0] == "describe") {
      status = Describe(args, buffer, err);
    } else if (args[0] == "eval") {
      status = Eval(args, buffer, err);
    } else if (args[0] == "scenario") {
      status = DescribeScenario(args, buffer, err);
    } else {
      err << "ercs-worker: unknown command '" << args[0] << "' (expected describe, eval or serve)\n";
      return kExitBadInput;
    }
  } catch (const std::exception& e) {
    err << "ercs-worker " << args[0] << ": internal error: " << e.what() << "\n";
    return kExitBadInput;
  }
  if (status == kExitOk) out << buffer.str();
  return status;
}

}  // namespace ercs
