#include "db/schema.h"

#include <spdlog/spdlog.h>

#include <string>
#include <vector>

#include "db/ledger.h"
#include "db/sqlite_handle.h"

namespace ercs {
namespace {

// Version 1. Integers for booleans and JobState; genes as BLOB (exact, the
// elite-cache key) plus genes_text for humans. Counters are rows in `events`.
constexpr const char* kSchemaV1 = R"sql(
CREATE TABLE sweeps (
  id              INTEGER PRIMARY KEY,
  name            TEXT    NOT NULL UNIQUE,
  seed            INTEGER NOT NULL,          -- uint64 stored as its int64 bit pattern
  config_text     TEXT    NOT NULL,          -- the sweep file, verbatim
  config_hash     TEXT    NOT NULL,
  ercs_version    TEXT    NOT NULL,
  git_revision    TEXT    NOT NULL,
  bullet_version  TEXT    NOT NULL,
  created_at      TEXT    NOT NULL,          -- UTC ISO-8601
  finished        INTEGER NOT NULL DEFAULT 0 CHECK (finished IN (0, 1))
);

CREATE TABLE experiments (
  sweep_id        INTEGER NOT NULL REFERENCES sweeps(id),
  idx             INTEGER NOT NULL,          -- position in the sweep
  morphology      TEXT    NOT NULL,
  morphology_text TEXT    NOT NULL,
  task            INTEGER NOT NULL,
  replicate       INTEGER NOT NULL,
  gene_count      INTEGER NOT NULL,
  generation      INTEGER NOT NULL DEFAULT -1,  -- newest generation created, -1 before any
  finished        INTEGER NOT NULL DEFAULT 0 CHECK (finished IN (0, 1)),
  PRIMARY KEY (sweep_id, idx)
);

CREATE TABLE generations (
  sweep_id        INTEGER NOT NULL,
  experiment      INTEGER NOT NULL,
  generation      INTEGER NOT NULL,
  created_at      TEXT    NOT NULL,
  PRIMARY KEY (sweep_id, experiment, generation),
  FOREIGN KEY (sweep_id, experiment) REFERENCES experiments(sweep_id, idx)
);

CREATE TABLE jobs (
  id              INTEGER PRIMARY KEY,
  sweep_id        INTEGER NOT NULL,
  experiment      INTEGER NOT NULL,
  generation      INTEGER NOT NULL,          -- generation that first needed these genes
  genes           BLOB    NOT NULL,          -- little-endian float64 array
  genes_text      TEXT    NOT NULL,          -- the same, '%.17g' joined by ';'
  state           INTEGER NOT NULL DEFAULT 0 CHECK (state IN (0, 1, 2, 3)),
  attempts        INTEGER NOT NULL DEFAULT 0,
  deaths          INTEGER NOT NULL DEFAULT 0,
  lease_worker    TEXT    NOT NULL DEFAULT '',
  lease_expiry    REAL    NOT NULL DEFAULT 0,
  failure         TEXT    NOT NULL DEFAULT '',
  UNIQUE (sweep_id, experiment, genes),      -- the elite cache
  FOREIGN KEY (sweep_id, experiment) REFERENCES experiments(sweep_id, idx)
);
CREATE INDEX jobs_by_state ON jobs(sweep_id, state);

CREATE TABLE individuals (
  sweep_id        INTEGER NOT NULL,
  experiment      INTEGER NOT NULL,
  generation      INTEGER NOT NULL,
  idx             INTEGER NOT NULL,          -- position in the population
  origin          INTEGER NOT NULL,          -- 0 initial, 1 elite, 2 bred
  parent_a        INTEGER NOT NULL DEFAULT -1,
  parent_b        INTEGER NOT NULL DEFAULT -1,
  job_id          INTEGER NOT NULL REFERENCES jobs(id),
  PRIMARY KEY (sweep_id, experiment, generation, idx),
  FOREIGN KEY (sweep_id, experiment, generation)
    REFERENCES generations(sweep_id, experiment, generation)
);
CREATE INDEX individuals_by_job ON individuals(job_id);

CREATE TABLE evaluations (
  job_id          INTEGER PRIMARY KEY REFERENCES jobs(id),
  fitness         REAL    NOT NULL,
  valid           INTEGER NOT NULL CHECK (valid IN (0, 1)),
  energy          REAL    NOT NULL,
  steps           INTEGER NOT NULL,
  wall_s          REAL    NOT NULL,
  worker          TEXT    NOT NULL,
  attempt         INTEGER NOT NULL,
  invalid_reason  TEXT    NOT NULL DEFAULT '',
  committed_at    TEXT    NOT NULL
);

CREATE TABLE events (
  id              INTEGER PRIMARY KEY,
  sweep_id        INTEGER NOT NULL REFERENCES sweeps(id),
  job_id          INTEGER REFERENCES jobs(id),
  kind            TEXT    NOT NULL
                  CHECK (kind IN ('requeue', 'duplicate', 'rejected', 'quarantine')),
  detail          TEXT    NOT NULL DEFAULT '',
  at              TEXT    NOT NULL
);
CREATE INDEX events_by_kind ON events(sweep_id, kind);

-- One row per individual, evaluated or not.
CREATE VIEW v_individuals AS
SELECT s.name AS sweep, i.sweep_id, i.experiment, e.morphology, e.task, e.replicate,
       i.generation, i.idx AS "index", j.genes_text AS genes, v.fitness, v.valid,
       i.origin, i.parent_a, i.parent_b, i.job_id, j.state AS job_state
FROM individuals i
JOIN sweeps s ON s.id = i.sweep_id
JOIN experiments e ON e.sweep_id = i.sweep_id AND e.idx = i.experiment
JOIN jobs j ON j.id = i.job_id
LEFT JOIN evaluations v ON v.job_id = i.job_id;

-- Individuals whose genes have a result (shared results appear once per individual).
CREATE VIEW v_evaluated_individuals AS
SELECT * FROM v_individuals WHERE fitness IS NOT NULL;

-- Best and mean fitness per generation; complete once no job is pending or leased.
CREATE VIEW v_generation_stats AS
SELECT sweep, sweep_id, experiment, morphology, task, replicate, generation,
       COUNT(*) AS individuals,
       COUNT(fitness) AS evaluated,
       SUM(valid) AS valid,
       MAX(fitness) AS best,
       AVG(fitness) AS mean,
       SUM(job_state IN (0, 1)) = 0 AS complete
FROM v_individuals
GROUP BY sweep_id, experiment, generation;

-- Per experiment: the best fitness, its genes and the first generation it appeared in.
CREATE VIEW v_best AS
SELECT sweep, sweep_id, experiment, morphology, task, replicate,
       fitness AS best_fitness, genes, generation, "index", valid, job_id
FROM (SELECT *, ROW_NUMBER() OVER (PARTITION BY sweep_id, experiment
                                   ORDER BY fitness DESC, generation, "index") AS rank
      FROM v_evaluated_individuals)
WHERE rank = 1;

-- Counters per sweep (jobs requeued, duplicates ignored, ...).
CREATE VIEW v_event_counts AS
SELECT s.name AS sweep, ev.sweep_id, ev.kind, COUNT(*) AS count
FROM events ev JOIN sweeps s ON s.id = ev.sweep_id
GROUP BY ev.sweep_id, ev.kind;
)sql";

// Version 2 (issue 17): each experiment's optimizer, carried by the views
// (appended as their last column, so positional readers of version 1 still
// work). Existing experiments ran the report's GA: the default 'ga'.
constexpr const char* kSchemaV2Optimizer = R"sql(
ALTER TABLE experiments ADD COLUMN optimizer TEXT NOT NULL DEFAULT 'ga';

DROP VIEW IF EXISTS v_best;
DROP VIEW IF EXISTS v_generation_stats;
DROP VIEW IF EXISTS v_evaluated_individuals;
DROP VIEW IF EXISTS v_individuals;

CREATE VIEW v_individuals AS
SELECT s.name AS sweep, i.sweep_id, i.experiment, e.morphology, e.task, e.replicate,
       i.generation, i.idx AS "index", j.genes_text AS genes, v.fitness, v.valid,
       i.origin, i.parent_a, i.parent_b, i.job_id, j.state AS job_state, e.optimizer
FROM individuals i
JOIN sweeps s ON s.id = i.sweep_id
JOIN experiments e ON e.sweep_id = i.sweep_id AND e.idx = i.experiment
JOIN jobs j ON j.id = i.job_id
LEFT JOIN evaluations v ON v.job_id = i.job_id;

CREATE VIEW v_evaluated_individuals AS
SELECT * FROM v_individuals WHERE fitness IS NOT NULL;

CREATE VIEW v_generation_stats AS
SELECT sweep, sweep_id, experiment, morphology, task, replicate, generation,
       COUNT(*) AS individuals,
       COUNT(fitness) AS evaluated,
       SUM(valid) AS valid,
       MAX(fitness) AS best,
       AVG(fitness) AS mean,
       SUM(job_state IN (0, 1)) = 0 AS complete,
       optimizer
FROM v_individuals
GROUP BY sweep_id, experiment, generation;

CREATE VIEW v_best AS
SELECT sweep, sweep_id, experiment, morphology, task, replicate,
       fitness AS best_fitness, genes, generation, "index", valid, job_id, optimizer
FROM (SELECT *, ROW_NUMBER() OVER (PARTITION BY sweep_id, experiment
                                   ORDER BY fitness DESC, generation, "index") AS rank
      FROM v_evaluated_individuals)
WHERE rank = 1;
)sql";

