// sweep_config: TOML sweep files to a SweepConfig. Every field is type- and
// range-checked and every error names the source, the line and the field, so
// a typo in a sweep never silently runs with a default.
#include "common/sweep_config.h"
#include "common/simulation_limits.h"


#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <variant>

namespace ercs {
namespace {

// Numbers as a user wrote them: integral values without exponent ("100000").
std::string FormatNumber(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  if (x == std::floor(x) && std::abs(x) < 1e15) return std::to_string(static_cast<int64_t>(x));
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  return ec == std::errc() ? std::string(buf, end) : "?";
}

// What a node holds, for "got ..." in errors.
std::string Describe(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::integer:
      return std::to_string(node.as_integer()->get());
    case toml::node_type::floating_point:
      return FormatNumber(node.as_floating_point()->get());
    case toml::node_type::string:
      return "\"" + node.as_string()->get() + "\"";
    case toml::node_type::boolean:
      return node.as_boolean()->get() ? "true" : "false";
    case toml::node_type::array:
      return node.as_array()->empty() ? "an empty array" : "an array";
    case toml::node_type::table:
      return "a table";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    default:
      return "nothing";
  }
}

class Parser {
 public:
  explicit Parser(std::string_view source) : source_(source) {}

  Status At(const toml::node& node, const std::string& message) const {
    return Status::InvalidArgument(std::string(source_) + ":" + std::to_string(node.source().begin.line) + ": " +
                         message);
  }

  Status Int(const toml::node& node, const std::string& field, int64_t lo, int64_t hi, int64_t& out) const {
    const auto* v = node.as_integer();
    if (v == nullptr || v->get() < lo || v->get() > hi) {
      return At(node, "field '" + field + "' must be an integer in [" + std::to_string(lo) + ", " +
                          std::to_string(hi) + "], got " + Describe(node));
    }
    out = v->get();
    return OkStatus();
  }

  Status Int(const toml::node& node, const std::string& field, int lo, int hi, int& out) const {
    int64_t wide = 0;
    Status s = Int(node, field, int64_t{lo}, int64_t{hi}, wide);
    if (s.ok()) out = static_cast<int>(wide);
    return s;
  }

  // A number in [lo, hi], or (lo, hi] if lo_open; TOML integers are accepted.
  Status Number(const toml::node& node, const std::string& field, double lo, bool lo_open, double hi,
                double& out) const {
    std::optional<double> x;
    if (const auto* i = node.as_integer()) x = static_cast<double>(i->get());
    if (const auto* f = node.as_floating_point()) x = f->get();
    const bool in_range = x && std::isfinite(*x) && (lo_open ? *x > lo : *x >= lo) && *x <= hi;
    if (!in_range) {
      return At(node, "field '" + field + "' must be a number in " + (lo_open ? "(" : "[") +
                          FormatNumber(lo) + ", " + FormatNumber(hi) + "], got " + Describe(node));
    }
    out = *x;
    return OkStatus();
  }

  Status Bool(const toml::node& node, const std::string& field, bool& out) const {
    const auto* v = node.as_boolean();
    if (v == nullptr) return At(node, "field '" + field + "' must be true or false, got " + Describe(node));
    out = v->get();
    return OkStatus();
  }

