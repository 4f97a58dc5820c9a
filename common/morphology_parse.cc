// Parser and printer for the morphology language (see morphology.h).
#include <algorithm>
#include <cctype>
#include <charconv>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "common/morphology.h"

namespace ercs {

extern const std::pair<std::string_view, std::string_view> kBuiltinMorphologies[];
extern const int kNumBuiltinMorphologies;

namespace {

bool IsNameStart(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool IsNameChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
}
bool IsValidName(std::string_view s) {
  if (s.empty() || !IsNameStart(s[0])) return false;
  return std::all_of(s.begin(), s.end(), IsNameChar);
}

std::vector<std::string_view> SplitWords(std::string_view line) {
  std::vector<std::string_view> words;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    size_t j = i;
    while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j]))) ++j;
    if (j > i) words.push_back(line.substr(i, j - i));
    i = j;
  }
  return words;
}

bool ParseInt(std::string_view s, long long& out) {
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size();
}

// Appendix D's visit rule, counting parts; stops once `limit` is passed.
void CountVisit(const MorphologyGraph& g, int node, int depth, bool recurse, int limit, int& count) {
  if (++count > limit) return;
  for (int target : g.nodes[node].edges) {
    if ((recurse || target != node) && depth < 2 * g.depth_limit) {
      CountVisit(g, target, depth + 1, depth + 1 < g.depth_limit, limit, count);
      if (count > limit) return;
    }
  }
}

struct PendingEdge {
  std::string target;
  int repeat;
};

}  // namespace

int CountParts(const MorphologyGraph& graph) {
  if (graph.root < 0 || graph.root >= static_cast<int>(graph.nodes.size())) return 0;
  int count = 0;
  CountVisit(graph, graph.root, 0, true, kMaxParts, count);
  return std::min(count, kMaxParts + 1);
}

