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

// One ParseMorphology call: the graph so far plus what the directives left
// to check at the end (edges may name nodes declared further down, and
// 'root' and 'depth' may come in any order).
class MorphologyParser {
 public:
  explicit MorphologyParser(std::string_view source) : src_(source) {}

  // `line` is line `line_no` with its comment removed.
  Status ParseLine(int line_no, std::string_view line) {
    const std::vector<std::string_view> words = SplitWords(line);
    if (words.empty()) return OkStatus();
    const std::string directive(words[0]);
    if (directive == "name") return ParseName(line_no, words);
    if (directive == "root") return ParseRoot(line_no, words);
    if (directive == "depth") return ParseDepth(line_no, line, words);
    if (directive == "node") return ParseNode(line_no, words);
    return Error(line_no, "unknown directive '" + directive + "' (expected name, root, depth or node)");
  }

  // The checks that need the whole file, in the order users see them.
  StatusOr<MorphologyGraph> Finish() {
    if (graph_.nodes.empty()) return Status::InvalidArgument(src_ + ": no nodes declared");
    if (Status s = ResolveEdges(); !s.ok()) return s;
    if (!root_line_) return Status::InvalidArgument(src_ + ": missing 'root' line");
    auto root = index_of_.find(root_name_);
    if (root == index_of_.end()) return Error(root_line_, "root '" + root_name_ + "' is not a declared node");
    graph_.root = root->second;
    if (!depth_line_) return Status::InvalidArgument(src_ + ": missing 'depth' line");
    if (graph_.name.empty()) graph_.name = "unnamed";
    if (CountParts(graph_) > kMaxParts)
      return Error(depth_line_, "depth " + std::to_string(graph_.depth_limit) + " would instantiate more than " +
                                    std::to_string(kMaxParts) + " parts");
    return std::move(graph_);
  }

 private:
  using Words = std::vector<std::string_view>;

  Status Error(int line, const std::string& what) const {
    return Status::InvalidArgument(src_ + ":" + std::to_string(line) + ": " + what);
  }

  Status ParseName(int line_no, const Words& words) {
    if (name_line_)
      return Error(line_no, "duplicate 'name' (first given on line " + std::to_string(name_line_) + ")");
    if (words.size() != 2 || !IsValidName(words[1]))
      return Error(line_no, "'name' needs one name of letters, digits, '_' or '-'");
    graph_.name = std::string(words[1]);
    name_line_ = line_no;
    return OkStatus();
  }

  Status ParseRoot(int line_no, const Words& words) {
    if (root_line_) return Error(line_no, "duplicate root (first given on line " + std::to_string(root_line_) + ")");
    if (words.size() != 2 || !IsValidName(words[1])) return Error(line_no, "'root' needs one node name");
    root_name_ = std::string(words[1]);
    root_line_ = line_no;
    return OkStatus();
  }

  // `line` too, because the error quotes everything after "depth" as written.
  Status ParseDepth(int line_no, std::string_view line, const Words& words) {
    if (depth_line_)
      return Error(line_no, "duplicate 'depth' (first given on line " + std::to_string(depth_line_) + ")");
    long long d = 0;
    if (words.size() != 2 || !ParseInt(words[1], d))
      return Error(line_no,
                   "'depth' needs one integer, got '" + std::string(line.substr(line.find("depth") + 5)) + "'");
    if (d < 0 || d > kMaxDepthLimit)
      return Error(line_no,
                   "depth " + std::to_string(d) + " is outside [0, " + std::to_string(kMaxDepthLimit) + "]");
    graph_.depth_limit = static_cast<int>(d);
    depth_line_ = line_no;
    return OkStatus();
  }