 private:
  std::string_view source_;
};

// One key of a [section]: how to read it into the config.
using FieldReader = std::function<Status(const toml::node&, const std::string& field)>;
struct Field {
  const char* key;
  FieldReader read;
};

Status ReadSection(const Parser& p, const toml::node& node, const std::string& section,
                   const std::vector<Field>& fields) {
  const toml::table* table = node.as_table();
  if (table == nullptr) {
    return p.At(node, "field '" + section + "' must be a table, got " + Describe(node));
  }
  for (auto&& [key, value] : *table) {
    const std::string field = section + "." + std::string(key.str());
    const Field* known = nullptr;
    for (const Field& f : fields) {
      if (key.str() == f.key) known = &f;
    }
    if (known == nullptr) return p.At(value, "unknown field '" + field + "'");
    if (Status s = known->read(value, field); !s.ok()) return s;
  }
  return OkStatus();
}

// Readers for the common field kinds.
FieldReader IntIn(const Parser& p, int lo, int hi, int& out) {
  return [&p, lo, hi, &out](const toml::node& n, const std::string& f) { return p.Int(n, f, lo, hi, out); };
}
FieldReader NumIn(const Parser& p, double lo, double hi, double& out) {
  return [&p, lo, hi, &out](const toml::node& n, const std::string& f) {
    return p.Number(n, f, lo, false, hi, out);
  };
}
FieldReader PositiveUpTo(const Parser& p, double hi, double& out) {
  return
      [&p, hi, &out](const toml::node& n, const std::string& f) { return p.Number(n, f, 0, true, hi, out); };
}

StatusOr<Aggregate> ParseAggregateView(std::string_view text) { return ParseAggregate(std::string(text)); }

// A string field parsed by `parse` (a ParseX of common/task.h).
template <typename T>
FieldReader Named(const Parser& p, StatusOr<T> (*parse)(std::string_view), T& out) {
  return [&p, parse, &out](const toml::node& n, const std::string& f) -> Status {
    const auto* s = n.as_string();
    if (s == nullptr) return p.At(n, "field '" + f + "' must be a string, got " + Describe(n));
    StatusOr<T> value = parse(s->get());
    if (!value.ok()) return p.At(n, "field '" + f + "': " + value.status().message());
    out = *value;
    return OkStatus();
  };
}

Status ReadMorphologies(const Parser& p, const toml::node& node, std::vector<std::string>& out) {
  const toml::array* array = node.as_array();
  if (array == nullptr || array->empty()) {
    return p.At(node, "field 'morphologies' must be a non-empty array of strings, got " + Describe(node));
  }
  std::set<std::string> seen;
  for (size_t i = 0; i < array->size(); ++i) {
    const toml::node& element = *array->get(i);
    const auto* s = element.as_string();
    if (s == nullptr || s->get().empty()) {
      return p.At(element, "field 'morphologies[" + std::to_string(i) +
                               "]' must be a non-empty string, got " + Describe(element));
    }
    if (!seen.insert(s->get()).second) {
      return p.At(element, "duplicate morphology '" + s->get() + "' in 'morphologies'");
    }
    out.push_back(s->get());
  }
  return OkStatus();
}

Status ReadTasks(const Parser& p, const toml::node& node, std::vector<Task>& out) {
  const toml::array* array = node.as_array();
  if (array == nullptr || array->empty()) {
    return p.At(node,
                "field 'tasks' must be a non-empty array of task names or indices, got " + Describe(node));
  }
  std::set<Task> seen;
  for (size_t i = 0; i < array->size(); ++i) {
    const toml::node& element = *array->get(i);
    const std::string field = "tasks[" + std::to_string(i) + "]";
    std::string text;
    if (const auto* s = element.as_string()) {
      text = s->get();
    } else if (const auto* n = element.as_integer()) {
      text = std::to_string(n->get());
    } else {
      return p.At(element, "field '" + field + "' must be a task name or index, got " + Describe(element));
    }
    StatusOr<Task> task = ParseTask(text);
    if (!task.ok()) return p.At(element, "field '" + field + "': " + task.status().message());
    if (!seen.insert(*task).second) {
      return p.At(element, "duplicate task '" + std::string(TaskName(*task)) + "' in 'tasks'");
    }
    out.push_back(*task);
  }
  return OkStatus();
}

std::vector<Field> GaFields(const Parser& p, GaSettings& ga) {
  return {
      {"population", IntIn(p, 2, 100000, ga.population)},
      {"generations", IntIn(p, 1, 100000, ga.generations)},
      {"selection_power", NumIn(p, 0, 100, ga.selection_power)},
      {"elitism", IntIn(p, 0, 100000, ga.elitism)},
      {"mutation_rate", NumIn(p, 0, 1, ga.mutation_rate)},
      {"mutation_scale", NumIn(p, 0, 1, ga.mutation_scale)},
      {"crossover_rate", NumIn(p, 0, 1, ga.crossover_rate)},
  };
}

// ga-spine's own fields; its start values are [ga]'s mutation_rate and mutation_scale.
std::vector<Field> GaSpineFields(const Parser& p, GaSpineSettings& spine) {
  return {
      {"anneal",
       [&p, &spine](const toml::node& n, const std::string& f) {
         const auto* v = n.as_string();
         const std::optional<Anneal> a = v != nullptr ? ParseAnnealName(v->get()) : std::nullopt;
         if (!a) {
           return p.At(n, "field '" + f + "' must be \"none\", \"linear\" or \"exponential\", got " + Describe(n));
         }
         spine.anneal = *a;
         return OkStatus();
       }},
      {"mutation_rate_end", NumIn(p, 0, 1, spine.mutation_rate_end)},
      {"mutation_scale_end", NumIn(p, 0, 1, spine.mutation_scale_end)},
  };
}

std::vector<Field> CmaesFields(const Parser& p, CmaesSettings& cma) {
  return {
      {"sigma0", PositiveUpTo(p, 1000, cma.sigma0)},
      {"lambda", IntIn(p, 2, 100000, cma.lambda)},
      {"ipop", [&p, &cma](const toml::node& n, const std::string& f) { return p.Bool(n, f, cma.ipop); }},
      {"tol_fun", NumIn(p, 0, 1, cma.tol_fun)},
      {"tol_x", NumIn(p, 0, 1, cma.tol_x)},
  };
}

std::vector<Field> SimulationFields(const Parser& p, SimulationSettings& sim) {
  return {
      {"physics_hz", PositiveUpTo(p, 100000, sim.physics_hz)},
      {"solver_iterations", IntIn(p, 1, 10000, sim.solver_iterations)},
      {"control_hz", PositiveUpTo(p, 100000, sim.control_hz)},
      {"locomotion_seconds", PositiveUpTo(p, 86400, sim.locomotion_seconds)},
      {"rotation_seconds", PositiveUpTo(p, 86400, sim.rotation_seconds)},
      {"box_distance", PositiveUpTo(p, 10000, sim.box_distance)},
      {"alpha", NumIn(p, 0, 1e6, sim.alpha)},
      {"beta", NumIn(p, 0, 1e6, sim.beta)},
      {"ground_friction", NumIn(p, 0, 100, sim.ground_friction)},
      {"slippery_friction", NumIn(p, 0, 100, sim.slippery_friction)},
      {"spawn_jitter", NumIn(p, 0, 2 * 3.14159265358979323846, sim.spawn_jitter)},
      {"measured_point", Named(p, &ParseMeasuredPoint, sim.measured_point)},
      {"rotation_metric", Named(p, &ParseRotationMetric, sim.rotation_metric)},
      {"weight_mass", PositiveUpTo(p, 1e4, sim.weight_mass)},
      {"weight_edge", PositiveUpTo(p, 10, sim.weight_edge)},
      {"ramp_degrees", NumIn(p, 0, 30, sim.ramp_degrees)},
      {"block_scale", NumIn(p, 0, 10, sim.block_scale)},
      {"density", PositiveUpTo(p, 1e5, sim.density)},
      {"torque_per_force", PositiveUpTo(p, 1e6, sim.torque_per_force)},
      {"servo_speed", PositiveUpTo(p, 1e4, sim.servo_speed)},
      {"drive", Named(p, &ParseDrive, sim.drive)},
      {"drive_ratio", PositiveUpTo(p, 1e6, sim.drive_ratio)},
      {"spring_damping", NumIn(p, 0, 1e3, sim.spring_damping)},
      {"spring_force_limit", NumIn(p, 0, 1e9, sim.spring_force_limit)},
  };
}

std::vector<Field> ControllerFields(const Parser& p, ControllerSettings& ctl) {
  return {
      {"raise_amount", NumIn(p, 0, 180, ctl.raise_amount)},
      {"swing_amount", NumIn(p, 0, 180, ctl.swing_amount)},
      {"spring", NumIn(p, 0, 1e6, ctl.spring)},
      {"max_frequency", NumIn(p, 0, 1000, ctl.max_frequency)},
  };
}

// Ranges: docs/simulation.md, "Perturbations" (ours, see common/perturbation.h).
std::vector<Field> PerturbationFields(const Parser& p, PerturbationSettings& x) {
  return {
      {"friction", NumIn(p, 0, 0.9, x.friction)},
      {"mass", NumIn(p, 0, 0.9, x.mass)},
      {"motor", NumIn(p, 0, 0.9, x.motor)},
      {"motor_failure", NumIn(p, 0, 1, x.motor_failure)},
      {"heading_degrees", NumIn(p, 0, 180, x.heading_degrees)},
      {"offset", NumIn(p, 0, 5, x.offset)},
      {"ramp_degrees", NumIn(p, 0, 10, x.ramp_degrees)},
      {"block_shift", NumIn(p, 0, 2, x.block_shift)},
      {"block_height", NumIn(p, 0, 0.9, x.block_height)},
      {"servo_noise_degrees", NumIn(p, 0, 30, x.servo_noise_degrees)},
  };
}

std::vector<Field> RobustnessFields(const Parser& p, RobustnessSettings& r) {
  return {
      {"scenarios", IntIn(p, 0, 1000, r.scenarios)},
      {"aggregate", Named(p, &ParseAggregateView, r.aggregate)},
  };
}

std::vector<Field> LimitFields(const Parser& p, LimitSettings& limits) {
  return {{"evaluation_seconds", NumIn(p, 0, 7 * 86400, limits.evaluation_seconds)}};
}

std::vector<Field> VerificationFields(const Parser& p, VerificationSettings& v) {
  return {{"fraction", NumIn(p, 0, 1, v.fraction)},
          {"newcomer_results", IntIn(p, 0, 1000000, v.newcomer_results)},
          {"best_before_breeding",
           [&p, &v](const toml::node& n, const std::string& f) { return p.Bool(n, f, v.best_before_breeding); }}};
}

StatusOr<BodyOrigin> ParseBodyOrigin(std::string_view text) {
  if (text == "morphologies") return BodyOrigin::kMorphologies;
  if (text == "random") return BodyOrigin::kRandom;
  return Status::InvalidArgument("unknown origin '" + std::string(text) + "' (known: morphologies, random)");
}

std::vector<Field> BodySearchFields(const Parser& p, BodySearchSettings& b) {
  return {{"population", IntIn(p, 2, 10000, b.population)},
          {"generations", IntIn(p, 1, 10000, b.generations)},
          {"elitism", IntIn(p, 0, 10000, b.elitism)},
          {"selection_power", NumIn(p, 0, 100, b.selection_power)},
          {"crossover_rate", NumIn(p, 0, 1, b.crossover_rate)},
          {"origin", Named(p, &ParseBodyOrigin, b.origin)},
          {"random_nodes", IntIn(p, 1, kMaxNodes, b.random_nodes)},
          {"max_parts", IntIn(p, 2, kMaxParts, b.rules.max_parts)},
          {"max_nodes", IntIn(p, 1, kMaxNodes, b.rules.max_nodes)},
          {"max_edges_per_node", IntIn(p, 1, kMaxEdgesPerNode, b.rules.max_edges_per_node)},
          {"max_depth", IntIn(p, 1, kMaxDepthLimit, b.rules.max_depth)},
          {"inherit_genes",
           [&p, &b](const toml::node& n, const std::string& f) { return p.Bool(n, f, b.inherit_genes); }}};
}

// The nodes of the fields that were written, so that the final checks can
// tell a missing field from a default and point at the right line.
struct WrittenFields {
  const toml::node* name = nullptr;
  const toml::node* seed = nullptr;
  const toml::node* morphologies = nullptr;
  const toml::node* tasks = nullptr;
  const toml::node* population = nullptr;
  const toml::node* elitism = nullptr;
  const toml::node* physics_hz = nullptr;
  const toml::node* control_hz = nullptr;
  const toml::node* optimizer = nullptr;        // `optimizer` or `optimizers`
  const toml::node* scenarios = nullptr;        // robustness.scenarios
  const toml::node* spawn_jitter = nullptr;     // simulation.spawn_jitter
  const toml::node* seed_genes = nullptr;       // [[seed_genes]]
  std::vector<std::pair<std::string, const toml::node*>> ga_operators;  // [ga] fields other than the budget
  // [ga-spine], [cmaes], [sep-cmaes]: the sections and what they set
  const toml::node* sections[kNumOptimizerKinds] = {};
  OptimizerSpec settings[kNumOptimizerKinds];
};

// `optimizer = "name"` or `optimizers = ["name", ...]` into `out`.
Status ReadOptimizers(const Parser& p, std::string_view key, const toml::node& node,
                      std::vector<OptimizerSpec>& out) {
  const std::string field(key);
  std::vector<const toml::node*> names;
  if (key == "optimizer") {
    names.push_back(&node);
  } else if (const toml::array* array = node.as_array(); array != nullptr && !array->empty()) {
    for (size_t i = 0; i < array->size(); ++i) names.push_back(array->get(i));
  } else {
    return p.At(node, "field 'optimizers' must be a non-empty array of optimizer names, got " + Describe(node));
  }
  out.clear();
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string at = key == "optimizer" ? field : field + "[" + std::to_string(i) + "]";
    const auto* v = names[i]->as_string();
    const std::optional<OptimizerKind> kind = v != nullptr ? ParseOptimizerName(v->get()) : std::nullopt;
    if (!kind) {
      return p.At(*names[i], "field '" + at + "': unknown optimizer " + Describe(*names[i]) +
                                 " (known: ga, ga-spine, cmaes, sep-cmaes)");
    }
    for (const OptimizerSpec& o : out) {
      if (o.kind == *kind) return p.At(*names[i], "duplicate optimizer '" + v->get() + "' in 'optimizers'");
    }
    out.push_back(OptimizerSpec{*kind, {}, {}});
  }
  return OkStatus();
}

