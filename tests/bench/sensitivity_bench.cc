// ercs-bench-sensitivity: do the study's headline findings survive the
// constants we invented? (issue 14, "Sensitivity").
//
// A shortened study in process: for every (instance, task) pair the report's
// GA (common/ga.h, seeded per experiment and generation as the master seeds
// it, with the elite cache: a chromosome the experiment already has is not
// evaluated again), once at the defaults and once per variant of one
// constant. The score of a pair is its best valid fitness, as in the study.
// Per variant and task it reports the Kendall tau-b of the types' mean
// normalised scores (eq. 4.1; the type ranking) against the default's, and
// the Spearman rho of the instances' scores against the default's. Noise
// baselines, the default rerun with other GA seeds, show how much of that is
// GA luck. Settings are changes to the defaults (bench_settings.h), so the
// bench follows them as they change. docs/fidelity-and-sensitivity.md.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/findings.h"
#include "common/fitness.h"
#include "common/ga.h"
#include "common/job_seed.h"
#include "common/rng.h"
#include "tests/bench/bench_settings.h"
#include "tests/worker/world_driver.h"

namespace ercs {
namespace {

using bench::Setting;

constexpr const char* kUsage = R"(usage: ercs-bench-sensitivity [options]

A shortened study per variant of one invented constant; the type ranking per
task (Kendall tau) and the instances' rank correlation (Spearman) against the
default's, beside noise baselines (the default with other GA seeds).

