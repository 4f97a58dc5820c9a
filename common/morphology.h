// The morphology language (report §2.1): a directed, possibly cyclic graph,
// a root node and a depth limit, written as a small text file.
//
//   # insect-0: a body spine carrying pairs of legs
//   name  insect-0
//   root  A
//   depth 2
//   node  A:  B0 A B0      # edges in order; the order places the children
//   node  B0: B1
//   node  B1
//
// `X*3` repeats an edge three times. Parsing is pure (text in, graph or error
// out); reading files is the caller's business.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"

namespace ercs {

// Limits that keep instantiation bounded; a file beyond them is rejected.
inline constexpr int kMaxDepthLimit = 64;
inline constexpr int kMaxParts = 1000;
inline constexpr int kMaxNodes = 256;
inline constexpr int kMaxEdgesPerNode = 16;

struct MorphologyNode {
  std::string name;
  std::vector<int> edges;  // target node indices, in placement order
  int line = 0;            // where the node was declared (for messages)
};

struct MorphologyGraph {
  std::string name;
  std::vector<MorphologyNode> nodes;
  int root = -1;
  int depth_limit = 0;
};

// Parses `text`; `source` (a file name or "<builtin>") prefixes every error as
// "source:line: what is wrong". Rejects unknown nodes, missing or duplicate
// root, depth outside [0, kMaxDepthLimit], and graphs whose instantiation would
// exceed kMaxParts parts.
StatusOr<MorphologyGraph> ParseMorphology(std::string_view text, std::string_view source);

// Canonical text of a graph; ParseMorphology(FormatMorphology(g)) == g.
std::string FormatMorphology(const MorphologyGraph& graph);

// Number of parts the Appendix D traversal would create, without building.
// Stops counting at kMaxParts + 1.
int CountParts(const MorphologyGraph& graph);

// The 12 instances of report §3.3 ("snake-0".."insect-3"), shipped as files in
// morphologies/ and compiled in. Returns the file text, or an error naming the
// unknown morphology and the known ones.
StatusOr<std::string> BuiltinMorphologyText(std::string_view name);
std::vector<std::string> BuiltinMorphologyNames();

}  // namespace ercs
