// Ledger: opening, locking, the schema, sweeps and generations.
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

}  // namespace
}  // namespace ercs
