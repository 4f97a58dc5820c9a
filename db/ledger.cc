#include "db/ledger.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <map>
#include <type_traits>
#include <utility>

#include "common/os/unique_fd.h"
#include "db/gene_blob.h"
#include "db/schema.h"
#include "db/sqlite_handle.h"

namespace ercs {
namespace {

using sqlite::Binder;

std::string NowUtc() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  tm t{};
  gmtime_r(&ts.tv_sec, &t);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03ldZ", t.tm_year + 1900, t.tm_mon + 1,
                t.tm_mday, t.tm_hour, t.tm_min, t.tm_sec, ts.tv_nsec / 1000000);
  return buf;
}

std::string Errno(const std::string& what) { return what + ": " + std::strerror(errno); }

// Takes the writer lock on "<path>.lock" and writes our pid into it; the lock
// lives as long as the returned descriptor.
StatusOr<UniqueFd> TakeMasterLock(const std::string& path) {
  const std::string lock_path = path + ".lock";
  UniqueFd fd(::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600));
  if (!fd.valid()) return Status::IOError(Errno("open lock file " + lock_path));
  if (::flock(fd.get(), LOCK_EX | LOCK_NB) != 0) {
    if (errno != EWOULDBLOCK) return Status::IOError(Errno("lock " + lock_path));
    char buf[32] = {};
    ssize_t n = ::pread(fd.get(), buf, sizeof buf - 1, 0);
    std::string pid = n > 0 ? std::string(buf, static_cast<size_t>(n)) : "unknown";
    while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
    return Status::Busy("database " + path + " is in use by another master (pid " + pid + ")");
  }
  std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd.get(), 0) != 0 ||
      ::pwrite(fd.get(), pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    return Status::IOError(Errno("write pid to " + lock_path));
  }
  return fd;
}

// The database file is created here rather than by SQLite so that its mode
// is 0600 (SQLite gives its -wal and -shm files the same mode).
Status CreateDatabaseFile(const std::string& path) {
  UniqueFd fd(::open(path.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0600));
  if (!fd.valid() && errno != EEXIST) return Status::IOError(Errno("create database " + path));
  if (fd.valid()) spdlog::info("created ledger {}", path);
  return OkStatus();
}

bool FileExists(const std::string& path) {
  struct stat st{};
  return ::stat(path.c_str(), &st) == 0;
}

SweepRecord ReadSweep(const Binder& b) {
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

constexpr const char* kSweepColumns =
    "id, name, seed, config_text, config_hash, ercs_version, git_revision, bullet_version, "
    "created_at, finished";

// A failed insert of rows the caller gave: a constraint (a duplicate index, a
// bad reference) is bad input; a full disk or a lock stays what it is.
Status AsBadInput(const Status& s, const std::string& context) {
  if (s.IsIOError() || s.IsBusy() || s.IsCorruption()) return s.WithContext(context);
  return Status::InvalidArgument(context + ": " + s.message());
}

// A stored gene blob that does not decode: the row is damaged.
Status CorruptGenes(const Status& s, const std::string& context = "") {
  return Status::Corruption(context.empty() ? s.message() : context + ": " + s.message());
}

}  // namespace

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
                 b.Bind(3, std::string_view(kind)).Bind(4, detail).Bind(5, std::string_view(NowUtc()));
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
    StatusOr<std::optional<JobRow>> job = FindJob(result.job_id);
    if (!job.ok()) return job.status();
    if (!job->has_value()) {
      outcome = CommitOutcome::kUnknownJob;
      return OkStatus();
    }
    const JobRow& row = **job;
    // Done and quarantined are final: a late or repeated result is only counted.
    if (row.state == JobState::kDone || row.state == JobState::kQuarantined) {
      outcome = CommitOutcome::kDuplicate;
      return AddEvent(row.sweep_id, result.job_id, "duplicate",
                             "attempt " + std::to_string(result.attempt) + " from " + result.worker +
                                 " for a " + ToString(row.state) + " job");
    }
    Status ins = Run(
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
              .Bind(10, std::string_view(NowUtc()))
              .Bind(11, result.physics_id);
        });
    if (!ins.ok()) return ins;
    return Run("UPDATE jobs SET state = 2, lease_worker = '', lease_expiry = 0 WHERE id = ?",
                      [&](Binder& b) { b.Bind(1, result.job_id); });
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
    if (!i.ok()) return AsBadInput(i, "individual " + std::to_string(ind.index));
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
                         .Bind(4, std::string_view(NowUtc()));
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