StatusOr<MorphologyGraph> ParseMorphology(std::string_view text, std::string_view source) {
  const std::string src(source);
  auto error = [&](int line, const std::string& what) {
    return Status::InvalidArgument(src + ":" + std::to_string(line) + ": " + what);
  };

  MorphologyGraph graph;
  int name_line = 0, root_line = 0, depth_line = 0;
  std::string root_name;
  std::map<std::string, int> index_of;
  std::vector<std::vector<PendingEdge>> pending;  // per node
  std::vector<std::vector<int>> pending_lines;

  int line_no = 0;
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    std::vector<std::string_view> words = SplitWords(line);
    if (words.empty()) {
      if (eol == text.size()) break;
      continue;
    }
    const std::string directive(words[0]);
    if (directive == "name") {
      if (name_line) return error(line_no, "duplicate 'name' (first given on line " + std::to_string(name_line) + ")");
      if (words.size() != 2 || !IsValidName(words[1]))
        return error(line_no, "'name' needs one name of letters, digits, '_' or '-'");
      graph.name = std::string(words[1]);
      name_line = line_no;
    } else if (directive == "root") {
      if (root_line) return error(line_no, "duplicate root (first given on line " + std::to_string(root_line) + ")");
      if (words.size() != 2 || !IsValidName(words[1])) return error(line_no, "'root' needs one node name");
      root_name = std::string(words[1]);
      root_line = line_no;
    } else if (directive == "depth") {
      if (depth_line) return error(line_no, "duplicate 'depth' (first given on line " + std::to_string(depth_line) + ")");
      long long d = 0;
      if (words.size() != 2 || !ParseInt(words[1], d))
        return error(line_no, "'depth' needs one integer, got '" + std::string(line.substr(line.find("depth") + 5)) + "'");
      if (d < 0 || d > kMaxDepthLimit)
        return error(line_no, "depth " + std::to_string(d) + " is outside [0, " + std::to_string(kMaxDepthLimit) + "]");
      graph.depth_limit = static_cast<int>(d);
      depth_line = line_no;
    } else if (directive == "node") {
      if (words.size() < 2) return error(line_no, "'node' needs a name");
      std::string_view name = words[1];
      std::vector<std::string_view> edge_words(words.begin() + 2, words.end());
      // "A:" or "A :" or "A: B" all accepted.
      if (!name.empty() && name.back() == ':') {
        name.remove_suffix(1);
      } else if (!edge_words.empty() && edge_words.front() == ":") {
        edge_words.erase(edge_words.begin());
      } else if (!edge_words.empty() && edge_words.front().front() == ':') {
        edge_words.front().remove_prefix(1);
      } else if (!edge_words.empty()) {
        return error(line_no, "expected ':' after node name '" + std::string(name) + "'");
      }
      if (!IsValidName(name)) return error(line_no, "invalid node name '" + std::string(name) + "'");
      const std::string key(name);
      if (auto it = index_of.find(key); it != index_of.end())
        return error(line_no, "duplicate node '" + key + "' (first declared on line " +
                                  std::to_string(graph.nodes[it->second].line) + ")");
      if (static_cast<int>(graph.nodes.size()) >= kMaxNodes)
        return error(line_no, "more than " + std::to_string(kMaxNodes) + " nodes");
      std::vector<PendingEdge> edges;
      int total = 0;
      for (std::string_view w : edge_words) {
        if (w.empty()) continue;
        PendingEdge e{std::string(w), 1};
        if (size_t star = w.find('*'); star != std::string_view::npos) {
          long long n = 0;
          if (!ParseInt(w.substr(star + 1), n) || n < 1 || n > kMaxEdgesPerNode)
            return error(line_no, "bad repeat count in edge '" + std::string(w) + "' (expected 1.." +
                                      std::to_string(kMaxEdgesPerNode) + ")");
          e.target = std::string(w.substr(0, star));
          e.repeat = static_cast<int>(n);
        }
        if (!IsValidName(e.target)) return error(line_no, "invalid edge target '" + std::string(w) + "'");
        total += e.repeat;
        edges.push_back(std::move(e));
      }
      if (total > kMaxEdgesPerNode)
        return error(line_no, "node '" + key + "' has " + std::to_string(total) + " edges, more than " +
                                  std::to_string(kMaxEdgesPerNode));
      index_of[key] = static_cast<int>(graph.nodes.size());
      graph.nodes.push_back(MorphologyNode{key, {}, line_no});
      pending.push_back(std::move(edges));
    } else {
      return error(line_no, "unknown directive '" + directive + "' (expected name, root, depth or node)");
    }
    if (eol == text.size()) break;
  }

  if (graph.nodes.empty()) return Status::InvalidArgument(src + ": no nodes declared");
  // Edges may name nodes declared further down: resolve them now.
  for (size_t n = 0; n < graph.nodes.size(); ++n) {
    for (const PendingEdge& e : pending[n]) {
      auto it = index_of.find(e.target);
      if (it == index_of.end())
        return error(graph.nodes[n].line, "edge from '" + graph.nodes[n].name + "' to unknown node '" + e.target + "'");
      graph.nodes[n].edges.insert(graph.nodes[n].edges.end(), e.repeat, it->second);
    }
  }
  if (!root_line) return Status::InvalidArgument(src + ": missing 'root' line");
  auto root = index_of.find(root_name);
  if (root == index_of.end()) return error(root_line, "root '" + root_name + "' is not a declared node");
  graph.root = root->second;
  if (!depth_line) return Status::InvalidArgument(src + ": missing 'depth' line");
  if (graph.name.empty()) graph.name = "unnamed";
  if (CountParts(graph) > kMaxParts)
    return error(depth_line, "depth " + std::to_string(graph.depth_limit) + " would instantiate more than " +
                                 std::to_string(kMaxParts) + " parts");
  return graph;
}

std::string FormatMorphology(const MorphologyGraph& graph) {
  std::ostringstream out;
  out << "name  " << graph.name << "\n";
  out << "root  " << graph.nodes.at(graph.root).name << "\n";
  out << "depth " << graph.depth_limit << "\n";
  for (const MorphologyNode& node : graph.nodes) {
    out << "node  " << node.name << ":";
    for (int e : node.edges) out << " " << graph.nodes.at(e).name;
    out << "\n";
  }
  return out.str();
}

StatusOr<std::string> BuiltinMorphologyText(std::string_view name) {
  for (int i = 0; i < kNumBuiltinMorphologies; ++i) {
    if (kBuiltinMorphologies[i].first == name) return std::string(kBuiltinMorphologies[i].second);
  }
  std::string known;
  for (const std::string& n : BuiltinMorphologyNames()) known += (known.empty() ? "" : ", ") + n;
  return Status::InvalidArgument("unknown morphology '" + std::string(name) + "' (built-in: " + known + ")");
}

std::vector<std::string> BuiltinMorphologyNames() {
  // The report's order: snakes (type 0), starfish (type 1), insects (type 2).
  auto family = [](std::string_view n) {
    return n.starts_with("snake") ? 0 : n.starts_with("starfish") ? 1 : n.starts_with("insect") ? 2 : 3;
  };
  std::vector<std::string> names;
  for (int i = 0; i < kNumBuiltinMorphologies; ++i) names.emplace_back(kBuiltinMorphologies[i].first);
  std::stable_sort(names.begin(), names.end(), [&](const std::string& a, const std::string& b) {
    return family(a) != family(b) ? family(a) < family(b) : a < b;
  });
  return names;
}

}  // namespace ercs