// [[seed_genes]]: an array of tables {morphology, task, genes}; the
// morphologies and tasks are checked against the sweep's by CheckWholeConfig.
Status ReadSeedGenes(const Parser& p, const toml::node& node, std::vector<SeedGenes>& out) {
  const toml::array* array = node.as_array();
  if (array == nullptr || array->empty()) {
    return p.At(node, "field 'seed_genes' must be a non-empty array of tables ([[seed_genes]]), got " +
                          Describe(node));
  }
  for (size_t i = 0; i < array->size(); ++i) {
    const toml::node& element = *array->get(i);
    const std::string at = "seed_genes[" + std::to_string(i) + "]";
    const toml::table* t = element.as_table();
    if (t == nullptr) return p.At(element, "field '" + at + "' must be a table, got " + Describe(element));
    SeedGenes seed;
    bool has_morphology = false, has_task = false, has_genes = false;
    for (auto&& [key, value] : *t) {
      const std::string field = at + "." + std::string(key.str());
      if (key.str() == "morphology") {
        const auto* v = value.as_string();
        if (v == nullptr || v->get().empty()) {
          return p.At(value, "field '" + field + "' must be a non-empty string, got " + Describe(value));
        }
        seed.morphology = v->get();
        has_morphology = true;
      } else if (key.str() == "task") {
        const auto* v = value.as_string();
        StatusOr<Task> task = v != nullptr ? ParseTask(v->get()) : Status::InvalidArgument("not a string");
        if (!task.ok()) return p.At(value, "field '" + field + "' must be a task name, got " + Describe(value));
        seed.task = *task;
        has_task = true;
      } else if (key.str() == "genes") {
        const toml::array* genes = value.as_array();
        if (genes == nullptr || genes->empty()) {
          return p.At(value, "field '" + field + "' must be a non-empty array of numbers, got " + Describe(value));
        }
        for (size_t g = 0; g < genes->size(); ++g) {
          double x = 0;
          if (Status s = p.Number(*genes->get(g), field + "[" + std::to_string(g) + "]", 0, false, 1, x); !s.ok()) {
            return s;
          }
          seed.genes.push_back(x);
        }
        has_genes = true;
      } else {
        return p.At(value, "unknown field '" + field + "'");
      }
    }
    if (!has_morphology || !has_task || !has_genes) {
      return p.At(element, "field '" + at + "' needs morphology, task and genes");
    }
    for (const SeedGenes& other : out) {
      if (other.morphology == seed.morphology && other.task == seed.task) {
        return p.At(element, "field '" + at + "': a second seed for morphology '" + seed.morphology + "' at " +
                                 std::string(TaskName(seed.task)));
      }
    }
    out.push_back(std::move(seed));
  }
  return OkStatus();
}

