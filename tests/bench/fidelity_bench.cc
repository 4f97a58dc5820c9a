// ercs-bench-fidelity: how faithfully cheaper physics settings rank control
// strategies, against a fine reference (issue 14, "Fidelity of the physics rate").
//
// For each (instance, task) pair of the sample, N chromosomes are drawn as the
// GA draws its first generation (uniform in each gene's domain, seeded) and
// evaluated at the reference settings and at every variant. Reported per
// variant and pair: the Spearman rank correlation of the variant's fitnesses
// with the reference's (invalid evaluations score kInvalidFitness, the worst,
// as the GA sees them), the fraction of invalid evaluations and the CPU
// seconds per evaluation (per-thread CPU time; the settings of one chromosome
// run back to back on one thread, their order rotated from one chromosome to
// the next, so that a shared machine's drift hits all of them alike).
// Settings are changes to the defaults of SimulationSettings and WorldOptions
// (bench_settings.h), so the bench follows the defaults as they change.
// docs/fidelity-and-sensitivity.md gives the method, the options and the costs.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "common/fitness.h"
#include "common/findings.h"
#include "common/ga.h"
#include "common/rng.h"
#include "tests/bench/bench_settings.h"
#include "tests/worker/world_driver.h"

namespace ercs {
namespace {

using bench::Setting;

constexpr const char* kUsage = R"(usage: ercs-bench-fidelity [options]

Spearman rank correlation of fitness at cheaper physics settings against a fine
reference, on random chromosomes per (instance, task) pair.

