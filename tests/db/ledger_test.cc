#include "db/ledger.h"
#include "db/schema.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <bit>
#include <csignal>
#include <cmath>
#include <cstring>
#include <limits>

#include "tests/db/ledger_fixture.h"

namespace ercs {
namespace {

using testing::LedgerTest;

// --- opening, schema, locking ---

TEST_F(LedgerTest, MigratesEmptyFileToCurrentSchema) {
  {
    auto ledger = OpenMaster();
    ASSERT_NE(ledger, nullptr);
    auto sweeps = ledger->Sweeps();
    ASSERT_TRUE(sweeps.ok()) << sweeps.status().message();
    EXPECT_TRUE(sweeps->empty());
  }
  EXPECT_EQ(RawInt("PRAGMA user_version"), kSchemaVersion);
  for (const char* table : {"sweeps", "experiments", "generations", "individuals", "jobs", "evaluations", "events"}) {
    EXPECT_EQ(RawInt(std::string("SELECT COUNT(*) FROM sqlite_master WHERE type='table' AND name='") + table + "'"), 1)
        << table;
  }
  for (const char* view : {"v_individuals", "v_evaluated_individuals", "v_generation_stats", "v_best"}) {
    EXPECT_EQ(RawInt(std::string("SELECT COUNT(*) FROM sqlite_master WHERE type='view' AND name='") + view + "'"), 1)
        << view;
  }
  // Reopening an up-to-date file changes nothing.
  auto again = OpenMaster();
  ASSERT_NE(again, nullptr);
  again.reset();
  EXPECT_EQ(RawInt("PRAGMA user_version"), kSchemaVersion);
}

// A version-1 ledger (before optimizers) migrates to the current version: its
// experiments ran the GA, and the views carry the optimizer as last column.
TEST_F(LedgerTest, MigratesVersionOneExperimentsToTheGaOptimizer) {
  // a file as ERCS left it at schema version 1, with one sweep of two experiments
  RawExec(std::string(MigrationSql(0)) + "; PRAGMA user_version = 1;" +
          "INSERT INTO sweeps (id, name, seed, config_text, config_hash, ercs_version, git_revision,"
          "                    bullet_version, created_at) VALUES (1, 's', 1, '', 'h', 'v', 'g', 'b', 't');"
          "INSERT INTO experiments (sweep_id, idx, morphology, morphology_text, task, replicate, gene_count)"
          "  VALUES (1, 0, 'snake-0', 'x', 0, 0, 4), (1, 1, 'snake-1', 'x', 0, 0, 4);");
  const int64_t id = 1;
  auto ledger = OpenMaster();
  ASSERT_NE(ledger, nullptr);
  EXPECT_EQ(RawInt("PRAGMA user_version"), kSchemaVersion);
  auto exps = ledger->Experiments(id);
  ASSERT_TRUE(exps.ok()) << exps.status().message();
  EXPECT_EQ((*exps)[0].optimizer, "ga");
  EXPECT_EQ((*exps)[1].optimizer, "ga");
  for (const char* view : {"v_individuals", "v_evaluated_individuals", "v_generation_stats", "v_best"}) {
    EXPECT_EQ(RawInt(std::string("SELECT COUNT(*) FROM pragma_table_info('") + view + "') WHERE name = 'optimizer'"),
              1)
        << view;
  }
}

TEST_F(LedgerTest, StoresEachExperimentsOptimizer) {
  auto ledger = OpenMaster();
  std::vector<ExperimentRecord> exps = Experiments();
  exps[1].optimizer = "sep-cmaes";
  auto id = ledger->CreateSweep(Sweep(), exps);
  ASSERT_TRUE(id.ok()) << id.status().message();
  auto back = ledger->Experiments(*id);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ((*back)[0].optimizer, "ga");
  EXPECT_EQ((*back)[1].optimizer, "sep-cmaes");
}

TEST_F(LedgerTest, ExtendSweepMovesStoredExperimentsWithTheirRowsAndAddsNewOnes) {
  auto ledger = OpenMaster();
  auto id = ledger->CreateSweep(Sweep(), Experiments());
  ASSERT_TRUE(id.ok()) << id.status().message();
  for (int e = 0; e < 2; ++e) {
    std::vector<IndividualRecord> gen = {Individual(0, {0.1 * (e + 1), 0.2, 0.3, 0.4})};
    ASSERT_TRUE(ledger->InsertGeneration(*id, e, 0, gen).ok());
    ASSERT_EQ(*ledger->CommitResult(Result(gen[0].job_id, 1.0 + e)), CommitOutcome::kAccepted);
    ASSERT_TRUE(ledger->MarkExperimentFinished(*id, e).ok());
  }
  ASSERT_TRUE(ledger->MarkSweepFinished(*id).ok());
  // a wrong mapping is refused and changes nothing
  EXPECT_TRUE(ledger->ExtendSweep(*id, "new", "h2", {0}, {}, false).IsInvalidArgument());
  // stored 1 (quadruped) moves to 2; a new experiment takes 1
  ExperimentRecord added = Experiments()[0];
  added.index = 1;
  added.replicate = 1;
  ASSERT_TRUE(ledger->ExtendSweep(*id, "new file", "h2", {0, 2}, {added}, true).ok());
  auto exps = ledger->Experiments(*id);
  ASSERT_TRUE(exps.ok());
  ASSERT_EQ(exps->size(), 3u);
  EXPECT_EQ((*exps)[1].morphology, "snake");
  EXPECT_EQ((*exps)[1].generation, -1);
  EXPECT_EQ((*exps)[2].morphology, "quadruped");
  EXPECT_EQ((*exps)[2].generation, 0);
  EXPECT_FALSE((*exps)[2].finished);  // reopened: more generations to run
  auto moved = ledger->Individuals(*id, 2, 0);
  ASSERT_TRUE(moved.ok());
  ASSERT_EQ(moved->size(), 1u);
  EXPECT_EQ((*moved)[0].genes, (std::vector<double>{0.2, 0.2, 0.3, 0.4}));
  auto jobs = ledger->Jobs(*id);
  ASSERT_TRUE(jobs.ok());
  EXPECT_EQ((*jobs)[1].experiment, 2);
  auto sweep = ledger->FindSweep("demo");
  EXPECT_EQ((**sweep).config_text, "new file");
  EXPECT_EQ((**sweep).config_hash, "h2");
  EXPECT_FALSE((**sweep).finished);
  EXPECT_EQ(RawText("PRAGMA foreign_key_check"), "");
}

TEST_F(LedgerTest, RecordWorkersKeepsThePresentOpenAndClosesTheRest) {
  auto ledger = OpenMaster();
  auto id = ledger->CreateSweep(Sweep(), Experiments());
  ASSERT_TRUE(id.ok()) << id.status().message();
  auto worker = [](std::string name, std::string state, int leases, int64_t results) {
    WorkerRecord w;
    w.worker = std::move(name);
    w.own = true;
    w.state = std::move(state);
    w.threads = 2;
    w.leases = leases;
    w.results = results;
    return w;
  };
  ASSERT_TRUE(ledger->RecordWorkers(*id, {worker("h:1", "waiting", 0, 0), worker("h:2", "ready", 2, 5)}).ok());
  usleep(3000);  // timestamps have millisecond resolution
  ASSERT_TRUE(ledger->RecordWorkers(*id, {worker("h:2", "drained", 1, 9)}).ok());
  auto rows = ledger->Workers(*id);
  ASSERT_TRUE(rows.ok()) << rows.status().message();
  ASSERT_EQ(rows->size(), 2u);
  const WorkerRecord one = (*rows)[0].worker == "h:1" ? (*rows)[0] : (*rows)[1];  // copies: `rows` is read again below
  const WorkerRecord two = (*rows)[0].worker == "h:2" ? (*rows)[0] : (*rows)[1];
  // h:1 was not seen the second time: it left when last seen
  EXPECT_EQ(one.state, "left");
  ASSERT_TRUE(one.left_at.has_value());
  EXPECT_EQ(*one.left_at, one.seen_at);
  // h:2 is open with what was seen last; it joined at the first sighting
  EXPECT_EQ(two.state, "drained");
  EXPECT_FALSE(two.left_at.has_value());
  EXPECT_EQ(two.leases, 1);
  EXPECT_EQ(two.results, 9);
  EXPECT_EQ(two.threads, 2);
  EXPECT_TRUE(two.own);
  EXPECT_LT(two.joined_at, two.seen_at);
  EXPECT_EQ(two.joined_at, one.joined_at);
  // the master stops: every row closes, holding nothing
  ASSERT_TRUE(ledger->RecordWorkers(*id, {}).ok());
  rows = ledger->Workers(*id);
  for (const WorkerRecord& w : *rows) {
    EXPECT_EQ(w.state, "left") << w.worker;
    EXPECT_EQ(w.leases, 0) << w.worker;
    EXPECT_TRUE(w.left_at.has_value()) << w.worker;
  }
  // a name seen again (a later run's pid) joins again
  usleep(3000);
  ASSERT_TRUE(ledger->RecordWorkers(*id, {worker("h:1", "ready", 0, 1)}).ok());
  rows = ledger->Workers(*id);
  const WorkerRecord& back = (*rows)[0].worker == "h:1" ? (*rows)[0] : (*rows)[1];
  EXPECT_EQ(back.state, "ready");
  EXPECT_FALSE(back.left_at.has_value());
  EXPECT_GT(back.joined_at, one.joined_at);
  // a state the schema does not know is refused, naming the worker
  Status bad = ledger->RecordWorkers(*id, {worker("h:3", "sleeping", 0, 0)});
  EXPECT_TRUE(bad.IsInvalidArgument()) << bad.message();
  EXPECT_NE(bad.message().find("h:3"), std::string::npos) << bad.message();
}

TEST_F(LedgerTest, UsesWalJournal) {
  auto ledger = OpenMaster();
  ASSERT_NE(ledger, nullptr);
  EXPECT_EQ(RawText("PRAGMA journal_mode"), "wal");
}

// Every commit is on disk when the call returns (a crash of the machine, not
// only of the process, keeps it): FULL is 2. A process kill alone could not
// tell (AcknowledgedResultsSurviveKill9 passes with OFF too).
TEST_F(LedgerTest, MasterConnectionSyncsEveryCommit) {
  auto ledger = OpenMaster();
  ASSERT_NE(ledger, nullptr);
  auto sync = ledger->QueryTextForTesting("PRAGMA synchronous");
  ASSERT_TRUE(sync.ok()) << sync.status().message();
  EXPECT_EQ(*sync, "2");
  auto fk = ledger->QueryTextForTesting("PRAGMA foreign_keys");
  ASSERT_TRUE(fk.ok());
  EXPECT_EQ(*fk, "1");
}

TEST_F(LedgerTest, RefusesNewerSchema) {
  OpenMaster().reset();
  RawExec("PRAGMA user_version = 99");
  const std::string expected = "database schema version 99 is newer than this ercs (supports up to " +
                               std::to_string(kSchemaVersion) + ")";
  auto master = Ledger::Open(path_, OpenMode::kMaster);
  ASSERT_FALSE(master.ok());
  EXPECT_EQ(master.status().message(), expected);
  EXPECT_TRUE(master.status().IsInvalidArgument());
  auto reader = Ledger::Open(path_, OpenMode::kReadOnly);
  ASSERT_FALSE(reader.ok());
  EXPECT_EQ(reader.status().message(), expected);
  EXPECT_TRUE(reader.status().IsInvalidArgument());
  EXPECT_EQ(RawInt("PRAGMA user_version"), 99);
}

TEST_F(LedgerTest, ReadOnlyRefusesFileThatIsNotALedger) {
  RawExec("CREATE TABLE other (x)");
  auto reader = Ledger::Open(path_, OpenMode::kReadOnly);
  ASSERT_FALSE(reader.ok());
  EXPECT_EQ(reader.status().message(), "database " + path_ + " is not an ercs ledger (schema version 0)");
  EXPECT_TRUE(reader.status().IsInvalidArgument());
}

TEST_F(LedgerTest, SecondMasterIsRefusedWhileFirstHoldsTheLock) {
  auto first = OpenMaster();
  ASSERT_NE(first, nullptr);
  auto second = Ledger::Open(path_, OpenMode::kMaster);
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.status().message(),
            "database " + path_ + " is in use by another master (pid " + std::to_string(getpid()) + ")");
  EXPECT_TRUE(second.status().IsBusy());
  // Readers are still welcome.
  auto reader = Ledger::Open(path_, OpenMode::kReadOnly);
  EXPECT_TRUE(reader.ok()) << reader.status().message();
  first.reset();
  auto third = Ledger::Open(path_, OpenMode::kMaster);
  EXPECT_TRUE(third.ok()) << third.status().message();
}

TEST_F(LedgerTest, ReadOnlyOpenOfMissingFileFailsWithoutCreatingIt) {
  auto reader = Ledger::Open(path_, OpenMode::kReadOnly);
  ASSERT_FALSE(reader.ok());
  EXPECT_EQ(reader.status().message(), "database " + path_ + " does not exist");
  EXPECT_TRUE(reader.status().IsNotFound());
  EXPECT_FALSE(std::filesystem::exists(path_));
}

TEST_F(LedgerTest, MasterOpenInMissingFolderFailsClearly) {
  const std::string path = (dir_ / "no" / "such" / "x.db").string();
  auto ledger = Ledger::Open(path, OpenMode::kMaster);
  ASSERT_FALSE(ledger.ok());
  EXPECT_EQ(ledger.status().message(), "open lock file " + path + ".lock: No such file or directory");
  EXPECT_TRUE(ledger.status().IsIOError());
}

TEST_F(LedgerTest, CreatesDatabaseFileWithMode0600) {
  auto ledger = OpenMaster();
  ASSERT_NE(ledger, nullptr);
  ASSERT_TRUE(ledger->CreateSweep(Sweep(), Experiments()).ok());
  for (const std::string& p : {path_, path_ + "-wal", path_ + ".lock"}) {
    struct stat st{};
    ASSERT_EQ(stat(p.c_str(), &st), 0) << p;
    EXPECT_EQ(st.st_mode & 0777, 0600u) << p;
  }
}

TEST_F(LedgerTest, ReadOnlyLedgerRefusesWrites) {
  OpenMaster().reset();
  auto reader = Ledger::Open(path_, OpenMode::kReadOnly);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  auto id = (*reader)->CreateSweep(Sweep(), Experiments());
  ASSERT_FALSE(id.ok());
  EXPECT_EQ(id.status().message(), "create sweep 'demo': ledger " + path_ + " is open read-only");
}

// --- sweeps and experiments ---

TEST_F(LedgerTest, CreatesAndFindsSweepWithProvenance) {
  auto ledger = OpenMaster();
  auto id = ledger->CreateSweep(Sweep(), Experiments());
  ASSERT_TRUE(id.ok()) << id.status().message();
  auto found = ledger->FindSweep("demo");
  ASSERT_TRUE(found.ok());
  ASSERT_TRUE(found->has_value());
  const SweepRecord& s = **found;
  EXPECT_EQ(s.id, *id);
  EXPECT_EQ(s.seed, 0xfedcba9876543210ULL);
  EXPECT_EQ(s.config_text, "name = \"demo\"\n");
  EXPECT_EQ(s.config_hash, "abc123");
  EXPECT_EQ(s.ercs_version, "0.1.0");
  EXPECT_EQ(s.git_revision, "deadbeef");
  EXPECT_EQ(s.bullet_version, "3.24");
  EXPECT_EQ(s.created_at, "2024-01-02T03:04:05Z");
  EXPECT_FALSE(s.finished);

  auto missing = ledger->FindSweep("other");
  ASSERT_TRUE(missing.ok());
  EXPECT_FALSE(missing->has_value());

  auto exps = ledger->Experiments(*id);
  ASSERT_TRUE(exps.ok());
  ASSERT_EQ(exps->size(), 2u);
  EXPECT_EQ((*exps)[1].morphology, "quadruped");
  EXPECT_EQ((*exps)[1].morphology_text, "quadruped text");
  EXPECT_EQ((*exps)[1].task, 1);
  EXPECT_EQ((*exps)[1].replicate, 1);
  EXPECT_EQ((*exps)[1].gene_count, 4);
  EXPECT_EQ((*exps)[1].generation, -1);  // none created yet

  ASSERT_TRUE(ledger->MarkExperimentFinished(*id, 1).ok());
  ASSERT_TRUE(ledger->MarkSweepFinished(*id).ok());
  EXPECT_TRUE((*ledger->Experiments(*id))[1].finished);
  EXPECT_TRUE((*ledger->Sweeps())[0].finished);
  Status bad = ledger->MarkExperimentFinished(*id, 7);
  EXPECT_EQ(bad.message(), "mark experiment 7 of sweep " + std::to_string(*id) + " finished: no such experiment");
}

TEST_F(LedgerTest, RefusesSecondSweepWithSameName) {
  auto ledger = OpenMaster();
  ASSERT_TRUE(ledger->CreateSweep(Sweep(), Experiments()).ok());
  auto again = ledger->CreateSweep(Sweep(), Experiments());
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.status().message(), "create sweep 'demo': a sweep with this name already exists (id 1)");
}

