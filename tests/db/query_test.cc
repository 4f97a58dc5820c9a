#include "db/query.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "tests/db/ledger_fixture.h"

namespace ercs {
namespace {

using nlohmann::json;

// A small hand-made ledger:
//   experiment 0 (snake, level, replicate 0):
//     gen 0: #0 fitness 1.5, #1 fitness 2.25
//     gen 1: #0 elite of gen-0 #1 (shared result), #1 invalid (-1000)
//   experiment 1 (quadruped, rotation, replicate 1): gen 0: #0 pending
class QueryTest : public testing::LedgerTest {
 protected:
  void SetUp() override {
    LedgerTest::SetUp();
    auto ledger = OpenMaster();
    ASSERT_NE(ledger, nullptr);
    int64_t sweep = *ledger->CreateSweep(Sweep(), Experiments());
    std::vector<IndividualRecord> g0 = {Individual(0, {0.1, 0.2, 0.3, 0.4}), Individual(1, {0.5, 0.6, 0.7, 0.8})};
    ASSERT_TRUE(ledger->InsertGeneration(sweep, 0, 0, g0).ok());
    ASSERT_EQ(*ledger->CommitResult(Result(g0[0].job_id, 1.5)), CommitOutcome::kAccepted);
    ASSERT_EQ(*ledger->CommitResult(Result(g0[1].job_id, 2.25)), CommitOutcome::kAccepted);
    std::vector<IndividualRecord> g1 = {Individual(0, {0.5, 0.6, 0.7, 0.8}, 1),
                                        Individual(1, {1.0 / 3.0, 0.2, 0.3, 0.4}, 2)};
    ASSERT_TRUE(ledger->InsertGeneration(sweep, 0, 1, g1).ok());
    ASSERT_TRUE(ledger->RecordLease(g1[1].job_id, 1, "w", 5).ok());
    ASSERT_TRUE(ledger->ReleaseJob(g1[1].job_id, "timeout", false).ok());
    ASSERT_EQ(*ledger->CommitResult(Result(g1[1].job_id, -1000, false)), CommitOutcome::kAccepted);
    ASSERT_EQ(*ledger->CommitResult(Result(g1[1].job_id, -1000, false)), CommitOutcome::kDuplicate);
    ASSERT_TRUE(ledger->MarkExperimentFinished(sweep, 0).ok());
    std::vector<IndividualRecord> q0 = {Individual(0, {0.1, 0.2, 0.3, 0.4})};
    ASSERT_TRUE(ledger->InsertGeneration(sweep, 1, 0, q0).ok());
  }

  int Run(std::vector<std::string> args) {
    out_.str("");
    err_.str("");
    std::vector<std::string> full = {"--db", path_};
    full.insert(full.end(), args.begin(), args.end());
    return RunQuery(full, out_, err_);
  }