Status ReadName(const Parser& p, const toml::node& value, std::string& out) {
  const auto* v = value.as_string();
  if (v == nullptr || v->get().empty()) {
    return p.At(value, "field 'name' must be a non-empty string, got " + Describe(value));
  }
  out = v->get();
  return OkStatus();
}

// One top-level key into `config`, noting in `written` where it was.
Status ReadTopLevelField(const Parser& p, std::string_view k, const toml::node& value, SweepConfig& config,
                         WrittenFields& written) {
  if (k == "name") {
    written.name = &value;
    return ReadName(p, value, config.name);
  }
  if (k == "seed") {
    written.seed = &value;
    int64_t x = 0;
    Status s = p.Int(value, "seed", int64_t{0}, std::numeric_limits<int64_t>::max(), x);
    config.seed = static_cast<uint64_t>(x);
    return s;
  }
  if (k == "morphologies") {
    written.morphologies = &value;
    return ReadMorphologies(p, value, config.morphologies);
  }
  if (k == "tasks") {
    written.tasks = &value;
    return ReadTasks(p, value, config.tasks);
  }
  if (k == "replicates") return p.Int(value, "replicates", 1, 10000, config.replicates);
  if (k == "defaults") return OkStatus();  // read first, by ParseSweepConfig
  if (k == "experiment_seeds") {
    const auto* v = value.as_string();
    if (v != nullptr && v->get() == "index") {
      config.experiment_seeds = ExperimentSeeds::kIndex;
    } else if (v != nullptr && v->get() == "identity") {
      config.experiment_seeds = ExperimentSeeds::kIdentity;
    } else {
      return p.At(value, "field 'experiment_seeds' must be \"index\" or \"identity\", got " + Describe(value));
    }
    return OkStatus();
  }
  if (k == "optimizer" || k == "optimizers") {
    if (written.optimizer != nullptr) {
      return p.At(value, "fields 'optimizer' and 'optimizers' exclude each other; write one");
    }
    written.optimizer = &value;
    return ReadOptimizers(p, k, value, config.optimizers);
  }
  if (const std::optional<OptimizerKind> kind = ParseOptimizerName(k); kind && *kind != OptimizerKind::kGa) {
    const int i = static_cast<int>(*kind);
    written.sections[i] = &value;
    OptimizerSpec& spec = written.settings[i];
    return *kind == OptimizerKind::kGaSpine ? ReadSection(p, value, std::string(k), GaSpineFields(p, spec.spine))
                                            : ReadSection(p, value, std::string(k), CmaesFields(p, spec.cmaes));
  }
  if (k == "ga") {
    Status s = ReadSection(p, value, "ga", GaFields(p, config.ga));
    if (const toml::table* t = value.as_table()) {
      written.population = t->get("population");
      written.elitism = t->get("elitism");
      for (auto&& [key, node] : *t) {
        if (key.str() == "population" || key.str() == "generations") continue;
        written.ga_operators.emplace_back(std::string(key.str()), &node);
      }
    }
    return s;
  }
  if (k == "simulation") {
    Status s = ReadSection(p, value, "simulation", SimulationFields(p, config.simulation));
    if (const toml::table* t = value.as_table()) {
      written.physics_hz = t->get("physics_hz");
      written.control_hz = t->get("control_hz");
      written.spawn_jitter = t->get("spawn_jitter");
    }
    return s;
  }
  if (k == "perturbation") return ReadSection(p, value, "perturbation", PerturbationFields(p, config.perturbation));
  if (k == "robustness") {
    Status s = ReadSection(p, value, "robustness", RobustnessFields(p, config.robustness));
    if (const toml::table* t = value.as_table()) written.scenarios = t->get("scenarios");
    return s;
  }
  if (k == "controller") return ReadSection(p, value, "controller", ControllerFields(p, config.controller));
  if (k == "limits") return ReadSection(p, value, "limits", LimitFields(p, config.limits));
  if (k == "verification") {
    return ReadSection(p, value, "verification", VerificationFields(p, config.verification));
  }
  if (k == "body_search") {
    config.body_search.enabled = true;
    return ReadSection(p, value, "body_search", BodySearchFields(p, config.body_search));
  }
  if (k == "seed_genes") {
    written.seed_genes = &value;
    return ReadSeedGenes(p, value, config.seed_genes);
  }
  return p.At(value, "unknown field '" + std::string(k) + "'");
}

