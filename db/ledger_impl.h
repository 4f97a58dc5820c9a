// Internal to db/: the Ledger's connection, its statement cache and the
// helpers the ledger's source files share (ledger.cc: opening, sweeps,
// generations, jobs and batches; ledger_trust.cc: workers, verification,
// quarantine and rewinds; ledger_read.cc: what reports and resume read;
// ledger_extras.cc: physics, reuse keys, panels and bodies). Not included
// outside db/.
#pragma once

#include <sqlite3.h>

#include <cstdio>
#include <ctime>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/os/unique_fd.h"
#include "db/gene_blob.h"
#include "db/ledger.h"
#include "db/sqlite_handle.h"

namespace ercs {
namespace ledger_detail {

using sqlite::Binder;

using sqlite::Binder;

inline std::string NowUtc() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  tm t{};
  gmtime_r(&ts.tv_sec, &t);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03ldZ", t.tm_year + 1900, t.tm_mon + 1,
                t.tm_mday, t.tm_hour, t.tm_min, t.tm_sec, ts.tv_nsec / 1000000);
  return buf;
}

inline SweepRecord ReadSweep(const Binder& b) {
  SweepRecord s;
  s.id = b.Int(0);
  s.name = b.Text(1);
  s.seed = static_cast<uint64_t>(b.Int(2));
  s.config_text = b.Text(3);
  s.config_hash = b.Text(4);
  s.ercs_version = b.Text(5);
  s.git_revision = b.Text(6);
  s.bullet_version = b.Text(7);
  s.created_at = b.Text(8);
  s.finished = b.Int(9) != 0;
  return s;
}

inline constexpr const char* kSweepColumns =
    "id, name, seed, config_text, config_hash, ercs_version, git_revision, bullet_version, "
    "created_at, finished";

// A failed insert of rows the caller gave: a constraint (a duplicate index, a
// bad reference) is bad input; a full disk or a lock stays what it is.
inline Status AsBadInput(const Status& s, const std::string& context) {
  if (s.IsIOError() || s.IsBusy() || s.IsCorruption()) return s.WithContext(context);
  return Status::InvalidArgument(context + ": " + s.message());
}

// A stored gene blob that does not decode: the row is damaged.
inline Status CorruptGenes(const Status& s, const std::string& context = "") {
  return Status::Corruption(context.empty() ? s.message() : context + ": " + s.message());
}

// Columns 0-8 of a row: job_id, fitness, valid, energy, steps, wall_s,
// worker, attempt, invalid_reason (in that order).
inline EvaluationRecord EvaluationFromRow(const Binder& r) {
  EvaluationRecord e;
  e.job_id = r.Int(0);
  e.fitness = r.Real(1);
  e.valid = r.Int(2) != 0;
  e.energy = r.Real(3);
  e.steps = r.Int(4);
  e.wall_s = r.Real(5);
  e.worker = r.Text(6);
  e.attempt = static_cast<int>(r.Int(7));
  e.invalid_reason = r.Text(8);
  return e;
}

}  // namespace ledger_detail

using ledger_detail::Binder;

struct Ledger::Impl {
  std::string path;
  OpenMode mode = OpenMode::kReadOnly;
  UniqueFd lock;  // held for the Ledger's lifetime (kMaster)
  // Declared after `lock`, so the connection closes before the lock is dropped;
  // statements are finalized before the connection closes.
  sqlite::Connection db;
  std::map<std::string, sqlite::StatementPtr, std::less<>> statements;
  // BeginBatch..CommitBatch: one open transaction; the first failure in it
  bool batch_open = false;
  Status batch_error;

  // The plain SQLite error, to be prefixed with the operation by Transaction().
  Status LastError() const {
    return Status::FromCode(sqlite::CodeOf(sqlite3_extended_errcode(db.get())), sqlite3_errmsg(db.get()));
  }

  // A cached prepared statement, bound through the returned Binder.
  StatusOr<sqlite3_stmt*> Prepare(std::string_view sql) {
    auto it = statements.find(sql);
    if (it != statements.end()) return it->second.get();
    sqlite3_stmt* raw = nullptr;
    if (sqlite3_prepare_v3(db.get(), sql.data(), static_cast<int>(sql.size()), SQLITE_PREPARE_PERSISTENT,
                           &raw, nullptr) != SQLITE_OK) {
      return LastError();
    }
    sqlite3_stmt* stmt = raw;
    statements.emplace(std::string(sql), sqlite::StatementPtr(raw));
    return stmt;
  }

  // Runs `sql` with `bind`, expecting no rows back.
  template <typename BindFn>
  Status Run(std::string_view sql, BindFn&& bind) {
    StatusOr<sqlite3_stmt*> stmt = Prepare(sql);
    if (!stmt.ok()) return stmt.status();
    Binder b(*stmt);
    bind(b);
    int rc = b.Step();
    if (rc != SQLITE_DONE && rc != SQLITE_ROW) return LastError();
    return OkStatus();
  }
  Status Run(std::string_view sql) {
    return Run(sql, [](Binder&) {});
  }