Ledger::Ledger(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Ledger::~Ledger() = default;

StatusOr<std::unique_ptr<Ledger>> Ledger::Open(const std::string& path, OpenMode mode) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->mode = mode;

  int flags = SQLITE_OPEN_NOMUTEX;
  if (mode == OpenMode::kMaster) {
    // Lock first, so that creating and migrating the file happen under it.
    StatusOr<UniqueFd> lock = TakeMasterLock(path);
    if (!lock.ok()) return lock.status();
    impl->lock = std::move(*lock);
    if (Status s = CreateDatabaseFile(path); !s.ok()) return s;
    flags |= SQLITE_OPEN_READWRITE;
  } else {
    if (!FileExists(path)) return Status::NotFound("database " + path + " does not exist");
    flags |= SQLITE_OPEN_READONLY;
  }

  sqlite3* raw = nullptr;
  int rc = sqlite3_open_v2(path.c_str(), &raw, flags, nullptr);
  impl->db.reset(raw);
  if (rc != SQLITE_OK) {
    return Status::FromCode(sqlite::CodeOf(rc), "open database " + path + ": " +
                                               (raw ? sqlite3_errmsg(raw) : sqlite3_errstr(rc)));
  }
  sqlite3* db = impl->db.get();
  sqlite3_extended_result_codes(db, 1);
  sqlite3_busy_timeout(db, 5000);

  const std::string what = "open database " + path;
  // Corruption is never silent: SQLite's quick check (every page and index
  // entry's structure; not the UNIQUE and CHECK constraints) before anything
  // is read or resumed. A flipped byte that still parses is refused here.
  // The master, which resumes and breeds from what is stored, runs the full
  // check (indexes against tables too; once per run, seconds per 100 MB).
  {
    std::vector<std::string> problems;
    const char* check = mode == OpenMode::kMaster ? "integrity_check" : "quick_check";
    Status s = impl->Query(std::string("PRAGMA ") + check + "(5)", [](Binder&) {},
                           [&](const Binder& r) { problems.push_back(r.Text(0)); });
    if (!s.ok()) return s.WithContext(what + ": " + check);
    if (problems.size() != 1 || problems[0] != "ok") {
      std::string list;
      for (const std::string& p : problems) list += (list.empty() ? "" : "; ") + p;
      return Status::Corruption("database " + path + " is corrupt (PRAGMA " + check + ": " + list +
                                "); nothing was read or written. Restore a copy, with its -wal file, which holds "
                                "committed results");
    }
  }
  if (mode == OpenMode::kMaster) {
    // journal_mode answers with the mode in force; anything but "wal" means
    // the file cannot give the durability the ledger promises.
    std::string journal;
    Status s = impl->Query("PRAGMA journal_mode = WAL", [](Binder&) {},
                           [&](const Binder& r) { journal = r.Text(0); });
    if (!s.ok()) return s.WithContext(what);
    if (journal != "wal") return Status::IOError(what + ": cannot enable WAL (journal_mode is " + journal + ")");
    if (Status e = sqlite::Exec(db, "PRAGMA synchronous = FULL", what); !e.ok()) return e;
    // Ours: a 64 MB page cache (SQLite's default is 2 MB). The master's
    // indexes outgrow 2 MB within a paper-sized sweep, and each commit then
    // reads pages back from the file (BENCHMARKS.md, master capacity).
    if (Status e = sqlite::Exec(db, "PRAGMA cache_size = -65536", what); !e.ok()) return e;
    // foreign keys on after migrating: a migration that rebuilds a table
    // (version 4) must not have its rows checked half-way (SQLite's
    // "making other kinds of table schema changes")
    if (Status m = MigrateSchema(db); !m.ok()) {
      if (m.message().starts_with("database schema version")) return m;
      return m.WithContext(what);
    }
    if (Status e = sqlite::Exec(db, "PRAGMA foreign_keys = ON", what); !e.ok()) return e;
  } else {
    if (Status c = CheckSchemaVersion(db, path); !c.ok()) {
      if (c.message().starts_with("database")) return c;
      return c.WithContext(what);
    }
  }
  return std::unique_ptr<Ledger>(new Ledger(std::move(impl)));
}

Status Ledger::CheckIntegrity() {
  std::vector<std::string> problems;
  Status s = impl_->Query("PRAGMA integrity_check(5)", [](Binder&) {},
                          [&](const Binder& r) { problems.push_back(r.Text(0)); });
  if (!s.ok()) return s.WithContext("integrity check of " + impl_->path);
  if (problems.size() == 1 && problems[0] == "ok") return OkStatus();
  std::string list;
  for (const std::string& p : problems) list += (list.empty() ? "" : "; ") + p;
  return Status::Corruption("database " + impl_->path + " is corrupt (PRAGMA integrity_check: " + list +
                            "); nothing was exported. Restore a copy, with its -wal file, which holds committed "
                            "results");
}

// --- sweeps and experiments ---

