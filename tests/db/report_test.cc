#include "db/report.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <tuple>

#include "common/morphology.h"
#include "common/task.h"
#include "db/query.h"
#include "tests/db/ledger_fixture.h"

namespace ercs {
namespace {

namespace fs = std::filesystem;

std::string ReadFile(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// A hand-made sweep of 3 morphologies (types snake, starfish) x 2 tasks:
//
//   experiment  morphology  task      best  state
//   0           snake-0     level     2     finished
//   1           snake-0     rotation  1     finished
//   2           snake-1     level     4     finished
//   3           snake-1     rotation  1     finished
//   4           starfish-0  level     6     finished
//   5           starfish-0  rotation  3     running (generation 1 pending)
//
// Normalised: level 0, 0.5, 1; rotation 0, 0, 1 (min 1, max 3).
// Sample variances: snake-0 0, snake-1 0.125, starfish-0 0; per type snake
// 0.0625 (specialist), starfish 0 (generalist).
class ReportTest : public testing::LedgerTest {
 protected:
  struct Spec {
    std::string morphology;
    int task;
    int replicate;
    std::vector<double> fitness;  // generation 0, one individual each; none: one pending
    bool finished;
  };

  void Build(const std::vector<Spec>& specs, bool sweep_finished = false) {
    auto ledger = OpenMaster();
    ASSERT_NE(ledger, nullptr);
    std::vector<ExperimentRecord> exps;
    for (size_t i = 0; i < specs.size(); ++i) {
      ExperimentRecord e;
      e.index = static_cast<int>(i);
      e.morphology = specs[i].morphology;
      StatusOr<std::string> text = BuiltinMorphologyText(specs[i].morphology);
      e.morphology_text = text.ok() ? *text : "not a morphology";
      e.task = specs[i].task;
      e.replicate = specs[i].replicate;
      e.gene_count = 4;
      exps.push_back(e);
    }
    // a sweep file the replays' job files can be built from
    SweepRecord record = Sweep("small");
    std::string morphologies, tasks;
    for (const Spec& spec : specs) {
      const std::string m = "\"" + spec.morphology + "\"", t = "\"" + std::string(TaskName(static_cast<Task>(spec.task))) + "\"";
      if (morphologies.find(m) == std::string::npos) morphologies += (morphologies.empty() ? "" : ", ") + m;
      if (tasks.find(t) == std::string::npos) tasks += (tasks.empty() ? "" : ", ") + t;
    }
    record.config_text = "name = \"small\"\nseed = 3\nmorphologies = [" + morphologies + "]\ntasks = [" + tasks + "]\n";
    StatusOr<int64_t> sweep = ledger->CreateSweep(record, exps);
    ASSERT_TRUE(sweep.ok()) << sweep.status().message();
    for (size_t i = 0; i < specs.size(); ++i) {
      const int e = static_cast<int>(i);
      std::vector<IndividualRecord> gen;
      for (size_t k = 0; k < specs[i].fitness.size(); ++k) {
        gen.push_back(Individual(static_cast<int>(k), {0.1 * static_cast<double>(k), 0.2, 0.3, 0.4}));
      }
      if (gen.empty()) gen.push_back(Individual(0, {0.5, 0.5, 0.5, 0.5}));  // pending, never evaluated
      ASSERT_TRUE(ledger->InsertGeneration(*sweep, e, 0, gen).ok());
      for (size_t k = 0; k < specs[i].fitness.size(); ++k) {
        ASSERT_EQ(*ledger->CommitResult(Result(gen[k].job_id, specs[i].fitness[k])), CommitOutcome::kAccepted);
      }
      if (specs[i].finished) {
        ASSERT_TRUE(ledger->MarkExperimentFinished(*sweep, e).ok());
      } else if (!specs[i].fitness.empty()) {
        std::vector<IndividualRecord> next = {Individual(0, {0.9, 0.9, 0.9, 0.9})};
        ASSERT_TRUE(ledger->InsertGeneration(*sweep, e, 1, next).ok());
      }
    }
    if (sweep_finished) {
      ASSERT_TRUE(ledger->MarkSweepFinished(*sweep).ok());
    }
  }

  void BuildSmall() {
    Build({{"snake-0", 0, 0, {1, 2}, true},
           {"snake-0", 1, 0, {0, 1}, true},
           {"snake-1", 0, 0, {3, 4}, true},
           {"snake-1", 1, 0, {0, 1}, true},
           {"starfish-0", 0, 0, {5, 6}, true},
           {"starfish-0", 1, 0, {2, 3}, false}});
  }

  int Run(std::vector<std::string> args) {
    out_.str("");
    err_.str("");
    std::vector<std::string> full = {"--db", path_};
    full.insert(full.end(), args.begin(), args.end());
    return RunQuery(full, out_, err_);
  }

  std::string Out(const std::string& file) { return ReadFile(dir_ / "report" / file); }

  std::string report_dir() const { return (dir_ / "report").string(); }

  std::ostringstream out_, err_;
};

TEST_F(ReportTest, ScoresAndNormalisedScoresAreExact) {
  BuildSmall();
  ASSERT_EQ(Run({"report", "--no-gaits", "--out", report_dir(), "--gnuplot", ""}), 0) << err_.str();
  EXPECT_EQ(Out("scores.csv"),
            "morphology,type,task,task_name,replicates,unfinished,score,normalised\n"
            "snake-0,snake,0,level,1,0,2,0\n"
            "snake-0,snake,1,rotation,1,0,1,0\n"
            "snake-1,snake,0,level,1,0,4,0.5\n"
            "snake-1,snake,1,rotation,1,0,1,0\n"
            "starfish-0,starfish,0,level,1,0,6,1\n"
            "starfish-0,starfish,1,rotation,1,1,3,1\n");
  EXPECT_EQ(Out("score_matrix.csv"),
            "morphology,type,level,rotation\n"
            "snake-0,snake,2,1\n"
            "snake-1,snake,4,1\n"
            "starfish-0,starfish,6,3\n");
  EXPECT_EQ(Out("normalised_matrix.csv"),
            "morphology,type,level,rotation\n"
            "snake-0,snake,0,0\n"
            "snake-1,snake,0.5,0\n"
            "starfish-0,starfish,1,1\n");
  EXPECT_EQ(Out("type_means.csv"),
            "type,task,task_name,instances,mean_score,mean_normalised\n"
            "snake,0,level,2,3,0.25\n"
            "snake,1,rotation,2,1,0\n"
            "starfish,0,level,1,6,1\n"
            "starfish,1,rotation,1,3,1\n");
}

TEST_F(ReportTest, VarianceIsTheSampleVarianceAndNamesSpecialists) {
  BuildSmall();
  ASSERT_EQ(Run({"report", "--no-gaits", "--out", report_dir(), "--gnuplot", ""}), 0) << err_.str();
  EXPECT_EQ(Out("variance.csv"),
            "morphology,type,tasks,variance\n"
            "snake-0,snake,2,0\n"
            "snake-1,snake,2,0.125\n"
            "starfish-0,starfish,2,0\n");
  EXPECT_EQ(Out("type_variance.csv"),
            "type,instances,mean_variance,role\n"
            "snake,2,0.0625,specialist\n"
            "starfish,1,0,generalist\n");
  EXPECT_NE(Out("index.html").find("the <b>snake</b> type comes out the specialist and the <b>starfish</b> type"),
            std::string::npos);
}

TEST_F(ReportTest, FeaturesAndCorrelationsAreExact) {
  BuildSmall();
  ASSERT_EQ(Run({"report", "--no-gaits", "--out", report_dir(), "--gnuplot", ""}), 0) << err_.str();
  // Appendix B's Tables B.1-B.3 for these three
  EXPECT_EQ(Out("features.csv"),
            "morphology,type,parts,spines,length\n"
            "snake-0,snake,2,1,2\n"
            "snake-1,snake,3,1,3\n"
            "starfish-0,starfish,7,3,3\n");
  // parts (2, 3, 7) against level (2, 4, 6): r = 10 / sqrt(112); with 1 df,
  // p = 1 - (2 / pi) atan(t), t = 10 / sqrt(12). Spearman: identical ranks.
  // length (2, 3, 3) against rotation (1, 1, 3): r = 0.5, p = 2/3.
  EXPECT_EQ(Out("feature_correlations.csv"),
            "feature,task,task_name,n,pearson_r,pearson_p,spearman_rho,spearman_p\n"
            "parts,0,level,3,0.944911182523,0.21229561501,1,0\n"
            "parts,1,rotation,3,0.981980506062,0.121037718324,0.866025403784,0.333333333333\n"
            "spines,0,level,3,0.866025403784,0.333333333333,0.866025403784,0.333333333333\n"
            "spines,1,rotation,3,1,0,1,0\n"
            "length,0,level,3,0.866025403784,0.333333333333,0.866025403784,0.333333333333\n"
            "length,1,rotation,3,0.5,0.666666666667,0.5,0.666666666667\n");
}

TEST_F(ReportTest, TypeTestsAcrossInstancesWithoutReplicates) {
  BuildSmall();
  ASSERT_EQ(Run({"report", "--no-gaits", "--out", report_dir(), "--gnuplot", ""}), 0) << err_.str();
  // snake {2, 4}, starfish {6}: starfish has a single instance, no spread
  // of its own, so the type tests are not computed (before: F = 3 on (1, 1)
  // df at level, inf at rotation) and the page says why. OneWayAnova's and
  // KruskalWallis's arithmetic is tested in tests/common/findings_test.cc.
  EXPECT_EQ(Out("type_tests.csv"),
            "task,task_name,unit,groups,n,anova_f,anova_df1,anova_df2,anova_p,kruskal_h,kruskal_df,kruskal_p,"
            "anova_eta2,anova_p_holm,kruskal_epsilon2,kruskal_p_holm\n"
            "0,level,instances,2,3,,,,,,,,,,,\n"
            "1,rotation,instances,2,3,,,,,,,,,,,\n");
  EXPECT_NE(Out("index.html").find("Type tests not computed: a type with a single instance has no spread to test "
                                   "against (starfish)"),
            std::string::npos);
  const std::string page = Out("index.html");
  EXPECT_NE(page.find("treat the instances (morphologies) of a type as its observations"), std::string::npos);
  // one replicate: the interval columns are empty
  const std::string intervals = Out("confidence_intervals.csv");
  EXPECT_EQ(intervals.substr(0, intervals.find("snake-0,snake,1")),
            "morphology,type,task,task_name,n,mean,sd,ci95_low,ci95_high\n"
            "snake-0,snake,0,level,1,2,,,\n");
}

TEST_F(ReportTest, GenerationsAndExperimentsWithReplayCommands) {
  BuildSmall();
  ASSERT_EQ(Run({"report", "--no-gaits", "--out", report_dir(), "--gnuplot", ""}), 0) << err_.str();
  EXPECT_EQ(Out("generations.csv"),
            "experiment,morphology,task,task_name,replicate,generation,individuals,evaluated,valid,best,mean,complete\n"
            "0,snake-0,0,level,0,0,2,2,2,2,1.5,1\n"
            "1,snake-0,1,rotation,0,0,2,2,2,1,0.5,1\n"
            "2,snake-1,0,level,0,0,2,2,2,4,3.5,1\n"
            "3,snake-1,1,rotation,0,0,2,2,2,1,0.5,1\n"
            "4,starfish-0,0,level,0,0,2,2,2,6,5.5,1\n"
            "5,starfish-0,1,rotation,0,0,2,2,2,3,2.5,1\n"
            "5,starfish-0,1,rotation,0,1,1,0,0,,,0\n");
  // the ledger's file name, not its path: the commands run beside it
  const std::string db = "sweep.db";
  EXPECT_EQ(Out("experiments.csv"),
            "experiment,morphology,type,task,task_name,replicate,state,generation,best_fitness,valid,replay,gait,gltf,"
            "replay_check\n"
            "0,snake-0,snake,0,level,0,finished,0,2,1,ercs-worker replay --db " +
                db +
                " --experiment 0 --out gait-0,,,\n"
                "1,snake-0,snake,1,rotation,0,finished,0,1,1,ercs-worker replay --db " +
                db +
                " --experiment 1 --out gait-1,,,\n"
                "2,snake-1,snake,0,level,0,finished,0,4,1,ercs-worker replay --db " +
                db +
                " --experiment 2 --out gait-2,,,\n"
                "3,snake-1,snake,1,rotation,0,finished,0,1,1,ercs-worker replay --db " +
                db +
                " --experiment 3 --out gait-3,,,\n"
                "4,starfish-0,starfish,0,level,0,finished,0,6,1,ercs-worker replay --db " +
                db +
                " --experiment 4 --out gait-4,,,\n"
                "5,starfish-0,starfish,1,rotation,0,running,1,3,1,ercs-worker replay --db " +
                db + " --experiment 5 --out gait-5,,,\n");
  EXPECT_NE(Out("index.html").find("ercs-worker replay --db " + db + " --experiment 5 --out gait-5"),
            std::string::npos);
}

TEST_F(ReportTest, NoGeneratedFileNamesTheLedgerByItsLocalPath) {
  BuildSmall();
  ASSERT_EQ(Run({"report", "--no-gaits", "--out", report_dir(), "--gnuplot", ""}), 0) << err_.str();
  const std::string page = Out("index.html");
  EXPECT_NE(page.find("rebuilt from the ledger <code>sweep.db</code>."), std::string::npos);
  EXPECT_EQ(page.find(dir_.string()), std::string::npos);
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir_ / "report")) {
    if (!entry.is_regular_file()) continue;
    ++files;
    EXPECT_EQ(ReadFile(entry.path()).find(dir_.string()), std::string::npos) << entry.path();
  }
  EXPECT_GE(files, 20);  // 19 tables and the page, at least
}

TEST_F(ReportTest, OutputDirectoryThatCannotBeCreatedIsAnIOError) {
  BuildSmall();
  std::ofstream(dir_ / "blocker") << "a file, not a directory";
  auto ledger = Ledger::Open(path_, OpenMode::kReadOnly);
  ASSERT_TRUE(ledger.ok()) << ledger.status().message();
  auto sweeps = (*ledger)->Sweeps();
  ASSERT_TRUE(sweeps.ok() && !sweeps->empty());
  ReportOptions options;
  options.out_dir = (dir_ / "blocker" / "report").string();
  options.gaits = false;
  options.gnuplot = "";
  StatusOr<ReportSummary> report = WriteReport(**ledger, sweeps->back(), options);
  ASSERT_FALSE(report.ok());
  EXPECT_TRUE(report.status().IsIOError());
  EXPECT_EQ(report.status().message(), "cannot write report: cannot create directory " + options.out_dir +
                                           "/plots: Not a directory");

  options.out_dir = "";
  report = WriteReport(**ledger, sweeps->back(), options);
  ASSERT_FALSE(report.ok());
  EXPECT_TRUE(report.status().IsInvalidArgument());
}

TEST_F(ReportTest, PageIsOfflineAndSaysUnfinished) {
  BuildSmall();
  ASSERT_EQ(Run({"report", "--no-gaits", "--out", report_dir(), "--gnuplot", ""}), 0) << err_.str();
  EXPECT_EQ(out_.str(), "wrote " + report_dir() +
                            "/index.html (19 tables, 0 plots, 0 gaits); the sweep is unfinished\n"
                            "plots were skipped: no gnuplot configured\n");
  const std::string page = Out("index.html");
  ASSERT_FALSE(page.empty());
  EXPECT_NE(page.find("This sweep is unfinished."), std::string::npos);
  EXPECT_NE(page.find("5 of 6 experiments finished, 1 running, 0 not started"), std::string::npos);
  EXPECT_EQ(page.find("http://"), std::string::npos);
  EXPECT_EQ(page.find("https://"), std::string::npos);
  // two tasks: no simplex, and the page says why
  EXPECT_NE(page.find("simplex projections need at least 3 tasks"), std::string::npos);
  EXPECT_EQ(Out("simplex.csv"), "task_a,task_b,task_c,morphology,type,a,b,c,x,y,radius\n");
  EXPECT_NE(page.find("plots were skipped"), std::string::npos);
  // no panel: the Robustness section is one line, and no robustness table is written
  EXPECT_NE(page.find("<h2 id=\"robustness\">Robustness: the champions on held-out scenarios</h2>\n<p>No robustness "
                      "results: the sweep was evaluated nominally and has no held-out panel (run `ercs-master panel "
                      "--db sweep.db --perturbation SWEEPFILE --tasks all`, docs/robustness.md).</p>\n<h2"),
            std::string::npos);
  EXPECT_EQ(Out("robustness.csv"), "");
}

TEST_F(ReportTest, FinishedSweepWithReplicatesHasIntervalsAndTests) {
  // snake-0 and snake-1, starfish-0; one task (level); two replicates each
  Build({{"snake-0", 0, 0, {1, 2}, true},
         {"snake-0", 0, 1, {3, 4}, true},
         {"snake-1", 0, 0, {0, 3}, true},
         {"snake-1", 0, 1, {0, 5}, true},
         {"starfish-0", 0, 0, {9, 10}, true},
         {"starfish-0", 0, 1, {11, 12}, true}},
        /*sweep_finished=*/true);
  ASSERT_EQ(Run({"report", "--no-gaits", "--out", report_dir(), "--gnuplot", ""}), 0) << err_.str();
  // snake-0: mean 3 of {2, 4}; sd sqrt(2); half width t(0.975, 1) * sqrt(2) / sqrt(2) = 12.7062...
  EXPECT_EQ(Out("confidence_intervals.csv"),
            "morphology,type,task,task_name,n,mean,sd,ci95_low,ci95_high\n"
            "snake-0,snake,0,level,2,3,1.41421356237,-9.70620473617,15.7062047362\n"
            "snake-1,snake,0,level,2,4,1.41421356237,-8.70620473617,16.7062047362\n"
            "starfish-0,starfish,0,level,2,11,1.41421356237,-1.70620473617,23.7062047362\n");
  // instances as units, not the replicates pooled: snake {3, 4}, starfish
  // {11}; starfish's one instance leaves the tests uncomputed (before: F =
  // 75 on (1, 1) df from the two snakes' spread alone)
  EXPECT_EQ(Out("type_tests.csv"),
            "task,task_name,unit,groups,n,anova_f,anova_df1,anova_df2,anova_p,kruskal_h,kruskal_df,kruskal_p,"
            "anova_eta2,anova_p_holm,kruskal_epsilon2,kruskal_p_holm\n"
            "0,level,instances,2,3,,,,,,,,,,,\n");
  EXPECT_EQ(Out("scores.csv"),
            "morphology,type,task,task_name,replicates,unfinished,score,normalised\n"
            "snake-0,snake,0,level,2,0,3,0\n"
            "snake-1,snake,0,level,2,0,4,0.125\n"
            "starfish-0,starfish,0,level,2,0,11,1\n");
  // one task: variance undefined
  EXPECT_EQ(Out("variance.csv"),
            "morphology,type,tasks,variance\n"
            "snake-0,snake,1,\n"
            "snake-1,snake,1,\n"
            "starfish-0,starfish,1,\n");
  const std::string page = Out("index.html");
  EXPECT_EQ(page.find("This sweep is unfinished"), std::string::npos);
  EXPECT_NE(page.find("The sweep is finished"), std::string::npos);
  EXPECT_NE(page.find("This sweep has 1 task: simplex projections need at least 3 tasks"), std::string::npos);
  EXPECT_NE(page.find("replicates of one morphology are not independent samples of its type"), std::string::npos);
  // two replicates: the page names what it cannot state
  EXPECT_NE(page.find("statements this report cannot make"), std::string::npos);
}

TEST_F(ReportTest, SingleScoreOfATaskNormalisesToOneHalf) {
  Build({{"worm-a-1", 0, 0, {7}, true}}, true);
  ASSERT_EQ(Run({"report", "--no-gaits", "--out", report_dir(), "--gnuplot", ""}), 0) << err_.str();
  EXPECT_EQ(Out("scores.csv"),
            "morphology,type,task,task_name,replicates,unfinished,score,normalised\n"
            "worm-a-1,worm-a,0,level,1,0,7,0.5\n");
  // not a morphology text: features are empty and the page says why
  EXPECT_EQ(Out("features.csv"), "morphology,type,parts,spines,length\nworm-a-1,worm-a,,,\n");
  EXPECT_NE(Out("index.html").find("Features of worm-a-1 unavailable: worm-a-1:1:"), std::string::npos);
}

TEST_F(ReportTest, SixTasksGiveTwentySimplexTriples) {
  std::vector<Spec> specs;
  const std::vector<std::string> names = {"snake-0", "starfish-0", "insect-0"};
  for (size_t m = 0; m < names.size(); ++m) {
    for (int t = 0; t < 6; ++t) specs.push_back({names[m], t, 0, {static_cast<double>(m * t + m)}, true});
  }
  Build(specs, true);
  ASSERT_EQ(Run({"report", "--no-gaits", "--out", report_dir(), "--gnuplot", ""}), 0) << err_.str();
  const std::string simplex = Out("simplex.csv");
  EXPECT_EQ(std::count(simplex.begin(), simplex.end(), '\n'), 1 + 20 * 3);
  // task 0: scores 0, 1, 2 -> 0, 0.5, 1; snake-0 scores 0 everywhere: the origin, centred, radius 0
  EXPECT_NE(simplex.find("0,1,2,snake-0,snake,0,0,0,0.5,0.288675134595,0\n"), std::string::npos);
  // insect-0: 2, 4, 6 at tasks 0, 1, 2 normalise to 1, 1, 1: centre, radius 1
  EXPECT_NE(simplex.find("0,1,2,insect-0,insect,1,1,1,0.5,0.288675134595,1\n"), std::string::npos);
}

TEST_F(ReportTest, UnwritableOutputIsAnErrorWithStatus2) {
  BuildSmall();
  const fs::path file = dir_ / "a-file";
  std::ofstream(file) << "x";
  EXPECT_EQ(Run({"report", "--out", (file / "sub").string()}), 2);
  EXPECT_EQ(err_.str(), "ercs-query: cannot write report: cannot create directory " +
                            (file / "sub" / "plots").string() + ": Not a directory\n");
  EXPECT_EQ(Run({"report", "--out", file.string()}), 2);
  EXPECT_EQ(err_.str(), "ercs-query: cannot write report: cannot create directory " + (file / "plots").string() +
                            ": Not a directory\n");
  EXPECT_EQ(Run({"report"}), 2);
  EXPECT_NE(err_.str().find("--out is required"), std::string::npos);
}

TEST_F(ReportTest, MissingGnuplotSkipsPlotsButWritesThePage) {
  BuildSmall();
  ASSERT_EQ(Run({"--json", "report", "--no-gaits", "--out", report_dir(), "--gnuplot",
                 (dir_ / "no-such-gnuplot").string()}),
            0)
      << err_.str();
  nlohmann::json j = nlohmann::json::parse(out_.str());
  EXPECT_EQ(j["tables"].size(), 19u);
  EXPECT_TRUE(j["plots"].empty());
  EXPECT_EQ(j["unfinished"], true);
  const std::string note = j["plot_note"];
  EXPECT_EQ(note.rfind("plots were skipped: cannot run gnuplot", 0), 0u) << note;
  EXPECT_NE(Out("index.html").find("plots were skipped"), std::string::npos);
  // the scripts and data are there for a later run by hand
  EXPECT_TRUE(fs::exists(dir_ / "report" / "plots" / "scores_0_snake.gp"));
  EXPECT_TRUE(fs::exists(dir_ / "report" / "plots" / "scores_0_snake.dat"));
  // fitness axes name their unit: metres, and degrees at rotation
  const std::string gen = Out("plots/generations_0_snake-0.gp");
  EXPECT_NE(gen.find("set ylabel \"fitness (m)\""), std::string::npos) << gen;
  EXPECT_NE(gen.find("set ylabel \"fitness (degrees)\""), std::string::npos) << gen;
}

TEST_F(ReportTest, FailingGnuplotIsReportedPerPlot) {
  BuildSmall();
  // a "gnuplot" that accepts the probe and fails every script
  const fs::path fake = dir_ / "fake-gnuplot";
  std::ofstream(fake) << "#!/bin/sh\n[ \"$1\" = \"-e\" ] && exit 0\necho failing >&2\nexit 1\n";
  fs::permissions(fake, fs::perms::owner_all);
  ASSERT_EQ(Run({"report", "--no-gaits", "--out", report_dir(), "--gnuplot", fake.string()}), 0) << err_.str();
  EXPECT_NE(out_.str().find("plots failed (see plots/gnuplot.log): scores_0_snake"), std::string::npos) << out_.str();
  EXPECT_NE(ReadFile(dir_ / "report" / "plots" / "gnuplot.log").find("failing"), std::string::npos);
}

// A stand-in for `ercs-worker replay`: writes the files it is asked for and
// prints its arguments; experiment 3 does not reproduce, experiment 4 fails.
void WriteFakeWorker(const fs::path& path) {
  std::ofstream(path) << R"(#!/bin/sh
[ "$1" = replay ] || exit 2
[ "$2" = --help ] && { echo "usage: replay"; exit 0; }
echo "args: $*"
for a in "$@"; do
  case "$prev" in --out) out=$a ;; --viewer-script) script=$a ;; --job) job=$a ;; esac
  prev=$a