  --population P     GA population (default 12)
  --generations G    GA generations, the first included (default 3)
  --elitism E        elite copies (default round(2P/5), the report's 20 of 50)
  --seed S           GA seed of the default and the variants (default 2009,
                     the paper sweep's); noise baseline k uses S + k
  --noise-seeds K    noise baselines (default 1; 0 for none)
  --variant SPEC     a built-in name (--list) or NAME:key=value,... (repeatable;
                     default: every built-in). The constant a variant belongs
                     to is its name up to the last '-'.
  --list             print the built-in variants and exit
  --instances LIST   built-in instances, comma-separated (default: all 12)
  --tasks LIST       tasks, comma-separated (default: all 6)
  --threads T        worker threads (default 2)
  --csv FILE         also write one row per run and task as CSV
  --scores FILE      also write every experiment's best fitness as CSV
  --motionless FILE  also write, per run, a motionless snake-1's fitness (every
                     frequency gene 0) at level and weighted as CSV: the
                     report's floor (0.456), a calibration's gate
  --seconds S        shorten every simulation to S s (smoke tests only)
  --help             this text
)";

struct Builtin {
  const char* name;
  const char* spec;
};
const std::vector<Builtin>& BuiltinVariants() {
  static const std::vector<Builtin> v = {
      {"torque-x0.5", "torque=x0.5"},   {"torque-x2", "torque=x2"},     // SimulationSettings::torque_per_force
      {"density-x0.5", "density=x0.5"}, {"density-x2", "density=x2"},   // SimulationSettings::density
      {"servo-x0.5", "servo=x0.5"},     {"servo-x2", "servo=x2"},       // SimulationSettings::servo_speed
      {"control-30", "control=30"},     {"control-120", "control=120"}, // control_hz (physics_hz a multiple)
      {"iters-10", "iters=10"},         {"iters-40", "iters=40"},       // solver_iterations
      {"physics-120", "hz=120"},        {"physics-480", "hz=480"},      // physics_hz (240 the default)
  };
  return v;
}

struct Options {
  GaSettings ga;
  bool elitism_given = false;
  uint64_t seed = 2009;
  int noise_seeds = 1;
  std::vector<std::string> variants;
  std::vector<int> instances;
  std::vector<Task> tasks;
  int threads = 2;
  std::string csv;
  std::string scores;
  std::string motionless;
  double seconds = 0;
  bool list = false;
};

Status ParseList(const std::string& option, const std::string& value, Options& o) {
  const auto& names = testing::Builtins();
  for (const std::string& item : bench::SplitOn(value, ',')) {
    if (option == "--instances") {
      auto it = std::find(names.begin(), names.end(), item);
      if (it == names.end()) return Status::InvalidArgument("--instances: '" + item + "' is not a built-in (snake-0 .. insect-3)");
      o.instances.push_back(static_cast<int>(it - names.begin()));
    } else {
      StatusOr<Task> t = ParseTask(item);
      if (!t.ok()) return Status::InvalidArgument("--tasks: " + t.status().message());
      o.tasks.push_back(*t);
    }
  }
  return OkStatus();
}

StatusOr<Options> ParseOptions(int argc, char** argv) {
  Options o;
  o.ga.population = 12;
  o.ga.generations = 3;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") return Status::NotFound(kUsage);
    if (arg == "--list") {
      o.list = true;
      continue;
    }
    if (i + 1 >= argc) return Status::InvalidArgument(arg + ": missing value (or unknown option; see --help)");
    const std::string value = argv[++i];
    std::map<std::string, int*> ints = {{"--population", &o.ga.population}, {"--generations", &o.ga.generations},
                                        {"--elitism", &o.ga.elitism},       {"--noise-seeds", &o.noise_seeds},
                                        {"--threads", &o.threads}};
    if (auto it = ints.find(arg); it != ints.end()) {
      const int lo = arg == "--elitism" || arg == "--noise-seeds" ? 0 : arg == "--population" ? 2 : 1;
      StatusOr<int> v = bench::ParsePositive(arg, value, lo);
      if (!v.ok()) return v.status();
      *it->second = *v;
      o.elitism_given |= arg == "--elitism";
    } else if (arg == "--seed") {
      StatusOr<int> v = bench::ParsePositive(arg, value, 0);
      if (!v.ok()) return v.status();
      o.seed = static_cast<uint64_t>(*v);
    } else if (arg == "--variant") {
      o.variants.push_back(value);
    } else if (arg == "--instances" || arg == "--tasks") {
      if (Status s = ParseList(arg, value, o); !s.ok()) return s;
    } else if (arg == "--csv") {
      o.csv = value;
    } else if (arg == "--scores") {
      o.scores = value;
    } else if (arg == "--motionless") {
      o.motionless = value;
    } else if (arg == "--seconds") {
      const std::optional<double> s = bench::ParseNumber(value);
      if (!s || *s <= 0) return Status::InvalidArgument("--seconds must be a positive number, got '" + value + "'");
      o.seconds = *s;
    } else {
      return Status::InvalidArgument(arg + ": unknown option (see --help)");
    }
  }
  if (!o.elitism_given) o.ga.elitism = static_cast<int>(std::lround(0.4 * o.ga.population));
  if (o.ga.elitism > o.ga.population)
    return Status::InvalidArgument("--elitism (" + std::to_string(o.ga.elitism) + ") must not exceed --population (" +
                                   std::to_string(o.ga.population) + ")");
  if (o.instances.empty())
    for (int i = 0; i < testing::kNumBuiltins; ++i) o.instances.push_back(i);
  if (o.tasks.empty())
    for (int t = 0; t < kNumTasks; ++t) o.tasks.push_back(static_cast<Task>(t));
  if (o.instances.size() < 2) return Status::InvalidArgument("--instances: at least 2 are needed for a rank correlation");
  return o;
}

// One study: a setting and a GA seed.
struct Run {
  Setting setting;
  uint64_t seed = 0;
  std::string constant;  // "default", "noise" or the variant's constant
};

StatusOr<std::vector<Run>> ResolveRuns(const Options& o) {
  Setting base;
  base.name = "default";
  base.spec = "default";
  if (o.seconds > 0) base.sim.locomotion_seconds = base.sim.rotation_seconds = o.seconds;
  std::vector<Run> runs = {{base, o.seed, "default"}};
  for (int k = 1; k <= o.noise_seeds; ++k) {
    Setting s = base;
    s.name = "noise-" + std::to_string(k);
    runs.push_back({s, o.seed + static_cast<uint64_t>(k), "noise"});
  }
  std::vector<std::string> specs;
  if (o.variants.empty())
    for (const Builtin& b : BuiltinVariants()) specs.push_back(std::string(b.name) + ":" + b.spec);
  for (const std::string& v : o.variants) {
    auto it = std::find_if(BuiltinVariants().begin(), BuiltinVariants().end(),
                           [&](const Builtin& b) { return v == b.name; });
    specs.push_back(it != BuiltinVariants().end() ? std::string(it->name) + ":" + it->spec : v);
  }
  for (const std::string& spec : specs) {
    StatusOr<Setting> s = bench::ParseSetting(spec, base);
    if (!s.ok() && o.variants.empty()) {  // a built-in the defaults do not allow
      std::fprintf(stderr, "ercs-bench-sensitivity: skipped %s\n", s.status().message().c_str());
      continue;
    }
    if (!s.ok()) return Status::InvalidArgument("--variant: " + s.status().message());
    const size_t dash = s->name.rfind('-');
    runs.push_back({*s, o.seed, dash == std::string::npos || dash == 0 ? s->name : s->name.substr(0, dash)});
  }
  return runs;
}

struct ExperimentResult {
  std::optional<double> best;  // best valid fitness
  double best_max_frequency = 0;  // the best genome's largest frequency gene
  int evaluations = 0;
  int invalid = 0;  // evaluations that ended invalid (an exploded body)
  double cpu_s = 0;
};

// The report's GA on one pair, seeded as the master seeds experiment `index`.
ExperimentResult RunExperiment(const BodyPlan& plan, Task task, int index, const Run& run, const GaSettings& ga) {
  ExperimentResult out;
  std::map<std::vector<double>, Individual> cache;  // the elite cache: genes -> result
  std::vector<Individual> previous;
  const int gene_count = 4 * static_cast<int>(plan.spines.size());
  for (int g = 0; g < ga.generations; ++g) {
    Rng rng(MixSeed({run.seed, static_cast<uint64_t>(index), static_cast<uint64_t>(g)}));
    const std::vector<Offspring> offspring =
        g == 0 ? InitialPopulation(gene_count, ga, rng) : NextGeneration(previous, ga, rng);
    std::vector<Individual> current;
    for (const Offspring& child : offspring) {
      auto it = cache.find(child.genes);
      if (it == cache.end()) {
        EvaluationInput input;
        input.plan = &plan;
        input.task = task;
        input.genes = child.genes;
        input.seed = JobSeed(run.seed, index, g);
        input.simulation = run.setting.sim;
        input.world = run.setting.world;
        const double t0 = bench::ThreadCpuSeconds();
        const EvaluationResult r = Evaluate(input);
        out.cpu_s += bench::ThreadCpuSeconds() - t0;
        ++out.evaluations;
        out.invalid += r.valid ? 0 : 1;
        it = cache.emplace(child.genes, Individual{child.genes, r.fitness, r.valid}).first;
      }
      current.push_back(it->second);
    }
    previous = std::move(current);
  }
  for (const auto& [genes, ind] : cache) {
    if (ind.valid && (!out.best || ind.fitness > *out.best)) {
      out.best = ind.fitness;
      out.best_max_frequency = 0;
      for (size_t g = 0; g < genes.size(); g += 4) out.best_max_frequency = std::max(out.best_max_frequency, genes[g]);
    }
  }
  return out;
}

// scores[instance][task position] of one run
using Scores = std::vector<std::vector<std::optional<double>>>;

struct Comparison {
  std::vector<std::optional<double>> tau;  // per task position, then "all"
  std::vector<std::optional<double>> rho;  // per task position
  std::vector<std::vector<double>> type_means;  // [task position or all][type]
};

// Mean normalised score per type, per task position and over all tasks.
std::vector<std::vector<double>> TypeMeans(const Scores& s, const std::vector<int>& type_of, int num_types) {
  const size_t T = s.empty() ? 0 : s[0].size();
  std::vector<std::vector<double>> sum(T + 1, std::vector<double>(num_types, 0)), n = sum;
  for (size_t t = 0; t < T; ++t) {
    std::vector<std::optional<double>> column;
    for (const auto& row : s) column.push_back(row[t]);
    const std::vector<std::optional<double>> norm = NormaliseScores(column);
    for (size_t i = 0; i < norm.size(); ++i) {
      if (!norm[i]) continue;
      for (size_t slot : {t, T}) {
        sum[slot][type_of[i]] += *norm[i];
        n[slot][type_of[i]] += 1;
      }
    }
  }
  for (size_t t = 0; t <= T; ++t)
    for (int k = 0; k < num_types; ++k) sum[t][k] = n[t][k] > 0 ? sum[t][k] / n[t][k] : 0;
  return sum;
}

Comparison Compare(const Scores& ref, const Scores& run, const std::vector<int>& type_of, int num_types) {
  Comparison c;
  const std::vector<std::vector<double>> a = TypeMeans(ref, type_of, num_types);
  c.type_means = TypeMeans(run, type_of, num_types);
  for (size_t t = 0; t < a.size(); ++t) c.tau.push_back(num_types >= 2 ? KendallTau(a[t], c.type_means[t]) : std::nullopt);
  for (size_t t = 0; t + 1 < a.size(); ++t) {
    std::vector<double> x, y;
    for (size_t i = 0; i < ref.size(); ++i) {
      if (ref[i][t] && run[i][t]) {
        x.push_back(*ref[i][t]);
        y.push_back(*run[i][t]);
      }
    }
    std::optional<Correlation> r = Spearman(x, y);
    c.rho.push_back(r ? std::optional<double>(r->r) : std::nullopt);
  }
  return c;
}

std::string Num(const std::optional<double>& v, const char* format = "%.2f") {
  if (!v) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof buf, format, *v);
  return buf;
}