  // Runs `sql` with `bind` and calls `row` for each result row; `row` may
  // return a Status to stop early.
  template <typename BindFn, typename RowFn>
  Status Query(std::string_view sql, BindFn&& bind, RowFn&& row) {
    StatusOr<sqlite3_stmt*> stmt = Prepare(sql);
    if (!stmt.ok()) return stmt.status();
    Binder b(*stmt);
    bind(b);
    for (;;) {
      int rc = b.Step();
      if (rc == SQLITE_DONE) return OkStatus();
      if (rc != SQLITE_ROW) return LastError();
      if constexpr (std::is_same_v<decltype(row(b)), Status>) {
        if (Status s = row(b); !s.ok()) return s;
      } else {
        row(b);
      }
    }
  }

  // One-row integer query; `missing` when there is no row.
  template <typename BindFn>
  StatusOr<std::optional<int64_t>> QueryInt(std::string_view sql, BindFn&& bind) {
    std::optional<int64_t> value;
    Status s = Query(sql, bind, [&](const Binder& r) {
      if (!value) value = r.IsNull(0) ? 0 : r.Int(0);
    });
    if (!s.ok()) return s;
    return value;
  }

  // Every mutating call runs here: BEGIN IMMEDIATE, body, COMMIT; on any
  // failure the transaction is rolled back and the error names `op`.
  Status Transaction(const std::string& op, const std::function<Status()>& body) {
    if (mode != OpenMode::kMaster) return Status::Internal(op + ": ledger " + path + " is open read-only");
    if (batch_open) {
      // inside a batch: part of its one transaction; a failure dooms the batch
      if (!batch_error.ok()) {
        return Status::FromCode(batch_error.code(), op + ": an earlier write of this batch failed");
      }
      Status s = body();
      if (s.ok()) return OkStatus();
      batch_error = s.WithContext(op);
      return batch_error;
    }
    if (sqlite3_exec(db.get(), "BEGIN IMMEDIATE", nullptr, nullptr, nullptr) != SQLITE_OK) {
      return sqlite::Error(db.get(), op);
    }
    Status s = body();
    if (s.ok()) {
      if (sqlite3_exec(db.get(), "COMMIT", nullptr, nullptr, nullptr) == SQLITE_OK) return OkStatus();
      s = LastError();
    }
    // SQLite may already have rolled back (e.g. after SQLITE_FULL); ROLLBACK
    // only if a transaction is still open.
    if (!sqlite3_get_autocommit(db.get())) sqlite3_exec(db.get(), "ROLLBACK", nullptr, nullptr, nullptr);
    return s.WithContext(op);
  }

  // Reads run in one read transaction so that multi-query reports see a
  // single snapshot.
  Status Read(const std::string& op, const std::function<Status()>& body) {
    if (batch_open) {
      // the batch's transaction already gives one snapshot (and its own writes)
      Status s = body();
      return s.WithContext(op);
    }
    if (sqlite3_exec(db.get(), "BEGIN", nullptr, nullptr, nullptr) != SQLITE_OK) {
      return sqlite::Error(db.get(), op);
    }
    Status s = body();
    if (!sqlite3_get_autocommit(db.get())) sqlite3_exec(db.get(), "COMMIT", nullptr, nullptr, nullptr);
    return s.WithContext(op);
  }

  Status AddEvent(int64_t sweep_id, std::optional<int64_t> job_id, const char* kind, std::string_view detail) {
    return Run("INSERT INTO events (sweep_id, job_id, kind, detail, at) VALUES (?, ?, ?, ?, ?)",
               [&](Binder& b) {
                 b.Bind(1, sweep_id);
                 if (job_id) b.Bind(2, *job_id);
                 b.Bind(3, std::string_view(kind)).Bind(4, detail).Bind(5, std::string_view(ledger_detail::NowUtc()));
               });
  }

  struct JobRow {
    int64_t sweep_id = 0;
    JobState state = JobState::kPending;
    int deaths = 0;
  };
  StatusOr<std::optional<JobRow>> FindJob(int64_t job_id) {
    std::optional<JobRow> job;
    Status s = Query("SELECT sweep_id, state, deaths FROM jobs WHERE id = ?",
                     [&](Binder& b) { b.Bind(1, job_id); },
                     [&](const Binder& r) {
                       job = JobRow{r.Int(0), static_cast<JobState>(r.Int(1)), static_cast<int>(r.Int(2))};
                     });
    if (!s.ok()) return s;
    return job;
  }