TEST_F(LedgerTest, FailedSweepCreationLeavesNoRows) {
  auto ledger = OpenMaster();
  auto exps = Experiments();
  exps[1].index = 0;  // duplicate primary key
  auto id = ledger->CreateSweep(Sweep(), exps);
  ASSERT_FALSE(id.ok());
  EXPECT_EQ(id.status().message(),
            "create sweep 'demo': experiment 0: UNIQUE constraint failed: experiments.sweep_id, experiments.idx");
  EXPECT_TRUE(id.status().IsInvalidArgument());
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM sweeps"), 0);
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM experiments"), 0);
}

// --- generations and the elite cache ---

TEST_F(LedgerTest, InsertGenerationSharesJobForIdenticalGenesWithinExperiment) {
  auto ledger = OpenMaster();
  int64_t sweep = *ledger->CreateSweep(Sweep(), Experiments());
  std::vector<IndividualRecord> gen0 = {Individual(0, {0.1, 0.2, 0.3, 0.4}), Individual(1, {0.5, 0.6, 0.7, 0.8}),
                                        Individual(2, {0.1, 0.2, 0.3, 0.4})};
  ASSERT_TRUE(ledger->InsertGeneration(sweep, 0, 0, gen0).ok());
  EXPECT_NE(gen0[0].job_id, 0);
  EXPECT_NE(gen0[0].job_id, gen0[1].job_id);
  EXPECT_EQ(gen0[0].job_id, gen0[2].job_id);

  // An elite carried into generation 1 points at its old job.
  std::vector<IndividualRecord> gen1 = {Individual(0, {0.5, 0.6, 0.7, 0.8}, 1), Individual(1, {0.9, 0.9, 0.9, 0.9}, 2)};
  gen1[1].parent_a = 0;
  gen1[1].parent_b = 1;
  ASSERT_TRUE(ledger->InsertGeneration(sweep, 0, 1, gen1).ok());
  EXPECT_EQ(gen1[0].job_id, gen0[1].job_id);
  EXPECT_NE(gen1[1].job_id, gen0[0].job_id);

  auto jobs = ledger->Jobs(sweep);
  ASSERT_TRUE(jobs.ok());
  ASSERT_EQ(jobs->size(), 3u);
  EXPECT_EQ((*jobs)[2].generation, 1);
  EXPECT_EQ((*jobs)[2].state, JobState::kPending);
  EXPECT_EQ((*ledger->Experiments(sweep))[0].generation, 1);

  auto stored = ledger->Individuals(sweep, 0, 1);
  ASSERT_TRUE(stored.ok());
  ASSERT_EQ(stored->size(), 2u);
  EXPECT_EQ((*stored)[1].origin, 2);
  EXPECT_EQ((*stored)[1].parent_a, 0);
  EXPECT_EQ((*stored)[1].parent_b, 1);
  EXPECT_EQ((*stored)[1].generation, 1);
  EXPECT_EQ((*stored)[1].job_id, gen1[1].job_id);
  EXPECT_EQ((*stored)[1].genes, gen1[1].genes);

  auto stats = ledger->Stats(sweep);
  ASSERT_TRUE(stats.ok());
  EXPECT_EQ(stats->individuals, 5);
  EXPECT_EQ(stats->results_reused, 2);
  EXPECT_EQ(stats->pending, 3);
}