struct Study {
  std::vector<Run> runs;
  std::vector<std::string> task_names;  // per task position, then "all"
  std::vector<std::string> types;
  std::vector<Comparison> cmp;  // per run, against run 0
  std::vector<int> evaluations;
  std::vector<double> cpu_s;
};

void PrintTable(const Study& st, const char* title, bool tau) {
  std::printf("\n%s\n\n| run | settings |", title);
  const size_t T = st.task_names.size() - (tau ? 0 : 1);
  for (size_t t = 0; t < T; ++t) std::printf(" %s |", st.task_names[t].c_str());
  std::printf("\n|---|---|");
  for (size_t t = 0; t < T; ++t) std::printf("---|");
  std::printf("\n");
  for (size_t r = 1; r < st.runs.size(); ++r) {
    std::printf("| %s | %s %s |", st.runs[r].setting.name.c_str(), bench::Describe(st.runs[r].setting).c_str(),
                st.runs[r].setting.spec.c_str());
    for (size_t t = 0; t < T; ++t) std::printf(" %s |", Num(tau ? st.cmp[r].tau[t] : st.cmp[r].rho[t]).c_str());
    std::printf("\n");
  }
}

// Per constant, the tasks where a variant's tau or rho falls below every
// noise baseline's (below 1 when there is none).
void PrintDependence(const Study& st) {
  const size_t T = st.task_names.size();
  auto worst = [&](const std::string& constant, size_t t, bool tau) {
    std::optional<double> w;
    for (size_t r = 1; r < st.runs.size(); ++r) {
      if (st.runs[r].constant != constant) continue;
      const std::optional<double> v = tau ? st.cmp[r].tau[t] : st.cmp[r].rho[t];
      if (v) w = w ? std::min(*w, *v) : *v;
    }
    return w;
  };
  std::vector<std::string> constants;
  for (size_t r = 1; r < st.runs.size(); ++r)
    if (st.runs[r].constant != "noise" &&
        std::find(constants.begin(), constants.end(), st.runs[r].constant) == constants.end())
      constants.push_back(st.runs[r].constant);
  std::printf("\nWhich constants the findings depend on (worst variant below the worst noise baseline;\n"
              "without a baseline, below 1):\n\n");
  std::vector<std::string> robust;
  for (const std::string& c : constants) {
    std::string types, instances;
    for (size_t t = 0; t < T; ++t) {
      for (bool tau : {true, false}) {
        if (!tau && t + 1 == T) continue;
        const std::optional<double> w = worst(c, t, tau), noise = worst("noise", t, tau);
        const double bar = noise ? *noise : 1.0;
        if (w && *w < bar - 1e-9)
          (tau ? types : instances) += " " + st.task_names[t] + " (" + Num(w) + " vs " + Num(bar) + ")";
      }
    }
    if (types.empty() && instances.empty()) {
      robust.push_back(c);
      continue;
    }
    std::printf("- **%s**: type ranking at%s; instance ranks at%s\n", c.c_str(), types.empty() ? " none" : types.c_str(),
                instances.empty() ? " none" : instances.c_str());
  }
  std::printf("- within the noise everywhere:");
  for (const std::string& c : robust) std::printf(" %s", c.c_str());
  std::printf("%s\n", robust.empty() ? " none" : "");
}

