// The Ledger on workers and trust: worker events, verification, quarantined
// workers and rewinds (db/ledger.h; shared internals in db/ledger_impl.h).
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

Status Ledger::RecordWorkerEvent(int64_t sweep_id, std::string_view kind, std::string_view detail) {
  const std::string k(kind);
  return impl_->Transaction("record " + k + " event",
                            [&]() -> Status { return impl_->AddEvent(sweep_id, std::nullopt, k.c_str(), detail); });
}

Status Ledger::RecordVerification(int64_t sweep_id, const VerificationRecord& v) {
  return impl_->Transaction("record verification of job " + std::to_string(v.job_id), [&]() -> Status {
    return impl_->Run(
        "INSERT INTO verifications (sweep_id, job_id, purpose, outcome, first_worker, first_fitness, workers, "
        "fitness, corrected, detail, at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
        [&](Binder& b) {
          b.Bind(1, sweep_id)
              .Bind(2, v.job_id)
              .Bind(3, std::string_view(v.purpose))
              .Bind(4, std::string_view(v.outcome))
              .Bind(5, std::string_view(v.first_worker))
              .Bind(6, v.first_fitness)
              .Bind(7, std::string_view(v.workers));
          if (v.fitness) {
            b.Bind(8, *v.fitness);
          } else {
            b.BindNull(8);
          }
          b.Bind(9, v.corrected ? 1 : 0).Bind(10, std::string_view(v.detail)).Bind(11, std::string_view(NowUtc()));
        });
  });
}

Status Ledger::ReplaceEvaluation(const EvaluationRecord& e) {
  return impl_->Transaction("replace the result of job " + std::to_string(e.job_id), [&]() -> Status {
    Status u = impl_->Run(
        "UPDATE evaluations SET fitness = ?, valid = ?, energy = ?, steps = ?, wall_s = ?, worker = ?, attempt = ?, "
        "invalid_reason = ?, committed_at = ?, physics_id = NULLIF(?, 0) WHERE job_id = ?",
        [&](Binder& b) {
          b.Bind(1, e.fitness)
              .Bind(2, e.valid ? 1 : 0)
              .Bind(3, e.energy)
              .Bind(4, e.steps)
              .Bind(5, e.wall_s)
              .Bind(6, std::string_view(e.worker))
              .Bind(7, e.attempt)
              .Bind(8, std::string_view(e.invalid_reason))
              .Bind(9, std::string_view(NowUtc()))
              .Bind(10, e.physics_id)
              .Bind(11, e.job_id);
        });
    if (!u.ok()) return u;
    if (sqlite3_changes(impl_->db.get()) != 1) {
      return Status::NotFound("job " + std::to_string(e.job_id) + " has no stored result to replace");
    }
    return OkStatus();
  });
}

Status Ledger::QuarantineWorker(int64_t sweep_id, std::string_view worker, std::string_view reason) {
  return impl_->Transaction("quarantine worker " + std::string(worker), [&]() -> Status {
    return impl_->Run("INSERT OR IGNORE INTO quarantined_workers (sweep_id, worker, reason, at) VALUES (?, ?, ?, ?)",
                      [&](Binder& b) {
                        b.Bind(1, sweep_id).Bind(2, worker).Bind(3, reason).Bind(4, std::string_view(NowUtc()));
                      });
  });
}

StatusOr<std::vector<std::string>> Ledger::QuarantinedWorkers(int64_t sweep_id) {
  std::vector<std::string> out;
  Status s = impl_->Read("read quarantined workers", [&] {
    return impl_->Query("SELECT worker FROM quarantined_workers WHERE sweep_id = ? ORDER BY worker",
                        [&](Binder& b) { b.Bind(1, sweep_id); }, [&](const Binder& r) { out.push_back(r.Text(0)); });
  });
  if (!s.ok()) return s;
  return out;
}