TEST_F(LedgerTest, InsertGenerationDoesNotShareJobsAcrossExperiments) {
  auto ledger = OpenMaster();
  int64_t sweep = *ledger->CreateSweep(Sweep(), Experiments());
  std::vector<IndividualRecord> a = {Individual(0, {0.1, 0.2, 0.3, 0.4})};
  std::vector<IndividualRecord> b = {Individual(0, {0.1, 0.2, 0.3, 0.4})};
  ASSERT_TRUE(ledger->InsertGeneration(sweep, 0, 0, a).ok());
  ASSERT_TRUE(ledger->InsertGeneration(sweep, 1, 0, b).ok());
  EXPECT_NE(a[0].job_id, b[0].job_id);
  EXPECT_EQ(ledger->Jobs(sweep)->size(), 2u);
}

TEST_F(LedgerTest, InsertGenerationIsIdempotent) {
  auto ledger = OpenMaster();
  int64_t sweep = *ledger->CreateSweep(Sweep(), Experiments());
  std::vector<IndividualRecord> gen0 = {Individual(0, {0.1, 0.2, 0.3, 0.4}), Individual(1, {0.5, 0.6, 0.7, 0.8})};
  ASSERT_TRUE(ledger->InsertGeneration(sweep, 0, 0, gen0).ok());
  std::vector<IndividualRecord> again = {Individual(0, {0.1, 0.2, 0.3, 0.4}), Individual(1, {0.5, 0.6, 0.7, 0.8})};
  ASSERT_TRUE(ledger->InsertGeneration(sweep, 0, 0, again).ok());
  EXPECT_EQ(again[0].job_id, gen0[0].job_id);
  EXPECT_EQ(again[1].job_id, gen0[1].job_id);
  EXPECT_EQ(ledger->Stats(sweep)->individuals, 2);

  std::vector<IndividualRecord> different = {Individual(0, {0.1, 0.2, 0.3, 0.4}), Individual(1, {0.5, 0.6, 0.7, 0.9})};
  Status s = ledger->InsertGeneration(sweep, 0, 0, different);
  EXPECT_EQ(s.message(), "insert generation 0 of experiment 0: already stored with a different population");
  EXPECT_TRUE(s.IsInvalidArgument());
  EXPECT_EQ(different[1].job_id, 0);
}

TEST_F(LedgerTest, InsertGenerationRejectsWrongGeneCountAndUnknownExperiment) {
  auto ledger = OpenMaster();
  int64_t sweep = *ledger->CreateSweep(Sweep(), Experiments());
  std::vector<IndividualRecord> bad = {Individual(0, {0.1, 0.2, 0.3, 0.4}), Individual(1, {0.1, 0.2})};
  Status wrong_count = ledger->InsertGeneration(sweep, 0, 0, bad);
  EXPECT_EQ(wrong_count.message(),
            "insert generation 0 of experiment 0: individual 1 has 2 genes, the experiment expects 4");
  EXPECT_TRUE(wrong_count.IsInvalidArgument());
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM jobs"), 0);
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM generations"), 0);
  std::vector<IndividualRecord> ok = {Individual(0, {0.1, 0.2, 0.3, 0.4})};
  Status unknown = ledger->InsertGeneration(sweep, 5, 0, ok);
  EXPECT_EQ(unknown.message(),
            "insert generation 0 of experiment 5: sweep " + std::to_string(sweep) + " has no experiment 5");
  EXPECT_TRUE(unknown.IsNotFound());
}

TEST_F(LedgerTest, InsertGenerationRejectsADuplicateIndexAsBadInput) {
  auto ledger = OpenMaster();
  int64_t sweep = *ledger->CreateSweep(Sweep(), Experiments());
  std::vector<IndividualRecord> twice = {Individual(0, {0.1, 0.2, 0.3, 0.4}), Individual(0, {0.5, 0.6, 0.7, 0.8})};
  Status s = ledger->InsertGeneration(sweep, 0, 0, twice);
  EXPECT_EQ(s.message(),
            "insert generation 0 of experiment 0: individual 0: UNIQUE constraint failed: individuals.sweep_id, "
            "individuals.experiment, individuals.generation, individuals.idx");
  EXPECT_TRUE(s.IsInvalidArgument());
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM individuals"), 0);
}

TEST_F(LedgerTest, GenesRoundTripBitExactly) {
  auto ledger = OpenMaster();
  std::vector<ExperimentRecord> exps = Experiments();
  exps[0].gene_count = 8;
  int64_t sweep = *ledger->CreateSweep(Sweep(), exps);
  const std::vector<double> genes = {0.1,
                                     1.0 / 3.0,
                                     std::numeric_limits<double>::denorm_min(),
                                     2.5e-310,  // another subnormal
                                     -0.0,
                                     std::numeric_limits<double>::max(),
                                     std::nextafter(1.0, 2.0),
                                     -123456.78901234567};
  std::vector<IndividualRecord> gen0 = {Individual(0, genes)};
  ASSERT_TRUE(ledger->InsertGeneration(sweep, 0, 0, gen0).ok());
  ledger.reset();

  auto reader = Ledger::Open(path_, OpenMode::kReadOnly);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  auto back = (*reader)->Individuals(sweep, 0, 0);
  ASSERT_TRUE(back.ok()) << back.status().message();
  ASSERT_EQ(back->size(), 1u);
  ASSERT_EQ((*back)[0].genes.size(), genes.size());
  for (size_t i = 0; i < genes.size(); ++i) {
    EXPECT_EQ(std::bit_cast<uint64_t>((*back)[0].genes[i]), std::bit_cast<uint64_t>(genes[i])) << "gene " << i;
  }
  auto jobs = (*reader)->Jobs(sweep);
  ASSERT_TRUE(jobs.ok());
  EXPECT_EQ(std::memcmp((*jobs)[0].genes.data(), genes.data(), genes.size() * sizeof(double)), 0);
  // -0.0 and 0.0 are different genes: the cache key is the bits.
  EXPECT_EQ(RawInt("SELECT length(genes) FROM jobs"), 64);
}