// Version 3 (issue 19, misbehaving workers): events about workers, not
// jobs ("worker_drained": a lease passed its deadline and the worker gets
// nothing until it answers; "worker_barred": bad results; "worker_refused":
// other physics; "mixed_physics": admitted anyway). SQLite cannot change a
// CHECK constraint in place, so the table is rebuilt (ids kept) and the view
// over it made again. And the physics fingerprints (worker/physics_fingerprint.h):
// one row per distinct fingerprint, the sweep's (from its first worker) and
// each evaluation's; NULL for those stored before version 3.
constexpr const char* kSchemaV3Workers = R"sql(
CREATE TABLE physics (
  id              INTEGER PRIMARY KEY,
  fingerprint     TEXT    NOT NULL UNIQUE
);
ALTER TABLE sweeps ADD COLUMN physics_id INTEGER REFERENCES physics(id);
ALTER TABLE sweeps ADD COLUMN mixed_physics INTEGER NOT NULL DEFAULT 0 CHECK (mixed_physics IN (0, 1));
ALTER TABLE evaluations ADD COLUMN physics_id INTEGER REFERENCES physics(id);
DROP VIEW v_event_counts;
CREATE TABLE events_v2 (
  id              INTEGER PRIMARY KEY,
  sweep_id        INTEGER NOT NULL REFERENCES sweeps(id),
  job_id          INTEGER REFERENCES jobs(id),
  kind            TEXT    NOT NULL
                  CHECK (kind IN ('requeue', 'duplicate', 'rejected', 'quarantine',
                                  'worker_drained', 'worker_barred', 'worker_refused',
                                  'mixed_physics')),
  detail          TEXT    NOT NULL DEFAULT '',
  at              TEXT    NOT NULL
);
INSERT INTO events_v2 (id, sweep_id, job_id, kind, detail, at)
  SELECT id, sweep_id, job_id, kind, detail, at FROM events;
