// ercs-bench-growth: how one evaluation's cost grows with the number of parts.
//
//   ercs-bench-growth [--parts=2,5,10,20,50,100,200] [--families=snake,starfish]
//                     [--task=level] [benchmark flags, e.g. --benchmark_repetitions=5]
//
// Generates a morphology text per (family, part count), parses it with the
// real language (ParseMorphology, so the limits apply) and runs Evaluate() at
// the production settings with the same four genes on every spine.
//
//   snake      one self-looping node, depth P-1 (the report's snakes); beyond
//              the depth limit (64) a chain of distinct nodes, which the
//              traversal follows to depth 2 * depth: the same straight body, at
//              most 2 * 64 + 1 = 129 parts
//   starfish   a tail carrying 4 limbs of a self-looping node (the report's
//              starfish with n = 4), depth d: 1 + 4d parts
//   wide       a tail carrying 16 limbs (the most edges a node may have):
//              1 + 16d parts, so limbs stay short and thick
//
// The part count actually built is the nearest the family allows; it is in
// the name and the `parts` counter. Times are CPU times of the evaluating
// thread (Evaluate is single-threaded; on a quiet machine wall time is the
// same, on a shared one CPU time is the steadier figure). Counters:
// us_per_step (CPU time per physics step, the cost that should grow with the
// parts), steps and valid
// (a body that explodes ends its evaluation early: read us_per_step, not the
// time per evaluation, for such rows). Part thickness shrinks by 0.85 per
// traversal depth, so very long snakes and limbs are thin and light.
// Benchmarks measure, they assert nothing.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <deque>
#include <iostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common/body_plan.h"
#include "common/genes.h"
#include "common/morphology.h"
#include "common/task.h"
#include "worker/evaluate.h"

namespace ercs {
namespace {

// The morphology text of `family` closest to `parts` parts; empty if unknown.
std::string FamilyText(const std::string& family, int parts) {
  std::ostringstream t;
  const std::string name = family + "-" + std::to_string(parts);
  t << "name  " << name << "\nroot  A\n";
  if (family == "snake") {
    const int links = std::max(1, parts - 1);
    if (links <= kMaxDepthLimit) {
      t << "depth " << links << "\nnode  A: A\n";
    } else {
      const int n = std::min(parts, 2 * kMaxDepthLimit + 1);
      t << "depth " << (n - 1 + 1) / 2 << "\n";
      for (int i = 0; i < n; ++i) {
        t << "node  " << (i == 0 ? std::string("A") : "N" + std::to_string(i)) << ":";
        if (i + 1 < n) t << " N" << i + 1;
        t << "\n";
      }
    }
  } else if (family == "starfish" || family == "wide") {
    const int limbs = family == "starfish" ? 4 : kMaxEdgesPerNode;
    const int depth = std::clamp((parts - 1 + limbs / 2) / limbs, 1, kMaxDepthLimit);
    t << "depth " << depth << "\nnode  A: B*" << limbs << "\nnode  B: B\n";
  } else {
    return "";
  }
  return t.str();
}

SimulationSettings Chosen() {
  SimulationSettings s;  // the production defaults: 240 Hz, 20 iterations
  return s;
}

void BM_Growth(benchmark::State& state, const BodyPlan& plan, Task task) {
  EvaluationInput input;
  input.plan = &plan;
  input.task = task;
  for (size_t s = 0; s < plan.spines.size(); ++s) input.genes.insert(input.genes.end(), {1, 0.25, 0.6, 0.5});
  input.simulation = Chosen();
  int64_t steps = 0, valid = 0;
  for (auto _ : state) {
    const EvaluationResult r = Evaluate(input);
    benchmark::DoNotOptimize(r.fitness);
    steps += r.steps;
    valid += r.valid;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["parts"] = static_cast<double>(plan.parts.size());
  state.counters["spines"] = static_cast<double>(plan.spines.size());
  state.counters["steps"] = static_cast<double>(steps) / n;
  state.counters["valid"] = static_cast<double>(valid) / n;
  state.counters["us_per_step"] = benchmark::Counter(
      static_cast<double>(steps) * 1e-6, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

std::vector<std::string> Split(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream s(list);
  for (std::string item; std::getline(s, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace
}  // namespace ercs

int main(int argc, char** argv) {
  std::string parts_list = "2,5,10,20,50,100,200", families_list = "snake,starfish", task_name = "level";
  // our flags first; the rest go to Google Benchmark
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--parts=", 0) == 0) {
      parts_list = a.substr(8);
    } else if (a.rfind("--families=", 0) == 0) {
      families_list = a.substr(11);
    } else if (a.rfind("--task=", 0) == 0) {
      task_name = a.substr(7);
    } else {
      rest.push_back(argv[i]);
    }
  }
  const ercs::StatusOr<ercs::Task> task = ercs::ParseTask(task_name);
  if (!task.ok()) {
    std::cerr << "ercs-bench-growth: --task: " << task.status().message() << "\n";
    return 2;
  }
  std::set<std::string> registered;
  static std::deque<ercs::BodyPlan> plans;  // registered benchmarks refer to them: stable addresses
  for (const std::string& family : ercs::Split(families_list)) {
    for (const std::string& p : ercs::Split(parts_list)) {
      const int parts = std::atoi(p.c_str());
      const std::string text = ercs::FamilyText(family, parts);
      if (text.empty()) {
        std::cerr << "ercs-bench-growth: unknown family '" << family << "' (snake, starfish, wide)\n";
        return 2;
      }
      auto graph = ercs::ParseMorphology(text, family + "-" + p);
      if (!graph.ok()) {
        std::cerr << "ercs-bench-growth: " << graph.status().message() << "\n";
        return 2;
      }
      auto plan = ercs::BuildBodyPlan(*graph);
      if (!plan.ok()) {
        std::cerr << "ercs-bench-growth: " << plan.status().message() << "\n";
        return 2;
      }
      const std::string name = "BM_Growth/" + family + "/" + std::to_string(plan->parts.size());
      if (!registered.insert(name).second) continue;  // two sizes rounded to the same body
      plans.push_back(std::move(plan).value());
      const ercs::BodyPlan& built = plans.back();
      benchmark::RegisterBenchmark(name.c_str(), ercs::BM_Growth, std::cref(built), *task)
          ->Unit(benchmark::kMillisecond);
    }
  }
  int rest_argc = static_cast<int>(rest.size());
  benchmark::Initialize(&rest_argc, rest.data());
  if (benchmark::ReportUnrecognizedArguments(rest_argc, rest.data())) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