StatusOr<std::optional<SweepRecord>> Ledger::FindSweep(std::string_view name) {
  std::optional<SweepRecord> found;
  Status s = impl_->Read("find sweep '" + std::string(name) + "'", [&] {
    return impl_->Query(std::string("SELECT ") + kSweepColumns + " FROM sweeps WHERE name = ?",
                        [&](Binder& b) { b.Bind(1, name); },
                        [&](const Binder& r) { found = ReadSweep(r); });
  });
  if (!s.ok()) return s;
  return found;
}

StatusOr<int64_t> Ledger::CreateSweep(const SweepRecord& sweep, const std::vector<ExperimentRecord>& experiments) {
  int64_t id = 0;
  Status s = impl_->Transaction("create sweep '" + sweep.name + "'", [&]() -> Status {
    StatusOr<std::optional<int64_t>> existing =
        impl_->QueryInt("SELECT id FROM sweeps WHERE name = ?", [&](Binder& b) { b.Bind(1, sweep.name); });
    if (!existing.ok()) return existing.status();
    if (existing->has_value()) {
      return Status::InvalidArgument("a sweep with this name already exists (id " + std::to_string(**existing) + ")");
    }
    Status ins = impl_->Run(
        "INSERT INTO sweeps (name, seed, config_text, config_hash, ercs_version, git_revision, "
        "bullet_version, created_at, finished) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
        [&](Binder& b) {
          b.Bind(1, std::string_view(sweep.name))
              .Bind(2, static_cast<int64_t>(sweep.seed))
              .Bind(3, std::string_view(sweep.config_text))
              .Bind(4, std::string_view(sweep.config_hash))
              .Bind(5, std::string_view(sweep.ercs_version))
              .Bind(6, std::string_view(sweep.git_revision))
              .Bind(7, std::string_view(sweep.bullet_version))
              .Bind(8, std::string_view(sweep.created_at.empty() ? NowUtc() : sweep.created_at))
              .Bind(9, sweep.finished ? 1 : 0);
        });
    if (!ins.ok()) return ins;
    id = sqlite3_last_insert_rowid(impl_->db.get());
    for (const ExperimentRecord& e : experiments) {
      Status ex = impl_->Run(
          "INSERT INTO experiments (sweep_id, idx, morphology, morphology_text, task, replicate, "
          "gene_count, generation, finished, optimizer) VALUES (?, ?, ?, ?, ?, ?, ?, -1, ?, ?)",
          [&](Binder& b) {
            b.Bind(1, id)
                .Bind(2, e.index)
                .Bind(3, std::string_view(e.morphology))
                .Bind(4, std::string_view(e.morphology_text))
                .Bind(5, e.task)
                .Bind(6, e.replicate)
                .Bind(7, e.gene_count)
                .Bind(8, e.finished ? 1 : 0)
                .Bind(9, std::string_view(e.optimizer));
          });
      if (!ex.ok()) return AsBadInput(ex, "experiment " + std::to_string(e.index));
    }
    return OkStatus();
  });
  if (!s.ok()) return s;
  return id;
}

Status Ledger::ExtendSweep(int64_t sweep_id, const std::string& config_text, const std::string& config_hash,
                           const std::vector<int>& new_index, const std::vector<ExperimentRecord>& added,
                           bool reopen) {
  return impl_->Transaction("extend sweep " + std::to_string(sweep_id), [&]() -> Status {
    StatusOr<std::optional<int64_t>> stored = impl_->QueryInt(
        "SELECT COUNT(*) FROM experiments WHERE sweep_id = ?", [&](Binder& b) { b.Bind(1, sweep_id); });
    if (!stored.ok()) return stored.status();
    if (!stored->has_value() || **stored != static_cast<int64_t>(new_index.size())) {
      return Status::InvalidArgument("extend sweep: " + std::to_string(new_index.size()) +
                                     " new positions for " + std::to_string(stored->value_or(0)) +
                                     " stored experiments");
    }
    bool moved = false;
    for (size_t i = 0; i < new_index.size(); ++i) moved = moved || new_index[i] != static_cast<int>(i);
    if (moved) {
      // every stored experiment to its new position: first past every position
      // in use (keys stay unique on the way), then to the target; foreign keys
      // are checked at commit, when all four tables agree again
      constexpr int64_t kAside = 1LL << 40;
      if (Status s = impl_->Run("PRAGMA defer_foreign_keys = ON"); !s.ok()) return s;
      const char* tables[][2] = {{"experiments", "idx"}, {"generations", "experiment"}, {"jobs", "experiment"},
                                 {"individuals", "experiment"}};
      for (const auto& [table, column] : tables) {
        const std::string aside = std::string("UPDATE ") + table + " SET " + column + " = " + column + " + " +
                                  std::to_string(kAside) + " WHERE sweep_id = ?";
        if (Status s = impl_->Run(aside, [&](Binder& b) { b.Bind(1, sweep_id); }); !s.ok()) return s;
        const std::string move = std::string("UPDATE ") + table + " SET " + column + " = ? WHERE sweep_id = ? AND " +
                                 column + " = ?";
        for (size_t i = 0; i < new_index.size(); ++i) {
          Status s = impl_->Run(move, [&](Binder& b) {
            b.Bind(1, new_index[i]).Bind(2, sweep_id).Bind(3, static_cast<int64_t>(i) + kAside);
          });
          if (!s.ok()) return s;
        }
      }
    }
    for (const ExperimentRecord& e : added) {
      Status ex = impl_->Run(
          "INSERT INTO experiments (sweep_id, idx, morphology, morphology_text, task, replicate, "
          "gene_count, generation, finished, optimizer) VALUES (?, ?, ?, ?, ?, ?, ?, -1, 0, ?)",
          [&](Binder& b) {
            b.Bind(1, sweep_id)
                .Bind(2, e.index)
                .Bind(3, std::string_view(e.morphology))
                .Bind(4, std::string_view(e.morphology_text))
                .Bind(5, e.task)
                .Bind(6, e.replicate)
                .Bind(7, e.gene_count)
                .Bind(8, std::string_view(e.optimizer));
          });
      if (!ex.ok()) return AsBadInput(ex, "experiment " + std::to_string(e.index));
    }
    Status u = impl_->Run("UPDATE sweeps SET config_text = ?, config_hash = ?, finished = 0 WHERE id = ?",
                          [&](Binder& b) {
                            b.Bind(1, std::string_view(config_text))
                                .Bind(2, std::string_view(config_hash))
                                .Bind(3, sweep_id);
                          });
    if (!u.ok()) return u;
    if (reopen) {
      return impl_->Run("UPDATE experiments SET finished = 0 WHERE sweep_id = ?",
                        [&](Binder& b) { b.Bind(1, sweep_id); });
    }
    return OkStatus();
  });
}

