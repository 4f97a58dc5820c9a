// Ledger: every schema migration keeps what older files hold.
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

}  // namespace
}  // namespace ercs