  std::ostringstream out_, err_;
};

TEST_F(QueryTest, ExportCsvIsExactAndOrdered) {
  ASSERT_EQ(Run({"export", "--csv"}), 0) << err_.str();
  EXPECT_EQ(out_.str(),
            "experiment,morphology,task,task_name,replicate,generation,index,genes,fitness,valid,optimizer\n"
            "0,snake,0,level,0,0,0,0.10000000000000001;0.20000000000000001;0.29999999999999999;0.40000000000000002,1.5,1,ga\n"
            "0,snake,0,level,0,0,1,0.5;0.59999999999999998;0.69999999999999996;0.80000000000000004,2.25,1,ga\n"
            "0,snake,0,level,0,1,0,0.5;0.59999999999999998;0.69999999999999996;0.80000000000000004,2.25,1,ga\n"
            "0,snake,0,level,0,1,1,0.33333333333333331;0.20000000000000001;0.29999999999999999;0.40000000000000002,-1000,0,"
            "ga\n");
  EXPECT_EQ(err_.str(), "");
  // CSV is the default.
  std::string csv = out_.str();
  ASSERT_EQ(Run({"export"}), 0);
  EXPECT_EQ(out_.str(), csv);
}

TEST_F(QueryTest, ExportJsonHasExactGenes) {
  ASSERT_EQ(Run({"--json", "export"}), 0) << err_.str();
  json j = json::parse(out_.str());
  ASSERT_EQ(j.size(), 4u);
  EXPECT_EQ(j[3]["genes"][0].get<double>(), 1.0 / 3.0);
  EXPECT_EQ(j[3]["valid"], false);
  EXPECT_EQ(j[3]["generation"], 1);
  EXPECT_EQ(j[3]["morphology"], "snake");
  EXPECT_EQ(j[3]["task_name"], "level");
}

TEST_F(QueryTest, StatsCounts) {
  ASSERT_EQ(Run({"stats"}), 0) << err_.str();
  EXPECT_EQ(out_.str(),
            "sweep: demo\n"
            "individuals: 5\n"
            "evaluations: 3\n"
            "results_reused: 1\n"
            "requeued: 1\n"
            "duplicates: 1\n"
            "rejected: 0\n"
            "quarantined: 0\n"
            "pending: 1\n"
            "leased: 0\n"
            "done: 3\n"
            "lease_expiries: 0\n"
            "timeouts: 0\n"
            "workers_drained: 0\n"
            "workers_barred: 0\n"
            "workers_refused: 0\n"
            "workers_seen: 0\n"
            "workers_connected: 0\n"
            "result_workers: 1\n"
            "verified: 0\n"
            "verification_mismatches: 0\n"
            "unresolved: 0\n"
            "unverified: 0\n"
            "reruns: 0\n"
            "results_corrected: 0\n"
            "workers_quarantined: 0\n"
            "reused_across_sweeps: 0\n"
            "rebreeds: 0\n"
            "rebred_generations: 0\n"
            "discarded_evaluations: 0\n");
  ASSERT_EQ(Run({"stats", "--json"}), 0) << err_.str();
  json j = json::parse(out_.str());
  EXPECT_EQ(j["evaluations"], 3);
  EXPECT_EQ(j["results_reused"], 1);
  EXPECT_EQ(j["pending"], 1);
}

TEST_F(QueryTest, HistoryShowsBestAndMeanPerGeneration) {
  ASSERT_EQ(Run({"history", "0"}), 0) << err_.str();
  EXPECT_EQ(out_.str(),
            "generation  best  mean      evaluated  complete\n"
            "0           2.25  1.875     2/2        yes\n"
            "1           2.25  -498.875  2/2        yes\n");
  ASSERT_EQ(Run({"--json", "history", "1"}), 0) << err_.str();
  json j = json::parse(out_.str());
  EXPECT_EQ(j["experiment"], 1);
  ASSERT_EQ(j["generations"].size(), 1u);
  EXPECT_TRUE(j["generations"][0]["best"].is_null());
  EXPECT_EQ(j["generations"][0]["complete"], false);
}

TEST_F(QueryTest, HistoryOfUnknownExperimentExitsWith2) {
  EXPECT_EQ(Run({"history", "9"}), 2);
  EXPECT_EQ(err_.str(), "ercs-query: unknown experiment 9 in sweep 'demo' (it has experiments 0 to 1)\n");
  EXPECT_EQ(out_.str(), "");
}

TEST_F(QueryTest, BestPerExperiment) {
  ASSERT_EQ(Run({"best"}), 0) << err_.str();
  EXPECT_EQ(out_.str(),
            "experiment  morphology  task   replicate  fitness  best found in  genes\n"
            "0           snake       level  0          2.25     0              "
            "0.5;0.59999999999999998;0.69999999999999996;0.80000000000000004\n");
  ASSERT_EQ(Run({"best", "--json"}), 0);
  json j = json::parse(out_.str());
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["fitness"], 2.25);
  EXPECT_EQ(j[0]["best_found_in"], 0);
  EXPECT_FALSE(j[0].contains("generation"));
  EXPECT_EQ(j[0]["genes"].size(), 4u);
}

TEST_F(QueryTest, ExperimentsShowStateGenerationAndBest) {
  ASSERT_EQ(Run({"experiments"}), 0) << err_.str();
  EXPECT_EQ(out_.str(),
            "experiment  morphology  task      replicate  state     generation  best  best found in  optimizer\n"
            "0           snake       level     0          finished  1           2.25  0              ga\n"
            "1           quadruped   rotation  1          running   0           -     -              ga\n");
  ASSERT_EQ(Run({"experiments", "--json"}), 0);
  json j = json::parse(out_.str());
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[1]["state"], "running");
  EXPECT_TRUE(j[1]["best_fitness"].is_null());
  // the current generation and the one the best was found in are told apart
  EXPECT_EQ(j[0]["generation"], 1);
  EXPECT_EQ(j[0]["best_found_in"], 0);
  EXPECT_TRUE(j[1]["best_found_in"].is_null());
  EXPECT_EQ(j[0]["optimizer"], "ga");
}

TEST_F(QueryTest, SweepsListsProvenance) {
  ASSERT_EQ(Run({"--json", "sweeps"}), 0) << err_.str();
  json j = json::parse(out_.str());
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["name"], "demo");
  EXPECT_EQ(j[0]["experiments"], 2);
  EXPECT_EQ(j[0]["git_revision"], "deadbeef");
  EXPECT_EQ(j[0]["seed"].get<uint64_t>(), 0xfedcba9876543210ULL);
  ASSERT_EQ(Run({"sweeps"}), 0);
  EXPECT_NE(out_.str().find("demo"), std::string::npos);
}