void PrintStudy(const Study& st, const Options& o, FILE* csv) {
  std::printf("ercs-bench-sensitivity: %zu instances x %zu tasks, population %d, %d generations, elitism %d, seed %llu\n",
              o.instances.size(), o.tasks.size(), o.ga.population, o.ga.generations, o.ga.elitism,
              static_cast<unsigned long long>(o.seed));
  std::printf("\nThe default's mean normalised score per type (eq. 4.1):\n\n| type |");
  for (const std::string& t : st.task_names) std::printf(" %s |", t.c_str());
  std::printf("\n|---|");
  for (size_t t = 0; t < st.task_names.size(); ++t) std::printf("---|");
  std::printf("\n");
  for (size_t k = 0; k < st.types.size(); ++k) {
    std::printf("| %s |", st.types[k].c_str());
    for (size_t t = 0; t < st.task_names.size(); ++t) std::printf(" %.2f |", st.cmp[0].type_means[t][k]);
    std::printf("\n");
  }
  PrintTable(st, "Kendall tau-b of the type ranking against the default's (1: same order; 1/3: one swap):", true);
  PrintTable(st, "Spearman rho of the instances' scores against the default's:", false);
  PrintDependence(st);
  std::printf("\n| run | evaluations | CPU s | CPU s/eval |\n|---|---|---|---|\n");
  double total = 0;
  for (size_t r = 0; r < st.runs.size(); ++r) {
    total += st.cpu_s[r];
    std::printf("| %s | %d | %.1f | %.4f |\n", st.runs[r].setting.name.c_str(), st.evaluations[r], st.cpu_s[r],
                st.evaluations[r] > 0 ? st.cpu_s[r] / st.evaluations[r] : 0.0);
  }
  std::printf("\nCPU: %.1f core-s in all (%.1f core-min).\n", total, total / 60);
  if (csv == nullptr) return;
  std::fprintf(csv, "run,constant,settings,spec,seed,task,tau,rho,type_means,evaluations,cpu_s\n");
  for (size_t r = 0; r < st.runs.size(); ++r) {
    for (size_t t = 0; t < st.task_names.size(); ++t) {
      std::string means;
      for (size_t k = 0; k < st.types.size(); ++k)
        means += (k ? ";" : "") + st.types[k] + "=" + Num(st.cmp[r].type_means[t][k], "%.6f");
      const std::optional<double> rho = t < st.cmp[r].rho.size() ? st.cmp[r].rho[t] : std::nullopt;
      std::fprintf(csv, "%s,%s,%s,\"%s\",%llu,%s,%s,%s,%s,%d,%.3f\n", st.runs[r].setting.name.c_str(),
                   st.runs[r].constant.c_str(), bench::Describe(st.runs[r].setting).c_str(),
                   st.runs[r].setting.spec.c_str(), static_cast<unsigned long long>(st.runs[r].seed),
                   st.task_names[t].c_str(), st.cmp[r].tau[t] ? Num(st.cmp[r].tau[t], "%.6f").c_str() : "",
                   rho ? Num(rho, "%.6f").c_str() : "", means.c_str(), st.evaluations[r], st.cpu_s[r]);
    }
  }
}