  --n N              chromosomes per pair (default 200)
  --seed S           seed of the chromosomes (default 1)
  --pairs LIST       sample: "builtin" (default: the 12 built-ins once each,
                     instance i at task i mod 6), "all" (the 72 pairs), or
                     INSTANCE:TASK,... e.g. snake-0:level,insect-3:rough
  --reference SPEC   the reference (default "reference:hz=960,iters=50")
  --variant SPEC     a variant: a built-in name (--list) or NAME:key=value,...
                     (repeatable; default: the built-in default list)
  --list             print the built-in variants and exit
  --threads T        worker threads (default 2)
  --csv FILE         also write the per-pair and pooled rows as CSV
  --seconds S        shorten every simulation to S s (smoke tests only: the
                     numbers then say nothing about the study)
  --help             this text

SPEC keys (over the defaults of SimulationSettings and WorldOptions; "xF"
multiplies the default by F): hz iters control residual lazy margin erp split
mode torque density servo gain. See docs/fidelity-and-sensitivity.md.
)";

// name, spec, in the default list
struct Builtin {
  const char* name;
  const char* spec;
  bool in_default;
};
const std::vector<Builtin>& BuiltinVariants() {
  static const std::vector<Builtin> v = {
      {"default", "default", true},                 // today's 240/20, lazy rows
      {"120/20", "hz=120", true},                    // the default until 2026-12-17
      {"120/10", "hz=120,iters=10", true},
      {"120/15", "hz=120,iters=15", true},
      {"60/20", "hz=60", true},                      // one step per control tick at 60 Hz
      {"180/10", "hz=180,iters=10", true},
      {"240/10", "hz=240,iters=10", true},
      {"split-off", "split=0", true},                // Bullet's split impulse off
      {"2fric", "mode=warm+simd+2fric", true},       // two friction directions per contact
      {"no-warm", "mode=simd", true},                // warm starting off
      {"cache", "mode=warm+simd+cache", false},      // SOLVER_CACHE_FRIENDLY
      {"residual-1e-4", "residual=1e-4", false},     // stop iterating below this squared residual
      {"residual-1e-2", "residual=1e-2", false},
      {"margin-10", "margin=10", false},             // a wider limit-row margin
      {"eager", "lazy=0", false},                    // every limit row every step
      {"120/10-split-off", "hz=120,iters=10,split=0", false},
      {"120/10-2fric", "hz=120,iters=10,mode=warm+simd+2fric", false},
  };
  return v;
}

struct Pair {
  int instance;
  Task task;
};

StatusOr<std::vector<Pair>> ParsePairs(const std::string& text) {
  std::vector<Pair> pairs;
  const auto& names = testing::Builtins();
  if (text == "builtin") {
    for (int i = 0; i < testing::kNumBuiltins; ++i) pairs.push_back({i, static_cast<Task>(i % kNumTasks)});
    return pairs;
  }
  if (text == "all") {
    for (int i = 0; i < testing::kNumBuiltins; ++i)
      for (int t = 0; t < kNumTasks; ++t) pairs.push_back({i, static_cast<Task>(t)});
    return pairs;
  }
  for (const std::string& item : bench::SplitOn(text, ',')) {
    const size_t colon = item.find(':');
    const std::string name = item.substr(0, colon);
    auto it = std::find(names.begin(), names.end(), name);
    if (colon == std::string::npos || it == names.end())
      return Status::InvalidArgument("--pairs: '" + item + "' is not INSTANCE:TASK with a built-in instance (snake-0 .. insect-3)");
    StatusOr<Task> task = ParseTask(item.substr(colon + 1));
    if (!task.ok()) return Status::InvalidArgument("--pairs: '" + item + "': " + task.status().message());
    pairs.push_back({static_cast<int>(it - names.begin()), *task});
  }
  return pairs;
}

struct Options {
  int n = 200;
  uint64_t seed = 1;
  int threads = 2;
  std::string pairs = "builtin";
  std::string reference = "reference:hz=960,iters=50";
  std::vector<std::string> variants;
  std::string csv;
  double seconds = 0;
  bool list = false;
};

StatusOr<Options> ParseOptions(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") return Status::NotFound(kUsage);
    if (arg == "--list") {
      o.list = true;
      continue;
    }
    if (i + 1 >= argc) return Status::InvalidArgument(arg + ": missing value (or unknown option; see --help)");
    const std::string value = argv[++i];
    if (arg == "--n" || arg == "--threads" || arg == "--seed") {
      StatusOr<int> v = bench::ParsePositive(arg, value, arg == "--seed" ? 0 : 1);
      if (!v.ok()) return v.status();
      if (arg == "--n") o.n = *v;
      if (arg == "--threads") o.threads = *v;
      if (arg == "--seed") o.seed = static_cast<uint64_t>(*v);
      if (arg == "--n" && *v < 3) return Status::InvalidArgument("--n must be at least 3 (a rank correlation), got " + value);
    } else if (arg == "--pairs") {
      o.pairs = value;
    } else if (arg == "--reference") {
      o.reference = value;
    } else if (arg == "--variant") {
      o.variants.push_back(value);
    } else if (arg == "--csv") {
      o.csv = value;
    } else if (arg == "--seconds") {
      const std::optional<double> s = bench::ParseNumber(value);
      if (!s || *s <= 0) return Status::InvalidArgument("--seconds must be a positive number, got '" + value + "'");
      o.seconds = *s;
    } else {
      return Status::InvalidArgument(arg + ": unknown option (see --help)");
    }
  }
  return o;
}

// The base (the defaults, shortened by --seconds) and the settings to compare:
// the reference first, then the variants.
StatusOr<std::vector<Setting>> ResolveSettings(const Options& o) {
  Setting base;
  base.name = "default";
  base.spec = "default";
  if (o.seconds > 0) base.sim.locomotion_seconds = base.sim.rotation_seconds = o.seconds;
  std::vector<std::string> specs = {o.reference};
  if (o.variants.empty()) {
    for (const Builtin& b : BuiltinVariants())
      if (b.in_default) specs.push_back(std::string(b.name) + ":" + b.spec);
  }
  for (const std::string& v : o.variants) {
    auto it = std::find_if(BuiltinVariants().begin(), BuiltinVariants().end(),
                           [&](const Builtin& b) { return v == b.name; });
    specs.push_back(it != BuiltinVariants().end() ? std::string(it->name) + ":" + it->spec : v);
  }
  std::vector<Setting> out;
  for (size_t k = 0; k < specs.size(); ++k) {
    StatusOr<Setting> s = bench::ParseSetting(specs[k], base);
    if (!s.ok() && k > 0 && o.variants.empty()) {  // a built-in the defaults do not allow (e.g. 60/20)
      std::fprintf(stderr, "ercs-bench-fidelity: skipped %s\n", s.status().message().c_str());
      continue;
    }
    if (!s.ok()) return Status::InvalidArgument((k == 0 ? "--reference: " : "--variant: ") + s.status().message());
    out.push_back(*s);
  }
  return out;
}

