#include "common/body_genome.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>

#include "common/body_plan.h"
#include "common/sha256.h"

namespace ercs {
namespace {

bool SameGraph(const MorphologyGraph& a, const MorphologyGraph& b) {
  if (a.name != b.name || a.root != b.root || a.depth_limit != b.depth_limit || a.nodes.size() != b.nodes.size())
    return false;
  for (size_t i = 0; i < a.nodes.size(); ++i) {
    if (a.nodes[i].name != b.nodes[i].name || a.nodes[i].edges != b.nodes[i].edges) return false;
  }
  return true;
}

// Breadth-first order of the nodes reachable from the root.
std::vector<int> Reachable(const MorphologyGraph& g) {
  std::vector<int> order;
  if (g.root < 0 || g.root >= static_cast<int>(g.nodes.size())) return order;
  std::vector<bool> seen(g.nodes.size(), false);
  std::deque<int> queue{g.root};
  seen[static_cast<size_t>(g.root)] = true;
  while (!queue.empty()) {
    const int n = queue.front();
    queue.pop_front();
    order.push_back(n);
    for (int e : g.nodes[static_cast<size_t>(n)].edges) {
      if (!seen[static_cast<size_t>(e)]) {
        seen[static_cast<size_t>(e)] = true;
        queue.push_back(e);
      }
    }
  }
  return order;
}

// A child made by `change` from a copy of `parent`, canonical, checked;
// redrawn until it passes and differs, else the parent ("none").
BodyChild Redraw(const MorphologyGraph& parent, const BodyRules& rules,
                 const std::function<std::string(MorphologyGraph&)>& change) {
  const MorphologyGraph base = CanonicalBody(parent);
  for (int attempt = 0; attempt < kMaxBodyTries; ++attempt) {
    MorphologyGraph g = base;
    const std::string op = change(g);
    if (op.empty()) continue;
    MorphologyGraph child = CanonicalBody(g);
    if (SameGraph(child, base) || !CheckBody(child, rules, child.name).ok()) continue;
    return BodyChild{std::move(child), {op}, 0, -1};
  }
  return BodyChild{base, {"none"}, 0, -1};
}

std::string NodeName(const MorphologyGraph& g, int n) { return g.nodes[static_cast<size_t>(n)].name; }

// One mutation operator on `g` in place; its description, or "" if it does
// not apply to this graph.
std::string MutateOnce(MorphologyGraph& g, const BodyRules& rules, Rng& rng) {
  const int nodes = static_cast<int>(g.nodes.size());
  const int n = rng.UniformInt(nodes);
  std::vector<int>& edges = g.nodes[static_cast<size_t>(n)].edges;
  switch (rng.UniformInt(8)) {
    case 0: {  // add-edge
      if (static_cast<int>(edges.size()) >= rules.max_edges_per_node) return "";
      const int target = rng.UniformInt(nodes);
      edges.insert(edges.begin() + rng.UniformInt(static_cast<int>(edges.size()) + 1), target);
      return "add-edge " + NodeName(g, n) + "->" + NodeName(g, target);
    }
    case 1: {  // remove-edge
      if (edges.empty()) return "";
      const int k = rng.UniformInt(static_cast<int>(edges.size()));
      const std::string op = "remove-edge " + NodeName(g, n) + "." + std::to_string(k);
      edges.erase(edges.begin() + k);
      return op;
    }
    case 2: {  // retarget-edge
      if (edges.empty()) return "";
      const int k = rng.UniformInt(static_cast<int>(edges.size()));
      edges[static_cast<size_t>(k)] = rng.UniformInt(nodes);
      return "retarget-edge " + NodeName(g, n) + "." + std::to_string(k) + "->" +
             NodeName(g, edges[static_cast<size_t>(k)]);
    }
    case 3: {  // add-node: a new leaf hung on n
      if (nodes >= rules.max_nodes || static_cast<int>(edges.size()) >= rules.max_edges_per_node) return "";
      MorphologyNode leaf;
      leaf.name = "N" + std::to_string(nodes);
      g.nodes.push_back(leaf);
      g.nodes[static_cast<size_t>(n)].edges.push_back(nodes);
      return "add-node " + leaf.name + " under " + NodeName(g, n);
    }
    case 4: {  // remove-node: a node other than the root, and every edge to it
      if (n == g.root) return "";
      const std::string op = "remove-node " + NodeName(g, n);
      for (MorphologyNode& node : g.nodes) std::erase(node.edges, n);
      g.nodes[static_cast<size_t>(n)].edges.clear();  // unreachable now: dropped by CanonicalBody
      return op;
    }
    case 5:  // depth+1
      if (g.depth_limit >= rules.max_depth) return "";
      ++g.depth_limit;
      return "depth+1";
    case 6:  // depth-1
      if (g.depth_limit <= 1) return "";
      --g.depth_limit;
      return "depth-1";
    default: {  // mirror-edge: an edge repeated beside itself, a pair of limbs
      if (edges.empty() || static_cast<int>(edges.size()) >= rules.max_edges_per_node) return "";
      const int k = rng.UniformInt(static_cast<int>(edges.size()));
      edges.insert(edges.begin() + k, edges[static_cast<size_t>(k)]);
      return "mirror-edge " + NodeName(g, n) + "." + std::to_string(k);
    }
  }
}

}  // namespace

Status CheckBody(const MorphologyGraph& graph, const BodyRules& rules, std::string_view body) {
  const std::string who = "body " + std::string(body) + ": ";
  if (graph.nodes.empty() || graph.root < 0 || graph.root >= static_cast<int>(graph.nodes.size()))
    return Status::InvalidArgument(who + "has no root node");
  if (static_cast<int>(graph.nodes.size()) > rules.max_nodes) {
    return Status::InvalidArgument(who + std::to_string(graph.nodes.size()) + " nodes, more than the cap of " +
                                   std::to_string(rules.max_nodes));
  }
  for (const MorphologyNode& node : graph.nodes) {
    if (static_cast<int>(node.edges.size()) > rules.max_edges_per_node) {
      return Status::InvalidArgument(who + "node " + node.name + " has " + std::to_string(node.edges.size()) +
                                     " edges, more than the cap of " + std::to_string(rules.max_edges_per_node));
    }
    for (int e : node.edges) {
      if (e < 0 || e >= static_cast<int>(graph.nodes.size()))
        return Status::InvalidArgument(who + "node " + node.name + " has an edge to no node");
    }
  }
  if (graph.depth_limit < 1 || graph.depth_limit > rules.max_depth) {
    return Status::InvalidArgument(who + "depth " + std::to_string(graph.depth_limit) + " is outside [1, " +
                                   std::to_string(rules.max_depth) + "]");
  }
  const int parts = CountParts(graph);
  if (parts > rules.max_parts) {
    return Status::InvalidArgument(who + (parts > kMaxParts ? "more than " + std::to_string(kMaxParts)
                                                            : std::to_string(parts)) +
                                   " parts, more than the cap of " + std::to_string(rules.max_parts));
  }
  const std::string text = FormatMorphology(graph);
  auto parsed = ParseMorphology(text, "body " + std::string(body));
  if (!parsed.ok()) return Status::InvalidArgument(who + "its text does not parse: " + parsed.status().message());
  if (!SameGraph(*parsed, graph)) return Status::InvalidArgument(who + "its text does not parse back to the same graph");
  auto plan = BuildBodyPlan(graph);
  if (!plan.ok()) return Status::InvalidArgument(who + plan.status().message());
  if (plan->spines.empty()) return Status::InvalidArgument(who + "has no spine (one part: nothing to drive)");
  return OkStatus();
}

MorphologyGraph CanonicalBody(const MorphologyGraph& graph) {
  const std::vector<int> order = Reachable(graph);
  std::vector<int> index(graph.nodes.size(), -1);
  for (size_t i = 0; i < order.size(); ++i) index[static_cast<size_t>(order[i])] = static_cast<int>(i);
  MorphologyGraph out;
  out.root = order.empty() ? -1 : 0;
  out.depth_limit = graph.depth_limit;
  for (size_t i = 0; i < order.size(); ++i) {
    MorphologyNode node;
    node.name = "N" + std::to_string(i);
    for (int e : graph.nodes[static_cast<size_t>(order[i])].edges) node.edges.push_back(index[static_cast<size_t>(e)]);
    out.nodes.push_back(std::move(node));
  }
  if (out.nodes.empty()) return out;
  out.name = "body";
  std::string text = FormatMorphology(out);
  text = text.substr(text.find('\n') + 1);  // without the name line
  out.name = "body-" + Sha256Hex(text).substr(0, 12);
  return out;
}

std::string BodyText(const MorphologyGraph& graph) { return FormatMorphology(CanonicalBody(graph)); }

BodyChild MutateBody(const MorphologyGraph& parent, const BodyRules& rules, Rng& rng) {
  return Redraw(parent, rules, [&](MorphologyGraph& g) { return MutateOnce(g, rules, rng); });
}

BodyChild CrossBodies(const MorphologyGraph& a, const MorphologyGraph& b, const BodyRules& rules, Rng& rng) {
  const MorphologyGraph donor = CanonicalBody(b);
  BodyChild child = Redraw(a, rules, [&](MorphologyGraph& g) -> std::string {
    // an edge of g to re-point: drawn over all of g's edges
    std::vector<std::pair<int, int>> slots;
    for (int n = 0; n < static_cast<int>(g.nodes.size()); ++n) {
      for (int k = 0; k < static_cast<int>(g.nodes[static_cast<size_t>(n)].edges.size()); ++k) slots.emplace_back(n, k);
    }
    if (slots.empty() || donor.nodes.empty()) return "";
    const auto [n, k] = slots[static_cast<size_t>(rng.UniformInt(static_cast<int>(slots.size())))];
    // the donor's subgraph from a random node, copied in after g's nodes
    MorphologyGraph sub = donor;
    sub.root = rng.UniformInt(static_cast<int>(donor.nodes.size()));
    const std::vector<int> order = Reachable(sub);
    std::vector<int> index(sub.nodes.size(), -1);
    const int offset = static_cast<int>(g.nodes.size());
    for (size_t i = 0; i < order.size(); ++i) index[static_cast<size_t>(order[i])] = offset + static_cast<int>(i);
    for (size_t i = 0; i < order.size(); ++i) {
      MorphologyNode node;
      node.name = "G" + std::to_string(i);
      for (int e : sub.nodes[static_cast<size_t>(order[i])].edges) node.edges.push_back(index[static_cast<size_t>(e)]);
      g.nodes.push_back(std::move(node));
    }
    const std::string op = "graft " + g.nodes[static_cast<size_t>(n)].name + "." + std::to_string(k) + "<-b:" +
                           donor.nodes[static_cast<size_t>(sub.root)].name;
    g.nodes[static_cast<size_t>(n)].edges[static_cast<size_t>(k)] = offset;
    return op;
  });
  child.parent_b = child.operators.front() == "none" ? -1 : 1;
  return child;
}

StatusOr<MorphologyGraph> RandomBody(int nodes, const BodyRules& rules, Rng& rng) {
  nodes = std::clamp(nodes, 1, rules.max_nodes);
  for (int attempt = 0; attempt < 16 * kMaxBodyTries; ++attempt) {
    MorphologyGraph g;
    g.root = 0;
    g.depth_limit = 1 + rng.UniformInt(rules.max_depth);
    for (int i = 0; i < nodes; ++i) g.nodes.push_back(MorphologyNode{"N" + std::to_string(i), {}, 0});
    // a tree first (each node hangs under an earlier one), then extra edges
    for (int i = 1; i < nodes; ++i) g.nodes[static_cast<size_t>(rng.UniformInt(i))].edges.push_back(i);
    const int extra = rng.UniformInt(nodes + 1);
    for (int k = 0; k < extra; ++k) {
      std::vector<int>& edges = g.nodes[static_cast<size_t>(rng.UniformInt(nodes))].edges;
      if (static_cast<int>(edges.size()) < rules.max_edges_per_node) edges.push_back(rng.UniformInt(nodes));
    }
    MorphologyGraph body = CanonicalBody(g);
    if (CheckBody(body, rules, body.name).ok()) return body;
  }
  return Status::InvalidArgument("no random body of " + std::to_string(nodes) + " nodes passes the rules in " +
                                 std::to_string(16 * kMaxBodyTries) + " draws");
}

StatusOr<BodyTraits> MeasureBody(const MorphologyGraph& graph) {
  auto plan = BuildBodyPlan(graph);
  if (!plan.ok()) return plan.status();
  BodyTraits t;
  t.parts = static_cast<int>(plan->parts.size());
  t.spines = static_cast<int>(plan->spines.size());
  t.length = plan->Length();
  // the head's vertical plane through its axis: the head lies along x (body_plan.cc)
  constexpr double kTolerance = 1e-3;
  const double y0 = plan->parts.front().Center().y();
  int mirrored = 0;
  for (const Part& p : plan->parts) {
    const Eigen::Vector3d image(p.Center().x(), 2 * y0 - p.Center().y(), p.Center().z());
    const bool found = std::any_of(plan->parts.begin(), plan->parts.end(), [&](const Part& q) {
      return (q.Center() - image).norm() < kTolerance && std::abs(q.thickness - p.thickness) < kTolerance;
    });
    mirrored += found ? 1 : 0;
  }
  t.symmetry = t.parts == 0 ? 0 : static_cast<double>(mirrored) / t.parts;
  return t;
}

}  // namespace ercs