// results[run][instance][task]
using Results = std::vector<std::vector<std::vector<ExperimentResult>>>;

// Every run's experiments on o.threads threads, the costliest first so that
// the threads end together.
Results RunStudies(const std::vector<Run>& runs, const Options& o) {
  std::vector<BodyPlan> plans;
  for (const std::string& name : testing::Builtins()) plans.push_back(testing::BuiltinPlan(name));
  const int R = static_cast<int>(runs.size()), I = static_cast<int>(o.instances.size()),
            T = static_cast<int>(o.tasks.size());
  std::vector<std::array<int, 3>> items;  // (run, instance, task)
  for (int r = 0; r < R; ++r)
    for (int i = 0; i < I; ++i)
      for (int t = 0; t < T; ++t) items.push_back({r, i, t});
  auto cost = [&](const std::array<int, 3>& it) {
    const Setting& s = runs[it[0]].setting;
    return plans[o.instances[it[1]]].parts.size() * s.sim.physics_hz * (10.0 + s.sim.solver_iterations) *
           (o.tasks[it[2]] == Task::kRotation ? s.sim.rotation_seconds : s.sim.locomotion_seconds);
  };
  std::stable_sort(items.begin(), items.end(), [&](const auto& a, const auto& b) { return cost(a) > cost(b); });
  Results results(R, std::vector<std::vector<ExperimentResult>>(I, std::vector<ExperimentResult>(T)));
  std::atomic<int> done{0};
  const auto start = std::chrono::steady_clock::now();
  std::fprintf(stderr, "ercs-bench-sensitivity: %d runs x %d experiments on %d threads\n", R, I * T, o.threads);
  bench::ParallelFor(static_cast<int>(items.size()), o.threads, [&](int k) {
    const auto [r, i, t] = items[k];
    const int index = o.instances[i] * kNumTasks + static_cast<int>(o.tasks[t]);  // the paper sweep's numbering
    results[r][i][t] = RunExperiment(plans[o.instances[i]], o.tasks[t], index, runs[r], o.ga);
    const int d = ++done, n = static_cast<int>(items.size());
    if (d % ((n + 19) / 20) == 0 || d == n) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::fprintf(stderr, "  %d/%d experiments, %.0f s\n", d, n, el);
    }
  });
  return results;
}