  Status ParseNode(int line_no, const Words& words) {
    if (words.size() < 2) return Error(line_no, "'node' needs a name");
    std::string_view name = words[1];
    Words edge_words(words.begin() + 2, words.end());
    // "A:" or "A :" or "A: B" all accepted.
    if (!name.empty() && name.back() == ':') {
      name.remove_suffix(1);
    } else if (!edge_words.empty() && edge_words.front() == ":") {
      edge_words.erase(edge_words.begin());
    } else if (!edge_words.empty() && edge_words.front().front() == ':') {
      edge_words.front().remove_prefix(1);
    } else if (!edge_words.empty()) {
      return Error(line_no, "expected ':' after node name '" + std::string(name) + "'");
    }
    if (!IsValidName(name)) return Error(line_no, "invalid node name '" + std::string(name) + "'");
    const std::string key(name);
    if (auto it = index_of_.find(key); it != index_of_.end())
      return Error(line_no, "duplicate node '" + key + "' (first declared on line " +
                                std::to_string(graph_.nodes[it->second].line) + ")");
    if (static_cast<int>(graph_.nodes.size()) >= kMaxNodes)
      return Error(line_no, "more than " + std::to_string(kMaxNodes) + " nodes");
    std::vector<PendingEdge> edges;
    if (Status s = ParseEdges(line_no, key, edge_words, edges); !s.ok()) return s;
    index_of_[key] = static_cast<int>(graph_.nodes.size());
    graph_.nodes.push_back(MorphologyNode{key, {}, line_no});
    pending_.push_back(std::move(edges));
    return OkStatus();
  }

  // Edge words "B" or "B*3" of node `key`; targets are resolved in Finish.
  Status ParseEdges(int line_no, const std::string& key, const Words& edge_words,
                    std::vector<PendingEdge>& edges) const {
    int total = 0;
    for (std::string_view w : edge_words) {
      if (w.empty()) continue;
      PendingEdge e{std::string(w), 1};
      if (size_t star = w.find('*'); star != std::string_view::npos) {
        long long n = 0;
        if (!ParseInt(w.substr(star + 1), n) || n < 1 || n > kMaxEdgesPerNode)
          return Error(line_no, "bad repeat count in edge '" + std::string(w) + "' (expected 1.." +
                                    std::to_string(kMaxEdgesPerNode) + ")");
        e.target = std::string(w.substr(0, star));
        e.repeat = static_cast<int>(n);
      }
      if (!IsValidName(e.target)) return Error(line_no, "invalid edge target '" + std::string(w) + "'");
      total += e.repeat;
      edges.push_back(std::move(e));
    }
    if (total > kMaxEdgesPerNode)
      return Error(line_no, "node '" + key + "' has " + std::to_string(total) + " edges, more than " +
                                std::to_string(kMaxEdgesPerNode));
    return OkStatus();
  }

  Status ResolveEdges() {
    for (size_t n = 0; n < graph_.nodes.size(); ++n) {
      for (const PendingEdge& e : pending_[n]) {
        auto it = index_of_.find(e.target);
        if (it == index_of_.end())
          return Error(graph_.nodes[n].line,
                       "edge from '" + graph_.nodes[n].name + "' to unknown node '" + e.target + "'");
        graph_.nodes[n].edges.insert(graph_.nodes[n].edges.end(), e.repeat, it->second);
      }
    }
    return OkStatus();
  }

  const std::string src_;
  MorphologyGraph graph_;
  int name_line_ = 0, root_line_ = 0, depth_line_ = 0;  // 0: not given yet
  std::string root_name_;
  std::map<std::string, int> index_of_;
  std::vector<std::vector<PendingEdge>> pending_;  // per node
};

}  // namespace

int CountParts(const MorphologyGraph& graph) {
  if (graph.root < 0 || graph.root >= static_cast<int>(graph.nodes.size())) return 0;
  int count = 0;
  CountVisit(graph, graph.root, 0, true, kMaxParts, count);
  return std::min(count, kMaxParts + 1);
}

StatusOr<MorphologyGraph> ParseMorphology(std::string_view text, std::string_view source) {
  MorphologyParser parser(source);
  int line_no = 0;
  for (size_t pos = 0; pos <= text.size();) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view line = text.substr(pos, eol - pos);
    pos = eol + 1;
    if (size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    if (Status s = parser.ParseLine(++line_no, line); !s.ok()) return s;
  }
  return parser.Finish();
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
