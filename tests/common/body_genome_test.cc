// Body genomes (common/body_genome.h): the rules a body must pass, the
// canonical form, and the seeded operators of the body search.
#include "common/body_genome.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace ercs {
namespace {

MorphologyGraph Parse(const std::string& text) {
  auto g = ParseMorphology(text, "test");
  EXPECT_TRUE(g.ok()) << g.status().message();
  return g.ok() ? *g : MorphologyGraph{};
}

MorphologyGraph Builtin(const std::string& name) { return Parse(*BuiltinMorphologyText(name)); }

TEST(BodyGenome, EveryHandDrawnBodyPassesTheDefaultRules) {
  for (const std::string& name : BuiltinMorphologyNames()) {
    EXPECT_TRUE(CheckBody(Builtin(name), BodyRules{}, name).ok()) << CheckBody(Builtin(name), BodyRules{}, name).message();
  }
}

TEST(BodyGenome, RefusalsNameTheBodyAndTheRule) {
  BodyRules small;
  small.max_parts = 10;
  const Status parts = CheckBody(Builtin("insect-1"), small, "b7");
  EXPECT_EQ(parts.message(), "body b7: 42 parts, more than the cap of 10");
  // one part: nothing to drive
  const Status spine = CheckBody(Parse("name x\nroot A\ndepth 1\nnode A\n"), BodyRules{}, "b8");
  EXPECT_EQ(spine.message(), "body b8: has no spine (one part: nothing to drive)");
  // a cycle whose depth limit is past the rules
  const Status depth = CheckBody(Parse("name x\nroot A\ndepth 30\nnode A: A\n"), BodyRules{}, "b9");
  EXPECT_EQ(depth.message(), "body b9: depth 30 is outside [1, 8]");
}

TEST(BodyGenome, CanonicalFormIgnoresNodeNamesOrderAndUnreachableNodes) {
  const MorphologyGraph a = Parse("name one\nroot A\ndepth 2\nnode A: B0 A B0\nnode B0: B1\nnode B1\n");
  const MorphologyGraph b =
      Parse("name two\nroot Q\ndepth 2\nnode Z: Q\nnode L2\nnode L1: L2\nnode Q: L1 Q L1\n");
  EXPECT_EQ(BodyText(a), BodyText(b));
  const MorphologyGraph c = CanonicalBody(a);
  EXPECT_EQ(c.nodes.size(), 3u);
  EXPECT_EQ(c.name.substr(0, 5), "body-");
  EXPECT_EQ(BodyText(c), BodyText(a));  // idempotent
  // and the text is a morphology file that parses back to the same body
  EXPECT_EQ(BodyText(Parse(BodyText(a))), BodyText(a));
  EXPECT_TRUE(CheckBody(c, BodyRules{}, c.name).ok());
}

TEST(BodyGenome, MutationsAreSeededValidAndRecordTheirOperator) {
  const MorphologyGraph parent = Builtin("insect-0");
  std::set<std::string> kinds;
  for (uint64_t seed = 0; seed < 300; ++seed) {
    Rng r1(seed), r2(seed);
    const BodyChild a = MutateBody(parent, BodyRules{}, r1);
    const BodyChild b = MutateBody(parent, BodyRules{}, r2);
    ASSERT_EQ(BodyText(a.graph), BodyText(b.graph)) << "seed " << seed;
    ASSERT_EQ(a.operators, b.operators);
    ASSERT_EQ(a.operators.size(), 1u);
    kinds.insert(a.operators.front().substr(0, a.operators.front().find(' ')));
    EXPECT_TRUE(CheckBody(a.graph, BodyRules{}, a.graph.name).ok()) << a.operators.front();
    if (a.operators.front() != "none") {
      EXPECT_NE(BodyText(a.graph), BodyText(parent));
    }
    EXPECT_EQ(a.parent_a, 0);
    EXPECT_EQ(a.parent_b, -1);
  }
  // every operator is drawn
  for (const char* op : {"add-edge", "remove-edge", "retarget-edge", "add-node", "remove-node", "depth+1", "depth-1",
                         "mirror-edge"}) {
    EXPECT_EQ(kinds.count(op), 1u) << op;
  }
}

TEST(BodyGenome, GraftCopiesASubgraphOfTheSecondParent) {
  const MorphologyGraph a = Builtin("snake-2");
  const MorphologyGraph b = Builtin("insect-0");
  int grafted = 0;
  for (uint64_t seed = 0; seed < 100; ++seed) {
    Rng rng(seed);
    const BodyChild c = CrossBodies(a, b, BodyRules{}, rng);
    EXPECT_TRUE(CheckBody(c.graph, BodyRules{}, c.graph.name).ok());
    if (c.operators.front().rfind("graft ", 0) == 0) {
      ++grafted;
      EXPECT_EQ(c.parent_b, 1);
    }
  }
  EXPECT_GT(grafted, 50);
}

TEST(BodyGenome, RandomBodiesPassTheRules) {
  Rng rng(7);
  for (int i = 0; i < 50; ++i) {
    auto body = RandomBody(1 + i % 6, BodyRules{}, rng);
    ASSERT_TRUE(body.ok()) << body.status().message();
    EXPECT_TRUE(CheckBody(*body, BodyRules{}, body->name).ok());
  }
}

TEST(BodyGenome, TraitsCountPartsSpinesAndMirrorSymmetry) {
  auto snake = MeasureBody(Builtin("snake-1"));
  ASSERT_TRUE(snake.ok());
  EXPECT_EQ(snake->spines, 1);
  EXPECT_EQ(snake->length, snake->parts);
  EXPECT_DOUBLE_EQ(snake->symmetry, 1.0);  // a straight line is its own mirror image
  // a head with one limb to one side: the head and the first part of the
  // spine it extends are their own images, the lone limb is not
  auto lopsided = MeasureBody(Parse("name x\nroot A\ndepth 1\nnode A: B C\nnode B\nnode C\n"));
  ASSERT_TRUE(lopsided.ok());
  EXPECT_LT(lopsided->symmetry, 1.0);
  auto insect = MeasureBody(Builtin("insect-1"));
  ASSERT_TRUE(insect.ok());
  EXPECT_EQ(insect->parts, 42);
}

}  // namespace
}  // namespace ercs