// The comparisons of every run against run 0.
Study Analyse(const std::vector<Run>& runs, const Options& o, const Results& results) {
  Study st;
  st.runs = runs;
  std::vector<Scores> scores;
  for (const auto& run : results) {
    Scores s;
    int evaluations = 0;
    double cpu = 0;
    for (const auto& row : run) {
      s.emplace_back();
      for (const ExperimentResult& e : row) {
        s.back().push_back(e.best);
        evaluations += e.evaluations;
        cpu += e.cpu_s;
      }
    }
    scores.push_back(std::move(s));
    st.evaluations.push_back(evaluations);
    st.cpu_s.push_back(cpu);
  }
  std::vector<int> type_of;
  for (int i : o.instances) {
    const std::string type = MorphologyType(testing::Builtins()[i]);
    auto it = std::find(st.types.begin(), st.types.end(), type);
    if (it == st.types.end()) it = st.types.insert(st.types.end(), type);
    type_of.push_back(static_cast<int>(it - st.types.begin()));
  }
  for (Task t : o.tasks) st.task_names.emplace_back(TaskName(t));
  st.task_names.push_back("all");
  for (const Scores& s : scores) st.cmp.push_back(Compare(scores[0], s, type_of, static_cast<int>(st.types.size())));
  return st;
}

