// What a parsed sweep file expands to: its experiments, their seed keys,
// their seed genes, and the sweep text of a body search's outer generation.
#include <sstream>

#include <toml++/toml.h>

#include "common/rng.h"
#include "common/sweep_config.h"

namespace ercs {

namespace {
// FNV-1a, 64 bits: a stable word for a name (not a security measure).
uint64_t NameWord(std::string_view s) {
  uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}
}  // namespace

const std::vector<double>* SeedGenesFor(const SweepConfig& config, std::string_view morphology, Task task) {
  for (const SeedGenes& s : config.seed_genes) {
    if (s.morphology == morphology && s.task == task) return &s.genes;
  }
  return nullptr;
}

uint64_t ExperimentSeedKey(ExperimentSeeds seeds, int index, std::string_view morphology, int task,
                           std::string_view optimizer, int replicate) {
  if (seeds == ExperimentSeeds::kIndex) return static_cast<uint64_t>(index);
  constexpr uint64_t kSalt = 0x6964656e74ULL;  // "ident"
  return MixSeed({kSalt, NameWord(morphology), static_cast<uint64_t>(task), NameWord(optimizer),
                  static_cast<uint64_t>(replicate)});
}

std::vector<ExperimentSpec> ExpandExperiments(const SweepConfig& config) {
  std::vector<ExperimentSpec> out;
  for (const std::string& morphology : config.morphologies) {
    for (Task task : config.tasks) {
      for (size_t o = 0; o < config.optimizers.size(); ++o) {
        for (int r = 0; r < config.replicates; ++r) {
          out.push_back(ExperimentSpec{static_cast<int>(out.size()), morphology, task, r, static_cast<int>(o)});
        }
      }
    }
  }
  return out;
}

StatusOr<std::string> BodyGenerationSweepText(std::string_view text, std::string_view source, const std::string& name,
                                              const std::vector<std::string>& morphologies,
                                              const std::vector<SeedGenes>& seeds, int defaults) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    return Status::InvalidArgument(std::string(source) + ": " + std::string(e.description()));
  }
  root.erase("body_search");
  root.insert_or_assign("name", name);
  if (defaults > 0) root.insert_or_assign("defaults", defaults);
  toml::array list;
  for (const std::string& m : morphologies) list.push_back(m);
  root.insert_or_assign("morphologies", std::move(list));
  if (!seeds.empty()) {
    toml::array tables;
    for (const SeedGenes& seed : seeds) {
      toml::array genes;
      for (double x : seed.genes) genes.push_back(x);
      tables.push_back(toml::table{{"morphology", seed.morphology},
                                   {"task", std::string(TaskName(seed.task))},
                                   {"genes", std::move(genes)}});
    }
    root.insert_or_assign("seed_genes", std::move(tables));
  }
  std::ostringstream out;
  out << "# outer generation of a body search (" << source << "), written by ercs-master\n" << root << "\n";
  return out.str();
}

}  // namespace ercs