struct Outcome {
  double fitness = kInvalidFitness;
  bool valid = false;
  double cpu_s = 0;
};

struct Row {  // one variant at one pair, or pooled
  std::string variant, pair;
  int n = 0;
  std::optional<double> rho;
  double invalid = 0, ref_invalid = 0, cpu = 0, ref_cpu = 0;
};

Row Summarise(const std::string& variant, const std::string& pair, const std::vector<Outcome>& ref,
              const std::vector<Outcome>& var) {
  Row r{variant, pair, static_cast<int>(ref.size()), std::nullopt, 0, 0, 0, 0};
  std::vector<double> x, y;
  for (size_t k = 0; k < ref.size(); ++k) {
    x.push_back(ref[k].fitness);
    y.push_back(var[k].fitness);
    r.invalid += !var[k].valid;
    r.ref_invalid += !ref[k].valid;
    r.cpu += var[k].cpu_s;
    r.ref_cpu += ref[k].cpu_s;
  }
  if (std::optional<Correlation> c = Spearman(x, y)) r.rho = c->r;
  const double n = static_cast<double>(ref.size());
  r.invalid /= n;
  r.ref_invalid /= n;
  r.cpu /= n;
  r.ref_cpu /= n;
  return r;
}

std::string Rho(const std::optional<double>& rho) {
  char buf[32];
  if (!rho) return "n/a";
  std::snprintf(buf, sizeof buf, "%.3f", *rho);
  return buf;
}

