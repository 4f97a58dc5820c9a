#include "worker/worker_cli.h"

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/task.h"
#include <nlohmann/json.hpp>

namespace ercs {
namespace {

struct Outcome {
  int status;
  std::string out;
  std::string err;
};

Outcome Cli(std::vector<std::string> args) {
  std::ostringstream out, err;
  const int status = RunWorkerCommand(args, out, err);
  return {status, out.str(), err.str()};
}

const std::string kBuiltinList =
    "snake-0, snake-1, snake-2, snake-3, starfish-0, starfish-1, starfish-2, starfish-3, "
    "insect-0, insect-1, insect-2, insect-3";

// Runs the real binary through the shell; stderr is captured via a file.
Outcome Process(const std::string& args) {
  const char* bin_dir = std::getenv("ERCS_BIN_DIR");
  if (bin_dir == nullptr) return {-1, "", "ERCS_BIN_DIR is not set"};
  const std::filesystem::path err_file =
      std::filesystem::temp_directory_path() / ("ercs_worker_cli_test_" + std::to_string(::getpid()));
  const std::string command =
      std::string(bin_dir) + "/ercs-worker " + args + " 2>" + err_file.string();
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return {-1, "", "popen failed"};
  std::string out;
  char buffer[4096];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) out.append(buffer, n);
  const int raw = ::pclose(pipe);
  std::ifstream in(err_file);
  std::stringstream err;
  err << in.rdbuf();
  std::filesystem::remove(err_file);
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, out, err.str()};
}

// The raw text of the "fitness" field of a printed result.
std::string FitnessText(const std::string& json_line) {
  const std::string key = "\"fitness\":";
  const size_t at = json_line.find(key);
  if (at == std::string::npos) return "";
  const size_t end = json_line.find(',', at);
  return json_line.substr(at + key.size(), end - at - key.size());
}

struct Expected {
  const char* name;
  int parts, spines, length;
};

TEST(WorkerCli, DescribeCountsMatchTheReportForEveryBuiltin) {
  const Expected table[] = {
      {"snake-0", 2, 1, 2},     {"snake-1", 3, 1, 3},     {"snake-2", 6, 1, 6},
      {"snake-3", 9, 1, 9},     {"starfish-0", 7, 3, 3},  {"starfish-1", 9, 4, 3},
      {"starfish-2", 11, 5, 3}, {"starfish-3", 13, 3, 5},
  };
  for (const Expected& e : table) {
    const Outcome r = Cli({"describe", "--morphology", e.name});
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["name"], e.name);
    EXPECT_EQ(j["parts"], e.parts) << e.name;
    EXPECT_EQ(j["joints"], e.parts - 1) << e.name;
    EXPECT_EQ(j["spines"], e.spines) << e.name;
    EXPECT_EQ(j["length"], e.length) << e.name;
    EXPECT_EQ(j["genes"], 4 * e.spines) << e.name;
  }
  for (const char* insect : {"insect-0", "insect-1", "insect-2", "insect-3"}) {
    const Outcome r = Cli({"describe", "--morphology", insect});
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["joints"], j["parts"].get<int>() - 1);
    EXPECT_EQ(j["genes"], 4 * j["spines"].get<int>());
  }
}

TEST(WorkerCli, DescribePrintsTheFieldsInOrder) {
  const Outcome r = Cli({"describe", "--morphology", "snake-1"});
  EXPECT_EQ(r.out, "{\"name\":\"snake-1\",\"parts\":3,\"joints\":2,\"spines\":1,\"length\":3,\"genes\":4,\"drive\":\"servo\","
            "\"drive_ratio\":0.9061048816400498,\"head_gravity_torque_nm\":44.145,"
            "\"drive_ratio_of_this_head\":0.9061048816400498}\n");
  EXPECT_EQ(r.err, "");
}

TEST(WorkerCli, DescribeReadsAMorphologyFile) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "ercs_cli_test_tri.ercs";
  std::ofstream(path) << "name tri\nroot A\ndepth 1\nnode A: B B B\nnode B\n";
  const Outcome r = Cli({"describe", "--morphology", path.string()});
  std::filesystem::remove(path);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["name"], "tri");
  EXPECT_EQ(j["parts"], 4);
}

TEST(WorkerCli, EvalPrintsTheFiveFieldsInOrder) {
  const Outcome r = Cli({"eval", "--morphology", "snake-0", "--task", "level", "--genes", "1,0.5,0.5,0.5",
                     "--duration", "0.5"});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::ordered_json::parse(r.out);
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"fitness", "valid", "energy", "steps", "wall_s"}));
  EXPECT_EQ(j["valid"], true);
  // 0.5 s at the default physics rate.
  EXPECT_EQ(j["steps"], static_cast<int>(0.5 * SimulationSettings{}.physics_hz));
}

struct BadInput {
  std::vector<std::string> args;
  std::string err;
};