DROP TABLE events;
ALTER TABLE events_v2 RENAME TO events;
CREATE INDEX events_by_kind ON events(sweep_id, kind);
CREATE VIEW v_event_counts AS
SELECT s.name AS sweep, ev.sweep_id, ev.kind, COUNT(*) AS count
FROM events ev JOIN sweeps s ON s.id = ev.sweep_id
GROUP BY ev.sweep_id, ev.kind;
)sql";

// Version 4 (issue 15, robustness):
// scenario jobs. A job may now evaluate one scenario (a task plus one
// perturbation draw, common/perturbation.h): `scenario` k of the draws of
// generation `draw` (training), or of panel `panel_id` on task `task` (the
// held-out panel). Nominal jobs keep scenario = draw = -1, panel_id = 0,
// task = -1 (the experiment's), so the elite cache of a nominal sweep is
// what it was. SQLite cannot change a UNIQUE constraint in place, so the
// table is rebuilt (ids kept; foreign keys are off while migrating) and the
// views over it made again. An individual evaluated on K > 0 scenarios
// points at its scenario-0 job; its fitness is the aggregate in
// `robust_fitness`, which the views use.
constexpr const char* kSchemaV4Scenarios = R"sql(
DROP VIEW IF EXISTS v_best;
DROP VIEW IF EXISTS v_generation_stats;
DROP VIEW IF EXISTS v_evaluated_individuals;
DROP VIEW IF EXISTS v_individuals;
CREATE TABLE panels (
  id              INTEGER PRIMARY KEY,
  sweep_id        INTEGER NOT NULL REFERENCES sweeps(id),
  seed            INTEGER NOT NULL,          -- the panel's draws (common/perturbation.h DrawPanelScenario)
  scenarios       INTEGER NOT NULL,          -- M held-out draws per (champion, task)
  tasks           TEXT    NOT NULL CHECK (tasks IN ('own', 'all')),
  perturbation    TEXT    NOT NULL,          -- the ranges, canonical text
  created_at      TEXT    NOT NULL,
  finished        INTEGER NOT NULL DEFAULT 0 CHECK (finished IN (0, 1)),
  UNIQUE (sweep_id, seed, scenarios, tasks, perturbation)
);
CREATE TABLE jobs_v4 (
  id              INTEGER PRIMARY KEY,
  sweep_id        INTEGER NOT NULL,
  experiment      INTEGER NOT NULL,
  generation      INTEGER NOT NULL,
  genes           BLOB    NOT NULL,
  genes_text      TEXT    NOT NULL,
  state           INTEGER NOT NULL DEFAULT 0 CHECK (state IN (0, 1, 2, 3)),
  attempts        INTEGER NOT NULL DEFAULT 0,
  deaths          INTEGER NOT NULL DEFAULT 0,
  lease_worker    TEXT    NOT NULL DEFAULT '',
  lease_expiry    REAL    NOT NULL DEFAULT 0,
  failure         TEXT    NOT NULL DEFAULT '',
  scenario        INTEGER NOT NULL DEFAULT -1,   -- -1: nominal; k >= 0: scenario k
  draw            INTEGER NOT NULL DEFAULT -1,   -- generation of the training draws; -1 nominal; -2 panel
  panel_id        INTEGER NOT NULL DEFAULT 0,    -- panels.id of a panel job, else 0
  task            INTEGER NOT NULL DEFAULT -1,   -- the task run; -1: the experiment's
  UNIQUE (sweep_id, experiment, genes, draw, scenario, panel_id, task),  -- the elite cache
  FOREIGN KEY (sweep_id, experiment) REFERENCES experiments(sweep_id, idx)
);
INSERT INTO jobs_v4 (id, sweep_id, experiment, generation, genes, genes_text, state, attempts, deaths,
                     lease_worker, lease_expiry, failure)
  SELECT id, sweep_id, experiment, generation, genes, genes_text, state, attempts, deaths,
         lease_worker, lease_expiry, failure FROM jobs;
