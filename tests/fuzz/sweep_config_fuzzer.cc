// libFuzzer harness for sweep files (common/sweep_config.h, TOML via
// toml++): any text either parses into a config whose every field is in the
// documented range, or is refused with an error naming the file (and, for a
// TOML or field error, the line). Nothing may throw out of the parser.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>
#include <string_view>

#include "common/simulation_limits.h"
#include "common/sweep_config.h"

namespace {

constexpr std::string_view kSource = "fuzz.toml";

[[noreturn]] void Fail(const std::string& what, std::string_view input) {
  std::fprintf(stderr, "sweep_config_fuzzer: %s\ninput (%zu bytes):\n%.*s\n", what.c_str(), input.size(),
               static_cast<int>(input.size()), input.data());
  std::abort();
}

bool In(double x, double lo, double hi) { return std::isfinite(x) && x >= lo && x <= hi; }
bool Positive(double x, double hi) { return std::isfinite(x) && x > 0 && x <= hi; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  ercs::StatusOr<ercs::SweepConfig> parsed = [&]() -> ercs::StatusOr<ercs::SweepConfig> {
    try {
      return ercs::ParseSweepConfig(text, kSource);
    } catch (const std::exception& e) {
      Fail(std::string("ParseSweepConfig threw: ") + e.what(), text);
    }
  }();
  if (!parsed.ok()) {
    const std::string message = parsed.status().message();  // status() is a copy
    if (!message.starts_with(std::string(kSource) + ":") || message.size() <= kSource.size() + 2) {
      Fail("error without the file name: '" + message + "'", text);
    }
    return 0;
  }

  // every accepted config is within the ranges ParseSweepConfig documents
  const ercs::SweepConfig& c = *parsed;
  if (c.name.empty()) Fail("empty name", text);
  if (c.seed > static_cast<uint64_t>(INT64_MAX)) Fail("seed above INT64_MAX", text);
  if (c.morphologies.empty() || c.tasks.empty()) Fail("no morphologies or no tasks", text);
  if (std::set<std::string>(c.morphologies.begin(), c.morphologies.end()).size() != c.morphologies.size()) {
    Fail("duplicate morphology accepted", text);
  }
  for (const std::string& m : c.morphologies) {
    if (m.empty()) Fail("empty morphology accepted", text);
  }
  std::set<int> tasks;
  for (ercs::Task t : c.tasks) {
    const int i = static_cast<int>(t);
    if (i < 0 || i >= ercs::kNumTasks) Fail("task out of range", text);
    if (!tasks.insert(i).second) Fail("duplicate task accepted", text);
  }
  if (c.replicates < 1 || c.replicates > 10000) Fail("replicates out of range", text);
  const ercs::GaSettings& ga = c.ga;
  if (ga.population < 2 || ga.population > 100000 || ga.generations < 1 || ga.generations > 100000 ||
      ga.elitism < 0 || ga.elitism > ga.population || !In(ga.selection_power, 0, 100) ||
      !In(ga.mutation_rate, 0, 1) || !In(ga.mutation_scale, 0, 1) || !In(ga.crossover_rate, 0, 1)) {
    Fail("GA setting out of range", text);
  }
  const ercs::SimulationSettings& s = c.simulation;
  if (!Positive(s.physics_hz, 100000) || s.solver_iterations < 1 || s.solver_iterations > 10000 ||
      !Positive(s.control_hz, 100000) || s.control_hz > s.physics_hz || !Positive(s.locomotion_seconds, 86400) ||
      !Positive(s.rotation_seconds, 86400) || !Positive(s.box_distance, 10000) || !In(s.alpha, 0, 1e6) ||
      !In(s.beta, 0, 1e6) || !In(s.ground_friction, 0, 100) || !In(s.slippery_friction, 0, 100) ||
      !In(s.spawn_jitter, 0, 6.3) || !Positive(s.weight_mass, 1e4) || !Positive(s.weight_edge, 10) ||
      !In(s.ramp_degrees, 0, 30) || !In(s.block_scale, 0, 10) || !Positive(s.density, 1e5) ||
      !Positive(s.torque_per_force, 1e6) || !Positive(s.servo_speed, 1e4) || !Positive(s.drive_ratio, 1e6) ||
      !In(s.spring_damping, 0, 1e3) || !In(s.spring_force_limit, 0, 1e9)) {
    Fail("simulation setting out of range", text);
  }
  // a config the parser accepts is one every worker runs (one definition)
  if (!ercs::CheckJobSettings(c.simulation, c.controller).ok()) Fail("accepted settings a worker refuses", text);
  const ercs::ControllerSettings& k = c.controller;
  if (!In(k.raise_amount, 0, 180) || !In(k.swing_amount, 0, 180) || !In(k.spring, 0, 1e6) ||
      !In(k.max_frequency, 0, 1000)) {
    Fail("controller setting out of range", text);
  }

  // one experiment per (morphology, task, replicate), numbered in order
  // (only when small: replicates alone may ask for 10,000 per pair)
  const size_t expected = c.morphologies.size() * c.tasks.size() * static_cast<size_t>(c.replicates);
  if (expected <= 4096) {
    const std::vector<ercs::ExperimentSpec> experiments = ercs::ExpandExperiments(c);
    if (experiments.size() != expected) Fail("ExpandExperiments count", text);
    for (size_t i = 0; i < experiments.size(); ++i) {
      if (experiments[i].index != static_cast<int>(i)) Fail("experiment index", text);
    }
  }
  return 0;
}