std::string OptimizerList(const SweepConfig& config) {
  std::string list;
  for (const OptimizerSpec& o : config.optimizers) {
    list += (list.empty() ? "" : ", ") + std::string(OptimizerName(o.kind));
  }
  return list;
}

// Every optimizer section and [ga] operator field belongs to an optimizer the
// sweep runs; exponential annealing needs positive ends. Copies the sections'
// settings into config.optimizers.
Status CheckOptimizers(const Parser& p, SweepConfig& config, const WrittenFields& written) {
  for (int i = 0; i < kNumOptimizerKinds; ++i) {
    const toml::node* section = written.sections[i];
    const OptimizerKind kind = static_cast<OptimizerKind>(i);
    const bool runs = std::any_of(config.optimizers.begin(), config.optimizers.end(),
                                  [&](const OptimizerSpec& o) { return o.kind == kind; });
    if (section != nullptr && !runs) {
      return p.At(*section, "section '" + std::string(OptimizerName(kind)) +
                                "' sets an optimizer this sweep does not run (optimizers: " +
                                OptimizerList(config) + ")");
    }
  }
  const bool any_ga = std::any_of(config.optimizers.begin(), config.optimizers.end(),
                                  [](const OptimizerSpec& o) { return UsesGaOperators(o.kind); });
  if (!any_ga && !written.ga_operators.empty()) {
    const auto& [key, at] = written.ga_operators.front();
    return p.At(*at, "field 'ga." + key + "' does not apply to optimizer " + OptimizerList(config) +
                         " (of [ga], only 'population' and 'generations', the budget, do)");
  }
  for (OptimizerSpec& o : config.optimizers) {
    const int i = static_cast<int>(o.kind);
    o.spine = written.settings[i].spine;
    o.cmaes = written.settings[i].cmaes;
    if (o.kind == OptimizerKind::kGaSpine && o.spine.anneal == Anneal::kExponential) {
      const bool positive = config.ga.mutation_rate > 0 && config.ga.mutation_scale > 0 &&
                            o.spine.mutation_rate_end > 0 && o.spine.mutation_scale_end > 0;
      if (!positive) {
        return p.At(*written.sections[i], "section 'ga-spine': exponential annealing needs 'ga.mutation_rate', "
                                          "'ga.mutation_scale' and both '_end' values above 0");
      }
    }
  }
  return OkStatus();
}