// --- jobs and results ---

class LedgerJobsTest : public LedgerTest {
 protected:
  void SetUp() override {
    LedgerTest::SetUp();
    ledger_ = OpenMaster();
    ASSERT_NE(ledger_, nullptr);
    sweep_ = *ledger_->CreateSweep(Sweep(), Experiments());
    gen0_ = {Individual(0, {0.1, 0.2, 0.3, 0.4}), Individual(1, {0.5, 0.6, 0.7, 0.8})};
    ASSERT_TRUE(ledger_->InsertGeneration(sweep_, 0, 0, gen0_).ok());
    job_ = gen0_[0].job_id;
  }

  JobRecord Job(int64_t id) {
    auto jobs = ledger_->Jobs(sweep_);
    EXPECT_TRUE(jobs.ok()) << jobs.status().message();
    if (!jobs.ok()) return {};
    for (const JobRecord& j : *jobs) {
      if (j.id == id) return j;
    }
    ADD_FAILURE() << "no job " << id;
    return {};
  }

  std::unique_ptr<Ledger> ledger_;
  int64_t sweep_ = 0;
  std::vector<IndividualRecord> gen0_;
  int64_t job_ = 0;
};

TEST_F(LedgerJobsTest, RecordLeaseMarksJobLeased) {
  ASSERT_TRUE(ledger_->RecordLease(job_, 1, "host:7", 12.5).ok());
  JobRecord j = Job(job_);
  EXPECT_EQ(j.state, JobState::kLeased);
  EXPECT_EQ(j.attempts, 1);
  EXPECT_EQ(j.lease_worker, "host:7");
  EXPECT_EQ(j.lease_expiry, 12.5);
  EXPECT_EQ(ledger_->Jobs(sweep_, JobState::kLeased)->size(), 1u);
  EXPECT_EQ(ledger_->Jobs(sweep_, JobState::kPending)->size(), 1u);
  EXPECT_EQ(ledger_->RecordLease(999, 1, "host:7", 1).message(), "record lease of job 999: no job 999");
}

TEST_F(LedgerJobsTest, CommitResultStoresEvaluationAndMarksJobDone) {
  ASSERT_TRUE(ledger_->RecordLease(job_, 1, "host:42", 10).ok());
  EvaluationRecord r = Result(job_, 3.25);
  r.invalid_reason = "";
  auto outcome = ledger_->CommitResult(r);
  ASSERT_TRUE(outcome.ok()) << outcome.status().message();
  EXPECT_EQ(*outcome, CommitOutcome::kAccepted);
  EXPECT_EQ(Job(job_).state, JobState::kDone);
  EXPECT_EQ(Job(job_).lease_worker, "");
  auto e = ledger_->Evaluation(job_);
  ASSERT_TRUE(e.ok());
  ASSERT_TRUE(e->has_value());
  EXPECT_EQ((*e)->fitness, 3.25);
  EXPECT_TRUE((*e)->valid);
  EXPECT_EQ((*e)->energy, 1.5);
  EXPECT_EQ((*e)->steps, 3600);
  EXPECT_EQ((*e)->wall_s, 0.25);
  EXPECT_EQ((*e)->worker, "host:42");
  EXPECT_EQ((*e)->attempt, 1);
  EXPECT_FALSE(ledger_->Evaluation(gen0_[1].job_id)->has_value());
}

TEST_F(LedgerJobsTest, SecondResultForDoneJobIsCountedAsDuplicateNotStored) {
  ASSERT_EQ(*ledger_->CommitResult(Result(job_, 3.25)), CommitOutcome::kAccepted);
  EvaluationRecord late = Result(job_, 99.0);
  late.attempt = 2;
  auto outcome = ledger_->CommitResult(late);
  ASSERT_TRUE(outcome.ok());
  EXPECT_EQ(*outcome, CommitOutcome::kDuplicate);
  EXPECT_EQ((*ledger_->Evaluation(job_))->fitness, 3.25);
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM evaluations"), 1);
  auto stats = ledger_->Stats(sweep_);
  EXPECT_EQ(stats->duplicates, 1);
  EXPECT_EQ(stats->evaluations, 1);
}

TEST_F(LedgerJobsTest, ResultForUnknownJobIsReportedAndNotStored) {
  auto outcome = ledger_->CommitResult(Result(12345, 1.0));
  ASSERT_TRUE(outcome.ok());
  EXPECT_EQ(*outcome, CommitOutcome::kUnknownJob);
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM evaluations"), 0);
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM events"), 0);
}

TEST_F(LedgerJobsTest, NonFiniteFitnessIsRefused) {
  auto outcome = ledger_->CommitResult(Result(job_, std::nan("")));
  ASSERT_FALSE(outcome.ok());
  EXPECT_EQ(outcome.status().message(), "commit result for job " + std::to_string(job_) +
                                            ": fitness nan is not finite (count it with CountRejected)");
  EXPECT_EQ(Job(job_).state, JobState::kPending);
}

TEST_F(LedgerJobsTest, RejectedResultsAreCounted) {
  ASSERT_TRUE(ledger_->CountRejected(job_, "fitness is NaN").ok());
  ASSERT_TRUE(ledger_->CountRejected(777, "unknown job: nothing to count").ok());
  EXPECT_EQ(ledger_->Stats(sweep_)->rejected, 1);
  EXPECT_EQ(RawText("SELECT detail FROM events WHERE kind = 'rejected'"), "fitness is NaN");
}

TEST_F(LedgerJobsTest, ReleaseRequeuesLeasedJob) {
  ASSERT_TRUE(ledger_->RecordLease(job_, 1, "host:1", 10).ok());
  auto state = ledger_->ReleaseJob(job_, "lease deadline passed", /*worker_died=*/false);
  ASSERT_TRUE(state.ok()) << state.status().message();
  EXPECT_EQ(*state, JobState::kPending);
  JobRecord j = Job(job_);
  EXPECT_EQ(j.state, JobState::kPending);
  EXPECT_EQ(j.attempts, 1);  // kept
  EXPECT_EQ(j.deaths, 0);
  EXPECT_EQ(j.lease_worker, "");
  EXPECT_EQ(ledger_->Stats(sweep_)->requeues, 1);
}

TEST_F(LedgerJobsTest, QuarantinesAfterThreeDeaths) {
  for (int attempt = 1; attempt <= 3; ++attempt) {
    ASSERT_TRUE(ledger_->RecordLease(job_, attempt, "host:" + std::to_string(attempt), 10).ok());
    auto state = ledger_->ReleaseJob(job_, "worker disconnected", /*worker_died=*/true);
    ASSERT_TRUE(state.ok()) << state.status().message();
    EXPECT_EQ(*state, attempt < 3 ? JobState::kPending : JobState::kQuarantined) << attempt;
    EXPECT_EQ(Job(job_).deaths, attempt);
  }
  JobRecord j = Job(job_);
  EXPECT_EQ(j.state, JobState::kQuarantined);
  EXPECT_EQ(j.attempts, 3);
  EXPECT_EQ(j.failure, "worker disconnected");
  auto stats = ledger_->Stats(sweep_);
  EXPECT_EQ(stats->requeues, 2);
  EXPECT_EQ(stats->quarantined, 1);
  // A late result for a quarantined job does not change it.
  EXPECT_EQ(*ledger_->CommitResult(Result(job_, 1.0)), CommitOutcome::kDuplicate);
  EXPECT_EQ(Job(job_).state, JobState::kQuarantined);
  // Leasing a quarantined job is a bug in the caller.
  EXPECT_EQ(ledger_->RecordLease(job_, 4, "host:4", 10).message(),
            "record lease of job " + std::to_string(job_) + ": job is quarantined");
}

TEST_F(LedgerJobsTest, TimeoutsWithoutDeathsNeverQuarantine) {
  for (int attempt = 1; attempt <= 5; ++attempt) {
    ASSERT_TRUE(ledger_->RecordLease(job_, attempt, "host:1", 10).ok());
    EXPECT_EQ(*ledger_->ReleaseJob(job_, "deadline", false), JobState::kPending);
  }
  EXPECT_EQ(Job(job_).deaths, 0);
  EXPECT_EQ(ledger_->Stats(sweep_)->requeues, 5);
}

