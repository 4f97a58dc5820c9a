// The Ledger read by reports and resume: sweeps, experiments, individuals,
// jobs, stats, bests, timelines and scenarios (db/ledger.h).
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "db/gene_blob.h"
#include "db/ledger.h"
#include "db/ledger_impl.h"

namespace ercs {

using namespace ledger_detail;

StatusOr<std::vector<SweepRecord>> Ledger::Sweeps() {
  std::vector<SweepRecord> out;
  Status s = impl_->Read("list sweeps", [&] {
    return impl_->Query(std::string("SELECT ") + kSweepColumns + " FROM sweeps ORDER BY id", [](Binder&) {},
                        [&](const Binder& r) { out.push_back(ReadSweep(r)); });
  });
  if (!s.ok()) return s;
  return out;
}

StatusOr<std::vector<ExperimentRecord>> Ledger::Experiments(int64_t sweep_id) {
  std::vector<ExperimentRecord> out;
  Status s = impl_->Read("list experiments of sweep " + std::to_string(sweep_id), [&] {
    return impl_->Query(
        "SELECT sweep_id, idx, morphology, morphology_text, task, replicate, gene_count, generation, finished, "
        "optimizer FROM experiments WHERE sweep_id = ? ORDER BY idx",
        [&](Binder& b) { b.Bind(1, sweep_id); },
        [&](const Binder& r) {
          ExperimentRecord e;
          e.sweep_id = r.Int(0);
          e.index = static_cast<int>(r.Int(1));
          e.morphology = r.Text(2);
          e.morphology_text = r.Text(3);
          e.task = static_cast<int>(r.Int(4));
          e.replicate = static_cast<int>(r.Int(5));
          e.gene_count = static_cast<int>(r.Int(6));
          e.generation = static_cast<int>(r.Int(7));
          e.finished = r.Int(8) != 0;
          e.optimizer = r.Text(9);
          out.push_back(std::move(e));
        });
  });
  if (!s.ok()) return s;
  return out;
}

StatusOr<std::vector<IndividualRecord>> Ledger::Individuals(int64_t sweep_id, int experiment, int generation) {
  std::vector<IndividualRecord> out;
  Status s = impl_->Read(
      "read generation " + std::to_string(generation) + " of experiment " + std::to_string(experiment), [&] {
        return impl_->Query(
            "SELECT i.generation, i.idx, j.genes, i.origin, i.parent_a, i.parent_b, i.job_id "
            "FROM individuals i JOIN jobs j ON j.id = i.job_id "
            "WHERE i.sweep_id = ? AND i.experiment = ? AND i.generation = ? ORDER BY i.idx",
            [&](Binder& b) { b.Bind(1, sweep_id).Bind(2, experiment).Bind(3, generation); },
            [&](const Binder& r) -> Status {
              IndividualRecord ind;
              ind.generation = static_cast<int>(r.Int(0));
              ind.index = static_cast<int>(r.Int(1));
              StatusOr<std::vector<double>> genes = DecodeGeneBlob(r.Blob(2));
              if (!genes.ok()) return CorruptGenes(genes.status(), "job " + std::to_string(r.Int(6)));
              ind.genes = std::move(*genes);
              ind.origin = static_cast<int>(r.Int(3));
              ind.parent_a = static_cast<int>(r.Int(4));
              ind.parent_b = static_cast<int>(r.Int(5));
              ind.job_id = r.Int(6);
              out.push_back(std::move(ind));
              return OkStatus();
            });
      });
  if (!s.ok()) return s;
  return out;
}

StatusOr<std::vector<JobRecord>> Ledger::Jobs(int64_t sweep_id, std::optional<JobState> state) {
  std::vector<JobRecord> out;
  constexpr const char* kColumns =
      "SELECT id, sweep_id, experiment, generation, genes, state, attempts, deaths, lease_worker, "
      "lease_expiry, failure, scenario, draw, panel_id, task, job_key FROM jobs ";
  const std::string sql = std::string(kColumns) +
                          (state ? "WHERE sweep_id = ? AND state = ? ORDER BY id" : "WHERE sweep_id = ? ORDER BY id");
  Status s = impl_->Read("list jobs of sweep " + std::to_string(sweep_id), [&] {
    return impl_->Query(
        sql,
        [&](Binder& b) {
          b.Bind(1, sweep_id);
          if (state) b.Bind(2, static_cast<int>(*state));
        },
        [&](const Binder& r) -> Status {
          JobRecord j;
          j.id = r.Int(0);
          j.sweep_id = r.Int(1);
          j.experiment = static_cast<int>(r.Int(2));
          j.generation = static_cast<int>(r.Int(3));
          StatusOr<std::vector<double>> genes = DecodeGeneBlob(r.Blob(4));
          if (!genes.ok()) return CorruptGenes(genes.status(), "job " + std::to_string(j.id));
          j.genes = std::move(*genes);
          j.state = static_cast<JobState>(r.Int(5));
          j.attempts = static_cast<int>(r.Int(6));
          j.deaths = static_cast<int>(r.Int(7));
          j.lease_worker = r.Text(8);
          j.lease_expiry = r.Real(9);
          j.failure = r.Text(10);
          j.scenario = static_cast<int>(r.Int(11));
          j.draw = static_cast<int>(r.Int(12));
          j.panel_id = r.Int(13);
          j.task = static_cast<int>(r.Int(14));
          if (!r.IsNull(15)) j.job_key = r.Text(15);
          out.push_back(std::move(j));
          return OkStatus();
        });
  });
  if (!s.ok()) return s;
  return out;
}

StatusOr<std::optional<EvaluationRecord>> Ledger::Evaluation(int64_t job_id) {
  std::optional<EvaluationRecord> out;
  Status s = impl_->Read("read evaluation of job " + std::to_string(job_id), [&] {
    return impl_->Query(
        "SELECT job_id, fitness, valid, energy, steps, wall_s, worker, attempt, invalid_reason "
        "FROM evaluations WHERE job_id = ?",
        [&](Binder& b) { b.Bind(1, job_id); },
        [&](const Binder& r) {
          out = EvaluationFromRow(r);
        });
  });
  if (!s.ok()) return s;
  return out;
}

StatusOr<LedgerStats> Ledger::Stats(int64_t sweep_id) {
  LedgerStats st;
  Status s = impl_->Read("read stats of sweep " + std::to_string(sweep_id), [&]() -> Status {
    Status q = impl_->Query(
        "SELECT COUNT(*), COUNT(*) - COUNT(DISTINCT job_id) FROM individuals WHERE sweep_id = ?",
        [&](Binder& b) { b.Bind(1, sweep_id); },
        [&](const Binder& r) {
          st.individuals = r.Int(0);
          st.results_reused = r.Int(1);
        });
    if (!q.ok()) return q;
    q = impl_->Query(
        "SELECT COUNT(*), COUNT(DISTINCT CASE WHEN v.attempt > 0 THEN v.worker END) "
        "FROM evaluations v JOIN jobs j ON j.id = v.job_id WHERE j.sweep_id = ?",
        [&](Binder& b) { b.Bind(1, sweep_id); },
        [&](const Binder& r) {
          st.evaluations = r.Int(0);
          st.result_workers = r.Int(1);
        });
    if (!q.ok()) return q;
    q = impl_->Query("SELECT state, COUNT(*) FROM jobs WHERE sweep_id = ? GROUP BY state",
                     [&](Binder& b) { b.Bind(1, sweep_id); },
                     [&](const Binder& r) {
                       switch (static_cast<JobState>(r.Int(0))) {
                         case JobState::kPending: st.pending = r.Int(1); break;
                         case JobState::kLeased: st.leased = r.Int(1); break;
                         case JobState::kDone: st.done = r.Int(1); break;
                         case JobState::kQuarantined: st.quarantined = r.Int(1); break;
                       }
                     });
    if (!q.ok()) return q;
    q = impl_->Query("SELECT kind, COUNT(*) FROM events WHERE sweep_id = ? GROUP BY kind",
                        [&](Binder& b) { b.Bind(1, sweep_id); },
                        [&](const Binder& r) {
                          const std::string kind = r.Text(0);
                          if (kind == "requeue") st.requeues = r.Int(1);
                          if (kind == "duplicate") st.duplicates = r.Int(1);
                          if (kind == "rejected") st.rejected = r.Int(1);
                          if (kind == "worker_drained") st.workers_drained = r.Int(1);
                          if (kind == "worker_barred") st.workers_barred = r.Int(1);
                          if (kind == "worker_refused") st.workers_refused = r.Int(1);
                          if (kind == "reused") st.reused_across_sweeps = r.Int(1);
                        });
    if (!q.ok()) return q;
    q = impl_->Query(
        "SELECT COALESCE(SUM(outcome = 'match'), 0), COALESCE(SUM(outcome IN ('mismatch', 'unresolved')), 0), "
        "COALESCE(SUM(outcome = 'unverified'), 0), COALESCE(SUM(outcome = 'rerun'), 0), "
        "COALESCE(SUM(corrected), 0), COALESCE(SUM(outcome = 'unresolved'), 0) FROM verifications WHERE sweep_id = ?",
        [&](Binder& b) { b.Bind(1, sweep_id); },
        [&](const Binder& r) {
          st.verified = r.Int(0);
          st.verification_mismatches = r.Int(1);
          st.unverified = r.Int(2);
          st.reruns = r.Int(3);
          st.results_corrected = r.Int(4);
          st.unresolved = r.Int(5);
        });
    if (!q.ok()) return q;
    q = impl_->Query("SELECT COUNT(*), COALESCE(SUM(left_at IS NULL), 0) FROM workers WHERE sweep_id = ?",
                     [&](Binder& b) { b.Bind(1, sweep_id); },
                     [&](const Binder& r) {
                       st.workers_seen = r.Int(0);
                       st.workers_connected = r.Int(1);
                     });
    if (!q.ok()) return q;
    q = impl_->Query("SELECT COUNT(*) FROM quarantined_workers WHERE sweep_id = ?",
                     [&](Binder& b) { b.Bind(1, sweep_id); },
                     [&](const Binder& r) { st.workers_quarantined = r.Int(0); });
    if (!q.ok()) return q;
    q = impl_->Query(
        "SELECT COUNT(*), COALESCE(SUM(discarded_generations), 0), COALESCE(SUM(discarded_evaluations), 0) "
        "FROM rebreeds WHERE sweep_id = ?",
        [&](Binder& b) { b.Bind(1, sweep_id); },
        [&](const Binder& r) {
          st.rebreeds = r.Int(0);
          st.rebred_generations = r.Int(1);
          st.discarded_evaluations = r.Int(2);
        });
    if (!q.ok()) return q;
    // releases are events of kind requeue or quarantine; their detail starts
    // with the broker's reason
    return impl_->Query(
        "SELECT COALESCE(SUM(detail LIKE 'lease deadline passed%'), 0), "
        "COALESCE(SUM(detail LIKE 'evaluation timed out%'), 0) FROM events "
        "WHERE sweep_id = ? AND kind IN ('requeue', 'quarantine')",
        [&](Binder& b) { b.Bind(1, sweep_id); },
        [&](const Binder& r) {
          st.lease_expiries = r.Int(0);
          st.timeouts = r.Int(1);
        });
  });
  if (!s.ok()) return s;
  return st;
}

// --- reports ---

// An individual's fitness: its job's evaluation, or with K > 0 scenarios
// (its job is a scenario job) the aggregate in robust_fitness.
#define kJoinFitness                                                                    \
  "LEFT JOIN evaluations v ON v.job_id = i.job_id "                                     \
  "LEFT JOIN robust_fitness a ON a.sweep_id = i.sweep_id AND a.experiment = i.experiment " \
  "AND a.generation = i.generation AND a.idx = i.idx "
#define kFitness "(CASE WHEN j.scenario < 0 THEN v.fitness ELSE a.fitness END)"
#define kValid "(CASE WHEN j.scenario < 0 THEN v.valid ELSE a.valid END)"

StatusOr<std::vector<GenerationStatsRecord>> Ledger::GenerationStats(int64_t sweep_id, int experiment) {
  std::vector<GenerationStatsRecord> out;
  Status s = impl_->Read("read generation stats of experiment " + std::to_string(experiment), [&] {
    return impl_->Query(
        "SELECT experiment, generation, individuals, evaluated, valid, best, mean, complete "
        "FROM v_generation_stats WHERE sweep_id = ? AND experiment = ? ORDER BY generation",
        [&](Binder& b) { b.Bind(1, sweep_id).Bind(2, experiment); },
        [&](const Binder& r) {
          GenerationStatsRecord g;
          g.experiment = static_cast<int>(r.Int(0));
          g.generation = static_cast<int>(r.Int(1));
          g.individuals = r.Int(2);
          g.evaluated = r.Int(3);
          g.valid = r.IsNull(4) ? 0 : r.Int(4);
          if (!r.IsNull(5)) g.best = r.Real(5);
          if (!r.IsNull(6)) g.mean = r.Real(6);
          g.complete = r.Int(7) != 0;
          out.push_back(g);
        });
  });
  if (!s.ok()) return s;
  return out;
}

StatusOr<std::vector<EvaluationCountRecord>> Ledger::EvaluationCounts(int64_t sweep_id) {
  std::vector<EvaluationCountRecord> out;
  Status s = impl_->Read("count evaluations of sweep " + std::to_string(sweep_id), [&] {
    return impl_->Query(
        "SELECT experiment, generation, COUNT(*) FROM jobs WHERE sweep_id = ? AND state = 2 "
        "GROUP BY experiment, generation ORDER BY experiment, generation",
        [&](Binder& b) { b.Bind(1, sweep_id); },
        [&](const Binder& r) {
          out.push_back({static_cast<int>(r.Int(0)), static_cast<int>(r.Int(1)), r.Int(2)});
        });
  });
  if (!s.ok()) return s;
  return out;
}

StatusOr<std::vector<GenerationStatsRecord>> Ledger::GenerationBests(int64_t sweep_id) {
  std::vector<GenerationStatsRecord> out;
  Status s = impl_->Read("read generation bests of sweep " + std::to_string(sweep_id), [&] {
    return impl_->Query(
        "SELECT i.experiment, i.generation, COUNT(*), MAX(CASE WHEN " kValid " = 1 THEN " kFitness " END) "
        "FROM individuals i JOIN jobs j ON j.id = i.job_id " kJoinFitness
        "WHERE i.sweep_id = ? AND " kFitness " IS NOT NULL GROUP BY i.experiment, i.generation "
        "ORDER BY i.experiment, i.generation",
        [&](Binder& b) { b.Bind(1, sweep_id); },
        [&](const Binder& r) {
          GenerationStatsRecord g;
          g.experiment = static_cast<int>(r.Int(0));
          g.generation = static_cast<int>(r.Int(1));
          g.evaluated = r.Int(2);
          if (!r.IsNull(3)) g.best = r.Real(3);
          out.push_back(g);
        });
  });
  if (!s.ok()) return s;
  return out;
}

StatusOr<std::vector<std::pair<std::string, int64_t>>> Ledger::EvaluationTimeline(int64_t sweep_id, int buckets) {
  std::vector<std::pair<std::string, int64_t>> out;
  Status s = impl_->Read("read the evaluation timeline of sweep " + std::to_string(sweep_id), [&] {
    return impl_->Query(
        "SELECT * FROM (SELECT substr(v.committed_at, 1, 18) || '0' AS t, COUNT(*) FROM evaluations v "
        "JOIN jobs j ON j.id = v.job_id WHERE j.sweep_id = ? GROUP BY t ORDER BY t DESC LIMIT ?) ORDER BY t",
        [&](Binder& b) {
          b.Bind(1, sweep_id);
          b.Bind(2, static_cast<int64_t>(buckets));
        },
        [&](const Binder& r) { out.emplace_back(r.Text(0), r.Int(1)); });
  });
  if (!s.ok()) return s;
  return out;
}

StatusOr<int64_t> Ledger::DataVersion() {
  int64_t v = 0;
  Status s = impl_->Query("PRAGMA data_version", [](Binder&) {}, [&](const Binder& r) { v = r.Int(0); });
  if (!s.ok()) return s;
  return v;
}

StatusOr<std::vector<BestRecord>> Ledger::BestPerExperiment(int64_t sweep_id) {
  std::vector<BestRecord> out;
  Status s = impl_->Read("read best individuals of sweep " + std::to_string(sweep_id), [&] {
    return impl_->Query(
        // v_best's order (fitness DESC, generation, index), one LIMIT 1 per
        // experiment instead of ranking every individual of the sweep
        // (an individual of K > 0 scenarios scores its robust_fitness aggregate)
        "SELECT e.idx, " kFitness ", " kValid ", j.genes, i.generation, i.idx "
        "FROM experiments e "
        "JOIN individuals i ON i.rowid = (SELECT i2.rowid FROM individuals i2 "
        "  JOIN jobs j2 ON j2.id = i2.job_id LEFT JOIN evaluations v2 ON v2.job_id = i2.job_id "
        "  LEFT JOIN robust_fitness a2 ON a2.sweep_id = i2.sweep_id AND a2.experiment = i2.experiment "
        "    AND a2.generation = i2.generation AND a2.idx = i2.idx "
        "  WHERE i2.sweep_id = e.sweep_id AND i2.experiment = e.idx "
        "    AND (CASE WHEN j2.scenario < 0 THEN v2.fitness ELSE a2.fitness END) IS NOT NULL "
        "  ORDER BY (CASE WHEN j2.scenario < 0 THEN v2.fitness ELSE a2.fitness END) DESC, i2.generation, i2.idx "
        "  LIMIT 1) "
        "JOIN jobs j ON j.id = i.job_id " kJoinFitness
        "WHERE e.sweep_id = ? ORDER BY e.idx",
        [&](Binder& b) { b.Bind(1, sweep_id); },
        [&](const Binder& r) -> Status {
          BestRecord rec;
          rec.experiment = static_cast<int>(r.Int(0));
          rec.fitness = r.Real(1);
          rec.valid = r.Int(2) != 0;
          StatusOr<std::vector<double>> genes = DecodeGeneBlob(r.Blob(3));
          if (!genes.ok()) return CorruptGenes(genes.status());
          rec.genes = std::move(*genes);
          rec.generation = static_cast<int>(r.Int(4));
          rec.index = static_cast<int>(r.Int(5));
          out.push_back(std::move(rec));
          return OkStatus();
        });
  });
  if (!s.ok()) return s;
  return out;
}

Status Ledger::ForEachEvaluatedIndividual(int64_t sweep_id,
                                          const std::function<Status(const EvaluatedIndividualRecord&)>& fn) {
  // The caller's own error comes back as it was, not prefixed by Read().
  Status inner;
  Status s = impl_->Read("read evaluated individuals of sweep " + std::to_string(sweep_id), [&] {
    return impl_->Query(
        "SELECT i.experiment, e.morphology, e.task, e.replicate, i.generation, i.idx, j.genes, " kFitness ", "
        kValid ", e.optimizer, j.scenario, i.job_id FROM individuals i "
        "JOIN experiments e ON e.sweep_id = i.sweep_id AND e.idx = i.experiment "
        "JOIN jobs j ON j.id = i.job_id " kJoinFitness
        "WHERE i.sweep_id = ? AND " kFitness " IS NOT NULL ORDER BY i.experiment, i.generation, i.idx",
        [&](Binder& b) { b.Bind(1, sweep_id); },
        [&](const Binder& r) -> Status {
          EvaluatedIndividualRecord rec;
          rec.experiment = static_cast<int>(r.Int(0));
          rec.morphology = r.Text(1);
          rec.task = static_cast<int>(r.Int(2));
          rec.replicate = static_cast<int>(r.Int(3));
          rec.generation = static_cast<int>(r.Int(4));
          rec.index = static_cast<int>(r.Int(5));
          StatusOr<std::vector<double>> genes = DecodeGeneBlob(r.Blob(6));
          if (!genes.ok()) return CorruptGenes(genes.status());
          rec.genes = std::move(*genes);
          rec.fitness = r.Real(7);
          rec.valid = r.Int(8) != 0;
          rec.optimizer = r.Text(9);
          rec.robust = r.Int(10) >= 0;
          rec.job_id = r.Int(11);
          inner = fn(rec);
          return inner;
        });
  });
  if (!inner.ok()) return inner;
  return s;
}

// --- scenarios and panels (schema v4) ---

Status Ledger::RecordRobustFitness(int64_t sweep_id, int experiment, int generation, int index, double fitness,
                                   bool valid, int scenarios) {
  return impl_->Transaction("record robust fitness of individual " + std::to_string(index), [&]() -> Status {
    return impl_->Run(
        "INSERT OR REPLACE INTO robust_fitness (sweep_id, experiment, generation, idx, fitness, valid, scenarios) "
        "VALUES (?, ?, ?, ?, ?, ?, ?)",
        [&](Binder& b) {
          b.Bind(1, sweep_id).Bind(2, experiment).Bind(3, generation).Bind(4, index).Bind(5, fitness);
          b.Bind(6, valid ? 1 : 0).Bind(7, scenarios);
        });
  });
}

StatusOr<std::vector<ScenarioResultRecord>> Ledger::ScenarioResults(int64_t sweep_id) {
  std::vector<ScenarioResultRecord> out;
  Status s = impl_->Read("read scenario results of sweep " + std::to_string(sweep_id), [&] {
    return impl_->Query(
        "SELECT j.experiment, j.draw, j.scenario, j.panel_id, j.task, j.genes, j.state, v.fitness, v.valid "
        "FROM jobs j LEFT JOIN evaluations v ON v.job_id = j.id "
        "WHERE j.sweep_id = ? AND (j.scenario >= 0 OR j.panel_id > 0) "
        "ORDER BY j.experiment, j.panel_id, j.draw, j.genes, j.task, j.scenario",
        [&](Binder& b) { b.Bind(1, sweep_id); },
        [&](const Binder& r) -> Status {
          ScenarioResultRecord rec;
          rec.experiment = static_cast<int>(r.Int(0));
          rec.draw = static_cast<int>(r.Int(1));
          rec.scenario = static_cast<int>(r.Int(2));
          rec.panel_id = r.Int(3);
          rec.task = static_cast<int>(r.Int(4));
          StatusOr<std::vector<double>> genes = DecodeGeneBlob(r.Blob(5));
          if (!genes.ok()) return CorruptGenes(genes.status());
          rec.genes = std::move(*genes);
          rec.state = static_cast<JobState>(r.Int(6));
          if (!r.IsNull(7)) rec.fitness = r.Real(7);
          rec.valid = !r.IsNull(8) && r.Int(8) != 0;
          out.push_back(std::move(rec));
          return OkStatus();
        });
  });
  if (!s.ok()) return s;
  return out;
}

}  // namespace ercs