done
# the job file's origin names the experiment (text format leaves out 0)
exp=$(sed -n '/^origin {/,/^}/s/^  experiment: //p' "$job"); exp=${exp:-0}
if [ "$exp" = 4 ]; then echo "ercs-worker replay: experiment 4 is broken" >&2; exit 2; fi
echo gltf >"$out.gltf"; echo page >"$out.html"; echo svg >"$out.svg"; echo js >"$script"
if [ "$exp" = 3 ]; then echo "DETERMINISM FAILURE: job 9 gives 0, the ledger holds 1" >&2; exit 1; fi
echo "fitness reproduced bit for bit"
)";
  fs::permissions(path, fs::perms::owner_all);
}

TEST_F(ReportTest, GaitsAreLinkedPerExperimentAndFailuresAreLoud) {
  BuildSmall();
  const fs::path worker = dir_ / "fake-worker";
  WriteFakeWorker(worker);
  EXPECT_EQ(Run({"report", "--out", report_dir(), "--gnuplot", "", "--worker-binary", worker.string(), "--jobs", "2"}),
            1);
  const std::string index = report_dir() + "/index.html";
  EXPECT_NE(err_.str().find("ercs-query: rendering 6 gaits into " + report_dir() + "/gaits with " + worker.string() +
                            ", 2 at a time\n"),
            std::string::npos)
      << err_.str();
  EXPECT_NE(err_.str().find(": experiment 0 (snake-0, level): reproduced bit for bit, "), std::string::npos);
  EXPECT_NE(err_.str().find(": experiment 3 (snake-1, rotation): DETERMINISM FAILURE (see " + report_dir() +
                            "/gaits/experiment-3.log), "),
            std::string::npos);
  EXPECT_NE(err_.str().find("ercs-query: DETERMINISM FAILURE: 1 of 6 replays do not reproduce the stored fitness "
                            "(experiments 3); see " +
                            index + "\n"),
            std::string::npos)
      << err_.str();
  EXPECT_NE(err_.str().find("ercs-query: 1 of 6 replays failed (experiments 4); see " + index + "\n"),
            std::string::npos);
  EXPECT_NE(out_.str().find("(19 tables, 0 plots, 5 gaits)"), std::string::npos) << out_.str();

  // each replay is handed the job file of the individual the report shows
  EXPECT_NE(Out("gaits/experiment-0.log").find("args: replay --job " + report_dir() + "/gaits/experiment-0.job --out " +
                                               report_dir() + "/gaits/experiment-0 --viewer-script " + report_dir() +
                                               "/gaits/viewer.js"),
            std::string::npos)
      << Out("gaits/experiment-0.log");
  const std::string job = Out("gaits/experiment-0.job");
  EXPECT_NE(job.find("origin {\n  sweep: \"small\"\n  morphology: \"snake-0\"\n"),
            std::string::npos)
      << job;
  EXPECT_NE(job.find("\n  index: 1\n"), std::string::npos) << job;
  const std::string csv = Out("experiments.csv");
  EXPECT_NE(csv.find(" --out gait-0,gaits/experiment-0.html,gaits/experiment-0.gltf,reproduced\n"), std::string::npos)
      << csv;
  EXPECT_NE(csv.find(" --out gait-3,gaits/experiment-3.html,gaits/experiment-3.gltf,NOT REPRODUCED\n"),
            std::string::npos);
  EXPECT_NE(csv.find(" --out gait-4,,,replay failed\n"), std::string::npos);

  const std::string page = Out("index.html");
  for (int e : {0, 1, 2, 3, 5}) {
    const std::string stem = "gaits/experiment-" + std::to_string(e);
    EXPECT_NE(page.find("<a href=\"" + stem + ".html\">watch</a>"), std::string::npos) << e;
    EXPECT_NE(page.find("<a href=\"" + stem + ".gltf\">glTF</a>"), std::string::npos) << e;
    EXPECT_TRUE(fs::exists(dir_ / "report" / (stem + ".html"))) << e;
  }
  EXPECT_EQ(page.find("href=\"gaits/experiment-4.html\""), std::string::npos);
  // the champions' stills: the reproduced ones only, each linking to its viewer
  for (int e : {0, 1, 2, 5}) {
    const std::string stem = "gaits/experiment-" + std::to_string(e);
    EXPECT_NE(page.find("<a href=\"" + stem + ".html\"><img src=\"" + stem + ".svg\" loading=\"lazy\""),
              std::string::npos)
        << e;
  }
  EXPECT_EQ(page.find("<img src=\"gaits/experiment-3.svg\""), std::string::npos);  // not reproduced
  EXPECT_EQ(page.find("<img src=\"gaits/experiment-4.svg\""), std::string::npos);  // failed
  EXPECT_NE(page.find("<div class=\"banner failure\"><b>DETERMINISM FAILURE: the replays of 1 of 6 experiments do "
                      "not reproduce the stored fitness bit for bit.</b>"),
            std::string::npos);
  EXPECT_NE(page.find("<li><a href=\"gaits/experiment-3.html\">experiment 3 (snake-1, rotation)</a>: DETERMINISM "
                      "FAILURE: job 9 gives 0, the ledger holds 1 <a href=\"gaits/experiment-3.log\">(log)</a></li>"),
            std::string::npos);
  EXPECT_NE(page.find("<b>1 of 6 replays failed</b>"), std::string::npos);
  EXPECT_NE(page.find("experiment 4 (starfish-0, level): ercs-worker replay exited with status 2: ercs-worker replay: "
                      "experiment 4 is broken"),
            std::string::npos);
  EXPECT_NE(page.find("<td class=\"alarm\">NOT REPRODUCED</td>"), std::string::npos);
  EXPECT_NE(page.find("4 of 6 replays reproduced the stored fitness bit for bit."), std::string::npos);
}

