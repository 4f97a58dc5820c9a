#include <gtest/gtest.h>

#include "common/morphology.h"

namespace ercs {
namespace {

std::string ErrorOf(std::string_view text) {
  auto g = ParseMorphology(text, "m.ercs");
  return g.ok() ? std::string("ok") : g.status().message();
}

TEST(MorphologyParse, ParsesNodesEdgesRootAndDepthInOrder) {
  auto g = ParseMorphology("# a comment\nname t\nroot A\ndepth 2\nnode A: B*2 A  # trailing\nnode B\n", "m");
  ASSERT_TRUE(g.ok()) << g.status().message();
  EXPECT_EQ(g->name, "t");
  EXPECT_EQ(g->depth_limit, 2);
  ASSERT_EQ(g->nodes.size(), 2u);
  EXPECT_EQ(g->root, 0);
  EXPECT_EQ(g->nodes[0].edges, (std::vector<int>{1, 1, 0}));
  EXPECT_TRUE(g->nodes[1].edges.empty());
  EXPECT_EQ(g->nodes[1].line, 6);
}

TEST(MorphologyParse, AcceptsEdgesToNodesDeclaredLater) {
  EXPECT_EQ(ErrorOf("root A\ndepth 1\nnode A: B\nnode B\n"), "ok");
}

TEST(MorphologyParse, RejectsEdgeToUnknownNode) {
  EXPECT_EQ(ErrorOf("root A\ndepth 1\nnode A: A C\n"), "m.ercs:3: edge from 'A' to unknown node 'C'");
}

TEST(MorphologyParse, RejectsMissingRoot) {
  EXPECT_EQ(ErrorOf("depth 1\nnode A: A\n"), "m.ercs: missing 'root' line");
}

TEST(MorphologyParse, RejectsDuplicateRoot) {
  EXPECT_EQ(ErrorOf("root A\ndepth 1\nroot A\nnode A\n"), "m.ercs:3: duplicate root (first given on line 1)");
}

TEST(MorphologyParse, RejectsRootThatIsNotANode) {
  EXPECT_EQ(ErrorOf("root Z\ndepth 1\nnode A\n"), "m.ercs:1: root 'Z' is not a declared node");
}

TEST(MorphologyParse, RejectsNegativeDepth) {
  EXPECT_EQ(ErrorOf("root A\ndepth -1\nnode A\n"), "m.ercs:2: depth -1 is outside [0, 64]");
}

TEST(MorphologyParse, RejectsAbsurdDepth) {
  EXPECT_EQ(ErrorOf("root A\ndepth 1000000\nnode A\n"), "m.ercs:2: depth 1000000 is outside [0, 64]");
}

TEST(MorphologyParse, RejectsNonNumericDepth) {
  EXPECT_EQ(ErrorOf("root A\ndepth two\nnode A\n"), "m.ercs:2: 'depth' needs one integer, got ' two'");
}

TEST(MorphologyParse, RejectsMissingDepth) { EXPECT_EQ(ErrorOf("root A\nnode A\n"), "m.ercs: missing 'depth' line"); }

TEST(MorphologyParse, RejectsDuplicateNode) {
  EXPECT_EQ(ErrorOf("root A\ndepth 1\nnode A\nnode A\n"), "m.ercs:4: duplicate node 'A' (first declared on line 3)");
}

TEST(MorphologyParse, RejectsUnknownDirective) {
  EXPECT_EQ(ErrorOf("root A\ndepht 1\n"), "m.ercs:2: unknown directive 'depht' (expected name, root, depth or node)");
}

TEST(MorphologyParse, RejectsBadRepeatCount) {
  EXPECT_EQ(ErrorOf("root A\ndepth 1\nnode A: A*0\n"), "m.ercs:3: bad repeat count in edge 'A*0' (expected 1..16)");
}

TEST(MorphologyParse, RejectsTooManyEdges) {
  EXPECT_EQ(ErrorOf("root A\ndepth 1\nnode A: A*9 A*8\n"), "m.ercs:3: node 'A' has 17 edges, more than 16");
}

TEST(MorphologyParse, RejectsMissingColon) {
  EXPECT_EQ(ErrorOf("root A\ndepth 1\nnode A B\n"), "m.ercs:3: expected ':' after node name 'A'");
}

TEST(MorphologyParse, RejectsEmptyFile) { EXPECT_EQ(ErrorOf("# nothing\n"), "m.ercs: no nodes declared"); }

TEST(MorphologyParse, RejectsGraphBeyondThePartLimit) {
  // Four self-loops per node double the parts at every level.
  EXPECT_EQ(ErrorOf("root A\ndepth 8\nnode A: A*4\n"), "m.ercs:2: depth 8 would instantiate more than 1000 parts");
}

TEST(MorphologyParse, FormatRoundTrips) {
  for (const std::string& name : BuiltinMorphologyNames()) {
    auto text = BuiltinMorphologyText(name);
    ASSERT_TRUE(text.ok());
    auto g = ParseMorphology(*text, name);
    ASSERT_TRUE(g.ok()) << g.status().message();
    auto again = ParseMorphology(FormatMorphology(*g), "formatted");
    ASSERT_TRUE(again.ok()) << again.status().message();
    EXPECT_EQ(FormatMorphology(*again), FormatMorphology(*g));
    EXPECT_EQ(again->name, name);
    EXPECT_EQ(CountParts(*again), CountParts(*g));
  }
}

TEST(MorphologyParse, ShipsTheTwelveReportInstancesInReportOrder) {
  EXPECT_EQ(BuiltinMorphologyNames(),
            (std::vector<std::string>{"snake-0", "snake-1", "snake-2", "snake-3", "starfish-0", "starfish-1",
                                      "starfish-2", "starfish-3", "insect-0", "insect-1", "insect-2", "insect-3"}));
}

TEST(MorphologyParse, UnknownBuiltinNamesTheKnownOnes) {
  auto t = BuiltinMorphologyText("snake-9");
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.status().message().substr(0, 51), "unknown morphology 'snake-9' (built-in: snake-0, sn");
}

}  // namespace
}  // namespace ercs