void PrintTables(const std::vector<Setting>& settings, const std::vector<std::string>& pair_names,
                 const std::vector<std::vector<Row>>& rows, const std::vector<Row>& pooled, FILE* csv) {
  std::printf("\n| variant | settings | mean rho | min rho | pairs rho >= 0.95 | invalid | ref invalid | CPU s/eval | ratio to default |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  double default_cpu = 0;
  for (size_t v = 1; v < settings.size(); ++v)
    if (settings[v].spec == "default") default_cpu = pooled[v - 1].cpu;
  for (size_t v = 1; v < settings.size(); ++v) {
    const Row& p = pooled[v - 1];
    int good = 0, defined = 0;
    std::optional<double> lo;
    for (const Row& r : rows[v - 1]) {
      if (!r.rho) continue;
      ++defined;
      good += *r.rho >= 0.95;
      lo = lo ? std::min(*lo, *r.rho) : *r.rho;
    }
    char ratio[32] = "-";
    if (default_cpu > 0) std::snprintf(ratio, sizeof ratio, "%.3f", p.cpu / default_cpu);
    std::printf("| %s | %s %s | %s | %s | %d/%d | %.1f%% | %.1f%% | %.4f | %s |\n", settings[v].name.c_str(),
                bench::Describe(settings[v]).c_str(), settings[v].spec.c_str(), Rho(p.rho).c_str(), Rho(lo).c_str(),
                good, defined, 100 * p.invalid, 100 * p.ref_invalid, p.cpu, ratio);
  }
  std::printf("\nReference %s (%s): %.4f CPU s/eval.\n", settings[0].name.c_str(), bench::Describe(settings[0]).c_str(),
              pooled.empty() ? 0.0 : pooled[0].ref_cpu);
  std::printf("\nSpearman rho per pair:\n\n| pair |");
  for (size_t v = 1; v < settings.size(); ++v) std::printf(" %s |", settings[v].name.c_str());
  std::printf("\n|---|");
  for (size_t v = 1; v < settings.size(); ++v) std::printf("---|");
  std::printf("\n");
  for (size_t p = 0; p < pair_names.size(); ++p) {
    std::printf("| %s |", pair_names[p].c_str());
    for (size_t v = 1; v < settings.size(); ++v) std::printf(" %s |", Rho(rows[v - 1][p].rho).c_str());
    std::printf("\n");
  }
  if (csv == nullptr) return;
  std::fprintf(csv, "variant,settings,spec,pair,n,rho,invalid_fraction,ref_invalid_fraction,cpu_s_per_eval,ref_cpu_s_per_eval\n");
  for (size_t v = 1; v < settings.size(); ++v) {
    std::vector<Row> all = rows[v - 1];
    all.push_back(pooled[v - 1]);
    for (const Row& r : all)
      std::fprintf(csv, "%s,%s,\"%s\",%s,%d,%s,%.6f,%.6f,%.6f,%.6f\n", r.variant.c_str(),
                   bench::Describe(settings[v]).c_str(), settings[v].spec.c_str(), r.pair.c_str(), r.n,
                   r.rho ? Rho(r.rho).c_str() : "", r.invalid, r.ref_invalid, r.cpu, r.ref_cpu);
  }
}

// outcome[setting][pair][chromosome]
using Outcomes = std::vector<std::vector<std::vector<Outcome>>>;

// Every chromosome of every pair at every setting, on o.threads threads.
Outcomes RunAll(const std::vector<Pair>& pairs, const std::vector<Setting>& settings, const Options& o) {
  const int P = static_cast<int>(pairs.size()), S = static_cast<int>(settings.size());
  std::vector<BodyPlan> plans;
  for (const std::string& name : testing::Builtins()) plans.push_back(testing::BuiltinPlan(name));
  // chromosomes as the GA's generation 0 draws them, one stream per pair
  std::vector<std::vector<Offspring>> genes(P);
  for (int p = 0; p < P; ++p) {
    Rng rng(MixSeed({o.seed, static_cast<uint64_t>(pairs[p].instance), static_cast<uint64_t>(pairs[p].task), 0x666964ULL}));
    GaSettings ga;
    ga.population = o.n;
    genes[p] = InitialPopulation(4 * static_cast<int>(plans[pairs[p].instance].spines.size()), ga, rng);
  }
  Outcomes out(S, std::vector<std::vector<Outcome>>(P, std::vector<Outcome>(o.n)));
  std::atomic<int> done{0};
  const auto start = std::chrono::steady_clock::now();
  std::fprintf(stderr, "ercs-bench-fidelity: %d pairs x %d chromosomes x %d settings on %d threads\n", P, o.n, S, o.threads);
  bench::ParallelFor(P * o.n, o.threads, [&](int item) {
    const int p = item % P, k = item / P;  // pairs interleaved: the costly ones spread over the run
    for (int j = 0; j < S; ++j) {
      const int s = (j + k + p) % S;  // rotated order
      EvaluationInput input;
      input.plan = &plans[pairs[p].instance];
      input.task = pairs[p].task;
      input.genes = genes[p][k].genes;
      input.seed = o.seed;
      input.simulation = settings[s].sim;
      input.world = settings[s].world;
      const double t0 = bench::ThreadCpuSeconds();
      const EvaluationResult r = Evaluate(input);
      out[s][p][k] = Outcome{r.fitness, r.valid, bench::ThreadCpuSeconds() - t0};
    }
    const int d = ++done;
    if (d % ((P * o.n + 19) / 20) == 0 || d == P * o.n) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::fprintf(stderr, "  %d/%d chromosomes, %.0f s, about %.0f s to go\n", d, P * o.n, el, el * (P * o.n - d) / d);
    }
  });
  return out;
}