Status Ledger::MarkSweepFinished(int64_t sweep_id) {
  return impl_->Transaction("mark sweep " + std::to_string(sweep_id) + " finished", [&]() -> Status {
    Status s = impl_->Run("UPDATE sweeps SET finished = 1 WHERE id = ?", [&](Binder& b) { b.Bind(1, sweep_id); });
    if (!s.ok()) return s;
    if (sqlite3_changes(impl_->db.get()) == 0) return Status::NotFound("no such sweep");
    return OkStatus();
  });
}

Status Ledger::MarkExperimentFinished(int64_t sweep_id, int experiment) {
  return impl_->Transaction(
      "mark experiment " + std::to_string(experiment) + " of sweep " + std::to_string(sweep_id) + " finished",
      [&]() -> Status {
        Status s = impl_->Run("UPDATE experiments SET finished = 1 WHERE sweep_id = ? AND idx = ?",
                              [&](Binder& b) { b.Bind(1, sweep_id).Bind(2, experiment); });
        if (!s.ok()) return s;
        if (sqlite3_changes(impl_->db.get()) == 0) return Status::NotFound("no such experiment");
        return OkStatus();
      });
}

Status Ledger::InsertGeneration(int64_t sweep_id, int experiment, int generation,
                                std::vector<IndividualRecord>& individuals, int scenarios) {
  const Impl::GenerationKey key{sweep_id, experiment, generation};
  std::vector<int64_t> job_ids;
  Status s = impl_->Transaction(
      "insert generation " + std::to_string(generation) + " of experiment " + std::to_string(experiment),
      [&]() -> Status {
        StatusOr<int64_t> gene_count = impl_->GeneCount(key);
        if (!gene_count.ok()) return gene_count.status();
        StatusOr<bool> exists = impl_->GenerationExists(key);
        if (!exists.ok()) return exists.status();
        // Already stored (a resumed master recreating it): hand back the
        // stored job ids, but only if the population is the same one.
        if (*exists) {
          Status m = impl_->MatchStoredGeneration(key, individuals, job_ids);
          for (size_t k = 0; m.ok() && scenarios > 0 && k < individuals.size(); ++k) {
            StatusOr<std::vector<int64_t>> ids = impl_->ScenarioJobs(key, individuals[k].genes, scenarios);
            if (!ids.ok()) return ids.status();
            individuals[k].scenario_job_ids = *ids;
          }
          return m;
        }
        return impl_->StoreGeneration(key, *gene_count, scenarios, individuals, job_ids);
      });
  if (!s.ok()) return s;
  // Only a committed generation hands out job ids.
  for (size_t k = 0; k < individuals.size(); ++k) individuals[k].job_id = job_ids[k];
  return OkStatus();
}

// --- jobs ---