DROP TABLE jobs;
ALTER TABLE jobs_v4 RENAME TO jobs;
CREATE INDEX jobs_by_state ON jobs(sweep_id, state);
CREATE INDEX jobs_by_draw ON jobs(sweep_id, experiment, draw, panel_id);

CREATE TABLE robust_fitness (
  sweep_id        INTEGER NOT NULL,
  experiment      INTEGER NOT NULL,
  generation      INTEGER NOT NULL,
  idx             INTEGER NOT NULL,
  fitness         REAL    NOT NULL,          -- the [robustness] aggregate of its scenarios
  valid           INTEGER NOT NULL CHECK (valid IN (0, 1)),  -- every scenario valid
  scenarios       INTEGER NOT NULL,
  PRIMARY KEY (sweep_id, experiment, generation, idx),
  FOREIGN KEY (sweep_id, experiment, generation, idx) REFERENCES individuals(sweep_id, experiment, generation, idx)
);

)sql";

// The views of version 4 (also recreated by version 7, which rebuilds jobs).
constexpr const char* kViewsV4 = R"sql(
CREATE VIEW v_individuals AS
SELECT s.name AS sweep, i.sweep_id, i.experiment, e.morphology, e.task, e.replicate,
       i.generation, i.idx AS "index", j.genes_text AS genes,
       CASE WHEN j.scenario < 0 THEN v.fitness ELSE a.fitness END AS fitness,
       CASE WHEN j.scenario < 0 THEN v.valid ELSE a.valid END AS valid,
       i.origin, i.parent_a, i.parent_b, i.job_id,
       CASE WHEN j.scenario < 0 THEN j.state WHEN a.fitness IS NULL THEN 0 ELSE 2 END AS job_state,
       e.optimizer
FROM individuals i
JOIN sweeps s ON s.id = i.sweep_id
JOIN experiments e ON e.sweep_id = i.sweep_id AND e.idx = i.experiment
JOIN jobs j ON j.id = i.job_id
LEFT JOIN evaluations v ON v.job_id = i.job_id
LEFT JOIN robust_fitness a ON a.sweep_id = i.sweep_id AND a.experiment = i.experiment
                          AND a.generation = i.generation AND a.idx = i.idx;