TEST(WorkerCli, BadInputPrintsOneLineAndExitsWithTwo) {
  const std::filesystem::path bad = std::filesystem::temp_directory_path() / "ercs_cli_test_bad.ercs";
  std::ofstream(bad) << "name bad\nroot A\ndepth 1\nnode A: C\n";
  const std::vector<std::string> good_genes = {"--genes", "1,0.5,0.5,0.5"};
  const BadInput cases[] = {
      {{"describe", "--morphology", "nosuch"},
       "ercs-worker describe: --morphology 'nosuch' is neither a built-in morphology (" + kBuiltinList +
           ") nor a readable file\n"},
      {{"describe"}, "ercs-worker describe: --morphology is required\n"},
      {{"describe", "--morphology", "snake-0", "--bogus"},
       "ercs-worker describe: The following argument was not expected: --bogus\n"},
      {{"eval", "--morphology", "snake-0", "--task", "flying", "--genes", "1,0.5,0.5,0.5"},
       "ercs-worker eval: unknown task 'flying' (expected 0..5 or level, rotation, slippery, weighted, "
       "unlevel, rough)\n"},
      {{"eval", "--morphology", "snake-0", "--task", "6", "--genes", "1,0.5,0.5,0.5"},
       "ercs-worker eval: unknown task '6' (expected 0..5 or level, rotation, slippery, weighted, "
       "unlevel, rough)\n"},
      {{"eval", "--morphology", "snake-0", "--task", "0", "--genes", "1,0.5,0.5"},
       "ercs-worker eval: expected 4 genes (4 per spine x 1 spine), got 3\n"},
      {{"eval", "--morphology", "snake-0", "--task", "0", "--genes", "1,0.5,1.5,0.5"},
       "ercs-worker eval: gene 2 (raise_or_swing of spine 0) is 1.5, outside [0, 1]\n"},
      {{"eval", "--morphology", "snake-0", "--task", "0", "--genes", "1,nan,0.5,0.5"},
       "ercs-worker eval: gene list field 2 'nan' is not a finite number\n"},
      {{"eval", "--morphology", "snake-0", "--task", "0", "--genes", "1,0.5,0.5,0.5", "--seed", "-1"},
       "ercs-worker eval: --seed '-1' is not an integer in [0, 2^64-1]\n"},
      {{"eval", "--morphology", "snake-0", "--task", "0", "--genes", "1,0.5,0.5,0.5", "--physics-hz",
        "250"},
       "ercs-worker eval: physics_hz (250) is not a multiple of control_hz (60)\n"},
      {{"eval", "--morphology", "snake-0", "--task", "0"}, "ercs-worker eval: --genes is required\n"},
      {{"frobnicate"}, "ercs-worker: unknown command 'frobnicate' (expected describe, eval or serve)\n"},
  };
  for (const BadInput& c : cases) {
    const Outcome r = Cli(c.args);
    EXPECT_EQ(r.status, 2) << c.err;
    EXPECT_EQ(r.out, "") << c.err;
    EXPECT_EQ(r.err, c.err);
  }
  // an invalid file: the parser's message, prefixed by the path
  const Outcome r = Cli({"describe", "--morphology", bad.string()});
  std::filesystem::remove(bad);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err.rfind("ercs-worker describe: " + bad.string() + ":", 0), 0u) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line";
}

TEST(WorkerProcess, BadInputExitsWithTwoAndEmptyStdout) {
  const Outcome r = Process("eval --morphology snake-0 --task 0 --genes 1,0.5,0.5");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "ercs-worker eval: expected 4 genes (4 per spine x 1 spine), got 3\n");
  const Outcome unknown = Process("eval --morphology snake-0 --task 0 --genes 1,0.5,0.5,0.5 --frobnicate");
  EXPECT_EQ(unknown.status, 2);
  EXPECT_EQ(unknown.out, "");
  EXPECT_EQ(unknown.err, "ercs-worker eval: The following argument was not expected: --frobnicate\n");
  const Outcome none = Process("");
  EXPECT_EQ(none.status, 2);
  EXPECT_EQ(none.out, "");
  EXPECT_EQ(none.err, "ercs-worker: missing command (describe, eval or serve)\n");
}

TEST(WorkerProcess, DescribeMatchesTheLibrary) {
  const Outcome process = Process("describe --morphology insect-2");
  const Outcome library = Cli({"describe", "--morphology", "insect-2"});
  EXPECT_EQ(process.status, 0) << process.err;
  EXPECT_EQ(process.out, library.out);
}

TEST(WorkerProcess, EvalIsBitIdenticalAcrossProcesses) {
  const std::string args =
      "eval --morphology starfish-1 --task weighted --genes "
      "0.9,0.1,0.7,0.3,0.8,0.2,0.6,0.4,0.7,0.3,0.5,0.5,0.6,0.4,0.4,0.6 --duration 2 --seed 5";
  const Outcome a = Process(args);
  const Outcome b = Process(args);
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_FALSE(FitnessText(a.out).empty());
  EXPECT_EQ(FitnessText(a.out), FitnessText(b.out));
  // and the same bits as an evaluation inside this process
  const Outcome in_process = Cli({"eval", "--morphology", "starfish-1", "--task", "weighted", "--genes",
                              "0.9,0.1,0.7,0.3,0.8,0.2,0.6,0.4,0.7,0.3,0.5,0.5,0.6,0.4,0.4,0.6",
                              "--duration", "2", "--seed", "5"});
  EXPECT_EQ(FitnessText(in_process.out), FitnessText(a.out));
}

TEST(WorkerProcess, FitnessRoundTripsThroughTheText) {
  const Outcome r = Process("eval --morphology snake-2 --task rotation --genes 1,0.2,0.3,0.9 --duration 1");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string text = FitnessText(r.out);
  const double value = std::strtod(text.c_str(), nullptr);
  EXPECT_EQ(nlohmann::json(value).dump(), text);
}

}  // namespace
}  // namespace ercs