  StatusOr<JobRow> RequireJob(int64_t job_id) {
    StatusOr<std::optional<JobRow>> job = FindJob(job_id);
    if (!job.ok()) return job.status();
    if (!job->has_value()) return Status::NotFound("no job " + std::to_string(job_id));
    return **job;
  }

  // CommitResult's body, inside a transaction: the result stored and the job
  // done, or `outcome` says why not (a duplicate is counted).
  Status StoreResult(const EvaluationRecord& result, CommitOutcome& outcome) {
    // the job done if it was open; one statement on the common path, the
    // job read back only to say why not
    Status up = Run("UPDATE jobs SET state = 2, lease_worker = '', lease_expiry = 0 WHERE id = ? AND state IN (0, 1)",
                    [&](Binder& b) { b.Bind(1, result.job_id); });
    if (!up.ok()) return up;
    if (sqlite3_changes(db.get()) == 0) {
      StatusOr<std::optional<JobRow>> job = FindJob(result.job_id);
      if (!job.ok()) return job.status();
      if (!job->has_value()) {
        outcome = CommitOutcome::kUnknownJob;
        return OkStatus();
      }
      // done and quarantined are final: a late or repeated result is only counted
      const JobRow& row = **job;
      outcome = CommitOutcome::kDuplicate;
      return AddEvent(row.sweep_id, result.job_id, "duplicate",
                      "attempt " + std::to_string(result.attempt) + " from " + result.worker + " for a " +
                          ToString(row.state) + " job");
    }
    return Run(
        "INSERT INTO evaluations (job_id, fitness, valid, energy, steps, wall_s, worker, attempt, "
        "invalid_reason, committed_at, physics_id) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, NULLIF(?, 0))",
        [&](Binder& b) {
          b.Bind(1, result.job_id)
              .Bind(2, result.fitness)
              .Bind(3, result.valid ? 1 : 0)
              .Bind(4, result.energy)
              .Bind(5, result.steps)
              .Bind(6, result.wall_s)
              .Bind(7, std::string_view(result.worker))
              .Bind(8, result.attempt)
              .Bind(9, std::string_view(result.invalid_reason))
              .Bind(10, std::string_view(ledger_detail::NowUtc()))
              .Bind(11, result.physics_id);
        });
  }

  // --- the steps of InsertGeneration, inside its transaction ---

  struct GenerationKey {
    int64_t sweep_id = 0;
    int experiment = 0;
    int generation = 0;
  };

  // The experiment's genes per individual; NotFound without the experiment.
  StatusOr<int64_t> GeneCount(const GenerationKey& key) {
    StatusOr<std::optional<int64_t>> count =
        QueryInt("SELECT gene_count FROM experiments WHERE sweep_id = ? AND idx = ?",
                 [&](Binder& b) { b.Bind(1, key.sweep_id).Bind(2, key.experiment); });
    if (!count.ok()) return count.status();
    if (!count->has_value()) {
      return Status::NotFound("sweep " + std::to_string(key.sweep_id) + " has no experiment " +
                              std::to_string(key.experiment));
    }
    return **count;
  }

  StatusOr<bool> GenerationExists(const GenerationKey& key) {
    StatusOr<std::optional<int64_t>> exists =
        QueryInt("SELECT 1 FROM generations WHERE sweep_id = ? AND experiment = ? AND generation = ?",
                 [&](Binder& b) { b.Bind(1, key.sweep_id).Bind(2, key.experiment).Bind(3, key.generation); });
    if (!exists.ok()) return exists.status();
    return exists->has_value();
  }

  // The stored generation's job ids into `job_ids`, if it holds the same
  // individuals (index and genes, in order) as `individuals`.
  Status MatchStoredGeneration(const GenerationKey& key, const std::vector<IndividualRecord>& individuals,
                               std::vector<int64_t>& job_ids) {
    std::vector<std::pair<int, std::vector<unsigned char>>> stored;
    Status q = Query(
        "SELECT i.idx, j.genes, i.job_id FROM individuals i JOIN jobs j ON j.id = i.job_id "
        "WHERE i.sweep_id = ? AND i.experiment = ? AND i.generation = ? ORDER BY i.idx",
        [&](Binder& b) { b.Bind(1, key.sweep_id).Bind(2, key.experiment).Bind(3, key.generation); },
        [&](const Binder& r) {
          stored.emplace_back(static_cast<int>(r.Int(0)), r.Blob(1));
          job_ids.push_back(r.Int(2));
        });
    if (!q.ok()) return q;
    bool same = stored.size() == individuals.size();
    for (size_t k = 0; same && k < stored.size(); ++k) {
      same = stored[k].first == individuals[k].index && stored[k].second == EncodeGeneBlob(individuals[k].genes);
    }
    if (!same) return Status::InvalidArgument("already stored with a different population");
    return OkStatus();
  }

