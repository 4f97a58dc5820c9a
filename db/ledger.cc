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
#include <mutex>
#include <type_traits>
#include <utility>

#include "common/os/unique_fd.h"
#include "db/gene_blob.h"
#include "db/ledger_impl.h"
#include "db/schema.h"
#include "db/sqlite_handle.h"

namespace ercs {

using namespace ledger_detail;

namespace {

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

}  // namespace


Ledger::Ledger(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Ledger::~Ledger() = default;

StatusOr<std::unique_ptr<Ledger>> Ledger::Open(const std::string& path, OpenMode mode) {
  // Ours: no memory statistics (SQLite's own advice for speed): without
  // them sqlite3_malloc and sqlite3_free take no global mutex. Must precede
  // SQLite's initialisation; later calls change nothing.
  static std::once_flag configured;
  std::call_once(configured, [] { (void)sqlite3_config(SQLITE_CONFIG_MEMSTATUS, 0); });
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
    // Ours: checkpoint the WAL every 16,384 pages (64 MB) instead of SQLite's
    // 1,000. A busy master commits about 1.3 MB per batch, so at 1,000 it
    // checkpointed every few commits, writing the same hot pages (the jobs
    // index, the newest evaluations) again each time (BENCHMARKS.md section
    // 5). The WAL grows to at most about that size and is removed when the
    // master closes the ledger.
    if (Status e = sqlite::Exec(db, "PRAGMA wal_autocheckpoint = 16384", what); !e.ok()) return e;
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
    // one statement on the common path; the job read back only to say why not
    Status u = impl_->Run(
        "UPDATE jobs SET state = 1, attempts = MAX(attempts, ?), lease_worker = ?, lease_expiry = ? "
        "WHERE id = ? AND state IN (0, 1)",
        [&](Binder& b) { b.Bind(1, attempt).Bind(2, worker).Bind(3, expiry).Bind(4, job_id); });
    if (!u.ok() || sqlite3_changes(impl_->db.get()) == 1) return u;
    StatusOr<Impl::JobRow> job = impl_->RequireJob(job_id);
    if (!job.ok()) return job.status();
    return Status::InvalidArgument(std::string("job is ") + ToString(job->state));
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