CREATE VIEW v_evaluated_individuals AS
SELECT * FROM v_individuals WHERE fitness IS NOT NULL;

CREATE VIEW v_generation_stats AS
SELECT sweep, sweep_id, experiment, morphology, task, replicate, generation,
       COUNT(*) AS individuals,
       COUNT(fitness) AS evaluated,
       SUM(valid) AS valid,
       MAX(fitness) AS best,
       AVG(fitness) AS mean,
       SUM(job_state IN (0, 1)) = 0 AS complete,
       optimizer
FROM v_individuals
GROUP BY sweep_id, experiment, generation;

CREATE VIEW v_best AS
SELECT sweep, sweep_id, experiment, morphology, task, replicate,
       fitness AS best_fitness, genes, generation, "index", valid, job_id, optimizer
FROM (SELECT *, ROW_NUMBER() OVER (PARTITION BY sweep_id, experiment
                                   ORDER BY fitness DESC, generation, "index") AS rank
      FROM v_evaluated_individuals)
WHERE rank = 1;

-- One row per (individual, training scenario): the per-scenario results.
CREATE VIEW v_scenario_results AS
SELECT s.name AS sweep, i.sweep_id, i.experiment, e.morphology, e.task, e.replicate,
       i.generation, i.idx AS "index", sj.scenario, sj.id AS job_id, sj.state AS job_state,
       v.fitness, v.valid
FROM individuals i
JOIN sweeps s ON s.id = i.sweep_id
JOIN experiments e ON e.sweep_id = i.sweep_id AND e.idx = i.experiment
JOIN jobs j ON j.id = i.job_id
JOIN jobs sj ON sj.sweep_id = i.sweep_id AND sj.experiment = i.experiment AND sj.draw = i.generation
            AND sj.genes = j.genes AND sj.panel_id = 0 AND sj.scenario >= 0
LEFT JOIN evaluations v ON v.job_id = sj.id
WHERE j.scenario >= 0;

-- One row per panel evaluation: the champion's scenario m (-1: nominal) on a task.
CREATE VIEW v_panel_results AS
SELECT s.name AS sweep, p.sweep_id, p.id AS panel_id, j.experiment, e.morphology, e.task AS trained_task,
       j.task, j.scenario, j.id AS job_id, j.state AS job_state, v.fitness, v.valid
FROM jobs j
JOIN panels p ON p.id = j.panel_id
JOIN sweeps s ON s.id = p.sweep_id
JOIN experiments e ON e.sweep_id = j.sweep_id AND e.idx = j.experiment
LEFT JOIN evaluations v ON v.job_id = j.id
WHERE j.panel_id > 0;
)sql";

// Version 5 (issue 19, verification): one row per concluded verification
// of a job's result by other workers (purpose 'sample': the sweep's
// [verification] fraction; 'champion': an experiment's final best; 'rerun':
// a result of a quarantined worker run again), and the workers quarantined
// for a result another worker could not reproduce. A corrected result is
// rewritten in place in `evaluations`, so the export never holds two rows
// for a job.
constexpr const char* kSchemaV5Verification = R"sql(
CREATE TABLE verifications (
  id              INTEGER PRIMARY KEY,
  sweep_id        INTEGER NOT NULL REFERENCES sweeps(id),
  job_id          INTEGER NOT NULL REFERENCES jobs(id),
  purpose         TEXT    NOT NULL CHECK (purpose IN ('sample', 'champion', 'rerun')),
  outcome         TEXT    NOT NULL
                  CHECK (outcome IN ('match', 'mismatch', 'unresolved', 'unverified', 'rerun')),
  first_worker    TEXT    NOT NULL,          -- whose stored result was checked
  first_fitness   REAL    NOT NULL,
  workers         TEXT    NOT NULL DEFAULT '',  -- the workers that re-ran it, in order
  fitness         REAL,                      -- the result that stands (NULL: none agreed)
  corrected       INTEGER NOT NULL DEFAULT 0 CHECK (corrected IN (0, 1)),
  detail          TEXT    NOT NULL DEFAULT '',
  at              TEXT    NOT NULL
);
CREATE INDEX verifications_by_job ON verifications(sweep_id, job_id);
CREATE TABLE quarantined_workers (
  sweep_id        INTEGER NOT NULL REFERENCES sweeps(id),
  worker          TEXT    NOT NULL,          -- host:pid
  reason          TEXT    NOT NULL,
  at              TEXT    NOT NULL,
  PRIMARY KEY (sweep_id, worker)
);
)sql";