Status Ledger::RecordLease(int64_t job_id, int attempt, std::string_view worker, double expiry) {
  return impl_->Transaction("record lease of job " + std::to_string(job_id), [&]() -> Status {
    StatusOr<Impl::JobRow> job = impl_->RequireJob(job_id);
    if (!job.ok()) return job.status();
    if (job->state != JobState::kPending && job->state != JobState::kLeased) {
      return Status::InvalidArgument(std::string("job is ") + ToString(job->state));
    }
    return impl_->Run(
        "UPDATE jobs SET state = 1, attempts = MAX(attempts, ?), lease_worker = ?, lease_expiry = ? WHERE id = ?",
        [&](Binder& b) { b.Bind(1, attempt).Bind(2, worker).Bind(3, expiry).Bind(4, job_id); });
  });
}

StatusOr<JobState> Ledger::ReleaseJob(int64_t job_id, std::string_view reason, bool worker_died, int max_deaths) {
  JobState result = JobState::kPending;
  Status s = impl_->Transaction("release job " + std::to_string(job_id), [&]() -> Status {
    StatusOr<Impl::JobRow> job = impl_->RequireJob(job_id);
    if (!job.ok()) return job.status();
    result = job->state;
    // Only a leased job has a lease to lose (a result may have won the race).
    if (job->state != JobState::kLeased) return OkStatus();
    const int deaths = job->deaths + (worker_died ? 1 : 0);
    const bool quarantine = worker_died && deaths >= max_deaths;
    result = quarantine ? JobState::kQuarantined : JobState::kPending;
    Status u = impl_->Run(
        "UPDATE jobs SET state = ?, deaths = ?, lease_worker = '', lease_expiry = 0, "
        "failure = CASE WHEN ? THEN ? ELSE failure END WHERE id = ?",
        [&](Binder& b) {
          b.Bind(1, static_cast<int>(result))
              .Bind(2, deaths)
              .Bind(3, quarantine ? 1 : 0)
              .Bind(4, reason)
              .Bind(5, job_id);
        });
    if (!u.ok()) return u;
    const std::string detail =
        std::string(reason) + (worker_died ? " (worker died, death " + std::to_string(deaths) + ")" : "");
    return impl_->AddEvent(job->sweep_id, job_id, quarantine ? "quarantine" : "requeue", detail);
  });
  if (!s.ok()) return s;
  return result;
}

Status Ledger::QuarantineJob(int64_t job_id, std::string_view reason) {
  return impl_->Transaction("quarantine job " + std::to_string(job_id), [&]() -> Status {
    StatusOr<Impl::JobRow> job = impl_->RequireJob(job_id);
    if (!job.ok()) return job.status();
    // A result already stored stands; a quarantined job keeps its first reason.
    if (job->state == JobState::kDone || job->state == JobState::kQuarantined) return OkStatus();
    Status u = impl_->Run(
        "UPDATE jobs SET state = 3, lease_worker = '', lease_expiry = 0, failure = ? WHERE id = ?",
        [&](Binder& b) { b.Bind(1, reason).Bind(2, job_id); });
    if (!u.ok()) return u;
    return impl_->AddEvent(job->sweep_id, job_id, "quarantine", reason);
  });
}

StatusOr<CommitOutcome> Ledger::CommitResult(const EvaluationRecord& result) {
  if (!std::isfinite(result.fitness)) {
    return Status::InvalidArgument("commit result for job " + std::to_string(result.job_id) + ": fitness " +
                         std::to_string(result.fitness) + " is not finite (count it with CountRejected)");
  }
  CommitOutcome outcome = CommitOutcome::kAccepted;
  Status s = impl_->Transaction("commit result for job " + std::to_string(result.job_id),
                                [&]() -> Status { return impl_->StoreResult(result, outcome); });
  if (!s.ok()) return s;
  return outcome;
}

StatusOr<CommitOutcome> Ledger::CommitReusedResult(const EvaluationRecord& result, std::string_view detail) {
  CommitOutcome outcome = CommitOutcome::kAccepted;
  Status s = impl_->Transaction("commit reused result for job " + std::to_string(result.job_id), [&]() -> Status {
    if (Status st = impl_->StoreResult(result, outcome); !st.ok() || outcome != CommitOutcome::kAccepted) return st;
    StatusOr<Impl::JobRow> job = impl_->RequireJob(result.job_id);
    if (!job.ok()) return job.status();
    return impl_->AddEvent(job->sweep_id, result.job_id, "reused", detail);
  });
  if (!s.ok()) return s;
  return outcome;
}

Status Ledger::SetJobKeys(const std::vector<std::pair<int64_t, std::string>>& keys) {
  return impl_->Transaction("store " + std::to_string(keys.size()) + " job keys", [&]() -> Status {
    for (const auto& entry : keys) {
      Status u = impl_->Run("UPDATE jobs SET job_key = ? WHERE id = ?",
                            [&](Binder& b) { b.Bind(1, std::string_view(entry.second)).Bind(2, entry.first); });
      if (!u.ok()) return u;
    }
    return OkStatus();
  });
}

