// The body search's pure part (common/body_search.h) and its sweep-file
// section: generation 0, seeded breeding that never repeats a body, and the
// per-generation sweep file.
#include "common/body_search.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "common/sweep_config.h"

namespace ercs {
namespace {

std::vector<MorphologyGraph> Builtins(std::initializer_list<const char*> names) {
  std::vector<MorphologyGraph> out;
  for (const char* n : names) out.push_back(*ParseMorphology(*BuiltinMorphologyText(n), n));
  return out;
}

std::set<std::string> Texts(const std::vector<BodyIndividual>& bodies) {
  std::set<std::string> texts;
  for (const BodyIndividual& b : bodies) texts.insert(FormatMorphology(b.graph));
  return texts;
}

TEST(BodySearch, GenerationZeroIsTheGivenBodiesPaddedWithTheirMutants) {
  BodySearchSettings s;
  s.population = 6;
  Rng rng(1);
  auto bodies = InitialBodies(s, Builtins({"snake-1", "starfish-1"}), rng);
  ASSERT_TRUE(bodies.ok()) << bodies.status().message();
  ASSERT_EQ(bodies->size(), 6u);
  EXPECT_EQ((*bodies)[0].operators, std::vector<std::string>{"given snake-1"});
  EXPECT_EQ((*bodies)[1].operators, std::vector<std::string>{"given starfish-1"});
  EXPECT_EQ((*bodies)[2].parent_a, 0);
  EXPECT_EQ((*bodies)[3].parent_a, 1);
  EXPECT_EQ(Texts(*bodies).size(), 6u);  // no body twice
}

TEST(BodySearch, AGivenBodyPastTheRulesIsRefusedByName) {
  BodySearchSettings s;
  s.rules.max_parts = 10;
  Rng rng(1);
  auto bodies = InitialBodies(s, Builtins({"snake-1", "insect-1"}), rng);
  ASSERT_FALSE(bodies.ok());
  EXPECT_EQ(bodies.status().message(), "body insect-1: 42 parts, more than the cap of 10");
}

TEST(BodySearch, BreedingCarriesTheElitesAndIsSeeded) {
  BodySearchSettings s;
  s.population = 8;
  s.elitism = 2;
  Rng rng0(2);
  const std::vector<BodyIndividual> parents = *InitialBodies(s, Builtins({"snake-1", "starfish-1", "insect-0"}), rng0);
  std::vector<double> fitness = {0.2, 0.9, 0.5, 0.1, NAN, 0.3, 0.4, 0.6};
  Rng a(7), b(7);
  const std::vector<BodyIndividual> one = BreedBodies(parents, fitness, s, a);
  const std::vector<BodyIndividual> two = BreedBodies(parents, fitness, s, b);
  ASSERT_EQ(one.size(), 8u);
  ASSERT_EQ(Texts(one), Texts(two));
  for (size_t i = 0; i < one.size(); ++i) EXPECT_EQ(one[i].operators, two[i].operators);
  // the two fittest, unchanged, first
  EXPECT_EQ(one[0].parent_a, 1);
  EXPECT_EQ(one[0].operators, std::vector<std::string>{"elite"});
  EXPECT_EQ(FormatMorphology(one[0].graph), FormatMorphology(parents[1].graph));
  EXPECT_EQ(one[1].parent_a, 7);
  EXPECT_EQ(Texts(one).size(), 8u);
  // a body without a fitness is never a parent
  for (const BodyIndividual& c : one) {
    EXPECT_NE(c.parent_a, 4);
    EXPECT_NE(c.parent_b, 4);
  }
}

TEST(BodySearch, SectionIsParsedAndItsGenerationFileIsAPlainSweep) {
  const std::string text = R"(name = "b"
seed = 3
experiment_seeds = "identity"
morphologies = ["snake-1", "starfish-1"]
tasks = ["level"]

[ga]
population = 10
generations = 5
elitism = 2

[body_search]
population = 6
generations = 4
elitism = 1
origin = "random"
max_parts = 30
)";
  auto c = ParseSweepConfig(text, "b.toml");
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_TRUE(c->body_search.enabled);
  EXPECT_EQ(c->body_search.population, 6);
  EXPECT_EQ(c->body_search.origin, BodyOrigin::kRandom);
  EXPECT_EQ(c->body_search.rules.max_parts, 30);
  auto g1 = BodyGenerationSweepText(text, "b.toml", "b.g1", {"body-aaa", "body-bbb"});
  ASSERT_TRUE(g1.ok());
  auto sub = ParseSweepConfig(*g1, "b.g1");
  ASSERT_TRUE(sub.ok()) << sub.status().message() << "\n" << *g1;
  EXPECT_FALSE(sub->body_search.enabled);
  EXPECT_EQ(sub->name, "b.g1");
  EXPECT_EQ(sub->morphologies, (std::vector<std::string>{"body-aaa", "body-bbb"}));
  EXPECT_EQ(sub->ga.population, 10);
  EXPECT_EQ(sub->seed, 3u);
}

TEST(SeedGenes, AreParsedCheckedAndWrittenIntoAGenerationFile) {
  const std::string head = R"(name = "s"
seed = 3
experiment_seeds = "identity"
morphologies = ["snake-1", "starfish-1"]
tasks = ["level", "rough"]
)";
  auto c = ParseSweepConfig(head + R"(
[[seed_genes]]
morphology = "snake-1"
task = "rough"
genes = [0.5, 0.25, 1, 0]
)",
                            "s.toml");
  ASSERT_TRUE(c.ok()) << c.status().message();
  ASSERT_NE(SeedGenesFor(*c, "snake-1", Task::kRough), nullptr);
  EXPECT_EQ(*SeedGenesFor(*c, "snake-1", Task::kRough), (std::vector<double>{0.5, 0.25, 1, 0}));
  EXPECT_EQ(SeedGenesFor(*c, "snake-1", Task::kLevel), nullptr);
  EXPECT_EQ(SeedGenesFor(*c, "starfish-1", Task::kRough), nullptr);
  const std::pair<std::string, std::string> bad[] = {
      {"[[seed_genes]]\nmorphology = \"insect-0\"\ntask = \"level\"\ngenes = [0.5]\n",
       "morphology 'insect-0' is not in 'morphologies'"},
      {"[[seed_genes]]\nmorphology = \"snake-1\"\ntask = \"rotation\"\ngenes = [0.5]\n",
       "task 'rotation' is not in 'tasks'"},
      {"[[seed_genes]]\nmorphology = \"snake-1\"\ntask = \"level\"\ngenes = [0.5, 1.5]\n",
       "field 'seed_genes[0].genes[1]' must be a number in [0, 1], got 1.5"},
      {"[[seed_genes]]\nmorphology = \"snake-1\"\ntask = \"level\"\n", "needs morphology, task and genes"},
      {"[[seed_genes]]\nmorphology = \"snake-1\"\ntask = \"level\"\ngenes = [0.5]\n"
       "[[seed_genes]]\nmorphology = \"snake-1\"\ntask = \"level\"\ngenes = [0.5]\n",
       "a second seed for morphology 'snake-1' at level"},
      {"optimizer = \"cmaes\"\n[[seed_genes]]\nmorphology = \"snake-1\"\ntask = \"level\"\ngenes = [0.5]\n",
       "optimizer cmaes takes no seed genes"},
  };
  for (const auto& [tail, message] : bad) {
    auto b = ParseSweepConfig(head + tail, "s.toml");
    ASSERT_FALSE(b.ok()) << tail;
    EXPECT_NE(b.status().message().find(message), std::string::npos) << b.status().message();
  }
  // a generation file carries its seeds, exactly
  const SeedGenes seed{"body-aaa", Task::kRough, {0.1, 1.0 / 3, 0.7, 0.999999999999}};
  auto g = BodyGenerationSweepText(head + "\n[body_search]\npopulation = 4\n", "s.toml", "s.g1",
                                   {"body-aaa", "body-bbb"}, {seed});
  ASSERT_TRUE(g.ok());
  auto sub = ParseSweepConfig(*g, "s.g1");
  ASSERT_TRUE(sub.ok()) << sub.status().message() << "\n" << *g;
  ASSERT_NE(SeedGenesFor(*sub, "body-aaa", Task::kRough), nullptr) << *g;
  EXPECT_EQ(*SeedGenesFor(*sub, "body-aaa", Task::kRough), seed.genes) << *g;
}

TEST(BodySearch, SectionRefusesIndexSeedsAndBadFields) {
  auto index = ParseSweepConfig("name = \"b\"\nseed = 1\nmorphologies = [\"snake-1\"]\ntasks = [\"level\"]\n"
                                "[ga]\npopulation = 10\nelitism = 2\n[body_search]\n",
                                "b.toml");
  ASSERT_FALSE(index.ok());
  EXPECT_NE(index.status().message().find("needs experiment_seeds = \"identity\""), std::string::npos)
      << index.status().message();
  auto origin = ParseSweepConfig("name = \"b\"\nexperiment_seeds = \"identity\"\nmorphologies = [\"snake-1\"]\n"
                                 "tasks = [\"level\"]\n[body_search]\norigin = \"sims\"\n",
                                 "b.toml");
  ASSERT_FALSE(origin.ok());
  EXPECT_EQ(origin.status().message(),
            "b.toml:6: field 'body_search.origin': unknown origin 'sims' (known: morphologies, random)");
}

}  // namespace
}  // namespace ercs
