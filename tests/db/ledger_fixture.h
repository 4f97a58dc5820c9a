// Shared helpers for the ledger tests: a fresh temporary folder per test and
// a small hand-made sweep.
#pragma once

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "db/ledger.h"

namespace ercs::testing {

class LedgerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (std::filesystem::temp_directory_path() / "ercs-db-test-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    path_ = (dir_ / "sweep.db").string();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::unique_ptr<Ledger> OpenMaster() {
    auto ledger = Ledger::Open(path_, OpenMode::kMaster);
    EXPECT_TRUE(ledger.ok()) << ledger.status().message();
    return ledger.ok() ? std::move(*ledger) : nullptr;
  }

  static SweepRecord Sweep(const std::string& name = "demo") {
    SweepRecord s;
    s.name = name;
    s.seed = 0xfedcba9876543210ULL;  // above INT64_MAX: checks the bit-pattern storage
    s.config_text = "name = \"" + name + "\"\n";
    s.config_hash = "abc123";
    s.ercs_version = "0.1.0";
    s.git_revision = "deadbeef";
    s.bullet_version = "3.24";
    s.created_at = "2024-01-02T03:04:05Z";
    return s;
  }

  // Two experiments of four genes: 0 = snake on task 0, 1 = quadruped on task 1.
  static std::vector<ExperimentRecord> Experiments() {
    std::vector<ExperimentRecord> e(2);
    e[0].index = 0;
    e[0].morphology = "snake";
    e[0].morphology_text = "snake text";
    e[0].task = 0;
    e[0].replicate = 0;
    e[0].gene_count = 4;
    e[1] = e[0];
    e[1].index = 1;
    e[1].morphology = "quadruped";
    e[1].morphology_text = "quadruped text";
    e[1].task = 1;
    e[1].replicate = 1;
    return e;
  }

  static IndividualRecord Individual(int index, std::vector<double> genes, int origin = 0) {
    IndividualRecord r;
    r.index = index;
    r.genes = std::move(genes);
    r.origin = origin;
    return r;
  }

  static EvaluationRecord Result(int64_t job_id, double fitness, bool valid = true) {
    EvaluationRecord e;
    e.job_id = job_id;
    e.fitness = fitness;
    e.valid = valid;
    e.energy = 1.5;
    e.steps = 3600;
    e.wall_s = 0.25;
    e.worker = "host:42";
    e.attempt = 1;
    return e;
  }

  // Runs one query returning an integer on a separate raw connection.
  int64_t RawInt(const std::string& sql) {
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open_v2(path_.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
    sqlite3_stmt* stmt = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
    int64_t v = -1;
    if (sqlite3_step(stmt) == SQLITE_ROW) v = sqlite3_column_int64(stmt, 0);
    sqlite3_finalize(stmt);
    sqlite3_close(db);
    return v;
  }
  std::string RawText(const std::string& sql) {
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open_v2(path_.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
    sqlite3_stmt* stmt = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
    std::string v;
    if (sqlite3_step(stmt) == SQLITE_ROW && sqlite3_column_text(stmt, 0)) {
      v = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
    }
    sqlite3_finalize(stmt);
    sqlite3_close(db);
    return v;
  }
  void RawExec(const std::string& sql) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open_v2(path_.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr), SQLITE_OK);
    char* msg = nullptr;
    EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &msg), SQLITE_OK) << (msg ? msg : "");
    sqlite3_free(msg);
    sqlite3_close(db);
  }

  std::filesystem::path dir_;
  std::string path_;
};

}  // namespace ercs::testing