// Version 6 (results reused across sweeps, docs/usage.md): each job's key
// (master/job_key.h: SHA-256 of what the worker receives, without job id
// and attempt), indexed, so that a sweep can take a result another sweep of
// the same database committed for an identical job under the same physics
// instead of evaluating it. NULL: not computed yet (rows of earlier
// versions: the sweep's board fills them when it loads the sweep); '':
// never reused and never a source (a job with a test fault, panel jobs).
// The new event kind 'reused' records each result taken (detail names the
// source job and sweep); the events table is rebuilt for its CHECK as in
// version 3.
constexpr const char* kSchemaV6JobKeys = R"sql(
ALTER TABLE jobs ADD COLUMN job_key TEXT;
CREATE INDEX jobs_by_key ON jobs(job_key);
DROP VIEW v_event_counts;
CREATE TABLE events_v6 (
  id              INTEGER PRIMARY KEY,
  sweep_id        INTEGER NOT NULL REFERENCES sweeps(id),
  job_id          INTEGER REFERENCES jobs(id),
  kind            TEXT    NOT NULL
                  CHECK (kind IN ('requeue', 'duplicate', 'rejected', 'quarantine',
                                  'worker_drained', 'worker_barred', 'worker_refused',
                                  'mixed_physics', 'reused')),
  detail          TEXT    NOT NULL DEFAULT '',
  at              TEXT    NOT NULL
);
INSERT INTO events_v6 (id, sweep_id, job_id, kind, detail, at)
  SELECT id, sweep_id, job_id, kind, detail, at FROM events;
DROP TABLE events;
ALTER TABLE events_v6 RENAME TO events;
CREATE INDEX events_by_kind ON events(sweep_id, kind);
CREATE VIEW v_event_counts AS
SELECT s.name AS sweep, ev.sweep_id, ev.kind, COUNT(*) AS count
FROM events ev JOIN sweeps s ON s.id = ev.sweep_id
GROUP BY ev.sweep_id, ev.kind;
)sql";

// Version 7 (a worker found wrong is undone completely, docs/guarantees.md):
// the generations of an experiment bred from a result verification later
// corrected are deleted and bred again from the corrected results; each such
// rewind is a row of `rebreeds` (what was kept, what was discarded, the
// corrected job). Verifications gain the purposes 'newcomer' (a new worker's
// first results, all checked) and 'best' (a generation's best, checked before
// anything is bred from it); the table is rebuilt for its CHECK as in
// version 3. Job ids become AUTOINCREMENT, so that the id of a deleted job
// is never given to another (a worker may still hold a lease on it). And
// `bodies`: the lineage of a body search (master/body_search.h), one row per
// body of each outer generation.
constexpr const char* kSchemaV7Rebreeds = R"sql(
CREATE TABLE rebreeds (
  id                     INTEGER PRIMARY KEY,
  sweep_id               INTEGER NOT NULL REFERENCES sweeps(id),
  experiment             INTEGER NOT NULL,
  kept_through           INTEGER NOT NULL,  -- generations 0..this stand; the later ones are bred again
  discarded_generations  INTEGER NOT NULL,
  discarded_jobs         INTEGER NOT NULL,
  discarded_evaluations  INTEGER NOT NULL,
  cause_job              INTEGER NOT NULL,  -- the job whose corrected result changed the breeding
  detail                 TEXT    NOT NULL DEFAULT '',
  at                     TEXT    NOT NULL
);
CREATE INDEX rebreeds_by_sweep ON rebreeds(sweep_id, experiment);
CREATE TABLE bodies (
  sweep_id        INTEGER NOT NULL REFERENCES sweeps(id),  -- the outer generation's sweep
  search          TEXT    NOT NULL,          -- the body search's name
  generation      INTEGER NOT NULL,          -- outer generation
  idx             INTEGER NOT NULL,          -- position in it
  body            TEXT    NOT NULL,          -- the genome's name: its experiments' morphology
  text            TEXT    NOT NULL,          -- the genome: its .ercs file (common/body_genome.h)
  parent_a        INTEGER NOT NULL,          -- indices into the previous generation, -1: none
  parent_b        INTEGER NOT NULL,
  operators       TEXT    NOT NULL,          -- how it was made, '; '-separated
  fitness         REAL,                      -- the body's fitness (NULL: none)
  PRIMARY KEY (sweep_id, idx)
);
CREATE INDEX bodies_by_search ON bodies(search, generation);
DROP VIEW v_panel_results;
DROP VIEW v_scenario_results;
DROP VIEW v_best;
DROP VIEW v_generation_stats;
DROP VIEW v_evaluated_individuals;
DROP VIEW v_individuals;
CREATE TABLE jobs_v7 (
  id              INTEGER PRIMARY KEY AUTOINCREMENT,  -- never reused: a late answer for a deleted job finds no other
  sweep_id        INTEGER NOT NULL,
  experiment      INTEGER NOT NULL,
  generation      INTEGER NOT NULL,
  genes           BLOB    NOT NULL,
  genes_text      TEXT    NOT NULL,
  state           INTEGER NOT NULL DEFAULT 0 CHECK (state IN (0, 1, 2, 3)),
  attempts        INTEGER NOT NULL DEFAULT 0,
  deaths          INTEGER NOT NULL DEFAULT 0,
  lease_worker    TEXT    NOT NULL DEFAULT '',
  lease_expiry    REAL    NOT NULL DEFAULT 0,
  failure         TEXT    NOT NULL DEFAULT '',
  scenario        INTEGER NOT NULL DEFAULT -1,
  draw            INTEGER NOT NULL DEFAULT -1,
  panel_id        INTEGER NOT NULL DEFAULT 0,
  task            INTEGER NOT NULL DEFAULT -1,
  job_key         TEXT,
  UNIQUE (sweep_id, experiment, genes, draw, scenario, panel_id, task),
  FOREIGN KEY (sweep_id, experiment) REFERENCES experiments(sweep_id, idx)
);
INSERT INTO jobs_v7 (id, sweep_id, experiment, generation, genes, genes_text, state, attempts, deaths, lease_worker,
                     lease_expiry, failure, scenario, draw, panel_id, task, job_key)
  SELECT id, sweep_id, experiment, generation, genes, genes_text, state, attempts, deaths, lease_worker,
         lease_expiry, failure, scenario, draw, panel_id, task, job_key FROM jobs;