TEST_F(LedgerJobsTest, ReleaseAfterResultLeavesJobDone) {
  ASSERT_TRUE(ledger_->RecordLease(job_, 1, "host:1", 10).ok());
  ASSERT_EQ(*ledger_->CommitResult(Result(job_, 2.0)), CommitOutcome::kAccepted);
  EXPECT_EQ(*ledger_->ReleaseJob(job_, "worker died", true), JobState::kDone);
  EXPECT_EQ(Job(job_).deaths, 0);
  EXPECT_EQ(ledger_->Stats(sweep_)->requeues, 0);
}

TEST_F(LedgerJobsTest, QuarantineJobRecordsReason) {
  ASSERT_TRUE(ledger_->RecordLease(job_, 1, "host:1", 10).ok());
  ASSERT_TRUE(ledger_->QuarantineJob(job_, "worker: genes outside domain").ok());
  EXPECT_EQ(Job(job_).state, JobState::kQuarantined);
  EXPECT_EQ(Job(job_).failure, "worker: genes outside domain");
  EXPECT_EQ(ledger_->QuarantineJob(4242, "x").message(), "quarantine job 4242: no job 4242");
}

TEST_F(LedgerJobsTest, RequeueAllLeasedAtMasterStart) {
  ASSERT_TRUE(ledger_->RecordLease(gen0_[0].job_id, 1, "host:1", 10).ok());
  ASSERT_TRUE(ledger_->RecordLease(gen0_[1].job_id, 1, "host:2", 10).ok());
  ASSERT_EQ(*ledger_->CommitResult(Result(gen0_[1].job_id, 2.0)), CommitOutcome::kAccepted);
  ledger_.reset();  // the master "crashes" with one job leased

  ledger_ = OpenMaster();
  auto n = ledger_->RequeueAllLeased(sweep_);
  ASSERT_TRUE(n.ok()) << n.status().message();
  EXPECT_EQ(*n, 1);
  auto stats = ledger_->Stats(sweep_);
  EXPECT_EQ(stats->pending, 1);
  EXPECT_EQ(stats->leased, 0);
  EXPECT_EQ(stats->done, 1);
  EXPECT_EQ(stats->requeues, 1);
  EXPECT_EQ(*ledger_->RequeueAllLeased(sweep_), 0);
}

TEST_F(LedgerJobsTest, StatsCountEverything) {
  // gen 1 reuses both genes of gen 0 and adds one.
  std::vector<IndividualRecord> gen1 = {Individual(0, {0.1, 0.2, 0.3, 0.4}, 1), Individual(1, {0.5, 0.6, 0.7, 0.8}, 1),
                                        Individual(2, {0.9, 0.9, 0.9, 0.9}, 2)};
  ASSERT_TRUE(ledger_->InsertGeneration(sweep_, 0, 1, gen1).ok());
  const int64_t a = gen0_[0].job_id, b = gen0_[1].job_id, c = gen1[2].job_id;
  ASSERT_TRUE(ledger_->RecordLease(a, 1, "w1", 1).ok());
  ASSERT_TRUE(ledger_->ReleaseJob(a, "timeout", false).ok());
  ASSERT_TRUE(ledger_->RecordLease(a, 2, "w2", 1).ok());
  ASSERT_EQ(*ledger_->CommitResult(Result(a, 1.0)), CommitOutcome::kAccepted);
  ASSERT_EQ(*ledger_->CommitResult(Result(a, 1.0)), CommitOutcome::kDuplicate);
  ASSERT_TRUE(ledger_->CountRejected(b, "NaN").ok());
  ASSERT_TRUE(ledger_->RecordLease(b, 1, "w1", 1).ok());
  ASSERT_TRUE(ledger_->QuarantineJob(c, "bad").ok());

  auto st = ledger_->Stats(sweep_);
  ASSERT_TRUE(st.ok()) << st.status().message();
  EXPECT_EQ(st->individuals, 5);
  EXPECT_EQ(st->evaluations, 1);
  EXPECT_EQ(st->results_reused, 2);
  EXPECT_EQ(st->requeues, 1);
  EXPECT_EQ(st->duplicates, 1);
  EXPECT_EQ(st->rejected, 1);
  EXPECT_EQ(st->quarantined, 1);
  EXPECT_EQ(st->pending, 0);
  EXPECT_EQ(st->leased, 1);
  EXPECT_EQ(st->done, 1);
}

TEST_F(LedgerJobsTest, VerificationReplacesTheStoredResultInPlaceAndIsCounted) {
  ASSERT_EQ(*ledger_->CommitResult(Result(job_, 3.25)), CommitOutcome::kAccepted);
  EvaluationRecord agreed = Result(job_, 3.5);
  agreed.worker = "host:9";
  agreed.attempt = 3;
  ASSERT_TRUE(ledger_->ReplaceEvaluation(agreed).ok());
  auto e = ledger_->Evaluation(job_);
  ASSERT_TRUE(e.ok() && e->has_value());
  EXPECT_EQ((*e)->fitness, 3.5);
  EXPECT_EQ((*e)->worker, "host:9");
  // one row per job: the export never holds the verification as a second result
  auto st = ledger_->Stats(sweep_);
  ASSERT_TRUE(st.ok());
  EXPECT_EQ(st->evaluations, 1);
  EXPECT_EQ(ledger_->ReplaceEvaluation(Result(gen0_[1].job_id, 1)).message(),
            "replace the result of job " + std::to_string(gen0_[1].job_id) + ": job " +
                std::to_string(gen0_[1].job_id) + " has no stored result to replace");

  VerificationRecord v;
  v.job_id = job_;
  v.purpose = "sample";
  v.outcome = "mismatch";
  v.first_worker = "host:1";
  v.first_fitness = 3.25;
  v.workers = "host:2,host:9";
  v.fitness = 3.5;
  v.corrected = true;
  ASSERT_TRUE(ledger_->RecordVerification(sweep_, v).ok());
  v.outcome = "unverified";
  v.fitness.reset();
  v.corrected = false;
  ASSERT_TRUE(ledger_->RecordVerification(sweep_, v).ok());
  ASSERT_TRUE(ledger_->QuarantineWorker(sweep_, "host:1", "not reproduced").ok());
  ASSERT_TRUE(ledger_->QuarantineWorker(sweep_, "host:1", "again").ok());  // idempotent
  auto all = ledger_->Verifications(sweep_);
  ASSERT_TRUE(all.ok()) << all.status().message();
  ASSERT_EQ(all->size(), 2u);
  EXPECT_EQ((*all)[0].fitness, 3.5);
  EXPECT_FALSE((*all)[1].fitness.has_value());
  EXPECT_EQ(*ledger_->QuarantinedWorkers(sweep_), std::vector<std::string>{"host:1"});
  st = ledger_->Stats(sweep_);
  EXPECT_EQ(st->verification_mismatches, 1);
  EXPECT_EQ(st->unverified, 1);
  EXPECT_EQ(st->results_corrected, 1);
  EXPECT_EQ(st->workers_quarantined, 1);
  EXPECT_EQ(st->verified, 0);
  // the schema refuses an outcome it does not know
  v.outcome = "maybe";
  EXPECT_FALSE(ledger_->RecordVerification(sweep_, v).ok());
}

TEST_F(LedgerJobsTest, GenerationStatsAndBestFollowResults) {
  std::vector<IndividualRecord> gen1 = {Individual(0, {0.5, 0.6, 0.7, 0.8}, 1), Individual(1, {0.9, 0.9, 0.9, 0.9}, 2)};
  ASSERT_TRUE(ledger_->InsertGeneration(sweep_, 0, 1, gen1).ok());
  ASSERT_EQ(*ledger_->CommitResult(Result(gen0_[0].job_id, 1.0)), CommitOutcome::kAccepted);
  ASSERT_EQ(*ledger_->CommitResult(Result(gen0_[1].job_id, 4.0)), CommitOutcome::kAccepted);

  auto gens = ledger_->GenerationStats(sweep_, 0);
  ASSERT_TRUE(gens.ok()) << gens.status().message();
  ASSERT_EQ(gens->size(), 2u);
  EXPECT_EQ((*gens)[0].best, 4.0);
  EXPECT_EQ((*gens)[0].mean, 2.5);
  EXPECT_TRUE((*gens)[0].complete);
  EXPECT_EQ((*gens)[1].evaluated, 1);  // the elite's shared result
  EXPECT_EQ((*gens)[1].best, 4.0);
  EXPECT_FALSE((*gens)[1].complete);

  ASSERT_EQ(*ledger_->CommitResult(Result(gen1[1].job_id, -1000.0, false)), CommitOutcome::kAccepted);
  gens = ledger_->GenerationStats(sweep_, 0);
  EXPECT_TRUE((*gens)[1].complete);
  EXPECT_EQ((*gens)[1].valid, 1);
  EXPECT_EQ((*gens)[1].mean, (4.0 - 1000.0) / 2);

  // The best is first found in generation 0 (the elite repeats it in 1).
  auto best = ledger_->BestPerExperiment(sweep_);
  ASSERT_TRUE(best.ok()) << best.status().message();
  ASSERT_EQ(best->size(), 1u);
  EXPECT_EQ((*best)[0].experiment, 0);
  EXPECT_EQ((*best)[0].fitness, 4.0);
  EXPECT_EQ((*best)[0].generation, 0);
  EXPECT_EQ((*best)[0].index, 1);
  EXPECT_EQ((*best)[0].genes, (std::vector<double>{0.5, 0.6, 0.7, 0.8}));
}

