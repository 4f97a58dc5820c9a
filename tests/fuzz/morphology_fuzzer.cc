// libFuzzer harness for the morphology parser (common/morphology.h): any text
// either parses into a graph that respects the language's limits, formats to
// canonical text that parses back to the same graph and instantiates into a
// body plan, or is refused with an error naming the file.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "common/body_plan.h"
#include "common/morphology.h"

namespace {

constexpr std::string_view kSource = "fuzz.ercs";

// A broken invariant is a finding: print it and abort, so libFuzzer keeps the input.
[[noreturn]] void Fail(const std::string& what, std::string_view input) {
  std::fprintf(stderr, "morphology_fuzzer: %s\ninput (%zu bytes):\n%.*s\n", what.c_str(), input.size(),
               static_cast<int>(input.size()), input.data());
  std::abort();
}

bool SameGraph(const ercs::MorphologyGraph& a, const ercs::MorphologyGraph& b) {
  if (a.name != b.name || a.root != b.root || a.depth_limit != b.depth_limit ||
      a.nodes.size() != b.nodes.size()) {
    return false;
  }
  for (size_t i = 0; i < a.nodes.size(); ++i) {
    if (a.nodes[i].name != b.nodes[i].name || a.nodes[i].edges != b.nodes[i].edges) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  ercs::StatusOr<ercs::MorphologyGraph> graph = ercs::ParseMorphology(text, kSource);
  if (!graph.ok()) {
    // every error names the file ("fuzz.ercs:3: ..." or "fuzz.ercs: ...")
    const std::string message = graph.status().message();  // status() is a copy
    if (!message.starts_with(std::string(kSource) + ":") || message.size() <= kSource.size() + 2) {
      Fail("error without the file name: '" + message + "'", text);
    }
    return 0;
  }

  // the limits of morphology.h hold for every accepted graph
  const ercs::MorphologyGraph& g = *graph;
  if (g.nodes.empty() || static_cast<int>(g.nodes.size()) > ercs::kMaxNodes) Fail("node count", text);
  if (g.root < 0 || g.root >= static_cast<int>(g.nodes.size())) Fail("root out of range", text);
  if (g.depth_limit < 0 || g.depth_limit > ercs::kMaxDepthLimit) Fail("depth out of range", text);
  for (const ercs::MorphologyNode& node : g.nodes) {
    if (static_cast<int>(node.edges.size()) > ercs::kMaxEdgesPerNode) Fail("too many edges", text);
    for (int e : node.edges) {
      if (e < 0 || e >= static_cast<int>(g.nodes.size())) Fail("edge out of range", text);
    }
  }
  const int parts = ercs::CountParts(g);
  if (parts < 1 || parts > ercs::kMaxParts) Fail("accepted graph has " + std::to_string(parts) + " parts", text);

  // canonical text round-trips
  const std::string canonical = ercs::FormatMorphology(g);
  ercs::StatusOr<ercs::MorphologyGraph> again = ercs::ParseMorphology(canonical, kSource);
  if (!again.ok()) Fail("canonical text does not parse: " + again.status().message() + "\n" + canonical, text);
  if (!SameGraph(g, *again)) Fail("canonical text parses to another graph:\n" + canonical, text);

  // instantiation agrees with the count and gives every joint a spine
  ercs::StatusOr<ercs::BodyPlan> plan = ercs::BuildBodyPlan(g);
  if (!plan.ok()) Fail("accepted graph does not instantiate: " + plan.status().message(), text);
  if (static_cast<int>(plan->parts.size()) != parts) {
    Fail("body plan has " + std::to_string(plan->parts.size()) + " parts, CountParts says " +
             std::to_string(parts), text);
  }
  if (plan->joints.size() + 1 != plan->parts.size()) Fail("joints != parts - 1", text);
  size_t in_spines = 0;
  for (const ercs::Spine& spine : plan->spines) in_spines += spine.joints.size();
  if (in_spines != plan->joints.size()) Fail("spines do not cover the joints exactly", text);
  for (const ercs::Joint& joint : plan->joints) {
    if (joint.spine < 0 || joint.spine >= static_cast<int>(plan->spines.size())) Fail("joint without spine", text);
  }
  return 0;
}