DROP TABLE jobs;
ALTER TABLE jobs_v7 RENAME TO jobs;
CREATE INDEX jobs_by_state ON jobs(sweep_id, state);
CREATE INDEX jobs_by_draw ON jobs(sweep_id, experiment, draw, panel_id);
CREATE INDEX jobs_by_key ON jobs(job_key);
CREATE TABLE verifications_v7 (
  id              INTEGER PRIMARY KEY,
  sweep_id        INTEGER NOT NULL REFERENCES sweeps(id),
  job_id          INTEGER NOT NULL REFERENCES jobs(id),
  purpose         TEXT    NOT NULL CHECK (purpose IN ('sample', 'champion', 'rerun', 'newcomer', 'best')),
  outcome         TEXT    NOT NULL
                  CHECK (outcome IN ('match', 'mismatch', 'unresolved', 'unverified', 'rerun')),
  first_worker    TEXT    NOT NULL,
  first_fitness   REAL    NOT NULL,
  workers         TEXT    NOT NULL DEFAULT '',
  fitness         REAL,
  corrected       INTEGER NOT NULL DEFAULT 0 CHECK (corrected IN (0, 1)),
  detail          TEXT    NOT NULL DEFAULT '',
  at              TEXT    NOT NULL
);
INSERT INTO verifications_v7 SELECT * FROM verifications;
DROP TABLE verifications;
ALTER TABLE verifications_v7 RENAME TO verifications;
CREATE INDEX verifications_by_job ON verifications(sweep_id, job_id);
)sql";

// Version 8 (the dashboard's workers, issue 32): one row per worker
// connection of a sweep, written by the master about once a second while the
// connection lasts (its state, leases and accepted results) and closed
// (state 'left') when it goes or the master stops. A master killed outright
// leaves rows open; the next run of the sweep closes them at its first
// write. Read-only readers tell a stale row by its seen_at.
constexpr const char* kSchemaV8Workers = R"sql(
CREATE TABLE workers (
  sweep_id   INTEGER NOT NULL REFERENCES sweeps(id),
  worker     TEXT    NOT NULL,  -- the connection's name: host:pid, or host:pid#k
  own        INTEGER NOT NULL CHECK (own IN (0, 1)),  -- one of the master's own (--local-workers)
  state      TEXT    NOT NULL CHECK (state IN ('waiting', 'ready', 'drained', 'barred', 'left')),
  threads    INTEGER NOT NULL,  -- jobs it runs at once
  leases     INTEGER NOT NULL,  -- jobs it held when last seen
  results    INTEGER NOT NULL,  -- its results the board accepted (this connection)
  joined_at  TEXT    NOT NULL,
  seen_at    TEXT    NOT NULL,
  left_at    TEXT,
  PRIMARY KEY (sweep_id, worker)
);
)sql";

