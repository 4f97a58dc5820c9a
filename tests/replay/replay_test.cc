// `ercs-worker replay` end to end: real sweeps run by the real ercs-master
// (tests/replay/make_dbs.sh), then the real binary replays stored results.
// The databases come from the ctest fixture (ERCS_REPLAY_DB_DIR); run
// directly, the suite makes them itself.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <tiny_gltf.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "common/body_plan.h"
#include "common/morphology.h"
#include "common/sweep_config.h"
#include "common/task.h"
#include "db/ledger.h"

namespace ercs {
namespace {

namespace fs = std::filesystem;

// The environment's value (ctest sets it), else the build's default.
std::string EnvOr(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v == nullptr || *v == 0 ? std::string(fallback) : std::string(v);
}

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string G17(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

struct Outcome {
  int exit = -1;
  std::string out, err;
};

class ReplayTest : public ::testing::Test {
 protected:
  // A failure here must fail every test (gtest would merely skip them).
  static void SetUpTestSuite() {
    bin_ = EnvOr("ERCS_BIN_DIR", ERCS_TEST_BIN_DIR);
    tmp_ = fs::path(::testing::TempDir()) / ("ercs-replay-" + std::to_string(getpid()));
    fs::create_directories(tmp_);
    dbs_ = EnvOr("ERCS_REPLAY_DB_DIR", ERCS_TEST_DB_DIR);
    if (!fs::exists(dbs_ / "tiny.db") || !fs::exists(dbs_ / "scenes.db")) {
      dbs_ = tmp_ / "dbs";
      const std::string cmd = "ERCS_BIN_DIR='" + bin_.string() + "' ERCS_SOURCE_DIR='" +
                              EnvOr("ERCS_SOURCE_DIR", ERCS_TEST_SOURCE_DIR) + "' bash '" +
                              EnvOr("ERCS_SOURCE_DIR", ERCS_TEST_SOURCE_DIR) +
                              "/tests/replay/make_dbs.sh' '" + dbs_.string() + "' > '" +
                              (tmp_ / "make_dbs.log").string() + "' 2>&1";
      if (std::system(cmd.c_str()) != 0)
        setup_error_ = "make_dbs.sh failed:\n" + ReadText(tmp_ / "make_dbs.log");
    }
  }
  void SetUp() override {
    if (!setup_error_.empty()) FAIL() << setup_error_;
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(tmp_, ec);
  }

  // Runs ercs-worker with `args` (already shell-quoted where needed).
  static Outcome Worker(const std::string& args) {
    static int n = 0;
    const fs::path out = tmp_ / ("out" + std::to_string(n) + ".txt");
    const fs::path err = tmp_ / ("err" + std::to_string(n++) + ".txt");
    const std::string cmd = "'" + (bin_ / "ercs-worker").string() + "' " + args + " > '" + out.string() +
                            "' 2> '" + err.string() + "'";
    const int status = std::system(cmd.c_str());
    Outcome r;
    r.exit = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = ReadText(out);
    r.err = ReadText(err);
    return r;
  }

  static std::string Db(const std::string& name) { return "'" + (dbs_ / (name + ".db")).string() + "'"; }
  static fs::path Out(const std::string& name) { return tmp_ / name; }

  static std::unique_ptr<Ledger> Open(const std::string& name) {
    auto ledger = Ledger::Open((dbs_ / (name + ".db")).string(), OpenMode::kReadOnly);
    EXPECT_TRUE(ledger.ok()) << ledger.status().message();
    return std::move(ledger).value();
  }

  static std::string Line(const std::string& text, const std::string& prefix) {
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);)
      if (line.rfind(prefix, 0) == 0) return line.substr(prefix.size());
    return "";
  }