// Ties in fitness go to the earliest generation, then the lowest index (the
// order of v_best); an experiment with nothing evaluated has no best.
TEST_F(LedgerJobsTest, BestPerExperimentBreaksTiesByGenerationThenIndex) {
  std::vector<IndividualRecord> more = {Individual(2, {0.9, 0.1, 0.1, 0.1}), Individual(3, {0.2, 0.9, 0.1, 0.1})};
  std::vector<IndividualRecord> gen1 = {Individual(0, {0.3, 0.3, 0.9, 0.1}), Individual(1, {0.4, 0.4, 0.4, 0.9})};
  ASSERT_TRUE(ledger_->InsertGeneration(sweep_, 0, 1, gen1).ok());
  ASSERT_EQ(*ledger_->CommitResult(Result(gen0_[0].job_id, 2.0)), CommitOutcome::kAccepted);
  ASSERT_EQ(*ledger_->CommitResult(Result(gen0_[1].job_id, 7.0)), CommitOutcome::kAccepted);
  ASSERT_EQ(*ledger_->CommitResult(Result(gen1[0].job_id, 7.0)), CommitOutcome::kAccepted);  // tie, later
  ASSERT_EQ(*ledger_->CommitResult(Result(gen1[1].job_id, 7.0)), CommitOutcome::kAccepted);
  auto best = ledger_->BestPerExperiment(sweep_);
  ASSERT_TRUE(best.ok()) << best.status().message();
  ASSERT_EQ(best->size(), 1u);  // experiment 1 has no individuals
  EXPECT_EQ((*best)[0].fitness, 7.0);
  EXPECT_EQ((*best)[0].generation, 0);
  EXPECT_EQ((*best)[0].index, 1);
  // the same as the view
  EXPECT_EQ(RawInt("SELECT generation * 100 + \"index\" FROM v_best WHERE experiment = 0"), 1);

  // an invalid best still counts by fitness, as in the view
  ASSERT_TRUE(ledger_->InsertGeneration(sweep_, 1, 0, more).ok());
  ASSERT_EQ(*ledger_->CommitResult(Result(more[1].job_id, 3.0, false)), CommitOutcome::kAccepted);
  best = ledger_->BestPerExperiment(sweep_);
  ASSERT_EQ(best->size(), 2u);
  EXPECT_EQ((*best)[1].experiment, 1);
  EXPECT_EQ((*best)[1].index, 3);
  EXPECT_FALSE((*best)[1].valid);
  EXPECT_EQ(RawInt("SELECT \"index\" FROM v_best WHERE experiment = 1"), 3);
}

// --- failures ---

// A full disk, simulated by capping the file's size on the ledger's own
// connection: the call fails with a clear Status, nothing partial is left.
TEST_F(LedgerJobsTest, FailedCommitOnFullDiskLeavesDatabaseConsistent) {
  const int64_t pages = RawInt("PRAGMA page_count");
  ASSERT_TRUE(ledger_->ExecuteForTesting("PRAGMA max_page_count = " + std::to_string(pages)).ok());

  std::vector<IndividualRecord> big;
  for (int i = 0; i < 2000; ++i) big.push_back(Individual(i, {0.001 * i, 0.2, 0.3, 0.4}));
  Status s = ledger_->InsertGeneration(sweep_, 0, 1, big);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "insert generation 1 of experiment 0: database or disk is full");
  EXPECT_TRUE(s.IsIOError());
  EXPECT_EQ(big[0].job_id, 0);

  // A commit that fails keeps the job as it was.
  std::string text(1 << 20, 'x');
  EvaluationRecord r = Result(job_, 2.0);
  r.invalid_reason = text;
  auto outcome = ledger_->CommitResult(r);
  ASSERT_FALSE(outcome.ok());
  EXPECT_EQ(outcome.status().message(), "commit result for job " + std::to_string(job_) + ": database or disk is full");
  EXPECT_TRUE(outcome.status().IsIOError());

  EXPECT_EQ(RawText("PRAGMA integrity_check"), "ok");
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM generations"), 1);
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM individuals"), 2);
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM jobs"), 2);
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM evaluations"), 0);
  EXPECT_EQ(Job(job_).state, JobState::kPending);

  // Once space is back the ledger carries on.
  ASSERT_TRUE(ledger_->ExecuteForTesting("PRAGMA max_page_count = 1073741823").ok());
  EXPECT_TRUE(ledger_->InsertGeneration(sweep_, 0, 1, big).ok());
  EXPECT_EQ(*ledger_->CommitResult(r), CommitOutcome::kAccepted);
  EXPECT_EQ(RawText("PRAGMA integrity_check"), "ok");
}

TEST_F(LedgerJobsTest, DamagedGeneBlobIsCorruption) {
  RawExec("UPDATE jobs SET genes = x'0102' WHERE id = " + std::to_string(job_));
  auto jobs = ledger_->Jobs(sweep_);
  ASSERT_FALSE(jobs.ok());
  EXPECT_TRUE(jobs.status().IsCorruption());
  EXPECT_EQ(jobs.status().message(), "list jobs of sweep " + std::to_string(sweep_) + ": job " +
                                         std::to_string(job_) + ": gene blob of 2 bytes is not a whole number of doubles");
  auto individuals = ledger_->Individuals(sweep_, 0, 0);
  ASSERT_FALSE(individuals.ok());
  EXPECT_TRUE(individuals.status().IsCorruption());
}

TEST_F(LedgerJobsTest, BatchIsInvisibleToReadersUntilCommittedThenDurableAsAWhole) {
  auto reader = Ledger::Open(path_, OpenMode::kReadOnly);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  ASSERT_TRUE(ledger_->BeginBatch().ok());
  EXPECT_TRUE(ledger_->InBatch());
  ASSERT_TRUE(ledger_->RecordLease(job_, 1, "host:1", 5).ok());
  ASSERT_EQ(*ledger_->CommitResult(Result(job_, 2.0)), CommitOutcome::kAccepted);
  ASSERT_TRUE(ledger_->RecordLease(gen0_[1].job_id, 1, "host:1", 5).ok());
  // the batch's own reads see its writes; another connection does not
  EXPECT_EQ(ledger_->Stats(sweep_)->evaluations, 1);
  EXPECT_EQ((*reader)->Stats(sweep_)->evaluations, 0);
  EXPECT_EQ((*reader)->Stats(sweep_)->leased, 0);
  EXPECT_EQ(ledger_->BeginBatch().message(), "begin batch: a batch is already open");
  ASSERT_TRUE(ledger_->CommitBatch().ok());
  EXPECT_FALSE(ledger_->InBatch());
  EXPECT_EQ((*reader)->Stats(sweep_)->evaluations, 1);
  EXPECT_EQ((*reader)->Stats(sweep_)->leased, 1);
  EXPECT_EQ(ledger_->CommitBatch().message(), "commit batch: no batch is open");
}

TEST_F(LedgerJobsTest, RolledBackBatchLeavesNothing) {
  ASSERT_TRUE(ledger_->BeginBatch().ok());
  ASSERT_TRUE(ledger_->RecordLease(job_, 1, "host:1", 5).ok());
  ASSERT_EQ(*ledger_->CommitResult(Result(job_, 2.0)), CommitOutcome::kAccepted);
  ledger_->RollbackBatch();
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM evaluations"), 0);
  EXPECT_EQ(Job(job_).state, JobState::kPending);
  EXPECT_EQ(Job(job_).attempts, 0);
  // and the ledger carries on outside a batch
  EXPECT_EQ(*ledger_->CommitResult(Result(job_, 2.0)), CommitOutcome::kAccepted);
}

TEST_F(LedgerJobsTest, AFailedWriteDoomsTheWholeBatch) {
  ASSERT_TRUE(ledger_->BeginBatch().ok());
  ASSERT_EQ(*ledger_->CommitResult(Result(job_, 2.0)), CommitOutcome::kAccepted);
  EXPECT_EQ(ledger_->RecordLease(999, 1, "host:7", 1).message(), "record lease of job 999: no job 999");
  // later writes of the batch are refused, and the commit rolls everything back
  EXPECT_EQ(ledger_->RecordLease(gen0_[1].job_id, 1, "host:7", 1).message(),
            "record lease of job " + std::to_string(gen0_[1].job_id) + ": an earlier write of this batch failed");
  EXPECT_EQ(ledger_->CommitBatch().message(),
            "batch rolled back: record lease of job 999: no job 999");
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM evaluations"), 0);
  EXPECT_EQ(Job(job_).state, JobState::kPending);
}