StatusOr<std::vector<VerificationRecord>> Ledger::Verifications(int64_t sweep_id) {
  std::vector<VerificationRecord> out;
  Status s = impl_->Read("read verifications", [&] {
    return impl_->Query(
        "SELECT job_id, purpose, outcome, first_worker, first_fitness, workers, fitness, corrected, detail "
        "FROM verifications WHERE sweep_id = ? ORDER BY id",
        [&](Binder& b) { b.Bind(1, sweep_id); },
        [&](const Binder& r) {
          VerificationRecord v;
          v.job_id = r.Int(0);
          v.purpose = r.Text(1);
          v.outcome = r.Text(2);
          v.first_worker = r.Text(3);
          v.first_fitness = r.Real(4);
          v.workers = r.Text(5);
          if (!r.IsNull(6)) v.fitness = r.Real(6);
          v.corrected = r.Int(7) != 0;
          v.detail = r.Text(8);
          out.push_back(std::move(v));
        });
  });
  if (!s.ok()) return s;
  return out;
}

StatusOr<RebreedRecord> Ledger::RewindExperiment(int64_t sweep_id, int experiment, int kept_through,
                                                 int64_t cause_job, std::string_view detail) {
  RebreedRecord r;
  r.experiment = experiment;
  r.kept_through = kept_through;
  r.cause_job = cause_job;
  r.detail = std::string(detail);
  // the jobs first needed after `kept_through`: no generation that stands refers to them
  constexpr const char* kDiscarded =
      "SELECT id FROM jobs WHERE sweep_id = ?1 AND experiment = ?2 AND generation > ?3 AND panel_id = 0";
  auto bind = [&](Binder& b) { b.Bind(1, sweep_id).Bind(2, experiment).Bind(3, kept_through); };
  Status s = impl_->Transaction(
      "rewind experiment " + std::to_string(experiment) + " to generation " + std::to_string(kept_through),
      [&]() -> Status {
        Status q = impl_->Query(kDiscarded, bind, [&](const Binder& row) { r.discarded_job_ids.push_back(row.Int(0)); });
        if (!q.ok()) return q;
        r.discarded_jobs = static_cast<int64_t>(r.discarded_job_ids.size());
        q = impl_->Query(std::string("SELECT COUNT(*) FROM evaluations WHERE job_id IN (") + kDiscarded + ")", bind,
                         [&](const Binder& row) { r.discarded_evaluations = row.Int(0); });
        if (!q.ok()) return q;
        q = impl_->Query(
            "SELECT COUNT(*) FROM generations WHERE sweep_id = ?1 AND experiment = ?2 AND generation > ?3", bind,
            [&](const Binder& row) { r.discarded_generations = row.Int(0); });
        if (!q.ok()) return q;
        const std::string in = std::string(" IN (") + kDiscarded + ")";
        for (const std::string& sql : {
                 std::string("DELETE FROM robust_fitness WHERE sweep_id = ?1 AND experiment = ?2 AND generation > ?3"),
                 std::string("DELETE FROM individuals WHERE sweep_id = ?1 AND experiment = ?2 AND generation > ?3"),
                 std::string("DELETE FROM generations WHERE sweep_id = ?1 AND experiment = ?2 AND generation > ?3"),
                 "DELETE FROM verifications WHERE job_id" + in,
                 "UPDATE events SET job_id = NULL WHERE job_id" + in,
                 "DELETE FROM evaluations WHERE job_id" + in,
                 std::string("DELETE FROM jobs WHERE sweep_id = ?1 AND experiment = ?2 AND generation > ?3 "
                             "AND panel_id = 0"),
                 std::string("UPDATE experiments SET generation = ?3, finished = 0 WHERE sweep_id = ?1 AND idx = ?2"),
             }) {
          if (Status d = impl_->Run(sql, bind); !d.ok()) return d;
        }
        return impl_->Run(
            "INSERT INTO rebreeds (sweep_id, experiment, kept_through, discarded_generations, discarded_jobs, "
            "discarded_evaluations, cause_job, detail, at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
            [&](Binder& b) {
              b.Bind(1, sweep_id)
                  .Bind(2, experiment)
                  .Bind(3, kept_through)
                  .Bind(4, r.discarded_generations)
                  .Bind(5, r.discarded_jobs)
                  .Bind(6, r.discarded_evaluations)
                  .Bind(7, cause_job)
                  .Bind(8, detail)
                  .Bind(9, std::string_view(NowUtc()));
            });
      });
  if (!s.ok()) return s;
  return r;
}

