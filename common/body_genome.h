// Body genomes: the morphology language's graph (common/morphology.h) as the
// chromosome of the report's secondary GA (§5.2: "representing the graphical
// models as chromosomes, defining crossover and mutation operators on these
// chromosomes"), with the rules a body must pass before anything is
// evaluated for it and the operators that make children. Pure: a graph in, a
// graph or an error out; every random choice from the caller's Rng.
//
// A genome is canonical: nodes reachable from the root only, named N0, N1,
// ... in breadth-first order from the root (edges in their placement order),
// and the name "body-" + the first 12 hex digits of the SHA-256 of the rest
// of its text. So two genomes are the same body exactly when their texts are
// equal, and the text is the .ercs file that ercs-worker describe, eval and an
// ordinary sweep accept.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "common/morphology.h"
#include "common/rng.h"
#include "common/status.h"

namespace ercs {

// What a body may be. Ours, sized to admit the 12 hand-drawn bodies (2-42
// parts, up to 3 nodes, 3 edges a node and depth 8) with room to grow, while
// a body costs at most about 1.5 insect-1s (42 parts) per evaluation.
struct BodyRules {
  int max_parts = 60;
  int max_nodes = 8;
  int max_edges_per_node = 6;
  int max_depth = 8;
};

// Why `graph` may not be evaluated, naming `body` and the rule: more parts
// than rules.max_parts, more nodes or edges than the rules allow, a depth
// outside [1, rules.max_depth], no spine (nothing for a controller to
// drive), or a text that does not parse back to the same graph. OK if it may.
// Parts overlapping at spawn are not checked: the layout (common/body_plan.h)
// fans a part's children over the half-plane ahead of it, and parts joined
// to each other do not collide (worker/animat_world.cc).
Status CheckBody(const MorphologyGraph& graph, const BodyRules& rules, std::string_view body);

// The canonical form of `graph` (above): unreachable nodes dropped, nodes
// renamed and reordered, the name set from the hash.
MorphologyGraph CanonicalBody(const MorphologyGraph& graph);

// The canonical text of a genome: FormatMorphology(CanonicalBody(graph)).
std::string BodyText(const MorphologyGraph& graph);

// One child and how it was made: the operators applied in order (for
// example "add-edge N1->N2", "graft N0.1<-b:N1"), and its parents' indices in
// the population it was bred from (-1: none).
struct BodyChild {
  MorphologyGraph graph;  // canonical
  std::vector<std::string> operators;
  int parent_a = -1;
  int parent_b = -1;
};

// A mutation of `parent`: one operator drawn uniformly from add-edge,
// remove-edge, retarget-edge, add-node, remove-node, depth+1, depth-1 and
// mirror-edge (the symmetric change: an edge repeated, so that a fan gains a
// partner on the other side), redrawn until the child passes CheckBody and
// differs from the parent, at most kMaxBodyTries times; after that the child
// is the parent unchanged (operator "none").
inline constexpr int kMaxBodyTries = 64;
BodyChild MutateBody(const MorphologyGraph& parent, const BodyRules& rules, Rng& rng);

// Sims's graft: a random edge of `a` is pointed at a copy of the subgraph of
// `b` reachable from a random node of `b`; redrawn like MutateBody, and `a`
// unchanged after kMaxBodyTries.
BodyChild CrossBodies(const MorphologyGraph& a, const MorphologyGraph& b, const BodyRules& rules, Rng& rng);

// A random body: `nodes` nodes (at least 1) with random edges and depth,
// redrawn until it passes CheckBody (generation 0 from random bodies).
StatusOr<MorphologyGraph> RandomBody(int nodes, const BodyRules& rules, Rng& rng);

// What the report asks of its champions (§5.2: "symmetry or simplicity"),
// from the instantiated body: parts, spines, the longest spine (Table B.3's
// length) and bilateral symmetry, the share of parts whose mirror image
// across the head's vertical plane (y -> -y) is another part or itself,
// centre and thickness within 1 mm.
struct BodyTraits {
  int parts = 0;
  int spines = 0;
  int length = 0;
  double symmetry = 0;  // in [0, 1]
};
StatusOr<BodyTraits> MeasureBody(const MorphologyGraph& graph);

}  // namespace ercs