// Checks that no single field can make: required fields, then the pairs.
Status CheckWholeConfig(const Parser& p, std::string_view source, SweepConfig& config,
                        const WrittenFields& written) {
  // required fields, in the order a reader expects them
  const std::pair<const char*, const toml::node*> required[] = {{"name", written.name},
                                                                {"seed", written.seed},
                                                                {"morphologies", written.morphologies},
                                                                {"tasks", written.tasks}};
  for (const auto& [field, node] : required) {
    if (node == nullptr) return Status::InvalidArgument(std::string(source) + ": missing field '" + field + "'");
  }

  if (Status s = CheckOptimizers(p, config, written); !s.ok()) return s;

  // cross-field checks point at whichever of the two fields was written
  const bool any_ga = std::any_of(config.optimizers.begin(), config.optimizers.end(),
                                  [](const OptimizerSpec& o) { return UsesGaOperators(o.kind); });
  if (any_ga && config.ga.elitism > config.ga.population) {
    const toml::node* at = written.elitism != nullptr ? written.elitism : written.population;
    return p.At(*at, "field 'ga.elitism' is " + std::to_string(config.ga.elitism) +
                         " but 'ga.population' is " + std::to_string(config.ga.population) +
                         "; elitism must not exceed the population");
  }
  const SimulationSettings& sim = config.simulation;
  if (sim.control_hz > sim.physics_hz) {
    const toml::node* at = written.control_hz != nullptr ? written.control_hz : written.physics_hz;
    return p.At(*at, "field 'simulation.control_hz' is " + FormatNumber(sim.control_hz) +
                         " but 'simulation.physics_hz' is " + FormatNumber(sim.physics_hz) +
                         "; control must not tick faster than physics");
  }
  // what every worker refuses (one definition: common/simulation_limits.h)
  if (Status s = CheckJobSettings(sim, config.controller); !s.ok()) {
    return Status::InvalidArgument(std::string(source) + ": " + s.message() + ": a worker refuses such a job");
  }
  if (config.robustness.scenarios > 0 && !config.perturbation.any()) {
    return p.At(*written.scenarios, "field 'robustness.scenarios' is " + std::to_string(config.robustness.scenarios) +
                                        " but [perturbation] sets no perturbation: every scenario would be the "
                                        "nominal evaluation");
  }
  if (config.body_search.enabled) {
    const BodySearchSettings& b = config.body_search;
    if (b.elitism > b.population) {
      return Status::InvalidArgument(std::string(source) + ": field 'body_search.elitism' is " +
                                     std::to_string(b.elitism) + " but 'body_search.population' is " +
                                     std::to_string(b.population) + "; elitism must not exceed the population");
    }
    if (config.experiment_seeds != ExperimentSeeds::kIdentity) {
      return Status::InvalidArgument(std::string(source) + ": a [body_search] needs experiment_seeds = \"identity\", "
                                     "so that a body carried to the next generation keeps its seeds (and its results)");
    }
  }
  if (!config.seed_genes.empty()) {
    const toml::node& at = *written.seed_genes;
    for (const OptimizerSpec& o : config.optimizers) {
      if (!UsesGaOperators(o.kind)) {
        return p.At(at, "field 'seed_genes': optimizer " + std::string(OptimizerName(o.kind)) +
                            " takes no seed genes (only ga and ga-spine do)");
      }
    }
    for (const SeedGenes& seed : config.seed_genes) {
      if (std::find(config.morphologies.begin(), config.morphologies.end(), seed.morphology) ==
          config.morphologies.end()) {
        return p.At(at, "field 'seed_genes': morphology '" + seed.morphology + "' is not in 'morphologies'");
      }
      if (std::find(config.tasks.begin(), config.tasks.end(), seed.task) == config.tasks.end()) {
        return p.At(at, "field 'seed_genes': task '" + std::string(TaskName(seed.task)) + "' is not in 'tasks'");
      }
    }
  }
  if (config.robustness.scenarios > 0 && sim.spawn_jitter > 0) {
    return p.At(*written.spawn_jitter, "field 'simulation.spawn_jitter' cannot be combined with "
                                       "'robustness.scenarios' > 0; use 'perturbation.heading_degrees'");
  }
  return OkStatus();
}

}  // namespace

