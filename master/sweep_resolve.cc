// Sweep files resolved into what a sweep board runs: morphologies built,
// gene counts, and the settings fingerprint that decides whether a stored
// sweep may be continued (sweep_board.h).
#include <cinttypes>
#include <cstdio>
#include <algorithm>
#include <sstream>

#include "common/body_plan.h"
#include "common/morphology.h"
#include "master/sweep_board.h"

namespace ercs {
namespace {

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

// FNV-1a, 64 bits: a settings fingerprint, not a security measure.
std::string Fingerprint(const std::string& text) {
  uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, h);
  return buf;
}

// Everything that changes a sweep's results, in a fixed textual form.
std::string CanonicalSettings(const SweepConfig& c, const std::vector<std::string>& morphology_texts) {
  std::ostringstream o;
  o << "name=" << c.name << "\nseed=" << c.seed << "\nreplicates=" << c.replicates << "\n";
  // only a sweep seeded by identity says so: the hashes of the others stay
  if (c.experiment_seeds == ExperimentSeeds::kIdentity) o << "experiment_seeds=identity\n";
  for (Task t : c.tasks) o << "task=" << static_cast<int>(t) << "\n";
  for (size_t i = 0; i < c.morphologies.size(); ++i)
    o << "morphology=" << c.morphologies[i] << "\n" << morphology_texts[i];
  const GaSettings& g = c.ga;
  o << "ga=" << g.population << "," << g.generations << "," << Num(g.selection_power) << "," << g.elitism << ","
    << Num(g.mutation_rate) << "," << Num(g.mutation_scale) << "," << Num(g.crossover_rate) << "\n";
  const SimulationSettings& s = c.simulation;
  o << "sim=" << Num(s.physics_hz) << "," << s.solver_iterations << "," << Num(s.control_hz) << ","
    << Num(s.locomotion_seconds) << "," << Num(s.rotation_seconds) << "," << Num(s.box_distance) << ","
    << Num(s.alpha) << "," << Num(s.beta) << "," << Num(s.ground_friction) << "," << Num(s.slippery_friction) << ","
    << Num(s.spawn_jitter) << "\n";
  // Scenes v2: absent from sweeps stored before it, so those are refused
  // rather than continued under other physics.
  o << "scene=" << kSceneVersion << "," << MeasuredPointName(s.measured_point) << ","
    << RotationMetricName(s.rotation_metric) << "," << Num(s.weight_mass) << "," << Num(s.weight_edge) << ","
    << Num(s.ramp_degrees) << "," << Num(s.block_scale) << "," << Num(s.density) << ","
    << Num(s.torque_per_force) << "," << Num(s.servo_speed) << "\n";
  // The drive (issue 28): only a spring sweep says so, so the hashes of the
  // servo sweeps stored before it stay the same (they resume)
  if (s.drive != Drive::kServo) {
    o << "drive=" << DriveName(s.drive) << "," << Num(s.drive_ratio) << "," << Num(s.spring_damping) << ","
      << Num(s.spring_force_limit) << "\n";
  }
  // Robustness (issue 15): only a sweep that uses it says so, so the hashes
  // of nominal sweeps stay the same (they resume)
  const PerturbationSettings& p = c.perturbation;
  if (p.any()) {
    o << "perturbation=" << Num(p.friction) << "," << Num(p.mass) << "," << Num(p.motor) << ","
      << Num(p.motor_failure) << "," << Num(p.heading_degrees) << "," << Num(p.offset) << ","
      << Num(p.ramp_degrees) << "," << Num(p.block_shift) << "," << Num(p.block_height) << ","
      << Num(p.servo_noise_degrees) << "\n";
  }
  if (c.robustness.scenarios > 0) {
    o << "robustness=" << c.robustness.scenarios << "," << AggregateName(c.robustness.aggregate) << "\n";
  }
  // Seed genes: only a sweep that has them says so (hashes of the others stay)
  for (const SeedGenes& seed : c.seed_genes) {
    o << "seed_genes=" << seed.morphology << "," << static_cast<int>(seed.task);
    for (double x : seed.genes) o << "," << Num(x);
    o << "\n";
  }
  const ControllerSettings& k = c.controller;
  o << "controller=" << Num(k.raise_amount) << "," << Num(k.swing_amount) << "," << Num(k.spring) << ","
    << Num(k.max_frequency) << "\n";
  // only a sweep that is not the default GA says so, so that the hashes of
  // sweeps written before there were optimizers stay the same (they resume)
  const bool default_ga = c.optimizers.size() == 1 && c.optimizers[0].kind == OptimizerKind::kGa;
  if (!default_ga) {
    for (const OptimizerSpec& opt : c.optimizers) {
      o << "optimizer=" << OptimizerName(opt.kind);
      if (opt.kind == OptimizerKind::kGaSpine) {
        o << "," << AnnealName(opt.spine.anneal) << "," << Num(opt.spine.mutation_rate_end) << ","
          << Num(opt.spine.mutation_scale_end);
      } else if (IsCmaes(opt.kind)) {
        o << "," << Num(opt.cmaes.sigma0) << "," << opt.cmaes.lambda << "," << opt.cmaes.ipop << ","
          << Num(opt.cmaes.tol_fun) << "," << Num(opt.cmaes.tol_x);
      }
      o << "\n";
    }
  }
  return o.str();
}

StatusOr<ResolvedSweep> ResolveSweep(const std::string& config_text, const std::string& source,
                                     const std::function<StatusOr<std::string>(const std::string&)>& read_file) {
  auto config = ParseSweepConfig(config_text, source);
  if (!config.ok()) return config.status();
  ResolvedSweep r;
  r.config = std::move(config).value();
  r.file_text = config_text;
  r.config_text = WithDefaultsLine(config_text, r.config);
  r.source = source;
  for (const std::string& m : r.config.morphologies) {
    // A built-in name, else a file path.
    auto text = BuiltinMorphologyText(m);
    std::string origin = m;
    if (!text.ok()) {
      auto file = read_file(m);
      if (!file.ok())
        return Status::InvalidArgument(source + ": morphology '" + m + "' is neither built in nor a readable file: " +
                             file.status().message());
      text = std::move(file);
    } else {
      origin = m + ".ercs (built-in)";
    }
    auto graph = ParseMorphology(*text, origin);
    if (!graph.ok()) return graph.status();
    auto plan = BuildBodyPlan(*graph);
    if (!plan.ok()) return plan.status();
    if (plan->spines.empty())
      return Status::InvalidArgument(source + ": morphology '" + m + "' has no joints, so nothing to control");
    r.morphology_texts.push_back(FormatMorphology(*graph));
    r.gene_counts.push_back(plan->GeneCount());
  }
  for (const SeedGenes& seed : r.config.seed_genes) {
    const size_t i = static_cast<size_t>(
        std::find(r.config.morphologies.begin(), r.config.morphologies.end(), seed.morphology) -
        r.config.morphologies.begin());
    if (seed.genes.size() != static_cast<size_t>(r.gene_counts.at(i))) {
      return Status::InvalidArgument(source + ": seed_genes of morphology '" + seed.morphology + "' at " +
                                     std::string(TaskName(seed.task)) + " has " + std::to_string(seed.genes.size()) +
                                     " genes, but the morphology has " + std::to_string(r.gene_counts[i]));
    }
  }
  r.settings_hash = Fingerprint(CanonicalSettings(r.config, r.morphology_texts));
  return r;
}

StatusOr<ResolvedSweep> RebaseOnStored(const ResolvedSweep& now, const SweepRecord& stored) {
  if (now.config.defaults_written) return now;
  auto was = ParseStoredSweepConfig(stored.config_text, now.config.name + ".toml (stored in the ledger)");
  // a stored text that no longer parses is the comparison's to refuse
  if (!was.ok() || was->defaults == now.config.defaults) return now;
  // the morphologies do not depend on the defaults: only the settings change
  auto config = ParseSweepConfig(now.file_text, now.source, was->defaults);
  if (!config.ok()) return config.status();
  ResolvedSweep r = now;
  r.config = std::move(config).value();
  r.config_text = WithDefaultsLine(r.file_text, r.config);
  r.settings_hash = Fingerprint(CanonicalSettings(r.config, r.morphology_texts));
  return r;
}

}  // namespace ercs