TEST_F(LedgerJobsTest, BatchThatHitsAFullDiskFailsAndLeavesTheDatabaseAsBefore) {
  ASSERT_TRUE(ledger_->BeginBatch().ok());
  ASSERT_TRUE(ledger_->RecordLease(job_, 1, "host:1", 5).ok());
  const int64_t pages = RawInt("PRAGMA page_count");
  ASSERT_TRUE(ledger_->ExecuteForTesting("PRAGMA max_page_count = " + std::to_string(pages)).ok());
  EvaluationRecord r = Result(job_, 2.0);
  r.invalid_reason = std::string(1 << 20, 'x');
  EXPECT_FALSE(ledger_->CommitResult(r).ok());
  EXPECT_FALSE(ledger_->CommitBatch().ok());
  EXPECT_FALSE(ledger_->InBatch());
  EXPECT_EQ(RawText("PRAGMA integrity_check"), "ok");
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM evaluations"), 0);
  EXPECT_EQ(Job(job_).state, JobState::kPending);
  ASSERT_TRUE(ledger_->ExecuteForTesting("PRAGMA max_page_count = 1073741823").ok());
  EXPECT_EQ(*ledger_->CommitResult(Result(job_, 2.0)), CommitOutcome::kAccepted);
}

TEST_F(LedgerJobsTest, ReaderSeesCommittedResultsWhileMasterWrites) {
  auto reader = Ledger::Open(path_, OpenMode::kReadOnly);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  EXPECT_EQ((*reader)->Stats(sweep_)->evaluations, 0);
  ASSERT_EQ(*ledger_->CommitResult(Result(job_, 2.0)), CommitOutcome::kAccepted);
  EXPECT_EQ((*reader)->Stats(sweep_)->evaluations, 1);
}

// A master killed with SIGKILL mid-sweep loses no result it had committed:
// the child reports each job id only after CommitResult returned.
TEST_F(LedgerTest, AcknowledgedResultsSurviveKill9) {
  std::vector<IndividualRecord> gen0;
  int64_t sweep = 0;
  {
    auto ledger = OpenMaster();
    sweep = *ledger->CreateSweep(Sweep(), Experiments());
    for (int i = 0; i < 400; ++i) gen0.push_back(Individual(i, {0.001 * i, 0.2, 0.3, 0.4}));
    ASSERT_TRUE(ledger->InsertGeneration(sweep, 0, 0, gen0).ok());
  }
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(fds[0]);
    auto ledger = Ledger::Open(path_, OpenMode::kMaster);
    if (!ledger.ok()) _exit(3);
    for (const IndividualRecord& ind : gen0) {
      auto outcome = (*ledger)->CommitResult(Result(ind.job_id, ind.index));
      if (!outcome.ok() || *outcome != CommitOutcome::kAccepted) _exit(4);
      int64_t id = ind.job_id;
      if (write(fds[1], &id, sizeof id) != sizeof id) _exit(5);
    }
    _exit(0);
  }
  close(fds[1]);
  std::vector<int64_t> acked;
  int64_t id = 0;
  while (acked.size() < 50 && read(fds[0], &id, sizeof id) == sizeof id) acked.push_back(id);
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  while (read(fds[0], &id, sizeof id) == sizeof id) acked.push_back(id);
  close(fds[0]);
  ASSERT_GE(acked.size(), 50u);

  // The lock died with the child; the file is whole and has every acked result.
  auto ledger = OpenMaster();
  ASSERT_NE(ledger, nullptr);
  for (int64_t job : acked) {
    auto e = ledger->Evaluation(job);
    ASSERT_TRUE(e.ok());
    EXPECT_TRUE(e->has_value()) << "job " << job;
  }
  EXPECT_EQ(RawText("PRAGMA integrity_check"), "ok");
  auto st = ledger->Stats(sweep);
  EXPECT_EQ(st->done, st->evaluations);
  EXPECT_GE(st->evaluations, static_cast<int64_t>(acked.size()));
}

// --- results reused across sweeps (schema 6) ---

// A version-5 ledger migrates: its jobs have no key yet (NULL, filled by
// their sweep's board), its events are kept, and 'reused' is a kind.
TEST_F(LedgerTest, MigratesVersionFiveJobsWithoutKeysAndKeepsTheirEvents) {
  std::string v5;
  for (int v = 0; v < 5; ++v) v5 += std::string(MigrationSql(v)) + ";";
  RawExec(v5 + "PRAGMA user_version = 5;"
          "INSERT INTO sweeps (id, name, seed, config_text, config_hash, ercs_version, git_revision,"
          "                    bullet_version, created_at) VALUES (1, 's', 1, '', 'h', 'v', 'g', 'b', 't');"
          "INSERT INTO experiments (sweep_id, idx, morphology, morphology_text, task, replicate, gene_count)"
          "  VALUES (1, 0, 'snake-0', 'x', 0, 0, 1);"
          "INSERT INTO jobs (id, sweep_id, experiment, generation, genes, genes_text) VALUES (1, 1, 0, 0, x'0000000000000000', '0');"
          "INSERT INTO events (sweep_id, job_id, kind, detail, at) VALUES (1, 1, 'requeue', 'r', 't');");
  auto ledger = OpenMaster();
  ASSERT_NE(ledger, nullptr);
  EXPECT_EQ(RawInt("PRAGMA user_version"), kSchemaVersion);
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM jobs WHERE job_key IS NULL"), 1);
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM events WHERE kind = 'requeue' AND detail = 'r'"), 1);
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM sqlite_master WHERE type = 'index' AND name = 'jobs_by_key'"), 1);
  ASSERT_TRUE(ledger->SetJobKeys({{1, "k"}}).ok());
  EXPECT_EQ(*ledger->Jobs(1)->front().job_key, "k");
  EXPECT_TRUE(ledger->CommitReusedResult(Result(1, 2.5), "from elsewhere").ok());
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM events WHERE kind = 'reused' AND detail = 'from elsewhere'"), 1);
}

class LedgerReuseTest : public LedgerTest {
 protected:
  void SetUp() override {
    LedgerTest::SetUp();
    ledger_ = OpenMaster();
    ASSERT_NE(ledger_, nullptr);
    a_ = *ledger_->CreateSweep(Sweep("a"), Experiments());
    b_ = *ledger_->CreateSweep(Sweep("b"), Experiments());
    physics_ = *ledger_->PhysicsId("p");
    other_physics_ = *ledger_->PhysicsId("q");
    a_job_ = JobIn(a_, 0.1);
    b_job_ = JobIn(b_, 0.1);
  }

  int64_t JobIn(int64_t sweep, double gene) {
    std::vector<IndividualRecord> gen = {Individual(0, {gene, 0, 0, 0})};
    EXPECT_TRUE(ledger_->InsertGeneration(sweep, 0, 0, gen).ok());
    EXPECT_TRUE(ledger_->SetJobKeys({{gen[0].job_id, "key"}}).ok());
    return gen[0].job_id;
  }

  void Commit(int64_t job, int64_t physics, const std::string& worker = "host:42") {
    EvaluationRecord r = Result(job, 3.25);
    r.physics_id = physics;
    r.worker = worker;
    ASSERT_EQ(*ledger_->CommitResult(r), CommitOutcome::kAccepted);
  }

  std::optional<ReusableResult> Find(int64_t sweep, int64_t physics) {
    auto found = ledger_->FindReusableResult("key", sweep, physics);
    EXPECT_TRUE(found.ok()) << found.status().message();
    return found.ok() ? *found : std::nullopt;
  }

  std::unique_ptr<Ledger> ledger_;
  int64_t a_ = 0, b_ = 0, physics_ = 0, other_physics_ = 0, a_job_ = 0, b_job_ = 0;
};

TEST_F(LedgerReuseTest, FindsADoneJobOfAnotherSweepWithTheSameKeyAndPhysics) {
  EXPECT_FALSE(Find(b_, physics_).has_value());  // A's job not done yet
  Commit(a_job_, physics_);
  auto found = Find(b_, physics_);
  ASSERT_TRUE(found.has_value());
  EXPECT_EQ(found->result.job_id, a_job_);
  EXPECT_EQ(found->result.fitness, 3.25);
  EXPECT_EQ(found->result.physics_id, physics_);
  EXPECT_EQ(found->sweep, "a");
  EXPECT_FALSE(Find(a_, physics_).has_value());  // never its own sweep's
  EXPECT_FALSE(Find(b_, other_physics_).has_value());
  EXPECT_FALSE(ledger_->FindReusableResult("other key", b_, physics_)->has_value());
}