Status WriteScores(const std::string& path, const std::vector<Run>& runs, const Options& o, const Results& results) {
  FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return Status::IOError("--scores: cannot write '" + path + "'");
  std::fprintf(f, "run,seed,experiment,instance,task,best,evaluations,invalid,best_max_frequency,cpu_s\n");
  for (size_t r = 0; r < runs.size(); ++r)
    for (size_t i = 0; i < o.instances.size(); ++i)
      for (size_t t = 0; t < o.tasks.size(); ++t) {
        const ExperimentResult& e = results[r][i][t];
        std::fprintf(f, "%s,%llu,%d,%s,%s,%s,%d,%d,%.6g,%.4f\n", runs[r].setting.name.c_str(),
                     static_cast<unsigned long long>(runs[r].seed), o.instances[i] * kNumTasks + int(o.tasks[t]),
                     testing::Builtins()[o.instances[i]].c_str(), std::string(TaskName(o.tasks[t])).c_str(),
                     e.best ? Num(e.best, "%.17g").c_str() : "", e.evaluations, e.invalid, e.best_max_frequency,
                     e.cpu_s);
      }
  if (std::fclose(f) != 0) return Status::IOError("--scores: error writing '" + path + "'");
  return OkStatus();
}

// A motionless snake-1 (frequency genes 0, the others mid-range) per run at
// level and weighted, under each run's settings.
Status WriteMotionless(const std::string& path, const std::vector<Run>& runs) {
  FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return Status::IOError("--motionless: cannot write '" + path + "'");
  const BodyPlan plan = testing::BuiltinPlan("snake-1");
  std::vector<double> genes;
  for (size_t k = 0; k < plan.spines.size(); ++k) genes.insert(genes.end(), {0, 0.5, 0.5, 0.5});
  std::fprintf(f, "run,task,fitness,valid\n");
  for (const Run& run : runs) {
    if (run.seed != runs[0].seed) continue;  // noise baselines share the default's settings
    for (Task task : {Task::kLevel, Task::kWeighted}) {
      EvaluationInput input;
      input.plan = &plan;
      input.task = task;
      input.genes = genes;
      input.simulation = run.setting.sim;
      input.world = run.setting.world;
      const EvaluationResult r = Evaluate(input);
      std::fprintf(f, "%s,%s,%.17g,%d\n", run.setting.name.c_str(), std::string(TaskName(task)).c_str(), r.fitness,
                   r.valid ? 1 : 0);
    }
  }
  if (std::fclose(f) != 0) return Status::IOError("--motionless: error writing '" + path + "'");
  return OkStatus();
}

int Main(int argc, char** argv) {
  StatusOr<Options> parsed = ParseOptions(argc, argv);
  if (!parsed.ok() && parsed.status().code() == StatusCode::kNotFound) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  StatusOr<std::vector<Run>> runs = parsed.ok() ? ResolveRuns(*parsed) : StatusOr<std::vector<Run>>(parsed.status());
  if (!runs.ok()) {
    std::fprintf(stderr, "ercs-bench-sensitivity: %s\n", runs.status().message().c_str());
    return 2;
  }
  const Options& o = *parsed;
  if (o.list) {
    for (const Builtin& b : BuiltinVariants()) std::printf("%-14s %s\n", b.name, b.spec);
    return 0;
  }
  FILE* csv = nullptr;
  if (!o.csv.empty() && (csv = std::fopen(o.csv.c_str(), "w")) == nullptr) {
    std::fprintf(stderr, "ercs-bench-sensitivity: --csv: cannot write '%s'\n", o.csv.c_str());
    return 2;
  }
  const Results results = RunStudies(*runs, o);
  PrintStudy(Analyse(*runs, o, results), o, csv);
  if (csv != nullptr && std::fclose(csv) != 0) {
    std::fprintf(stderr, "ercs-bench-sensitivity: --csv: error writing '%s'\n", o.csv.c_str());
    return 1;
  }
  if (!o.scores.empty()) {
    if (Status s = WriteScores(o.scores, *runs, o, results); !s.ok()) {
      std::fprintf(stderr, "ercs-bench-sensitivity: %s\n", s.message().c_str());
      return 1;
    }
  }
  if (!o.motionless.empty()) {
    if (Status s = WriteMotionless(o.motionless, *runs); !s.ok()) {
      std::fprintf(stderr, "ercs-bench-sensitivity: %s\n", s.message().c_str());
      return 1;
    }
  }
  return 0;
}

}  // namespace
}  // namespace ercs

int main(int argc, char** argv) { return ercs::Main(argc, argv); }
