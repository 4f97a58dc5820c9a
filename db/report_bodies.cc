// The report's body-search section (issue 30): when the reported sweep is an
// outer generation of a body search (the ledger's `bodies` rows name it),
// every outer generation up to it: its bodies' raw scores and traits, the
// champion's lineage back to generation 0, and the traits of generation 0
// against this one. One search has no replicates; the finding with
// intervals over searches is tests/bench/body_finding.sh's.
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include "common/body_genome.h"
#include "common/morphology.h"
#include "common/task.h"
#include "db/report_internal.h"

namespace ercs::report {
namespace {

// A body's mean over replicates of its experiments' best, per task, in the
// sweep `name`; empty when the sweep is missing.
StatusOr<std::map<std::string, std::map<int, double>>> RawScores(Ledger& ledger, const std::string& name) {
  std::map<std::string, std::map<int, double>> out;
  auto sweep = ledger.FindSweep(name);
  if (!sweep.ok()) return sweep.status();
  if (!sweep->has_value()) return out;
  auto experiments = ledger.Experiments((**sweep).id);
  if (!experiments.ok()) return experiments.status();
  auto best = ledger.BestPerExperiment((**sweep).id);
  if (!best.ok()) return best.status();
  std::map<int, const BestRecord*> best_of;
  for (const BestRecord& b : *best) best_of[b.experiment] = &b;
  std::map<std::string, std::map<int, std::pair<double, int>>> sums;
  for (const ExperimentRecord& e : *experiments) {
    auto it = best_of.find(e.index);
    if (it == best_of.end() || !it->second->valid) continue;
    auto& [sum, n] = sums[e.morphology][e.task];
    sum += it->second->fitness;
    ++n;
  }
  for (const auto& [body, tasks] : sums) {
    for (const auto& [task, sn] : tasks) out[body][task] = sn.first / sn.second;
  }
  return out;
}

double Mean(const std::vector<double>& v) {
  return v.empty() ? std::nan("") : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

}  // namespace

Status LoadBodySearch(Ledger& ledger, Model& m) {
  auto all = ledger.Bodies("");
  if (!all.ok()) return all.status();
  const BodyRecord* here = nullptr;
  for (const BodyRecord& b : *all) {
    if (b.sweep == m.sweep.name) here = &b;
  }
  if (here == nullptr) return OkStatus();
  BodySearchModel& s = m.body_search;
  s.present = true;
  s.search = here->search;
  s.generation = here->generation;
  for (const BodyRecord& b : *all) {
    if (b.search != s.search || b.generation > s.generation) continue;
    BodySearchModel::Body body;
    body.record = b;
    auto graph = ParseMorphology(b.text, b.body);
    if (!graph.ok()) return Status::Corruption("ledger: body " + b.body + ": " + graph.status().message());
    auto traits = MeasureBody(*graph);
    if (!traits.ok()) return Status::Corruption("ledger: body " + b.body + ": " + traits.status().message());
    body.parts = traits->parts;
    body.spines = traits->spines;
    body.symmetry = traits->symmetry;
    s.bodies.push_back(std::move(body));
  }
  for (int g = 0; g <= s.generation; ++g) {
    std::string name;
    for (const BodySearchModel::Body& b : s.bodies) {
      if (b.record.generation == g) name = b.record.sweep;
    }
    auto raw = RawScores(ledger, name);
    if (!raw.ok()) return raw.status();
    for (BodySearchModel::Body& b : s.bodies) {
      if (b.record.generation != g) continue;
      auto it = raw->find(b.record.body);
      if (it != raw->end()) b.raw = it->second;
    }
  }
  return OkStatus();
}

BodySearchAnalysis AnalyseBodySearch(const Model& m) {
  BodySearchAnalysis a;
  const BodySearchModel& s = m.body_search;
  if (!s.present) return a;
  a.present = true;
  a.generations.file = "body_generations.csv";
  a.generations.header = {"generation", "bodies", "new_bodies"};
  for (int t : m.tasks) {
    const std::string task(TaskName(static_cast<Task>(t)));
    a.generations.header.push_back("best_" + task);
    a.generations.header.push_back("mean_" + task);
  }
  for (const char* h : {"mean_parts", "mean_spines", "mean_symmetry", "fittest"}) a.generations.header.push_back(h);
  a.bodies.file = "bodies.csv";
  a.bodies.header = {"generation", "index", "body", "parent_a", "parent_b", "operators", "parts", "spines",
                     "symmetry", "fitness"};
  for (int t : m.tasks) a.bodies.header.push_back("score_" + std::string(TaskName(static_cast<Task>(t))));

  std::map<int, std::vector<const BodySearchModel::Body*>> by_gen;
  for (const BodySearchModel::Body& b : s.bodies) by_gen[b.record.generation].push_back(&b);
  auto fittest = [](const std::vector<const BodySearchModel::Body*>& gen) {
    const BodySearchModel::Body* best = nullptr;
    for (const BodySearchModel::Body* b : gen) {
      if (b->record.fitness && (best == nullptr || *b->record.fitness > *best->record.fitness)) best = b;
    }
    return best;
  };
  for (const auto& [g, gen] : by_gen) {
    std::vector<Value> row = {Value::Int(g), Value::Int(static_cast<int64_t>(gen.size())),
                              Value::Int(std::count_if(gen.begin(), gen.end(), [](const auto* b) {
                                return b->record.operators != "elite";
                              }))};
    for (int t : m.tasks) {
      std::vector<double> scores;
      for (const auto* b : gen) {
        auto it = b->raw.find(t);
        if (it != b->raw.end()) scores.push_back(it->second);
      }
      row.push_back(Value::Num(scores.empty() ? std::nullopt
                                              : std::optional<double>(*std::max_element(scores.begin(), scores.end()))));
      row.push_back(Value::Num(scores.empty() ? std::nullopt : std::optional<double>(Mean(scores))));
    }
    std::vector<double> parts, spines, symmetry;
    for (const auto* b : gen) {
      parts.push_back(b->parts);
      spines.push_back(b->spines);
      symmetry.push_back(b->symmetry);
    }
    row.push_back(Value::Num(Mean(parts)));
    row.push_back(Value::Num(Mean(spines)));
    row.push_back(Value::Num(Mean(symmetry), "%.3f"));
    const BodySearchModel::Body* f = fittest(gen);
    row.push_back(Value::Text(f == nullptr ? "" : f->record.body));
    a.generations.rows.push_back(std::move(row));
    if (g == 0) a.traits_first = {Mean(parts), Mean(spines), Mean(symmetry)};
    if (g == s.generation) a.traits_last = {Mean(parts), Mean(spines), Mean(symmetry)};
    for (const auto* b : gen) {
      std::vector<Value> r = {Value::Int(g), Value::Int(b->record.index), Value::Text(b->record.body),
                              Value::Int(b->record.parent_a), Value::Int(b->record.parent_b),
                              Value::Text(b->record.operators), Value::Int(b->parts), Value::Int(b->spines),
                              Value::Num(b->symmetry, "%.3f"), Value::Num(b->record.fitness)};
      for (int t : m.tasks) {
        auto it = b->raw.find(t);
        r.push_back(Value::Num(it == b->raw.end() ? std::nullopt : std::optional<double>(it->second)));
      }
      a.bodies.rows.push_back(std::move(r));
    }
  }
  // the champion: this generation's fittest, and its first parents back to generation 0
  const BodySearchModel::Body* at = by_gen.count(s.generation) ? fittest(by_gen.at(s.generation)) : nullptr;
  if (at != nullptr) a.champion = at->record.body;
  while (at != nullptr) {
    std::string step = "generation " + std::to_string(at->record.generation) + " #" +
                       std::to_string(at->record.index) + " " + at->record.body + " (" + at->record.operators + ")";
    a.lineage.push_back(std::move(step));
    if (at->record.generation == 0 || at->record.parent_a < 0) break;
    const BodySearchModel::Body* parent = nullptr;
    for (const auto* b : by_gen[at->record.generation - 1]) {
      if (b->record.index == at->record.parent_a) parent = b;
    }
    at = parent;
  }
  return a;
}

std::string BodySearchSection(const Model& m, const BodySearchAnalysis& a) {
  if (!a.present) return "";
  const BodySearchModel& s = m.body_search;
  std::string out = "<h2 id=\"body-search\">The body search</h2>\n";
  auto p = [&](const std::string& html) { out += "<p>" + html + "</p>\n"; };
  p("This sweep is outer generation " + std::to_string(s.generation) + " of the body search <b>" + Html(s.search) +
    "</b> (docs/usage.md, \"Evolving the bodies\"): each outer generation is a sweep of the ledger, " +
    Html(s.search) + ".g0 .. " + Html(m.sweep.name) +
    ", whose bodies' controllers were searched by the sweep's own optimizer and budget. A body's fitness is its "
    "mean best per task over replicates, divided by the generation's largest, averaged over the tasks; its score "
    "per task (columns <code>best_</code>/<code>mean_</code>) is the raw mean best, in the task's unit.");
  out += TableHtml(a.generations, "Per outer generation: bodies (new: not elites), the best and mean raw score per "
                                  "task over its bodies, their mean parts, spines and mirror symmetry, and the "
                                  "fittest body.");
  if (!a.champion.empty()) {
    std::string chain;
    for (const std::string& step : a.lineage) chain += "<li>" + Html(step) + "</li>\n";
    p("The champion (the fittest body of generation " + std::to_string(s.generation) + "): <b>" + Html(a.champion) +
      "</b>; its gait is in the experiments table below (<a href=\"#gaits\">Experiments and their best gaits</a>), "
      "its .ercs file from <code>ercs-query body " + Html(a.champion) +
      "</code>. Its first parents back to generation 0:");
    out += "<ol>\n" + chain + "</ol>\n";
  }
  char traits[512];
  std::snprintf(traits, sizeof traits,
                "The report's question (&sect;5.2), for this one search: generation 0 has mean parts %.3g, spines "
                "%.3g, mirror symmetry %.3f; generation %d has %.3g, %.3g, %.3f.",
                a.traits_first[0], a.traits_first[1], a.traits_first[2], s.generation, a.traits_last[0],
                a.traits_last[1], a.traits_last[2]);
  p(std::string(traits) +
    " One search has no replicates and its champion's score is one noisy inner search: intervals over several "
    "searches, and the champions run again with fresh replicates against the best hand-drawn body, are "
    "<code>tests/bench/body_finding.sh</code>'s (docs/study.md, \"Evolved bodies\").");
  out += TableHtml(a.bodies, "Every body of the search up to this generation: lineage, traits, fitness and raw score "
                             "per task.");
  return out;
}

}  // namespace ercs::report