SimulationSettings DefaultSimulation(int defaults) {
  SimulationSettings s;  // version 1's values
  if (defaults >= 2) {
    s.weight_mass = 43.2;  // docs/simulation.md, "Calibration of the scene constants (pre-registered)"
    s.block_scale = 1;     // the same calibration
  }
  return s;
}

StatusOr<SweepConfig> ParseStoredSweepConfig(std::string_view text, std::string_view source) {
  return ParseSweepConfig(text, source, kDefaultsOfUnmarkedStoredText);
}

std::string WithDefaultsLine(const std::string& text, const SweepConfig& config) {
  if (config.defaults_written) return text;
  return "defaults = " + std::to_string(config.defaults) + "  # the defaults version this sweep was created with\n" +
         text;
}

StatusOr<SweepConfig> ParseSweepConfig(std::string_view text, std::string_view source, int absent_defaults) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    return Status::InvalidArgument(std::string(source) + ":" + std::to_string(e.source().begin.line) + ":" +
                         std::to_string(e.source().begin.column) + ": " + std::string(e.description()));
  }

  const Parser p(source);
  SweepConfig config;
  config.defaults = absent_defaults;
  // the defaults version first: every other field is read over its values
  if (const toml::node* d = root.get("defaults")) {
    int64_t v = 0;
    if (Status s = p.Int(*d, "defaults", int64_t{1}, int64_t{kDefaultsVersion}, v); !s.ok()) return s;
    config.defaults = static_cast<int>(v);
    config.defaults_written = true;
  }
  config.simulation = DefaultSimulation(config.defaults);
  WrittenFields written;
  for (auto&& [key, value] : root) {
    if (Status s = ReadTopLevelField(p, key.str(), value, config, written); !s.ok()) return s;
  }
  if (Status s = CheckWholeConfig(p, source, config, written); !s.ok()) return s;
  return config;
}

}  // namespace ercs