  static fs::path bin_, tmp_, dbs_;
  static std::string setup_error_;
};

fs::path ReplayTest::bin_, ReplayTest::tmp_, ReplayTest::dbs_;
std::string ReplayTest::setup_error_;

// Floats of an accessor (tightly packed, as the exporter writes them).
std::vector<float> Floats(const tinygltf::Model& m, int accessor) {
  const tinygltf::Accessor& a = m.accessors[accessor];
  const tinygltf::BufferView& v = m.bufferViews[a.bufferView];
  const int comps = tinygltf::GetNumComponentsInType(a.type);
  std::vector<float> out(a.count * comps);
  std::memcpy(out.data(), m.buffers[v.buffer].data.data() + v.byteOffset + a.byteOffset,
              out.size() * sizeof(float));
  return out;
}

std::string Kind(const tinygltf::Node& n) {
  return n.extras.Has("kind") ? n.extras.Get("kind").Get<std::string>() : "";
}

TEST_F(ReplayTest, BestOfEveryExperimentReproducesTheStoredFitnessBitForBit) {
  auto ledger = Open("tiny");
  auto sweeps = ledger->Sweeps();
  ASSERT_TRUE(sweeps.ok());
  auto best = ledger->BestPerExperiment(sweeps->front().id);
  ASSERT_TRUE(best.ok());
  ASSERT_EQ(best->size(), 4u);
  for (const BestRecord& b : *best) {
    SCOPED_TRACE("experiment " + std::to_string(b.experiment));
    const Outcome r = Worker("replay --db " + Db("tiny") + " --experiment " + std::to_string(b.experiment) +
                             " --out '" + Out("best" + std::to_string(b.experiment)).string() + "'");
    EXPECT_EQ(r.exit, 0) << r.out << r.err;
    EXPECT_EQ(r.err, "");
    EXPECT_EQ(Line(r.out, "stored fitness:   "), G17(b.fitness));
    EXPECT_EQ(Line(r.out, "replayed fitness: "), G17(b.fitness));
    EXPECT_NE(r.out.find("fitness reproduced bit for bit\n"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("generation " + std::to_string(b.generation) + ", individual " +
                         std::to_string(b.index) + ","),
              std::string::npos)
        << r.out;
    EXPECT_TRUE(fs::exists(Out("best" + std::to_string(b.experiment) + ".gltf")));
    EXPECT_TRUE(fs::exists(Out("best" + std::to_string(b.experiment) + ".html")));
  }
}

TEST_F(ReplayTest, EveryTaskSceneIsReproducedBitForBit) {
  for (int e = 0; e < 4; ++e) {
    SCOPED_TRACE("experiment " + std::to_string(e));
    const Outcome r = Worker("replay --db " + Db("scenes") + " --experiment " + std::to_string(e) +
                             " --out '" + Out("scene" + std::to_string(e)).string() + "'");
    EXPECT_EQ(r.exit, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("fitness reproduced bit for bit\n"), std::string::npos) << r.out;
  }
}

TEST_F(ReplayTest, IndividualByGenerationAndIndexIsReplayed) {
  auto ledger = Open("tiny");
  const int64_t sweep = ledger->Sweeps()->front().id;
  auto population = ledger->Individuals(sweep, 1, 1);
  ASSERT_TRUE(population.ok());
  ASSERT_GT(population->size(), 3u);
  auto stored = ledger->Evaluation((*population)[3].job_id);
  ASSERT_TRUE(stored.ok() && stored->has_value());

  const Outcome r = Worker("replay --db " + Db("tiny") + " --experiment 1 --generation 1 --index 3 --out '" +
                           Out("g1i3").string() + "'");
  EXPECT_EQ(r.exit, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("generation 1, individual 3,"), std::string::npos) << r.out;
  EXPECT_EQ(Line(r.out, "replayed fitness: "), G17((*stored)->fitness));
  EXPECT_NE(r.out.find("fitness reproduced bit for bit\n"), std::string::npos);
}

TEST_F(ReplayTest, BestOfAGenerationIsReplayed) {
  const Outcome r = Worker("replay --db " + Db("tiny") + " --experiment 0 --generation 0 --out '" +
                           Out("g0").string() + "'");
  EXPECT_EQ(r.exit, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("generation 0, individual "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("fitness reproduced bit for bit\n"), std::string::npos);
}

TEST_F(ReplayTest, GltfHasANodePerPartAndSceneBoxAndOneSamplerPairPerPart) {
  const Outcome r =
      Worker("replay --db " + Db("tiny") + " --experiment 0 --out '" + Out("model").string() + "'");
  ASSERT_EQ(r.exit, 0) << r.err;

  // what the file should hold, from the ledger and the scene
  auto ledger = Open("tiny");
  const SweepRecord sweep = ledger->Sweeps()->front();
  const ExperimentRecord exp = ledger->Experiments(sweep.id)->at(0);
  auto graph = ParseMorphology(exp.morphology_text, "test");
  ASSERT_TRUE(graph.ok());
  auto plan = BuildBodyPlan(*graph);
  ASSERT_TRUE(plan.ok());
  auto config = ParseStoredSweepConfig(sweep.config_text, "tiny.toml");
  ASSERT_TRUE(config.ok());
  const TaskScene scene = SceneForTask(static_cast<Task>(exp.task), config->simulation);

  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string error, warning;
  ASSERT_TRUE(loader.LoadASCIIFromFile(&model, &error, &warning, Out("model.gltf").string())) << error;
  EXPECT_EQ(error, "");
  EXPECT_EQ(model.asset.version, "2.0");
  size_t parts = 0, boxes = 0;
  for (const tinygltf::Node& n : model.nodes) {
    parts += Kind(n) == "part";
    boxes += n.name.rfind("box ", 0) == 0;
  }
  EXPECT_EQ(parts, plan->parts.size());
  EXPECT_EQ(boxes, scene.boxes.size());
  EXPECT_EQ(model.nodes.size(), 1 + 1 + parts + boxes);  // root, ground, parts, boxes (no weight)

  ASSERT_EQ(model.animations.size(), 1u);
  const tinygltf::Animation& anim = model.animations[0];
  ASSERT_EQ(anim.samplers.size(), 2 * plan->parts.size());
  ASSERT_EQ(anim.channels.size(), anim.samplers.size());
  const std::vector<float> times = Floats(model, anim.samplers[0].input);
  // 4 s at ~30 fps from 60 Hz ticks: every other tick, both ends included
  EXPECT_EQ(times.size(), 121u);
  EXPECT_EQ(times.front(), 0.0f);
  EXPECT_NEAR(times.back(), scene.duration_s, 1e-6);
  for (size_t i = 1; i < times.size(); ++i) ASSERT_LT(times[i - 1], times[i]) << "at keyframe " << i;
  for (size_t s = 0; s < anim.samplers.size(); ++s) {
    const tinygltf::AnimationSampler& sampler = anim.samplers[s];
    EXPECT_EQ(sampler.interpolation, "LINEAR");
    EXPECT_EQ(model.accessors[sampler.output].count, times.size());
    EXPECT_EQ(model.accessors[sampler.output].type, s % 2 == 0 ? TINYGLTF_TYPE_VEC3 : TINYGLTF_TYPE_VEC4);
    EXPECT_EQ(anim.channels[s].target_path, s % 2 == 0 ? "translation" : "rotation");
  }
  // the head moves: an evolved gait is not a still picture
  const std::vector<float> head = Floats(model, anim.samplers[0].output);
  EXPECT_NE(head[0], head[head.size() - 3]);
}

TEST_F(ReplayTest, WeightedTaskAnimatesTheWeight) {
  const Outcome r =
      Worker("replay --db " + Db("scenes") + " --experiment 0 --out '" + Out("weighted").string() + "'");
  ASSERT_EQ(r.exit, 0) << r.err;
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string error, warning;
  ASSERT_TRUE(loader.LoadASCIIFromFile(&model, &error, &warning, Out("weighted.gltf").string())) << error;
  int weight = -1;
  size_t parts = 0;
  for (size_t i = 0; i < model.nodes.size(); ++i) {
    if (model.nodes[i].name == "weight") weight = static_cast<int>(i);
    parts += Kind(model.nodes[i]) == "part";
  }
  ASSERT_GE(weight, 0);
  const tinygltf::Animation& anim = model.animations.at(0);
  ASSERT_EQ(anim.samplers.size(), 2 * (parts + 1));
  EXPECT_EQ(anim.channels[2 * parts].target_node, weight);
  EXPECT_EQ(anim.channels[2 * parts].target_path, "translation");
  EXPECT_EQ(anim.channels[2 * parts + 1].target_path, "rotation");
}

TEST_F(ReplayTest, GlbOutputIsBinaryGltfWithThePageBesideIt) {
  const Outcome r =
      Worker("replay --db " + Db("tiny") + " --experiment 2 --out '" + Out("binary.glb").string() + "'");
  ASSERT_EQ(r.exit, 0) << r.err;
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string error, warning;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &error, &warning, Out("binary.glb").string())) << error;
  EXPECT_EQ(model.animations.size(), 1u);
  EXPECT_TRUE(fs::exists(Out("binary.html")));
}

TEST_F(ReplayTest, PageIsSelfContained) {
  const Outcome r =
      Worker("replay --db " + Db("tiny") + " --experiment 0 --out '" + Out("page").string() + "'");
  ASSERT_EQ(r.exit, 0) << r.err;
  const std::string html = ReadText(Out("page.html"));
  EXPECT_EQ(html.find("@@ERCS_REPLAY_DATA@@"), std::string::npos);
  EXPECT_NE(html.find("\"deterministic\":true"), std::string::npos);
  // nothing to fetch: no external scripts, stylesheets or URLs to load
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_FALSE(std::regex_search(html, std::regex(R"((src|href)\s*=\s*["']?https?:)")));
}

TEST_F(ReplayTest, TamperedStoredFitnessIsADeterminismFailure) {
  const fs::path copy = Out("tampered.db");
  fs::copy_file(dbs_ / "tiny.db", copy, fs::copy_options::overwrite_existing);
  ASSERT_EQ(
      std::system(("sqlite3 '" + copy.string() + "' 'UPDATE evaluations SET fitness = fitness + 1'").c_str()),
      0);

  const Outcome r =
      Worker("replay --db '" + copy.string() + "' --experiment 0 --out '" + Out("tampered").string() + "'");
  EXPECT_EQ(r.exit, 1) << r.out << r.err;
  EXPECT_EQ(r.err.rfind("DETERMINISM FAILURE: ", 0), 0u) << r.err;
  EXPECT_EQ(r.out.find("fitness reproduced bit for bit"), std::string::npos);
  const double stored = std::stod(Line(r.out, "stored fitness:   "));
  const double replayed = std::stod(Line(r.out, "replayed fitness: "));
  EXPECT_EQ(stored, replayed + 1);
  // the files are still written: they show what the replay did
  EXPECT_TRUE(fs::exists(Out("tampered.gltf")));
  EXPECT_TRUE(fs::exists(Out("tampered.html")));
}

// ercs-query report renders every experiment's best with this ercs-worker.
TEST_F(ReplayTest, ReportLinksAWorkingGaitPerExperiment) {
  const fs::path dir = Out("report");
  const std::string query = "'" + (bin_ / "ercs-query").string() + "' --db " + Db("tiny") + " report --out '" +
                            dir.string() + "' --gnuplot '' --jobs 2 > '" + Out("report.out").string() + "' 2> '" +
                            Out("report.err").string() + "'";
  const int status = std::system(query.c_str());
  const std::string err = ReadText(Out("report.err"));
  ASSERT_TRUE(WIFEXITED(status)) << err;
  ASSERT_EQ(WEXITSTATUS(status), 0) << err;
  EXPECT_NE(ReadText(Out("report.out")).find("(19 tables, 0 plots, 4 gaits)"), std::string::npos);
  EXPECT_NE(err.find("ercs-query: rendering 4 gaits into " + (dir / "gaits").string() + " with " +
                     (bin_ / "ercs-worker").string() + ", 2 at a time\n"),
            std::string::npos)
      << err;

  const std::string index = ReadText(dir / "index.html");
  const fs::path script = dir / "gaits" / "viewer.js";
  ASSERT_TRUE(fs::exists(script));
  const auto script_size = fs::file_size(script);
  EXPECT_GT(script_size, 100000u);  // three.js
  for (int e = 0; e < 4; ++e) {
    SCOPED_TRACE("experiment " + std::to_string(e));
    const std::string stem = "gaits/experiment-" + std::to_string(e);
    EXPECT_NE(index.find("<a href=\"" + stem + ".html\">watch</a>"), std::string::npos);
    EXPECT_NE(index.find("<a href=\"" + stem + ".gltf\">glTF</a>"), std::string::npos);
    EXPECT_NE(err.find(": experiment " + std::to_string(e) + " ("), std::string::npos);
    // the page: this replay's data, the shared viewer linked, not copied
    const std::string html = ReadText(dir / (stem + ".html"));
    EXPECT_NE(html.find("\"deterministic\":true"), std::string::npos);
    EXPECT_NE(html.find("<script src=\"viewer.js\""), std::string::npos);
    EXPECT_LT(html.size(), script_size);
    // the glTF plays alone
    tinygltf::Model model;
    tinygltf::TinyGLTF loader;
    std::string error, warning;
    ASSERT_TRUE(loader.LoadASCIIFromFile(&model, &error, &warning, (dir / (stem + ".gltf")).string())) << error;
    EXPECT_EQ(model.animations.size(), 1u);
    EXPECT_EQ(model.buffers.size(), 1u);
    EXPECT_NE(ReadText(dir / (stem + ".log")).find("fitness reproduced bit for bit"), std::string::npos);
    // the job file the replay ran, beside its gait
    // (text format leaves out zeros: experiment 0 has no experiment line)
    const std::string job = ReadText(dir / (stem + ".job"));
    EXPECT_NE(job.find("origin {\n  sweep: \"tiny\"\n" + (e == 0 ? "" : "  experiment: " + std::to_string(e) + "\n")),
              std::string::npos)
        << job;
  }
  EXPECT_EQ(index.find("DETERMINISM FAILURE"), std::string::npos);
  EXPECT_NE(ReadText(dir / "experiments.csv").find(",gaits/experiment-3.html,gaits/experiment-3.gltf,reproduced\n"),
            std::string::npos);
}

TEST_F(ReplayTest, ReportOnATamperedLedgerShowsTheDeterminismFailure) {
  const fs::path copy = Out("tampered-report.db");
  fs::copy_file(dbs_ / "tiny.db", copy, fs::copy_options::overwrite_existing);
  ASSERT_EQ(std::system(("sqlite3 '" + copy.string() +
                         "' 'UPDATE evaluations SET fitness = fitness + 1 WHERE job_id IN "
                         "(SELECT job_id FROM v_best WHERE experiment = 2)'")
                            .c_str()),
            0);
  const fs::path dir = Out("tampered-report");
  const std::string query = "'" + (bin_ / "ercs-query").string() + "' --db '" + copy.string() + "' report --out '" +
                            dir.string() + "' --gnuplot '' > /dev/null 2> '" + Out("tampered-report.err").string() +
                            "'";
  const int status = std::system(query.c_str());
  const std::string err = ReadText(Out("tampered-report.err"));
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1) << err;
  EXPECT_NE(err.find("ercs-query: DETERMINISM FAILURE: 1 of 4 replays do not reproduce the stored fitness "
                     "(experiments 2); see " +
                     (dir / "index.html").string() + "\n"),
            std::string::npos)
      << err;
  const std::string index = ReadText(dir / "index.html");
  EXPECT_NE(index.find("<div class=\"banner failure\"><b>DETERMINISM FAILURE: the replays of 1 of 4 experiments"),
            std::string::npos);
  EXPECT_NE(index.find("<td class=\"alarm\">NOT REPRODUCED</td>"), std::string::npos);
  // the gait is still there, and its page says so too
  EXPECT_NE(ReadText(dir / "gaits" / "experiment-2.html").find("\"deterministic\":false"), std::string::npos);
}

TEST_F(ReplayTest, UnknownExperimentIsBadInput) {
  const Outcome r =
      Worker("replay --db " + Db("tiny") + " --experiment 99 --out '" + Out("x").string() + "'");
  EXPECT_EQ(r.exit, 2);
  EXPECT_EQ(r.err, "ercs-worker replay: experiment 99 not found in sweep 'tiny' (experiments 0..3)\n");
  EXPECT_FALSE(fs::exists(Out("x.gltf")));
}

TEST_F(ReplayTest, UnknownGenerationIsBadInput) {
  const Outcome r = Worker("replay --db " + Db("tiny") + " --experiment 0 --generation 7 --out '" +
                           Out("x").string() + "'");
  EXPECT_EQ(r.exit, 2);
  EXPECT_EQ(r.err, "ercs-worker replay: generation 7 not found in experiment 0 (generations 0..2)\n");
}

TEST_F(ReplayTest, UnknownIndexIsBadInput) {
  const Outcome r = Worker("replay --db " + Db("tiny") + " --experiment 0 --generation 1 --index 8 --out '" +
                           Out("x").string() + "'");
  EXPECT_EQ(r.exit, 2);
  EXPECT_EQ(r.err,
            "ercs-worker replay: individual 8 not found in generation 1 of experiment 0 (indices 0..7)\n");
}

TEST_F(ReplayTest, IndexWithoutGenerationIsBadInput) {
  const Outcome r =
      Worker("replay --db " + Db("tiny") + " --experiment 0 --index 1 --out '" + Out("x").string() + "'");
  EXPECT_EQ(r.exit, 2);
  EXPECT_NE(r.err.find("--index requires --generation"), std::string::npos) << r.err;
}

TEST_F(ReplayTest, UnwritableOutIsBadInputBeforeSimulating) {
  const Outcome r = Worker("replay --db " + Db("tiny") + " --experiment 0 --out /nonexistent/dir/x");
  EXPECT_EQ(r.exit, 2);
  EXPECT_EQ(r.err,
            "ercs-worker replay: --out: cannot write '/nonexistent/dir/x.gltf': directory '/nonexistent/dir' "
            "does not exist\n");
  EXPECT_EQ(r.out, "");
}

TEST_F(ReplayTest, MissingDatabaseIsBadInput) {
  const Outcome r = Worker("replay --db '" + Out("missing.db").string() + "' --experiment 0 --out '" +
                           Out("x").string() + "'");
  EXPECT_EQ(r.exit, 2);
  EXPECT_EQ(r.err.rfind("ercs-worker replay: --db: ", 0), 0u) << r.err;
}

// ercs-query job writes what the replay runs; the worker replays it with
// no ledger at all.
TEST_F(ReplayTest, AJobFileReplaysWithoutTheLedger) {
  const fs::path copy = Out("gone.db"), job = Out("gone.job");
  fs::copy_file(dbs_ / "tiny.db", copy, fs::copy_options::overwrite_existing);
  const std::string query = "'" + (bin_ / "ercs-query").string() + "' --db '" + copy.string() +
                            "' job --experiment 2 --generation 1 --index 5 --out '" + job.string() + "'";
  ASSERT_EQ(std::system(query.c_str()), 0);
  fs::remove(copy);
  const Outcome r = Worker("replay --job '" + job.string() + "' --out '" + Out("gone").string() + "'");
  EXPECT_EQ(r.exit, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("fitness reproduced bit for bit"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("experiment 2 ("), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("generation 1, individual 5"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(Out("gone.gltf")));
  // the same as the replay that asked ercs-query itself
  const Outcome viadb = Worker("replay --db " + Db("tiny") + " --experiment 2 --generation 1 --index 5 --out '" +
                               Out("viadb").string() + "'");
  EXPECT_EQ(viadb.exit, 0) << viadb.err;
  EXPECT_EQ(Line(viadb.out, "replayed fitness: "), Line(r.out, "replayed fitness: "));
}

TEST_F(ReplayTest, AnEditedGeneInAJobFileIsADeterminismFailure) {
  const fs::path job = Out("edited.job");
  const std::string query = "'" + (bin_ / "ercs-query").string() + "' --db " + Db("tiny") +
                            " job --experiment 0 > '" + job.string() + "'";
  ASSERT_EQ(std::system(query.c_str()), 0);
  std::string text = ReadText(job);
  const size_t gene = text.find("  genes: ");
  ASSERT_NE(gene, std::string::npos) << text;
  text.replace(gene, text.find('\n', gene) - gene, "  genes: 0.5");
  std::ofstream(job, std::ios::trunc) << text;
  const Outcome r = Worker("replay --job '" + job.string() + "' --out '" + Out("edited").string() + "'");
  EXPECT_EQ(r.exit, 1) << r.out << r.err;
  EXPECT_EQ(r.err.rfind("DETERMINISM FAILURE: ", 0), 0u) << r.err;
}

TEST_F(ReplayTest, ABadJobFileIsBadInputNamingTheFileAndLine) {
  const fs::path job = Out("bad.job");
  std::ofstream(job, std::ios::trunc) << "format: 1\njob {\n  genes: zero\n}\n";
  const Outcome r = Worker("replay --job '" + job.string() + "' --out '" + Out("bad").string() + "'");
  EXPECT_EQ(r.exit, 2);
  EXPECT_EQ(r.err.rfind("ercs-worker replay: --job: " + job.string() + ":3:", 0), 0u) << r.err;
  EXPECT_FALSE(fs::exists(Out("bad.gltf")));
}

TEST_F(ReplayTest, AJobFileAndALedgerTogetherAreBadInput) {
  const Outcome r = Worker("replay --job x.job --db " + Db("tiny") + " --out '" + Out("both").string() + "'");
  EXPECT_EQ(r.exit, 2);
  EXPECT_NE(r.err.find("excludes"), std::string::npos) << r.err;
  const Outcome none = Worker("replay --out '" + Out("none").string() + "'");
  EXPECT_EQ(none.exit, 2);
  EXPECT_EQ(none.err, "ercs-worker replay: which job? --job FILE (ercs-query job writes one) or --db FILE "
                      "--experiment ID\n");
}

// --db needs the ercs-query that reads the ledger; without it the error
// says so and how to do without.
TEST_F(ReplayTest, ALedgerWithoutErcsQueryIsBadInput) {
  const Outcome r = Worker("replay --db " + Db("tiny") + " --experiment 0 --query-binary /nonexistent/ercs-query"
                           " --out '" + Out("noquery").string() + "'");
  EXPECT_EQ(r.exit, 2);
  EXPECT_EQ(r.err.rfind("ercs-worker replay: --db needs ercs-query, which reads the ledger: cannot run "
                        "/nonexistent/ercs-query: ", 0),
            0u)
      << r.err;
}

}  // namespace
}  // namespace ercs