  // The job that evaluates `genes` in this experiment under `slot`: the
  // existing one (the elite cache: genes this experiment already has share
  // its job; for scenario jobs, within one generation's draws) or a new one.
  StatusOr<int64_t> JobForGenes(const GenerationKey& key, const std::vector<double>& genes,
                                const JobSlot& slot = {}) {
    const std::vector<unsigned char> blob = EncodeGeneBlob(genes);
    StatusOr<std::optional<int64_t>> job = QueryInt(
        "SELECT id FROM jobs WHERE sweep_id = ? AND experiment = ? AND genes = ? AND draw = ? AND scenario = ? "
        "AND panel_id = ? AND task = ?",
        [&](Binder& b) {
          b.Bind(1, key.sweep_id).Bind(2, key.experiment).BindBlob(3, blob).Bind(4, slot.draw);
          b.Bind(5, slot.scenario).Bind(6, slot.panel_id).Bind(7, slot.task);
        });
    if (!job.ok()) return job.status();
    if (job->has_value()) return **job;
    Status j = Run(
        "INSERT INTO jobs (sweep_id, experiment, generation, genes, genes_text, draw, scenario, panel_id, task) "
        "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
        [&](Binder& b) {
          b.Bind(1, key.sweep_id)
              .Bind(2, key.experiment)
              .Bind(3, key.generation)
              .BindBlob(4, blob)
              .Bind(5, std::string_view(FormatGenes(genes)));
          b.Bind(6, slot.draw).Bind(7, slot.scenario).Bind(8, slot.panel_id).Bind(9, slot.task);
        });
    if (!j.ok()) return j;
    return sqlite3_last_insert_rowid(db.get());
  }

  // Scenario jobs 0..scenarios-1 of generation key.generation's draws.
  StatusOr<std::vector<int64_t>> ScenarioJobs(const GenerationKey& key, const std::vector<double>& genes,
                                              int scenarios) {
    std::vector<int64_t> ids;
    for (int k = 0; k < scenarios; ++k) {
      StatusOr<int64_t> id = JobForGenes(key, genes, JobSlot{key.generation, k, 0, -1});
      if (!id.ok()) return id.status();
      ids.push_back(*id);
    }
    return ids;
  }

  Status InsertIndividual(const GenerationKey& key, const IndividualRecord& ind, int64_t job_id) {
    Status i = Run(
        "INSERT INTO individuals (sweep_id, experiment, generation, idx, origin, parent_a, parent_b, "
        "job_id) VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
        [&](Binder& b) {
          b.Bind(1, key.sweep_id)
              .Bind(2, key.experiment)
              .Bind(3, key.generation)
              .Bind(4, ind.index)
              .Bind(5, ind.origin)
              .Bind(6, ind.parent_a)
              .Bind(7, ind.parent_b)
              .Bind(8, job_id);
        });
    if (!i.ok()) return ledger_detail::AsBadInput(i, "individual " + std::to_string(ind.index));
    return OkStatus();
  }

  // A new generation: its row, a job per unseen genes, an individual each,
  // and the experiment's newest generation; job ids into `job_ids`.
  Status StoreGeneration(const GenerationKey& key, int64_t gene_count, int scenarios,
                         std::vector<IndividualRecord>& individuals, std::vector<int64_t>& job_ids) {
    Status g = Run("INSERT INTO generations (sweep_id, experiment, generation, created_at) VALUES (?, ?, ?, ?)",
                   [&](Binder& b) {
                     b.Bind(1, key.sweep_id)
                         .Bind(2, key.experiment)
                         .Bind(3, key.generation)
                         .Bind(4, std::string_view(ledger_detail::NowUtc()));
                   });
    if (!g.ok()) return g;
    for (IndividualRecord& ind : individuals) {
      if (static_cast<int64_t>(ind.genes.size()) != gene_count) {
        return Status::InvalidArgument("individual " + std::to_string(ind.index) + " has " +
                                       std::to_string(ind.genes.size()) + " genes, the experiment expects " +
                                       std::to_string(gene_count));
      }
      StatusOr<int64_t> job_id = 0;
      if (scenarios > 0) {
        StatusOr<std::vector<int64_t>> ids = ScenarioJobs(key, ind.genes, scenarios);
        if (!ids.ok()) return ids.status();
        ind.scenario_job_ids = *ids;
        job_id = ids->front();
      } else {
        job_id = JobForGenes(key, ind.genes);
      }
      if (!job_id.ok()) return job_id.status();
      if (Status i = InsertIndividual(key, ind, *job_id); !i.ok()) return i;
      job_ids.push_back(*job_id);
    }
    return Run("UPDATE experiments SET generation = MAX(generation, ?) WHERE sweep_id = ? AND idx = ?",
               [&](Binder& b) { b.Bind(1, key.generation).Bind(2, key.sweep_id).Bind(3, key.experiment); });
  }
};

}  // namespace ercs