// One variant's rows per pair (into `rows`) and its pooled row: the mean of
// the pairs' rho, invalid shares and CPU times averaged over the pairs.
Row SummariseVariant(const std::string& name, const std::vector<std::string>& pair_names,
                     const std::vector<std::vector<Outcome>>& ref, const std::vector<std::vector<Outcome>>& var,
                     std::vector<Row>& rows) {
  const double P = static_cast<double>(pair_names.size());
  Row pool{name, "pooled", 0, std::nullopt, 0, 0, 0, 0};
  double rho_sum = 0;
  int rho_n = 0;
  for (size_t p = 0; p < pair_names.size(); ++p) {
    Row r = Summarise(name, pair_names[p], ref[p], var[p]);
    if (r.rho) rho_sum += *r.rho, ++rho_n;
    pool.n += r.n;
    pool.invalid += r.invalid / P, pool.ref_invalid += r.ref_invalid / P;
    pool.cpu += r.cpu / P, pool.ref_cpu += r.ref_cpu / P;
    rows.push_back(r);
  }
  if (rho_n > 0) pool.rho = rho_sum / rho_n;
  return pool;
}

int Main(int argc, char** argv) {
  StatusOr<Options> parsed = ParseOptions(argc, argv);
  if (!parsed.ok()) {
    if (parsed.status().code() == StatusCode::kNotFound) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    std::fprintf(stderr, "ercs-bench-fidelity: %s\n", parsed.status().message().c_str());
    return 2;
  }
  const Options& o = *parsed;
  if (o.list) {
    for (const Builtin& b : BuiltinVariants()) std::printf("%-18s %-32s %s\n", b.name, b.spec, b.in_default ? "(default list)" : "");
    return 0;
  }
  StatusOr<std::vector<Pair>> pairs = ParsePairs(o.pairs);
  StatusOr<std::vector<Setting>> settings = pairs.ok() ? ResolveSettings(o) : pairs.status();
  if (!settings.ok()) {
    std::fprintf(stderr, "ercs-bench-fidelity: %s\n", settings.status().message().c_str());
    return 2;
  }
  FILE* csv = nullptr;
  if (!o.csv.empty() && (csv = std::fopen(o.csv.c_str(), "w")) == nullptr) {
    std::fprintf(stderr, "ercs-bench-fidelity: --csv: cannot write '%s'\n", o.csv.c_str());
    return 2;
  }
  const int P = static_cast<int>(pairs->size()), S = static_cast<int>(settings->size());
  std::vector<std::string> pair_names;
  for (const Pair& pr : *pairs) pair_names.push_back(testing::Builtins()[pr.instance] + ":" + std::string(TaskName(pr.task)));
  const Outcomes out = RunAll(*pairs, *settings, o);
  std::vector<std::vector<Row>> rows(S - 1);
  std::vector<Row> pooled;
  double cpu_total = 0;
  for (int s = 0; s < S; ++s)
    for (int p = 0; p < P; ++p)
      for (const Outcome& x : out[s][p]) cpu_total += x.cpu_s;
  for (int v = 1; v < S; ++v) pooled.push_back(SummariseVariant((*settings)[v].name, pair_names, out[0], out[v], rows[v - 1]));
  std::printf("ercs-bench-fidelity: %d pairs, %d chromosomes each, seed %llu; pooled rho = mean over pairs\n", P, o.n,
              static_cast<unsigned long long>(o.seed));
  PrintTables(*settings, pair_names, rows, pooled, csv);
  std::printf("\nCPU: %.1f core-s in all (%.1f core-min); at --n 200 on these pairs and settings about %.0f core-min.\n",
              cpu_total, cpu_total / 60, cpu_total / 60 * 200.0 / o.n);
  if (csv != nullptr && std::fclose(csv) != 0) {
    std::fprintf(stderr, "ercs-bench-fidelity: --csv: error writing '%s'\n", o.csv.c_str());
    return 1;
  }
  return 0;
}

}  // namespace
}  // namespace ercs

int main(int argc, char** argv) { return ercs::Main(argc, argv); }