TEST_F(QueryTest, DefaultsToNewestSweepAndSelectsByName) {
  {
    auto ledger = OpenMaster();
    ASSERT_TRUE(ledger->CreateSweep(Sweep("later"), Experiments()).ok());
  }
  ASSERT_EQ(Run({"stats"}), 0) << err_.str();
  EXPECT_EQ(out_.str().substr(0, 13), "sweep: later\n");
  ASSERT_EQ(Run({"--sweep", "demo", "stats"}), 0) << err_.str();
  EXPECT_EQ(out_.str().substr(0, 12), "sweep: demo\n");
  EXPECT_EQ(Run({"--sweep", "nope", "stats"}), 2);
  EXPECT_EQ(err_.str(), "ercs-query: no sweep named 'nope' in " + path_ + "\n");
}

// A sweep comparing optimizers: each experiment shows its own; the report's
// study sections cover one optimizer at a time (ga by default), so that
// replicates never mix them, and its comparison section covers all.
TEST_F(QueryTest, SweepComparingOptimizersShowsThemAndReportPicksOne) {
  {
    auto ledger = OpenMaster();
    std::vector<ExperimentRecord> exps = Experiments();
    exps[0].optimizer = "cmaes";
    ASSERT_TRUE(ledger->CreateSweep(Sweep("axis"), exps).ok());
  }
  ASSERT_EQ(Run({"--sweep", "axis", "--json", "experiments"}), 0) << err_.str();
  json j = json::parse(out_.str());
  EXPECT_EQ(j[0]["optimizer"], "cmaes");
  EXPECT_EQ(j[1]["optimizer"], "ga");
  const std::string out = (dir_ / "report").string();
  ASSERT_EQ(Run({"--sweep", "axis", "report", "--out", out, "--no-gaits", "--gnuplot", ""}), 0) << err_.str();
  auto read = [](const std::filesystem::path& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  };
  // ga, although cmaes comes first; experiment 1 only
  EXPECT_NE(read(dir_ / "report" / "index.html").find("cover the experiments of <b>ga</b> only"), std::string::npos);
  EXPECT_EQ(read(dir_ / "report" / "experiments.csv").find("\n0,"), std::string::npos);
  EXPECT_NE(read(dir_ / "report" / "experiments.csv").find("\n1,"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir_ / "report" / "optimizer_summary.csv"));
  EXPECT_EQ(Run({"--sweep", "axis", "report", "--out", out, "--no-gaits", "--optimizer", "sep-cmaes"}), 2);
  EXPECT_EQ(err_.str(), "ercs-query: sweep 'axis' has no experiment of optimizer 'sep-cmaes' (it has cmaes, ga)\n");
}

TEST_F(QueryTest, MissingFileExitsWith2) {
  std::ostringstream out, err;
  const std::string missing = (dir_ / "missing.db").string();
  EXPECT_EQ(RunQuery({"--db", missing, "stats"}, out, err), 2);
  EXPECT_EQ(err.str(), "ercs-query: database " + missing + " does not exist\n");
}

TEST_F(QueryTest, BadArgumentsExitWith2) {
  EXPECT_EQ(Run({"frobnicate"}), 2);
  EXPECT_NE(err_.str(), "");
  EXPECT_EQ(Run({}), 2);
  EXPECT_EQ(Run({"history"}), 2);
  EXPECT_EQ(Run({"--help"}), 0);
}

TEST_F(QueryTest, EmptyLedgerHasNoSweeps) {
  std::filesystem::remove(path_);
  std::filesystem::remove(path_ + "-wal");
  std::filesystem::remove(path_ + "-shm");
  OpenMaster().reset();
  EXPECT_EQ(Run({"stats"}), 2);
  EXPECT_EQ(err_.str(), "ercs-query: no sweeps in " + path_ + "\n");
  EXPECT_EQ(Run({"sweeps", "--json"}), 0);
  EXPECT_EQ(out_.str(), "[]\n");
}

// The installed binary: same reports, and the exit status a script sees.
TEST_F(QueryTest, BinaryExitsWith2OnErrors) {
  const char* bin_dir = std::getenv("ERCS_BIN_DIR");
  if (bin_dir == nullptr) GTEST_SKIP() << "ERCS_BIN_DIR not set (run through ctest)";
  const std::string bin = std::string(bin_dir) + "/ercs-query";
  const std::string out = (dir_ / "out.csv").string();
  int status = std::system((bin + " --db " + path_ + " export > " + out).c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  ASSERT_EQ(Run({"export"}), 0);
  std::ifstream in(out);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), out_.str());
  status = std::system((bin + " --db " + path_ + " history 42 2>/dev/null").c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  status = std::system((bin + " --db " + (dir_ / "none.db").string() + " stats 2>/dev/null").c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
}

}  // namespace
}  // namespace ercs