TEST_F(LedgerReuseTest, NeverFindsAResultOfOtherOrUnknownPhysics) {
  Commit(a_job_, 0);  // before fingerprints: NULL
  EXPECT_FALSE(Find(b_, physics_).has_value());
}

TEST_F(LedgerReuseTest, NeverFindsAResultOfAWorkerQuarantinedInItsSweep) {
  Commit(a_job_, physics_, "bad:1");
  ASSERT_TRUE(ledger_->QuarantineWorker(a_, "bad:1", "not reproduced").ok());
  EXPECT_FALSE(Find(b_, physics_).has_value());
}

TEST_F(LedgerReuseTest, NeverFindsAJobWhoseKeyWasCleared) {
  Commit(a_job_, physics_);
  ASSERT_TRUE(ledger_->SetJobKeys({{a_job_, ""}}).ok());
  EXPECT_FALSE(Find(b_, physics_).has_value());
}

TEST_F(LedgerReuseTest, AReusedResultIsCommittedWithItsEventAndCounted) {
  Commit(a_job_, physics_);
  EvaluationRecord copy = Find(b_, physics_)->result;
  copy.job_id = b_job_;
  copy.attempt = 0;
  ASSERT_EQ(*ledger_->CommitReusedResult(copy, "result of job 1 of sweep 'a'"), CommitOutcome::kAccepted);
  EXPECT_EQ((*ledger_->Evaluation(b_job_))->fitness, 3.25);
  EXPECT_EQ(ledger_->Stats(b_)->reused_across_sweeps, 1);
  EXPECT_EQ(ledger_->Stats(a_)->reused_across_sweeps, 0);
  // a second copy for the same job is a duplicate, with no second event
  EXPECT_EQ(*ledger_->CommitReusedResult(copy, "again"), CommitOutcome::kDuplicate);
  EXPECT_EQ(ledger_->Stats(b_)->reused_across_sweeps, 1);
}

// --- generations bred again (schema 7) ---

// A version-6 ledger migrates: its verifications are kept, the new purposes
// are accepted and the rebreeds table exists.
TEST_F(LedgerTest, MigratesVersionSixVerificationsAndAcceptsTheNewPurposes) {
  std::string v6;
  for (int v = 0; v < 6; ++v) v6 += std::string(MigrationSql(v)) + ";";
  RawExec(v6 + "PRAGMA user_version = 6;"
          "INSERT INTO sweeps (id, name, seed, config_text, config_hash, ercs_version, git_revision,"
          "                    bullet_version, created_at) VALUES (1, 's', 1, '', 'h', 'v', 'g', 'b', 't');"
          "INSERT INTO experiments (sweep_id, idx, morphology, morphology_text, task, replicate, gene_count)"
          "  VALUES (1, 0, 'snake-0', 'x', 0, 0, 1);"
          "INSERT INTO jobs (id, sweep_id, experiment, generation, genes, genes_text) VALUES (1, 1, 0, 0, x'0000000000000000', '0');"
          "INSERT INTO verifications (sweep_id, job_id, purpose, outcome, first_worker, first_fitness, at)"
          "  VALUES (1, 1, 'sample', 'match', 'w:1', 2.5, 't');");
  auto ledger = OpenMaster();
  ASSERT_NE(ledger, nullptr);
  EXPECT_EQ(RawInt("PRAGMA user_version"), kSchemaVersion);
  auto v = ledger->Verifications(1);
  ASSERT_TRUE(v.ok()) << v.status().message();
  ASSERT_EQ(v->size(), 1u);
  EXPECT_EQ((*v)[0].first_worker, "w:1");
  VerificationRecord r;
  r.job_id = 1;
  r.first_worker = "w:2";
  r.outcome = "match";
  for (const char* purpose : {"newcomer", "best"}) {
    r.purpose = purpose;
    EXPECT_TRUE(ledger->RecordVerification(1, r).ok()) << purpose;
  }
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM rebreeds"), 0);
  EXPECT_EQ(RawText("PRAGMA integrity_check"), "ok");
}

// Rewinding deletes the later generations and the jobs only they needed
// (with their results), keeps every job an earlier generation uses, and
// records what it discarded.
TEST_F(LedgerTest, RewindExperimentDeletesTheLaterGenerationsAndTheJobsOnlyTheyNeeded) {
  auto ledger = OpenMaster();
  int64_t sweep = *ledger->CreateSweep(Sweep(), Experiments());
  std::vector<IndividualRecord> gen0 = {Individual(0, {0.1, 0.2, 0.3, 0.4}), Individual(1, {0.5, 0.6, 0.7, 0.8})};
  ASSERT_TRUE(ledger->InsertGeneration(sweep, 0, 0, gen0).ok());
  for (const IndividualRecord& i : gen0) ASSERT_TRUE(ledger->CommitResult(Result(i.job_id, 1.0 + i.index)).ok());
  // generation 1 carries an elite and adds one job; generation 2 adds another
  std::vector<IndividualRecord> gen1 = {Individual(0, {0.5, 0.6, 0.7, 0.8}, 1), Individual(1, {0.9, 0.9, 0.9, 0.9}, 2)};
  ASSERT_TRUE(ledger->InsertGeneration(sweep, 0, 1, gen1).ok());
  ASSERT_TRUE(ledger->CommitResult(Result(gen1[1].job_id, 3.0)).ok());
  std::vector<IndividualRecord> gen2 = {Individual(0, {0.9, 0.9, 0.9, 0.9}, 1), Individual(1, {0.3, 0.3, 0.3, 0.3}, 2)};
  ASSERT_TRUE(ledger->InsertGeneration(sweep, 0, 2, gen2).ok());
  ASSERT_TRUE(ledger->RecordLease(gen2[1].job_id, 1, "w:1", 10).ok());
  ASSERT_TRUE(ledger->ReleaseJob(gen2[1].job_id, "lease deadline passed", false).ok());  // an event naming it
  VerificationRecord v;
  v.job_id = gen1[1].job_id;
  v.purpose = "sample";
  v.outcome = "match";
  v.first_worker = "w:1";
  ASSERT_TRUE(ledger->RecordVerification(sweep, v).ok());

  auto r = ledger->RewindExperiment(sweep, 0, 0, gen0[1].job_id, "why");
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->discarded_generations, 2);
  EXPECT_EQ(r->discarded_jobs, 2);
  EXPECT_EQ(r->discarded_evaluations, 1);
  EXPECT_EQ(r->discarded_job_ids, (std::vector<int64_t>{gen1[1].job_id, gen2[1].job_id}));
  auto jobs = ledger->Jobs(sweep);
  ASSERT_TRUE(jobs.ok());
  ASSERT_EQ(jobs->size(), 2u);  // generation 0's, with their results
  EXPECT_EQ(ledger->Individuals(sweep, 0, 1)->size(), 0u);
  EXPECT_EQ(ledger->Individuals(sweep, 0, 0)->size(), 2u);
  EXPECT_EQ((*ledger->Experiments(sweep))[0].generation, 0);
  EXPECT_FALSE((*ledger->Experiments(sweep))[0].finished);
  EXPECT_TRUE(ledger->Verifications(sweep)->empty());
  EXPECT_EQ(RawInt("SELECT COUNT(*) FROM events WHERE job_id IS NULL AND kind = 'requeue'"), 1);
  auto st = ledger->Stats(sweep);
  EXPECT_EQ(st->evaluations, 2);
  EXPECT_EQ(st->rebreeds, 1);
  EXPECT_EQ(st->rebred_generations, 2);
  EXPECT_EQ(st->discarded_evaluations, 1);
  auto rebreeds = ledger->Rebreeds(sweep);
  ASSERT_EQ(rebreeds->size(), 1u);
  EXPECT_EQ((*rebreeds)[0].cause_job, gen0[1].job_id);
  EXPECT_EQ((*rebreeds)[0].detail, "why");
  // generation 1 is bred again: the same genes get a new job
  std::vector<IndividualRecord> again = {Individual(0, {0.5, 0.6, 0.7, 0.8}, 1), Individual(1, {0.9, 0.9, 0.9, 0.9}, 2)};
  ASSERT_TRUE(ledger->InsertGeneration(sweep, 0, 1, again).ok());
  EXPECT_EQ(again[0].job_id, gen0[1].job_id);
  EXPECT_EQ(ledger->Jobs(sweep)->back().state, JobState::kPending);
  EXPECT_EQ(RawText("PRAGMA foreign_key_check"), "");
  EXPECT_EQ(RawText("PRAGMA integrity_check"), "ok");
}

}  // namespace
}  // namespace ercs
