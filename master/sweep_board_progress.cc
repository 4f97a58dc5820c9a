// SweepBoard's progress line: how far the sweep is, its rate and its ETA
// (sweep_board.h).
#include <algorithm>
#include <cstdio>
#include <vector>

#include <spdlog/spdlog.h>

#include "common/optimizer.h"
#include "master/sweep_board.h"

namespace ercs {
namespace {

std::string Label(const ExperimentRecord& e) { return e.morphology + "/" + std::to_string(e.replicate); }

// "level 11.95 (snake-1/0), rotation 89.93 (snake-0/0)"; "-" before any
std::string BestText(const std::vector<SweepProgress::TaskBest>& best) {
  std::string out;
  for (const SweepProgress::TaskBest& b : best) {
    char num[32];
    std::snprintf(num, sizeof num, "%.4g", b.fitness);
    out += (out.empty() ? "" : ", ") + b.task + " " + num + " (" + b.experiment + ")";
  }
  return out.empty() ? "-" : out;
}

}  // namespace

SweepProgress SweepBoard::Progress() const {
  SweepProgress p;
  p.experiments = static_cast<int>(experiments_.size());
  p.experiments_done = experiments_done_;
  p.evaluations = evaluations_;
  p.reused = reused_;
  p.jobs_total = static_cast<int64_t>(jobs_.size());
  p.jobs_done = jobs_resolved_;
  // generations' worth of the budget used, so that CMA-ES (other
  // population sizes) reads on the same scale as the GA
  const GaSettings& ga = sweep_.config.ga;
  double gen = 0;
  std::vector<ExperimentWork> work;
  work.reserve(experiments_.size());
  for (const ExperimentState& e : experiments_) {
    const double g = e.finished ? ga.generations : static_cast<double>(e.individuals_before) / ga.population;
    const std::optional<OptimizerKind> kind = ParseOptimizerName(e.record.optimizer);
    const int carried = kind && UsesGaOperators(*kind) ? ga.elitism : 0;
    gen += g;
    work.push_back({ExpectedEvaluations(g, ga.population, carried),
                    ExpectedEvaluations(ga.generations, ga.population, carried), e.wall_s, e.results});
  }
  p.mean_generation = experiments_.empty() ? 0 : gen / experiments_.size();
  p.work_fraction = CostWeightedFraction(work);
  // the sweep's tasks in its order; a task's best over its experiments
  std::vector<int> slot(kNumTasks, -1);
  for (Task t : sweep_.config.tasks) {
    if (slot[static_cast<int>(t)] >= 0) continue;
    slot[static_cast<int>(t)] = static_cast<int>(p.best.size());
    p.best.push_back({std::string(TaskName(t)), 0, ""});
  }
  for (const auto& [id, j] : jobs_) {
    if (j.state != JobState::kDone || !j.valid) continue;
    const ExperimentRecord& e = experiments_[j.experiment].record;
    if (e.task < 0 || e.task >= kNumTasks || slot[e.task] < 0) continue;
    SweepProgress::TaskBest& b = p.best[slot[e.task]];
    if (b.experiment.empty() || j.fitness > b.fitness) {
      b.fitness = j.fitness;
      b.experiment = Label(e);
    }
  }
  std::erase_if(p.best, [](const SweepProgress::TaskBest& b) { return b.experiment.empty(); });
  return p;
}

double ExpectedEvaluations(double generations, int population, int carried) {
  const int fresh = std::max(0, population - carried);
  return population * std::clamp(generations, 0.0, 1.0) + fresh * std::max(0.0, generations - 1);
}

double CostWeightedFraction(const std::vector<ExperimentWork>& work) {
  // mean wall time per result; 0: none known
  auto cost_of = [](const ExperimentWork& w) { return w.results > 0 ? w.wall_s / static_cast<double>(w.results) : 0; };
  double known = 0;
  int with_cost = 0;
  for (const ExperimentWork& w : work) {
    if (const double c = cost_of(w); c > 0) {
      known += c;
      ++with_cost;
    }
  }
  const double fallback = with_cost > 0 ? known / with_cost : 1.0;
  double done = 0, total = 0;
  for (const ExperimentWork& w : work) {
    const double c = cost_of(w) > 0 ? cost_of(w) : fallback;
    done += c * w.done;
    total += c * w.total;
  }
  return total > 0 ? done / total : 1.0;
}

std::optional<double> RemainingSeconds(double elapsed, double start_fraction, double fraction) {
  const double done_here = fraction - start_fraction;
  if (done_here < 0.01 || elapsed <= 1) return std::nullopt;
  return elapsed * std::max(0.0, 1 - fraction) / done_here;
}

void SweepBoard::Tick(double now) {
  if (started_ < 0) started_ = now;
  if (now - last_progress_ < 2.0) return;
  last_progress_ = now;
  const SweepProgress p = Progress();
  // the ETA's window opens at the first line, and again after a stretch of
  // reuse alone: results taken from other sweeps cost nothing, so it
  // extrapolates from the work after them. Reuse interleaved with
  // evaluation (a sweep with one arm reused, as the optimizer comparison's
  // ga arm) keeps the window: its mix is what the rest will be.
  if (eta_reused_ < 0 || (p.reused != eta_reused_ && p.evaluations == eta_evaluations_)) {
    eta_started_ = now;
    start_fraction_ = p.work_fraction;
  }
  eta_reused_ = p.reused;
  eta_evaluations_ = p.evaluations;
  const double elapsed = now - started_;
  const double rate = elapsed > 0 ? p.evaluations / elapsed : 0;
  std::string eta = "?";
  if (std::optional<double> remaining = RemainingSeconds(now - eta_started_, start_fraction_, p.work_fraction)) {
    const int s = static_cast<int>(*remaining);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%dm%02ds", s / 60, s % 60);
    eta = buf;
  }
  // the workers: usable of connected, and why the others are not
  std::string unusable;
  for (const auto& [n, what] : {std::pair{barred_, "barred"}, {drained_, "drained"},
                                {static_cast<int>(quarantined_.size()), "quarantined this sweep"}}) {
    if (n > 0) unusable += (unusable.empty() ? " (" : ", ") + std::to_string(n) + " " + what;
  }
  if (!unusable.empty()) unusable += ")";
  spdlog::info("experiments {}/{} done | generation {:.1f}/{} | {:.1f} evals/s | ETA {} | {} usable worker(s) of {} "
               "connected{} | best {}",
               p.experiments_done, p.experiments, p.mean_generation, sweep_.config.ga.generations, rate, eta,
               present_.size(), connected_, unusable, BestText(p.best));
}

}  // namespace ercs