StatusOr<std::vector<std::pair<std::string, int64_t>>> Ledger::KeyedResults(int64_t sweep_id) {
  std::vector<std::pair<std::string, int64_t>> out;
  Status s = impl_->Read("count keyed results", [&] {
    return impl_->Query(
        "SELECT s.name, COUNT(*) FROM jobs j JOIN sweeps s ON s.id = j.sweep_id "
        "WHERE j.sweep_id <> ? AND j.state = 2 AND j.job_key <> '' GROUP BY s.id ORDER BY s.name",
        [&](Binder& b) { b.Bind(1, sweep_id); },
        [&](const Binder& r) { out.emplace_back(r.Text(0), r.Int(1)); });
  });
  if (!s.ok()) return s;
  return out;
}

namespace {

// Columns 0-8 of a row: job_id, fitness, valid, energy, steps, wall_s,
// worker, attempt, invalid_reason (in that order).
EvaluationRecord EvaluationFromRow(const Binder& r) {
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

}  // namespace

StatusOr<std::optional<ReusableResult>> Ledger::FindReusableResult(std::string_view key, int64_t sweep_id,
                                                                   int64_t physics_id) {
  std::optional<ReusableResult> out;
  Status s = impl_->Read("find a reusable result", [&] {
    return impl_->Query(
        "SELECT v.job_id, v.fitness, v.valid, v.energy, v.steps, v.wall_s, v.worker, v.attempt, v.invalid_reason, "
        "v.physics_id, j.sweep_id, s.name FROM jobs j JOIN evaluations v ON v.job_id = j.id "
        "JOIN sweeps s ON s.id = j.sweep_id "
        "WHERE j.job_key = ? AND j.sweep_id <> ? AND j.state = 2 AND v.physics_id = ? "
        "AND NOT EXISTS (SELECT 1 FROM quarantined_workers q WHERE q.sweep_id = j.sweep_id AND q.worker = v.worker) "
        "ORDER BY j.id LIMIT 1",
        [&](Binder& b) { b.Bind(1, key).Bind(2, sweep_id).Bind(3, physics_id); },
        [&](const Binder& r) {
          ReusableResult found;
          found.result = EvaluationFromRow(r);
          found.result.physics_id = r.Int(9);
          found.sweep_id = r.Int(10);
          found.sweep = r.Text(11);
          out = std::move(found);
        });
  });
  if (!s.ok()) return s;
  return out;
}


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

Status Ledger::RecordBodies(int64_t sweep_id, const std::vector<BodyRecord>& bodies) {
  return impl_->Transaction("record the bodies of sweep " + std::to_string(sweep_id), [&]() -> Status {
    for (const BodyRecord& b : bodies) {
      Status s = impl_->Run(
          "INSERT OR REPLACE INTO bodies (sweep_id, search, generation, idx, body, parent_a, parent_b, operators, "
          "fitness, text) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
          [&](Binder& bind) {
            bind.Bind(1, sweep_id)
                .Bind(2, std::string_view(b.search))
                .Bind(3, b.generation)
                .Bind(4, b.index)
                .Bind(5, std::string_view(b.body))
                .Bind(6, b.parent_a)
                .Bind(7, b.parent_b)
                .Bind(8, std::string_view(b.operators));
            if (b.fitness) {
              bind.Bind(9, *b.fitness);
            } else {
              bind.BindNull(9);
            }
            bind.Bind(10, std::string_view(b.text));
          });
      if (!s.ok()) return s;
    }
    return OkStatus();
  });
}

StatusOr<std::vector<BodyRecord>> Ledger::Bodies(std::string_view search) {
  std::vector<BodyRecord> out;
  Status s = impl_->Read("read bodies", [&] {
    return impl_->Query(
        "SELECT b.search, b.generation, b.idx, b.body, b.parent_a, b.parent_b, b.operators, b.fitness, s.name, "
        "b.text "
        "FROM bodies b JOIN sweeps s ON s.id = b.sweep_id WHERE ?1 = '' OR b.search = ?1 "
        "ORDER BY b.search, b.generation, b.idx",
        [&](Binder& b) { b.Bind(1, search); },
        [&](const Binder& r) {
          BodyRecord b;
          b.search = r.Text(0);
          b.generation = static_cast<int>(r.Int(1));
          b.index = static_cast<int>(r.Int(2));
          b.body = r.Text(3);
          b.parent_a = static_cast<int>(r.Int(4));
          b.parent_b = static_cast<int>(r.Int(5));
          b.operators = r.Text(6);
          if (!r.IsNull(7)) b.fitness = r.Real(7);
          b.sweep = r.Text(8);
          b.text = r.Text(9);
          out.push_back(std::move(b));
        });
  });
  if (!s.ok()) return s;
  return out;
}

StatusOr<int64_t> Ledger::PhysicsId(std::string_view fingerprint) {
  int64_t id = 0;
  Status s = impl_->Transaction("record a physics fingerprint", [&]() -> Status {
    Status q = impl_->Run("INSERT OR IGNORE INTO physics (fingerprint) VALUES (?)",
                          [&](Binder& b) { b.Bind(1, fingerprint); });
    if (!q.ok()) return q;
    return impl_->Query("SELECT id FROM physics WHERE fingerprint = ?", [&](Binder& b) { b.Bind(1, fingerprint); },
                        [&](const Binder& r) { id = r.Int(0); });
  });
  if (!s.ok()) return s;
  return id;
}

StatusOr<std::optional<std::string>> Ledger::SweepPhysics(int64_t sweep_id) {
  std::optional<std::string> out;
  Status s = impl_->Read("read the physics of sweep " + std::to_string(sweep_id), [&] {
    return impl_->Query("SELECT p.fingerprint FROM sweeps s JOIN physics p ON p.id = s.physics_id WHERE s.id = ?",
                        [&](Binder& b) { b.Bind(1, sweep_id); }, [&](const Binder& r) { out = r.Text(0); });
  });
  if (!s.ok()) return s;
  return out;
}

Status Ledger::SetSweepPhysics(int64_t sweep_id, int64_t physics_id) {
  return impl_->Transaction("set the physics of sweep " + std::to_string(sweep_id), [&]() -> Status {
    return impl_->Run("UPDATE sweeps SET physics_id = ? WHERE id = ?",
                      [&](Binder& b) { b.Bind(1, physics_id).Bind(2, sweep_id); });
  });
}

Status Ledger::MarkMixedPhysics(int64_t sweep_id) {
  return impl_->Transaction("mark sweep " + std::to_string(sweep_id) + " mixed physics", [&]() -> Status {
    return impl_->Run("UPDATE sweeps SET mixed_physics = 1 WHERE id = ?", [&](Binder& b) { b.Bind(1, sweep_id); });
  });
}

Status Ledger::CountRejected(int64_t job_id, std::string_view reason) {
  return impl_->Transaction("count rejected result for job " + std::to_string(job_id), [&]() -> Status {
    StatusOr<std::optional<Impl::JobRow>> job = impl_->FindJob(job_id);
    if (!job.ok()) return job.status();
    // A bogus job id has no sweep to be counted against.
    if (!job->has_value()) return OkStatus();
    return impl_->AddEvent((*job)->sweep_id, job_id, "rejected", reason);
  });
}

StatusOr<int> Ledger::RequeueAllLeased(int64_t sweep_id) {
  int count = 0;
  Status s = impl_->Transaction("requeue leased jobs of sweep " + std::to_string(sweep_id), [&]() -> Status {
    std::vector<int64_t> ids;
    Status q = impl_->Query("SELECT id FROM jobs WHERE sweep_id = ? AND state = 1 ORDER BY id",
                            [&](Binder& b) { b.Bind(1, sweep_id); },
                            [&](const Binder& r) { ids.push_back(r.Int(0)); });
    if (!q.ok()) return q;
    for (int64_t id : ids) {
      if (Status e = impl_->AddEvent(sweep_id, id, "requeue", "master restarted"); !e.ok()) return e;
    }
    count = static_cast<int>(ids.size());
    return impl_->Run(
        "UPDATE jobs SET state = 0, lease_worker = '', lease_expiry = 0 WHERE sweep_id = ? AND state = 1",
        [&](Binder& b) { b.Bind(1, sweep_id); });
  });
  if (!s.ok()) return s;
  return count;
}

// --- reading ---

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

namespace {
constexpr const char* kPanelColumns = "id, sweep_id, seed, scenarios, tasks, perturbation, finished";
PanelRecord ReadPanel(const Binder& r) {
  PanelRecord p;
  p.id = r.Int(0);
  p.sweep_id = r.Int(1);
  p.seed = static_cast<uint64_t>(r.Int(2));
  p.scenarios = static_cast<int>(r.Int(3));
  p.tasks = r.Text(4);
  p.perturbation = r.Text(5);
  p.finished = r.Int(6) != 0;
  return p;
}
}  // namespace

StatusOr<std::vector<PanelRecord>> Ledger::Panels(int64_t sweep_id) {
  std::vector<PanelRecord> out;
  Status s = impl_->Read("read panels of sweep " + std::to_string(sweep_id), [&] {
    return impl_->Query(std::string("SELECT ") + kPanelColumns + " FROM panels WHERE sweep_id = ? ORDER BY id",
                        [&](Binder& b) { b.Bind(1, sweep_id); },
                        [&](const Binder& r) { out.push_back(ReadPanel(r)); });
  });
  if (!s.ok()) return s;
  return out;
}

StatusOr<PanelRecord> Ledger::FindOrCreatePanel(int64_t sweep_id, uint64_t seed, int scenarios,
                                                std::string_view tasks, std::string_view perturbation) {
  std::optional<PanelRecord> found;
  Status s = impl_->Transaction("find or create panel", [&]() -> Status {
    auto find = [&] {
      return impl_->Query(std::string("SELECT ") + kPanelColumns +
                              " FROM panels WHERE sweep_id = ? AND seed = ? AND scenarios = ? AND tasks = ? "
                              "AND perturbation = ?",
                          [&](Binder& b) {
                            b.Bind(1, sweep_id).Bind(2, static_cast<int64_t>(seed)).Bind(3, scenarios);
                            b.Bind(4, tasks).Bind(5, perturbation);
                          },
                          [&](const Binder& r) { found = ReadPanel(r); });
    };
    if (Status f = find(); !f.ok() || found) return f;
    Status i = impl_->Run(
        "INSERT INTO panels (sweep_id, seed, scenarios, tasks, perturbation, created_at) VALUES (?, ?, ?, ?, ?, ?)",
        [&](Binder& b) {
          b.Bind(1, sweep_id).Bind(2, static_cast<int64_t>(seed)).Bind(3, scenarios).Bind(4, tasks);
          b.Bind(5, perturbation).Bind(6, std::string_view(NowUtc()));
        });
    if (!i.ok()) return i;
    return find();
  });
  if (!s.ok()) return s;
  if (!found) return Status::Internal("panel not found after creating it");
  return *found;
}

StatusOr<int64_t> Ledger::EnsureJob(int64_t sweep_id, int experiment, const std::vector<double>& genes,
                                    const JobSlot& slot) {
  int64_t id = 0;
  Status s = impl_->Transaction("ensure job of experiment " + std::to_string(experiment), [&]() -> Status {
    StatusOr<int64_t> job = impl_->JobForGenes(Impl::GenerationKey{sweep_id, experiment, 0}, genes, slot);
    if (!job.ok()) return job.status();
    id = *job;
    return OkStatus();
  });
  if (!s.ok()) return s;
  return id;
}

Status Ledger::MarkPanelFinished(int64_t panel_id) {
  return impl_->Transaction("mark panel finished", [&]() -> Status {
    return impl_->Run("UPDATE panels SET finished = 1 WHERE id = ?", [&](Binder& b) { b.Bind(1, panel_id); });
  });
}

Status Ledger::BeginBatch() {
  if (impl_->mode != OpenMode::kMaster) {
    return Status::Internal("begin batch: ledger " + impl_->path + " is open read-only");
  }
  if (impl_->batch_open) return Status::Internal("begin batch: a batch is already open");
  if (sqlite3_exec(impl_->db.get(), "BEGIN IMMEDIATE", nullptr, nullptr, nullptr) != SQLITE_OK) {
    return sqlite::Error(impl_->db.get(), "begin batch");
  }
  impl_->batch_open = true;
  impl_->batch_error = OkStatus();
  return OkStatus();
}

Status Ledger::CommitBatch() {
  if (!impl_->batch_open) return Status::Internal("commit batch: no batch is open");
  impl_->batch_open = false;
  sqlite3* db = impl_->db.get();
  Status s;
  if (!impl_->batch_error.ok()) {
    s = impl_->batch_error.WithContext("batch rolled back");
  } else if (sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr) == SQLITE_OK) {
    return OkStatus();
  } else {
    s = sqlite::Error(db, "commit batch");
  }
  if (!sqlite3_get_autocommit(db)) sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
  return s;
}

void Ledger::RollbackBatch() {
  if (!impl_->batch_open) return;
  impl_->batch_open = false;
  if (!sqlite3_get_autocommit(impl_->db.get())) sqlite3_exec(impl_->db.get(), "ROLLBACK", nullptr, nullptr, nullptr);
}

bool Ledger::InBatch() const { return impl_->batch_open; }

const char* ToString(JobState state) {
  switch (state) {
    case JobState::kPending: return "pending";
    case JobState::kLeased: return "leased";
    case JobState::kDone: return "done";
    case JobState::kQuarantined: return "quarantined";
  }
  return "?";
}

Status Ledger::ExecuteForTesting(const std::string& sql) {
  return sqlite::Exec(impl_->db.get(), sql, "execute for testing");
}

StatusOr<std::string> Ledger::QueryTextForTesting(const std::string& sql) {
  std::string out;
  Status s = impl_->Query(sql, [](Binder&) {}, [&](const Binder& r) {
    if (out.empty()) out = r.Text(0);
  });
  if (!s.ok()) return s;
  return out;
}

}  // namespace ercs