StatusOr<std::vector<RebreedRecord>> Ledger::Rebreeds(int64_t sweep_id) {
  std::vector<RebreedRecord> out;
  Status s = impl_->Read("read rebreeds", [&] {
    return impl_->Query(
        "SELECT experiment, kept_through, discarded_generations, discarded_jobs, discarded_evaluations, cause_job, "
        "detail FROM rebreeds WHERE sweep_id = ? ORDER BY id",
        [&](Binder& b) { b.Bind(1, sweep_id); },
        [&](const Binder& row) {
          RebreedRecord r;
          r.experiment = static_cast<int>(row.Int(0));
          r.kept_through = static_cast<int>(row.Int(1));
          r.discarded_generations = row.Int(2);
          r.discarded_jobs = row.Int(3);
          r.discarded_evaluations = row.Int(4);
          r.cause_job = row.Int(5);
          r.detail = row.Text(6);
          out.push_back(std::move(r));
        });
  });
  if (!s.ok()) return s;
  return out;
}

Status Ledger::RecordWorkers(int64_t sweep_id, const std::vector<WorkerRecord>& present) {
  const std::string now = NowUtc();
  return impl_->Transaction("record the workers", [&]() -> Status {
    for (const WorkerRecord& w : present) {
      // a name seen again after it left (a pid reused by a later run) joins again
      Status s = impl_->Run(
          "INSERT INTO workers (sweep_id, worker, own, state, threads, leases, results, joined_at, seen_at) "
          "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?8) ON CONFLICT (sweep_id, worker) DO UPDATE SET "
          "own = excluded.own, state = excluded.state, threads = excluded.threads, leases = excluded.leases, "
          "results = excluded.results, seen_at = excluded.seen_at, "
          "joined_at = CASE WHEN workers.left_at IS NULL THEN workers.joined_at ELSE excluded.joined_at END, "
          "left_at = NULL",
          [&](Binder& b) {
            b.Bind(1, sweep_id)
                .Bind(2, w.worker)
                .Bind(3, w.own ? 1 : 0)
                .Bind(4, w.state)
                .Bind(5, w.threads)
                .Bind(6, w.leases)
                .Bind(7, w.results)
                .Bind(8, now);
          });
      if (!s.ok()) return AsBadInput(s, "record worker " + w.worker);
    }
    // what was not seen now has gone (or belongs to an earlier run)
    return impl_->Run(
        "UPDATE workers SET state = 'left', leases = 0, left_at = seen_at "
        "WHERE sweep_id = ?1 AND left_at IS NULL AND (?3 OR seen_at <> ?2)",
        [&](Binder& b) { b.Bind(1, sweep_id).Bind(2, now).Bind(3, present.empty() ? 1 : 0); });
  });
}

StatusOr<std::vector<WorkerRecord>> Ledger::Workers(int64_t sweep_id) {
  std::vector<WorkerRecord> out;
  Status s = impl_->Read("read workers", [&] {
    return impl_->Query(
        "SELECT w.worker, w.own, w.state, w.threads, w.leases, w.results, w.joined_at, w.seen_at, w.left_at, "
        "q.worker IS NOT NULL FROM workers w "
        "LEFT JOIN quarantined_workers q ON q.sweep_id = w.sweep_id AND q.worker = w.worker "
        "WHERE w.sweep_id = ? ORDER BY w.joined_at, w.worker",
        [&](Binder& b) { b.Bind(1, sweep_id); },
        [&](const Binder& r) {
          WorkerRecord w;
          w.worker = r.Text(0);
          w.own = r.Int(1) != 0;
          w.state = r.Text(2);
          w.threads = static_cast<int>(r.Int(3));
          w.leases = static_cast<int>(r.Int(4));
          w.results = r.Int(5);
          w.joined_at = r.Text(6);
          w.seen_at = r.Text(7);
          if (!r.IsNull(8)) w.left_at = r.Text(8);
          w.quarantined = r.Int(9) != 0;
          out.push_back(std::move(w));
        });
  });
  if (!s.ok()) return s;
  return out;
}

}  // namespace ercs
