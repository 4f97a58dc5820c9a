// PlanExtension: which changes of a sweep file continue a stored sweep, and
// where the stored experiments go.
#include "master/sweep_extension.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace ercs {
namespace {

std::string Text(const std::string& morphologies, const std::string& tasks, int replicates, int generations,
                 const std::string& extra = "experiment_seeds = \"identity\"\n", int population = 6) {
  return "name = \"g\"\nseed = 3\n" + extra + "morphologies = [" + morphologies + "]\ntasks = [" + tasks +
         "]\nreplicates = " + std::to_string(replicates) + "\n[ga]\npopulation = " + std::to_string(population) +
         "\ngenerations = " + std::to_string(generations) + "\nelitism = 2\n";
}

ResolvedSweep Resolve(const std::string& text) {
  StatusOr<ResolvedSweep> r =
      ResolveSweep(text, "g.toml", [](const std::string&) -> StatusOr<std::string> { return Status::NotFound("no"); });
  EXPECT_TRUE(r.ok()) << r.status().message();
  return r.ok() ? *r : ResolvedSweep{};
}

StatusOr<SweepExtension> Plan(const std::string& stored_text, const std::string& file_text) {
  const ResolvedSweep stored = Resolve(stored_text);
  return PlanExtension(stored.config, stored.morphology_texts, Resolve(file_text));
}

TEST(PlanExtension, MoreReplicatesAndTasksMoveStoredExperimentsToTheLargerFilesOrder) {
  // stored: (snake-1, level, 0) = 0, (snake-1, level, 1) = 1; the file nests
  // replicates in tasks in morphologies: level 0..2 are 0..2, rotation 3..5
  StatusOr<SweepExtension> x =
      Plan(Text("\"snake-1\"", "\"level\"", 2, 3), Text("\"snake-1\", \"snake-2\"", "\"level\", \"rotation\"", 3, 5));
  ASSERT_TRUE(x.ok()) << x.status().message();
  EXPECT_EQ(x->new_index, (std::vector<int>{0, 1}));
  ASSERT_EQ(x->added.size(), 10u);
  EXPECT_EQ(x->added.front().index, 2);
  EXPECT_TRUE(x->more_generations);
  EXPECT_EQ(x->summary, "ga.generations 3 -> 5, replicates 2 -> 3, morphologies 1 -> 2, tasks 1 -> 2");

  StatusOr<SweepExtension> y = Plan(Text("\"snake-1\"", "\"level\", \"rotation\"", 1, 3),
                                    Text("\"snake-1\"", "\"level\", \"rotation\"", 2, 3));
  ASSERT_TRUE(y.ok()) << y.status().message();
  EXPECT_EQ(y->new_index, (std::vector<int>{0, 2}));  // (rotation, 0) moves from 1 to 2
  EXPECT_FALSE(y->more_generations);
}

TEST(PlanExtension, IndexSeedsAllowOnlyGrowthThatKeepsPositions) {
  const std::string none;
  EXPECT_TRUE(Plan(Text("\"snake-1\"", "\"level\", \"rotation\"", 1, 3, none),
                   Text("\"snake-1\", \"snake-2\"", "\"level\", \"rotation\"", 1, 4, none))
                  .ok());
  StatusOr<SweepExtension> moved = Plan(Text("\"snake-1\"", "\"level\", \"rotation\"", 1, 3, none),
                                        Text("\"snake-1\"", "\"level\", \"rotation\"", 2, 3, none));
  ASSERT_FALSE(moved.ok());
  EXPECT_NE(moved.status().message().find("seeded by position (experiment_seeds = \"index\""), std::string::npos);
}

TEST(PlanExtension, RefusesEveryOtherChangeNamingIt) {
  const std::string base = Text("\"snake-1\", \"snake-2\"", "\"level\", \"rotation\"", 2, 3);
  auto message = [&](const std::string& file) {
    StatusOr<SweepExtension> x = Plan(base, file);
    return x.ok() ? std::string("ok") : x.status().message();
  };
  const std::string tail =
      "; only larger ga.generations or replicates and morphologies or tasks appended to their lists continue a "
      "sweep; rename the sweep or use another database";
  const std::string head = "database already holds a sweep named 'g' with other settings: ";
  EXPECT_EQ(message(Text("\"snake-1\", \"snake-2\"", "\"level\", \"rotation\"", 2, 3,
                         "experiment_seeds = \"identity\"\n", 8)),
            head + "field 'ga.population' is 8 in the file, 6 in the stored sweep" + tail);
  EXPECT_EQ(message(Text("\"snake-1\", \"snake-2\"", "\"level\", \"rotation\"", 2, 2)),
            head + "ga.generations is 2 in the file, 3 in the stored sweep" + tail);
  EXPECT_EQ(message(Text("\"snake-1\", \"snake-2\"", "\"level\", \"rotation\"", 1, 3)),
            head + "replicates is 1 in the file, 2 in the stored sweep" + tail);
  EXPECT_EQ(message(Text("\"snake-2\", \"snake-1\"", "\"level\", \"rotation\"", 2, 3)),
            head + "morphology 0 is 'snake-2' in the file, 'snake-1' in the stored sweep" + tail);
  EXPECT_EQ(message(Text("\"snake-1\", \"snake-2\"", "\"rotation\", \"level\"", 2, 3)),
            head + "tasks are [rotation, level] in the file, [level, rotation] in the stored sweep" + tail);
  std::string reseeded = base;
  reseeded.replace(reseeded.find("seed = 3"), 8, "seed = 4");
  EXPECT_EQ(message(reseeded), head + "field 'seed' is 4 in the file, 3 in the stored sweep" + tail);
  EXPECT_EQ(message(base + "[simulation]\nlocomotion_seconds = 4\n"),
            head + "field 'simulation.locomotion_seconds' is 4 in the file, 15 in the stored sweep" + tail);
  EXPECT_EQ(message(Text("\"snake-1\", \"snake-2\"", "\"level\", \"rotation\"", 2, 3, "")),
            head + "field 'experiment_seeds' is \"index\" (the default) in the file, \"identity\" in the stored sweep" +
                tail);
}

std::string ReadShipped(const std::string& name) {
  const char* dir = std::getenv("ERCS_SOURCE_DIR");
  if (dir == nullptr) dir = ERCS_TEST_SOURCE_DIR;
  std::ifstream in(std::string(dir) + "/deploy/sweeps/" + name);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(ShippedSweeps, TheFullStudyGrowsThePilot) {
  const std::string pilot = ReadShipped("study-pilot.toml"), full = ReadShipped("study.toml");
  ASSERT_FALSE(pilot.empty()) << "deploy/sweeps not found; set ERCS_SOURCE_DIR";
  StatusOr<SweepExtension> x = Plan(pilot, full);
  ASSERT_TRUE(x.ok()) << x.status().message();
  EXPECT_EQ(x->summary, "ga.generations 10 -> 100, replicates 5 -> 20");
  EXPECT_EQ(x->new_index.size(), 72u * 5);
  EXPECT_EQ(x->added.size(), 72u * 15);
  // the 30-generation check: its own sweep, with the pilot's seed and seeding
  const ResolvedSweep p = Resolve(pilot), c = Resolve(ReadShipped("study-pilot-30.toml"));
  EXPECT_EQ(c.config.seed, p.config.seed);
  EXPECT_EQ(c.config.experiment_seeds, ExperimentSeeds::kIdentity);
  EXPECT_EQ(ExpandExperiments(c.config).size(), 3u * 6 * 5);
  EXPECT_EQ(c.config.ga.generations, 30);
}

TEST(RebaseOnStored, AFileWithoutDefaultsContinuesAStoredSweepUnderTheVersionItWasCreatedWith) {
  const std::string file = Text("\"snake-1\"", "\"weighted\", \"rough\"", 1, 3);
  const ResolvedSweep now = Resolve(file);
  ASSERT_EQ(now.config.defaults, kDefaultsVersion);
  // stored before defaults versions existed: the same file, verbatim
  const ResolvedSweep as_then = Resolve("defaults = 1\n" + file);
  SweepRecord stored;
  stored.name = "g";
  stored.config_text = file;
  stored.config_hash = as_then.settings_hash;
  ASSERT_NE(now.settings_hash, stored.config_hash);  // the newest defaults are other settings

  StatusOr<ResolvedSweep> rebased = RebaseOnStored(now, stored);
  ASSERT_TRUE(rebased.ok()) << rebased.status().message();
  EXPECT_EQ(rebased->config.defaults, 1);
  EXPECT_EQ(rebased->settings_hash, stored.config_hash);  // so it resumes, not extends
  EXPECT_EQ(rebased->config.simulation.weight_mass, 21.6);
  EXPECT_EQ(rebased->config_text.rfind("defaults = 1", 0), 0u);
  EXPECT_EQ(rebased->file_text, file);

  // stored by this build: the line it wrote says the version
  stored.config_text = now.config_text;
  stored.config_hash = now.settings_hash;
  StatusOr<ResolvedSweep> same = RebaseOnStored(now, stored);
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(same->settings_hash, now.settings_hash);

  // a file that says its version keeps it: other settings than the stored sweep's
  stored.config_text = file;
  stored.config_hash = as_then.settings_hash;
  StatusOr<ResolvedSweep> said = RebaseOnStored(Resolve("defaults = 2\n" + file), stored);
  ASSERT_TRUE(said.ok());
  EXPECT_EQ(said->config.defaults, 2);
  EXPECT_NE(said->settings_hash, stored.config_hash);
}

}  // namespace
}  // namespace ercs