TEST_F(ReportTest, StaleGaitsOfAnEarlierReportAreNotLinked) {
  BuildSmall();
  const fs::path gaits = dir_ / "report" / "gaits";
  fs::create_directories(gaits);
  std::ofstream(gaits / "experiment-4.html") << "old";
  std::ofstream(gaits / "experiment-4.gltf") << "old";
  const fs::path worker = dir_ / "fake-worker";
  WriteFakeWorker(worker);
  EXPECT_EQ(Run({"report", "--out", report_dir(), "--gnuplot", "", "--worker-binary", worker.string()}), 1);
  EXPECT_FALSE(fs::exists(gaits / "experiment-4.html"));
  EXPECT_FALSE(fs::exists(gaits / "experiment-4.gltf"));
}

TEST_F(ReportTest, MissingWorkerStillWritesTheReportWithANote) {
  BuildSmall();
  const std::string worker = (dir_ / "no-such-worker").string();
  ASSERT_EQ(Run({"report", "--out", report_dir(), "--gnuplot", "", "--worker-binary", worker}), 0) << err_.str();
  const std::string note = "gaits were skipped: no executable ercs-worker at " + worker +
                           " (build ercs-worker, pass --worker-binary PATH, or --no-gaits to skip them)";
  EXPECT_EQ(out_.str(), "wrote " + report_dir() +
                            "/index.html (19 tables, 0 plots, 0 gaits); the sweep is unfinished\n"
                            "plots were skipped: no gnuplot configured\n" +
                            note + "\n");
  const std::string page = Out("index.html");
  EXPECT_NE(page.find("<b>Gaits:</b> " + note), std::string::npos);
  EXPECT_EQ(page.find("href=\"gaits/"), std::string::npos);
}