// migrations[i] takes user_version i to i + 1.
const std::vector<const char*>& Migrations() {
  static const std::string v4 = std::string(kSchemaV4Scenarios) + kViewsV4;
  static const std::string v7 = std::string(kSchemaV7Rebreeds) + kViewsV4;
  static const std::vector<const char*> steps = {kSchemaV1,        kSchemaV2Optimizer,    kSchemaV3Workers,
                                                 v4.c_str(),       kSchemaV5Verification, kSchemaV6JobKeys,
                                                 v7.c_str(),       kSchemaV8Workers};
  return steps;
}

}  // namespace

std::string_view MigrationSql(int version) {
  if (version < 0 || version >= static_cast<int>(Migrations().size())) return {};
  return Migrations()[version];
}

StatusOr<int> SchemaVersion(sqlite3* db) {
  sqlite3_stmt* raw = nullptr;
  if (sqlite3_prepare_v2(db, "PRAGMA user_version", -1, &raw, nullptr) != SQLITE_OK) {
    return sqlite::Error(db, "read schema version");
  }
  sqlite::StatementPtr stmt(raw);
  if (sqlite3_step(stmt.get()) != SQLITE_ROW) return sqlite::Error(db, "read schema version");
  return static_cast<int>(sqlite3_column_int64(stmt.get(), 0));
}

static Status NewerSchemaError(int version) {
  return Status::InvalidArgument("database schema version " + std::to_string(version) +
                       " is newer than this ercs (supports up to " +
                       std::to_string(kSchemaVersion) + ")");
}

Status MigrateSchema(sqlite3* db) {
  static_assert(kSchemaVersion >= 1);
  if (static_cast<int>(Migrations().size()) != kSchemaVersion) {
    return Status::Internal("internal: migration list does not reach schema version " +
                         std::to_string(kSchemaVersion));
  }
  // Read the version under the write lock so two openers cannot both migrate.
  if (Status s = sqlite::Exec(db, "BEGIN IMMEDIATE", "migrate schema"); !s.ok()) return s;
  auto fail = [db](Status s) {
    if (!sqlite3_get_autocommit(db)) sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
    return s;
  };
  StatusOr<int> version = SchemaVersion(db);
  if (!version.ok()) return fail(version.status());
  if (*version > kSchemaVersion) return fail(NewerSchemaError(*version));
  if (*version == kSchemaVersion) return sqlite::Exec(db, "COMMIT", "migrate schema");
  if (*version < 0) return fail(Status::Corruption("database schema version " + std::to_string(*version) + " is invalid"));

  for (int v = *version; v < kSchemaVersion; ++v) {
    if (Status s = sqlite::Exec(db, Migrations()[v], "migrate schema to version " + std::to_string(v + 1));
        !s.ok()) {
      return fail(s);
    }
  }
  if (Status s = sqlite::Exec(db, "PRAGMA user_version = " + std::to_string(kSchemaVersion),
                              "migrate schema");
      !s.ok()) {
    return fail(s);
  }
  if (Status s = sqlite::Exec(db, "COMMIT", "migrate schema"); !s.ok()) return fail(s);
  spdlog::info("ledger schema migrated from version {} to {}", *version, kSchemaVersion);
  return OkStatus();
}

Status CheckSchemaVersion(sqlite3* db, const std::string& path) {
  StatusOr<int> version = SchemaVersion(db);
  if (!version.ok()) return version.status();
  if (*version > kSchemaVersion) return NewerSchemaError(*version);
  if (*version == 0) return Status::InvalidArgument("database " + path + " is not an ercs ledger (schema version 0)");
  if (*version < kSchemaVersion) {
    return Status::InvalidArgument("database " + path + " has schema version " + std::to_string(*version) +
                         "; open it with the master once to migrate it to version " +
                         std::to_string(kSchemaVersion));
  }
  return OkStatus();
}

}  // namespace ercs
