#include "master/sweep_extension.h"

#include <map>
#include <sstream>
#include <tuple>

namespace ercs {
namespace {

using Identity = std::tuple<std::string, int, int, int>;  // morphology, task, optimizer, replicate

Identity IdentityOf(const ExperimentSpec& e) { return {e.morphology, static_cast<int>(e.task), e.optimizer, e.replicate}; }

Status Refuse(const std::string& name, const std::string& why) {
  return Status::InvalidArgument("database already holds a sweep named '" + name + "' with other settings: " + why +
                                 "; only larger ga.generations or replicates and morphologies or tasks appended to "
                                 "their lists continue a sweep; rename the sweep or use another database");
}

std::string TaskList(const std::vector<Task>& tasks) {
  std::string out;
  for (Task t : tasks) out += (out.empty() ? "" : ", ") + std::string(TaskName(t));
  return out;
}

// The stored lists must be prefixes of the file's.
Status CheckPrefixes(const SweepConfig& stored, const std::vector<std::string>& stored_texts, const ResolvedSweep& now) {
  const SweepConfig& c = now.config;
  if (c.morphologies.size() < stored.morphologies.size()) {
    return Refuse(c.name, "the file lists " + std::to_string(c.morphologies.size()) + " morphologies, the stored sweep " +
                              std::to_string(stored.morphologies.size()));
  }
  for (size_t i = 0; i < stored.morphologies.size(); ++i) {
    if (c.morphologies[i] != stored.morphologies[i]) {
      return Refuse(c.name, "morphology " + std::to_string(i) + " is '" + c.morphologies[i] + "' in the file, '" +
                                stored.morphologies[i] + "' in the stored sweep");
    }
    if (now.morphology_texts[i] != stored_texts[i]) {
      return Refuse(c.name, "morphology '" + c.morphologies[i] + "' is not the body the stored sweep ran");
    }
  }
  bool prefix = c.tasks.size() >= stored.tasks.size();
  for (size_t t = 0; prefix && t < stored.tasks.size(); ++t) prefix = c.tasks[t] == stored.tasks[t];
  if (!prefix) {
    return Refuse(c.name, "tasks are [" + TaskList(c.tasks) + "] in the file, [" + TaskList(stored.tasks) +
                              "] in the stored sweep");
  }
  if (c.ga.generations < stored.ga.generations) {
    return Refuse(c.name, "ga.generations is " + std::to_string(c.ga.generations) + " in the file, " +
                              std::to_string(stored.ga.generations) + " in the stored sweep");
  }
  if (c.replicates < stored.replicates) {
    return Refuse(c.name, "replicates is " + std::to_string(c.replicates) + " in the file, " +
                              std::to_string(stored.replicates) + " in the stored sweep");
  }
  return OkStatus();
}

// The fields of each line of CanonicalSettings (master/sweep_board.cc), in order.
const std::map<std::string, std::vector<std::string>>& LineFields() {
  static const std::map<std::string, std::vector<std::string>> fields = {
      {"name", {"name"}},
      {"seed", {"seed"}},
      {"experiment_seeds", {"experiment_seeds"}},
      {"ga", {"ga.population", "ga.generations", "ga.selection_power", "ga.elitism", "ga.mutation_rate",
              "ga.mutation_scale", "ga.crossover_rate"}},
      {"sim", {"simulation.physics_hz", "simulation.solver_iterations", "simulation.control_hz",
               "simulation.locomotion_seconds", "simulation.rotation_seconds", "simulation.box_distance",
               "simulation.alpha", "simulation.beta", "simulation.ground_friction", "simulation.slippery_friction",
               "simulation.spawn_jitter"}},
      {"scene", {"the scene version", "simulation.measured_point", "simulation.rotation_metric",
                 "simulation.weight_mass", "simulation.weight_edge", "simulation.ramp_degrees",
                 "simulation.block_scale", "simulation.density", "simulation.torque_per_force",
                 "simulation.servo_speed"}},
      {"drive", {"simulation.drive", "simulation.drive_ratio", "simulation.spring_damping",
                 "simulation.spring_force_limit"}},
      {"controller", {"controller.raise_amount", "controller.swing_amount", "controller.spring",
                      "controller.max_frequency"}}};
  return fields;
}

std::vector<std::string> Split(const std::string& s, char by) {
  std::vector<std::string> out(1);
  for (char ch : s) {
    if (ch == by) {
      out.emplace_back();
    } else {
      out.back() += ch;
    }
  }
  return out;
}

// The first difference between two canonical settings, by field name where
// the line is known: "field 'ga.population' is 8 in the file, 6 in the stored sweep".
std::string FirstDifference(const std::string& stored, const std::string& file) {
  std::istringstream a(stored), b(file);
  std::string la, lb;
  while (true) {
    const bool ga = static_cast<bool>(std::getline(a, la)), gb = static_cast<bool>(std::getline(b, lb));
    if (!ga && !gb) return "";
    if (ga && gb && la == lb) continue;
    if (!ga || !gb) return "'" + (gb ? lb : la) + "' is only in the " + (gb ? "file" : "stored sweep");
    const size_t ea = la.find('='), eb = lb.find('=');
    const std::string key = la.substr(0, ea);
    // a line written only when not the default
    if (key == "experiment_seeds" && lb.substr(0, eb) != key) {
      return "field 'experiment_seeds' is \"index\" (the default) in the file, \"identity\" in the stored sweep";
    }
    if (lb.substr(0, eb) == "experiment_seeds" && key != "experiment_seeds") {
      return "field 'experiment_seeds' is \"identity\" in the file, \"index\" (the default) in the stored sweep";
    }
    auto known = LineFields().find(key);
    if (ea != std::string::npos && eb != std::string::npos && key == lb.substr(0, eb) && known != LineFields().end()) {
      const std::vector<std::string> va = Split(la.substr(ea + 1), ','), vb = Split(lb.substr(eb + 1), ',');
      for (size_t i = 0; i < va.size() && i < vb.size() && i < known->second.size(); ++i) {
        if (va[i] != vb[i]) {
          return "field '" + known->second[i] + "' is " + vb[i] + " in the file, " + va[i] + " in the stored sweep";
        }
      }
    }
    return "'" + lb + "' in the file, '" + la + "' in the stored sweep";
  }
}

// Whether `spec`'s proposals at generation g depend on the total number of generations.
bool DependsOnTotal(const OptimizerSpec& spec) {
  if (spec.kind == OptimizerKind::kGa) return false;
  if (spec.kind == OptimizerKind::kGaSpine) return spec.spine.anneal != Anneal::kNone;
  return true;  // CMA-ES: its budget cuts the last generation short
}

std::string Grew(const std::string& what, size_t from, size_t to) {
  return from == to ? "" : what + " " + std::to_string(from) + " -> " + std::to_string(to);
}

}  // namespace

StatusOr<SweepExtension> PlanExtension(const SweepConfig& stored, const std::vector<std::string>& stored_texts,
                                       const ResolvedSweep& now) {
  const SweepConfig& c = now.config;
  if (Status s = CheckPrefixes(stored, stored_texts, now); !s.ok()) return s;
  // everything else must be exactly as stored: compare the file cut back to
  // the stored sweep's size with the stored settings
  SweepConfig cut = c;
  cut.ga.generations = stored.ga.generations;
  cut.replicates = stored.replicates;
  cut.morphologies.resize(stored.morphologies.size());
  cut.tasks.resize(stored.tasks.size());
  const std::vector<std::string> cut_texts(now.morphology_texts.begin(),
                                           now.morphology_texts.begin() + static_cast<long>(stored_texts.size()));
  const std::string a = CanonicalSettings(stored, stored_texts), b = CanonicalSettings(cut, cut_texts);
  if (a != b) return Refuse(c.name, FirstDifference(a, b));

  SweepExtension x;
  x.more_generations = c.ga.generations > stored.ga.generations;
  if (x.more_generations) {
    for (const OptimizerSpec& o : c.optimizers) {
      if (DependsOnTotal(o)) {
        return Refuse(c.name, "ga.generations grows, but optimizer '" + std::string(OptimizerName(o.kind)) +
                                  "' plans with its total budget (CMA-ES cuts its last generation to it, an annealed "
                                  "ga-spine anneals over it), so its stored generations are not those of the "
                                  "larger sweep");
      }
    }
  }
  std::map<Identity, int> position;
  for (const ExperimentSpec& e : ExpandExperiments(c)) position[IdentityOf(e)] = e.index;
  std::map<Identity, bool> kept;
  bool moved = false;
  for (const ExperimentSpec& e : ExpandExperiments(stored)) {
    const int to = position.at(IdentityOf(e));  // present: the file's lists contain the stored ones
    x.new_index.push_back(to);
    kept[IdentityOf(e)] = true;
    moved = moved || to != e.index;
  }
  if (moved && c.experiment_seeds == ExperimentSeeds::kIndex) {
    return Refuse(c.name, "its experiments are seeded by position (experiment_seeds = \"index\", the default), and "
                          "more replicates or tasks move them; a sweep created with experiment_seeds = \"identity\" "
                          "can grow them");
  }
  for (const ExperimentSpec& e : ExpandExperiments(c)) {
    if (!kept.count(IdentityOf(e))) x.added.push_back(e);
  }
  for (const std::string& part :
       {Grew("ga.generations", static_cast<size_t>(stored.ga.generations), static_cast<size_t>(c.ga.generations)),
        Grew("replicates", static_cast<size_t>(stored.replicates), static_cast<size_t>(c.replicates)),
        Grew("morphologies", stored.morphologies.size(), c.morphologies.size()),
        Grew("tasks", stored.tasks.size(), c.tasks.size())}) {
    if (!part.empty()) x.summary += (x.summary.empty() ? "" : ", ") + part;
  }
  return x;
}

}  // namespace ercs