TEST_F(ReportTest, WorkerWithoutReplayCommandIsANote) {
  BuildSmall();
  const fs::path worker = dir_ / "old-worker";
  std::ofstream(worker) << "#!/bin/sh\necho 'ercs-worker: this build has no replay command' >&2\nexit 2\n";
  fs::permissions(worker, fs::perms::owner_all);
  ASSERT_EQ(Run({"--json", "report", "--out", report_dir(), "--gnuplot", "", "--worker-binary", worker.string()}), 0);
  nlohmann::json j = nlohmann::json::parse(out_.str());
  EXPECT_EQ(j["gait_note"], "gaits were skipped: `" + worker.string() +
                                " replay --help` exited with status 2: ercs-worker: this build has no replay command "
                                "(build ercs-worker, pass --worker-binary PATH, or --no-gaits to skip them)");
  EXPECT_TRUE(j["gaits"].empty());
}

TEST_F(ReportTest, DrawsSvgPlotsWithGnuplot) {
  if (std::system("gnuplot -e 'set terminal svg' >/dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot not installed";
  std::vector<Spec> specs;
  const std::vector<std::string> names = {"snake-0", "snake-1", "starfish-0", "insect-0"};
  for (size_t m = 0; m < names.size(); ++m) {
    for (int t = 0; t < 3; ++t) {
      specs.push_back({names[m], t, 0, {static_cast<double>(m), static_cast<double>((m + 1) * (t + 1))}, m != 3});
    }
  }
  // a type with nothing evaluated yet: empty plots must not break gnuplot
  for (int t = 0; t < 3; ++t) specs.push_back({"worm-1", t, 0, {}, false});
  Build(specs);
  ASSERT_EQ(Run({"--json", "report", "--no-gaits", "--out", report_dir()}), 0) << err_.str();
  nlohmann::json j = nlohmann::json::parse(out_.str());
  EXPECT_EQ(j["plot_note"], "") << ReadFile(dir_ / "report" / "plots" / "gnuplot.log");
  // 4 types, 3 features, 1 simplex, 5 morphologies' generations, 3 tasks' convergence
  EXPECT_EQ(j["plots"].size(), 16u);
  for (const auto& p : j["plots"]) {
    const std::string svg = ReadFile(dir_ / "report" / p.get<std::string>());
    EXPECT_NE(svg.find("</svg>"), std::string::npos) << p;
  }
  const std::string page = Out("index.html");
  EXPECT_NE(page.find("<img src=\"plots/simplex_0_1_2.svg\""), std::string::npos);
  EXPECT_EQ(page.find("http://"), std::string::npos);
}

// Three replicates of 3 snakes and 3 starfish at one task (level), 12
// generations of one individual each. Within the first 10 generations the
// snakes lead: replicate bests snake-j {5, 6, 7} + j, starfish-j {0, 1, 2} + j;
// in generations 10 and 11 the starfish jump to {20, 21, 22} + j.
class ReplicateReportTest : public ReportTest {
 protected:
  // `last_generations` < 12: the last experiment is still running, with
  // that many complete generations, and the sweep is unfinished
  void BuildBudgets(int last_generations = 12,
                    const std::vector<std::string>& names = {"snake-0", "snake-1", "snake-2", "starfish-0",
                                                             "starfish-1", "starfish-2"}) {
    auto ledger = OpenMaster();
    ASSERT_NE(ledger, nullptr);
    std::vector<ExperimentRecord> exps;
    for (size_t m = 0; m < names.size(); ++m) {
      for (int r = 0; r < 3; ++r) {
        ExperimentRecord e;
        e.index = static_cast<int>(exps.size());
        e.morphology = names[m];
        e.morphology_text = *BuiltinMorphologyText(names[m]);
        e.task = 0;
        e.replicate = r;
        e.gene_count = 4;
        exps.push_back(e);
      }
    }
    StatusOr<int64_t> sweep = ledger->CreateSweep(Sweep("replicates"), exps);
    ASSERT_TRUE(sweep.ok()) << sweep.status().message();
    for (const ExperimentRecord& e : exps) {
      const bool star = e.morphology.rfind("starfish", 0) == 0;
      const double j = e.morphology.back() - '0';
      const double early = (star ? 0 : 5) + j + e.replicate, late = star ? 20 + j + e.replicate : 0;
      const bool running = e.index + 1 == static_cast<int>(exps.size()) && last_generations < 12;
      for (int g = 0; g < (running ? last_generations : 12); ++g) {
        std::vector<IndividualRecord> gen = {Individual(0, {0.01 * g, 0.2, 0.3, 0.4})};
        ASSERT_TRUE(ledger->InsertGeneration(*sweep, e.index, g, gen).ok());
        ASSERT_EQ(*ledger->CommitResult(Result(gen[0].job_id, g < 10 ? early : late)), CommitOutcome::kAccepted);
      }
      if (!running) {
        ASSERT_TRUE(ledger->MarkExperimentFinished(*sweep, e.index).ok());
      }
    }
    if (last_generations == 12) {
      ASSERT_TRUE(ledger->MarkSweepFinished(*sweep).ok());
    }
  }

  // The row of `csv` whose line starts with `prefix`.
  static std::string Line(const std::string& csv, const std::string& prefix) {
    const size_t at = csv.find("\n" + prefix);
    if (at == std::string::npos) return "";
    return csv.substr(at + 1, csv.find('\n', at + 1) - at - 1);
  }
};

TEST_F(ReplicateReportTest, FindingsAtEachBudgetWithInstancesAsUnits) {
  BuildBudgets();
  ASSERT_EQ(Run({"report", "--no-gaits", "--out", report_dir(), "--gnuplot", ""}), 0) << err_.str();
  // budget 10: instance means snakes {6, 7, 8}, starfish {1, 2, 3}: Welch
  // difference 5, se^2 = 1/3 + 1/3, t = 5 / sqrt(2/3), df = 4, p = 0.0036022
  // (mpmath), Hedges g = 5 / 1 * (1 - 3 / 15) = 4; one task, so Holm p = p.
  const std::string types = Out("type_comparisons.csv");
  EXPECT_EQ(Line(types, "10,0,"),
            "10,0,level,6,snake,7,starfish,2,6.12372435696,4,0.0036022326091,0.0036022326091,4,1,starfish,"
            "0.0036022326091");
  // everything stored (12): starfish {21, 22, 23} against snakes: difference
  // 15, t = 15 / sqrt(2/3), g = 12
  EXPECT_EQ(Line(types, "12,0,").substr(0, 40), "12,0,level,6,starfish,22,snake,7,18.3711");
  // the verdicts: the report's "starfish best at level" fails at 10, holds at 12
  const std::string verdicts = Out("verdicts.csv");
  EXPECT_NE(Line(verdicts, "10,best type at level,starfish,snake,fails,"), "");
  EXPECT_NE(Line(verdicts, "12,best type at level,starfish,starfish,holds,"), "");
  // best instance (replicates as units): at 10 snake-2 {7, 8, 9} beats the
  // report's starfish-2 {2, 3, 4} (p = 0.0036); at 12 starfish-2 {22, 23, 24}
  // against starfish-1 {21, 22, 23}: t = 1 / sqrt(2/3), p = 0.28786: undecided
  EXPECT_NE(Line(verdicts, "10,best instance at level,starfish-2,snake-2,fails,"), "");
  EXPECT_NE(Line(verdicts, "12,best instance at level,starfish-2,starfish-2,undecided,"), "");
  EXPECT_NE(Out("instance_comparisons.csv").find("12,0,level,starfish-2,23,starfish-1,22,0.287864134727"),
            std::string::npos);
  // one task: H1 cannot be decided, the variances across tasks are undefined
  EXPECT_NE(Line(verdicts, "12,H1: the morphologies that excel differ from task to task,\"holds (§4.2, §4.5)\","
                           "level starfish,undecided,"),
            "");
  EXPECT_NE(Line(verdicts, "12,Table 4.1: specialist and generalist type,"), "");
  // per (morphology, task): mean, bootstrap interval inside the range, iqm = mean (n < 4), sd, min, max
  const std::string stats = Out("replicate_stats.csv");
  const std::string snake0 = Line(stats, "10,snake-0,");
  // with 3 replicates the percentile bootstrap's 2.5% bound is the minimum:
  // all three resampled at 5 has probability 1/27 > 2.5%; the t interval is
  // 6 -+ t(0.975, 2) / sqrt(3), t(0.975, 2) = 0.95 / sqrt(2 * 0.975 * 0.025)
  EXPECT_EQ(snake0, "10,snake-0,snake,0,level,3,6,5,7,6,1,5,7,3.51586228825,8.48413771175");
  // budgets: 12 generations, 12 chromosomes and 12 evaluations each
  EXPECT_EQ(Line(Out("budgets.csv"), "0,"), "0,snake-0,snake,0,level,0,12,12,12");
  // convergence: the starfish's mean best-so-far at generation 11 is 22 over 3 instances
  EXPECT_NE(Out("convergence.csv").find("0,level,starfish,11,3,12,12,22,"), std::string::npos);
  const std::string page = Out("index.html");
  EXPECT_NE(page.find("10 generations: "), std::string::npos);
  EXPECT_NE(page.find("12 generations (everything stored): "), std::string::npos);
  EXPECT_EQ(page.find("statements this report cannot make"), std::string::npos);
  EXPECT_NE(page.find("18 experiments bred 216 chromosomes and ran 216 evaluations"), std::string::npos);
}


TEST_F(ReplicateReportTest, FeatureCorrelationsNeedSixInstances) {
  // one instance per type, as in study-30: H3 is not tested, and says why
  BuildBudgets(12, {"snake-0", "starfish-0", "starfish-1"});
  ASSERT_EQ(Run({"report", "--no-gaits", "--out", report_dir(), "--gnuplot", ""}), 0) << err_.str();
  EXPECT_NE(Line(Out("verdicts.csv"), "12,H3: the features correlate with the tasks the morphologies excel at,"
                                      "fails (§4.4),not tested,undecided,a feature-task correlation is tested over "
                                      "at least 6 instances; this sweep has 3 with scores at a task"),
            "");
}

TEST_F(ReplicateReportTest, UnfinishedSweepSaysHowShortItsFinalBudgetIs) {
  BuildBudgets(/*last_generations=*/7);
  ASSERT_EQ(Run({"report", "--no-gaits", "--out", report_dir(), "--gnuplot", ""}), 0) << err_.str();
  const std::string page = Out("index.html");
  // 10 generations is past what the running experiment has: only everything stored is shown
  EXPECT_EQ(page.find("<li>10 generations: "), std::string::npos);
  EXPECT_NE(page.find("up to 12 generations (everything stored; the sweep is unfinished, some experiment has "
                      "only 7 complete): "),
            std::string::npos);
  EXPECT_EQ(page.find("12 generations (everything stored): "), std::string::npos);
}

// A sweep comparing optimizers on snake-0 at level, 2 replicates each, two
// generations of two individuals (letters: distinct chromosomes):
//
//   experiment  optimizer  replicate  generation 0   generation 1       best so far per evaluation
//   0           ga         0          A 1, B 3       B (elite), C 2     1 3 3
//   1           ga         1          D 2, E 1       D (elite), F 5     2 2 5
//   2           cmaes      0          G 4, H 0       I 6, J 1           4 4 6 6
//   3           cmaes      1          K 9 invalid,   M 3, N 3.5         - 4.5 4.5 4.5
//                                     L 4.5
//
// The GA's final best: (3 + 5) / 2 = 4, reached by replicate 1 at its 3rd
// evaluation (median 3); cmaes reaches 4 at evaluations 1 and 2 (median
// 1.5): ratio 0.5, at most half on 1 of 1 pair.
class OptimizerReportTest : public ReportTest {
 protected:
  struct Run_ {
    std::string optimizer;
    int replicate;
    // per generation: (chromosome letter, fitness, valid); a letter seen before is an elite
    std::vector<std::vector<std::tuple<char, double, bool>>> generations;
  };

  void BuildOptimizers(const std::vector<Run_>& runs) {
    auto ledger = OpenMaster();
    ASSERT_NE(ledger, nullptr);
    std::vector<ExperimentRecord> exps;
    for (const Run_& r : runs) {
      ExperimentRecord e;
      e.index = static_cast<int>(exps.size());
      e.morphology = "snake-0";
      e.morphology_text = *BuiltinMorphologyText("snake-0");
      e.task = 0;
      e.replicate = r.replicate;
      e.gene_count = 4;
      e.optimizer = r.optimizer;
      e.finished = true;
      exps.push_back(e);
    }
    StatusOr<int64_t> sweep = ledger->CreateSweep(Sweep("compare"), exps);
    ASSERT_TRUE(sweep.ok()) << sweep.status().message();
    for (size_t e = 0; e < runs.size(); ++e) {
      std::set<char> seen;
      for (size_t g = 0; g < runs[e].generations.size(); ++g) {
        std::vector<IndividualRecord> gen;
        for (const auto& [letter, fitness, valid] : runs[e].generations[g]) {
          gen.push_back(Individual(static_cast<int>(gen.size()), {0.01 * (letter - 'A'), 0.2, 0.3, 0.4}));
        }
        ASSERT_TRUE(ledger->InsertGeneration(*sweep, static_cast<int>(e), static_cast<int>(g), gen).ok());
        for (size_t k = 0; k < gen.size(); ++k) {
          const auto& [letter, fitness, valid] = runs[e].generations[g][k];
          if (!seen.insert(letter).second) continue;  // an elite shares its job
          ASSERT_EQ(*ledger->CommitResult(Result(gen[k].job_id, fitness, valid)), CommitOutcome::kAccepted);
        }
      }
      ASSERT_TRUE(ledger->MarkExperimentFinished(*sweep, static_cast<int>(e)).ok());
    }
    ASSERT_TRUE(ledger->MarkSweepFinished(*sweep).ok());
  }

  void BuildGaAndCmaes() {
    BuildOptimizers({{"ga", 0, {{{'A', 1, true}, {'B', 3, true}}, {{'B', 3, true}, {'C', 2, true}}}},
                     {"ga", 1, {{{'D', 2, true}, {'E', 1, true}}, {{'D', 2, true}, {'F', 5, true}}}},
                     {"cmaes", 0, {{{'G', 4, true}, {'H', 0, true}}, {{'I', 6, true}, {'J', 1, true}}}},
                     {"cmaes", 1, {{{'K', 9, false}, {'L', 4.5, true}}, {{'M', 3, true}, {'N', 3.5, true}}}}});
  }

  // The first `columns` comma-separated fields of every row of `csv`.
  static std::string Columns(const std::string& csv, int columns) {
    std::string out;
    std::istringstream in(csv);
    for (std::string line; std::getline(in, line);) {
      size_t at = 0;
      for (int c = 0; c < columns && at != std::string::npos; ++c) at = line.find(',', at + (c ? 1 : 0));
      out += line.substr(0, at) + "\n";
    }
    return out;
  }
};

TEST_F(OptimizerReportTest, ComparesEveryOptimizerOnDistinctEvaluations) {
  BuildGaAndCmaes();
  ASSERT_EQ(Run({"report", "--no-gaits", "--out", report_dir(), "--gnuplot", ""}), 0) << err_.str();
  EXPECT_EQ(Out("optimizer_summary.csv"),
            "morphology,type,task,task_name,optimizer,replicates,budget,evaluations,final_best,final_best_ci95_low,"
            "final_best_ci95_high,ga_final_best,reached,evaluations_to_reach,ga_evaluations_to_reach,ratio_to_ga,"
            "art,ga_art,art_ratio_to_ga\n"
            // finals {3, 5}: sd sqrt(2), t(0.975, 1) = 12.7062047362, half-width 12.7062047362;
            // target 4: replicate 1 reaches it at 3, replicate 0 misses after 3, aRT (3 + 3) / 1 = 6
            "snake-0,snake,0,level,ga,2,4,3,4,-8.70620473617,16.7062047362,4,1,3,3,1,6,6,1\n"
            // finals {6, 4.5}: half-width 12.7062047362 * 0.75 = 9.52965355213;
            // hits at 1 and 2: median 1.5, aRT (1 + 2) / 2 = 1.5, over the GA's 6 = 0.25
            "snake-0,snake,0,level,cmaes,2,4,4,5.25,-4.27965355213,14.7796535521,4,2,1.5,3,0.5,1.5,6,0.25\n");
  // the means; at 1 evaluation cmaes replicate 1 has nothing valid: one replicate, no interval
  EXPECT_EQ(Columns(Out("optimizer_curves.csv"), 9),
            "morphology,type,task,task_name,optimizer,evaluations,replicates,mean_best,ci95_low\n"
            "snake-0,snake,0,level,ga,1,2,1.5,-4.85310236809\n"
            "snake-0,snake,0,level,ga,2,2,2.5,-3.85310236809\n"
            "snake-0,snake,0,level,ga,3,2,4,-8.70620473617\n"
            "snake-0,snake,0,level,cmaes,1,1,4,\n"
            "snake-0,snake,0,level,cmaes,2,2,4.25,1.07344881596\n"
            "snake-0,snake,0,level,cmaes,3,2,5.25,-4.27965355213\n"
            "snake-0,snake,0,level,cmaes,4,2,5.25,-4.27965355213\n");
  const std::string page = Out("index.html");
  EXPECT_NE(page.find("<h2 id=\"optimizers\">Optimizers compared</h2>"), std::string::npos);
  EXPECT_NE(page.find("<b>cmaes</b>: at most half of the GA's evaluations on 1 of 1 (morphology, task) pairs; it "
                      "reached the GA's final best on 1 of 1; by average runtime, at most half on 1."),
            std::string::npos);
  // the study sections: ga's two experiments, by default
  EXPECT_NE(page.find("cover the experiments of <b>ga</b> only (the default: <code>ga</code> when the sweep runs it)"),
            std::string::npos);
  const std::string experiments = Out("experiments.csv");
  EXPECT_EQ(std::count(experiments.begin(), experiments.end(), '\n'), 3) << experiments;
  EXPECT_EQ(experiments.find("\n2,"), std::string::npos);
  EXPECT_NE(page.find("<li><a href=\"optimizer_summary.csv\">optimizer_summary.csv</a> (2 rows)</li>"),
            std::string::npos);
}

TEST_F(OptimizerReportTest, OptimizerOptionPicksTheStudySectionsNotTheComparison) {
  BuildGaAndCmaes();
  ASSERT_EQ(Run({"report", "--no-gaits", "--out", report_dir(), "--gnuplot", ""}), 0) << err_.str();
  const std::string curves = Out("optimizer_curves.csv"), summary = Out("optimizer_summary.csv");
  ASSERT_EQ(Run({"report", "--no-gaits", "--out", report_dir(), "--gnuplot", "", "--optimizer", "cmaes"}), 0)
      << err_.str();
  EXPECT_EQ(Out("optimizer_curves.csv"), curves);
  EXPECT_EQ(Out("optimizer_summary.csv"), summary);
  EXPECT_NE(Out("index.html").find("cover the experiments of <b>cmaes</b> only (chosen with <code>--optimizer</code>)"),
            std::string::npos);
  // the study sections' cmaes score: replicate 0's 6 (replicate 1's best is the invalid 9, so the
  // study sections leave it out; the comparison above takes its best valid, 4.5)
  EXPECT_NE(Out("scores.csv").find("snake-0,snake,0,level,1,0,6,"), std::string::npos) << Out("scores.csv");
}

TEST_F(OptimizerReportTest, WithoutGaThereIsNoTargetAndTheFirstOptimizerIsCovered) {
  BuildOptimizers({{"cmaes", 0, {{{'A', 1, true}, {'B', 2, true}}}},
                   {"ga-spine", 0, {{{'C', 3, true}, {'D', 1, true}}}}});
  ASSERT_EQ(Run({"report", "--no-gaits", "--out", report_dir(), "--gnuplot", ""}), 0) << err_.str();
  EXPECT_EQ(Out("optimizer_summary.csv"),
            "morphology,type,task,task_name,optimizer,replicates,budget,evaluations,final_best,final_best_ci95_low,"
            "final_best_ci95_high,ga_final_best,reached,evaluations_to_reach,ga_evaluations_to_reach,ratio_to_ga,"
            "art,ga_art,art_ratio_to_ga\n"
            "snake-0,snake,0,level,cmaes,1,2,2,2,,,,,,,,,,\n"
            "snake-0,snake,0,level,ga-spine,1,2,2,3,,,,,,,,,,\n");
  const std::string page = Out("index.html");
  EXPECT_NE(page.find("No <code>ga</code> in this sweep"), std::string::npos);
  EXPECT_NE(page.find("cover the experiments of <b>cmaes</b> only (the default: the first of the sweep's optimizers"),
            std::string::npos);
}

TEST_F(ReportTest, SweepWithOneOptimizerHasNoComparison) {
  BuildSmall();
  ASSERT_EQ(Run({"report", "--no-gaits", "--out", report_dir(), "--gnuplot", ""}), 0) << err_.str();
  EXPECT_FALSE(fs::exists(dir_ / "report" / "optimizer_curves.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "report" / "optimizer_summary.csv"));
  const std::string page = Out("index.html");
  EXPECT_NE(page.find("This sweep runs one optimizer (ga): comparing optimizers needs an optimizers = [...] axis"),
            std::string::npos);
  EXPECT_EQ(page.find("<b>Optimizer:</b>"), std::string::npos);
}

}  // namespace
}  // namespace ercs
