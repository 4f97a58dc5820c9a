#include "worker/gait_still.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

namespace ercs {
namespace {

using Point = std::array<double, 2>;

// The convex hull of `p` (Andrew's monotone chain), counter-clockwise.
std::vector<Point> Hull(std::vector<Point> p) {
  std::sort(p.begin(), p.end());
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  auto cross = [](const Point& o, const Point& a, const Point& b) {
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  };
  std::vector<Point> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// The top-view footprint of a box: its 8 corners projected on the ground.
std::vector<Point> Footprint(const Eigen::Vector3d& center, const Eigen::Quaterniond& rotation,
                             const Eigen::Vector3d& half) {
  std::vector<Point> corners;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d local((i & 1 ? 1 : -1) * half.x(), (i & 2 ? 1 : -1) * half.y(), (i & 4 ? 1 : -1) * half.z());
    const Eigen::Vector3d w = center + rotation * local;
    corners.push_back({w.x(), w.y()});
  }
  return Hull(corners);
}

std::string Escaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&') out += "&amp;";
    else if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else out += c;
  }
  return out;
}

}  // namespace

StatusOr<std::string> GaitStillSvg(const GltfReplay& replay, int snapshots) {
  if (replay.plan == nullptr || replay.scene == nullptr) return Status::InvalidArgument("gait still: no plan or scene");
  if (replay.frames.empty()) return Status::InvalidArgument("gait still: no frames");
  const size_t parts = replay.plan->parts.size();
  for (const Frame& f : replay.frames) {
    if (f.positions.size() != parts || f.rotations.size() != parts) {
      return Status::InvalidArgument("gait still: a frame at t = " + std::to_string(f.t) + " has " +
                                     std::to_string(f.positions.size()) + " poses for " + std::to_string(parts) +
                                     " parts");
    }
  }
  const int n = std::max(2, snapshots);
  std::vector<size_t> picks;
  for (int s = 0; s < n; ++s) {
    picks.push_back(static_cast<size_t>(std::llround(s * (replay.frames.size() - 1) / static_cast<double>(n - 1))));
  }
  picks.erase(std::unique(picks.begin(), picks.end()), picks.end());

  std::vector<Eigen::Vector3d> halves;
  for (const Part& p : replay.plan->parts) {
    halves.emplace_back(0.5 * (p.end - p.start).norm(), 0.5 * p.thickness, 0.5 * p.thickness);
  }
  // the drawn area: every snapshot's parts and the head's whole path, with a margin
  double lo_x = std::numeric_limits<double>::infinity(), lo_y = lo_x, hi_x = -lo_x, hi_y = -lo_x;
  auto grow = [&](const Point& q) {
    lo_x = std::min(lo_x, q[0]), hi_x = std::max(hi_x, q[0]);
    lo_y = std::min(lo_y, q[1]), hi_y = std::max(hi_y, q[1]);
  };
  std::vector<std::vector<std::vector<Point>>> shapes;  // [snapshot][part]
  for (size_t k : picks) {
    const Frame& f = replay.frames[k];
    shapes.emplace_back();
    for (size_t i = 0; i < parts; ++i) {
      shapes.back().push_back(Footprint(f.positions[i], f.rotations[i], halves[i]));
      for (const Point& q : shapes.back().back()) grow(q);
    }
  }
  for (const Frame& f : replay.frames) grow({f.positions[0].x(), f.positions[0].y()});
  const double margin = 0.5;
  lo_x -= margin, lo_y -= margin, hi_x += margin, hi_y += margin;
  // at least 4 m across, square pixels, 480 px wide
  const double span = std::max({hi_x - lo_x, hi_y - lo_y, 4.0});
  const double width_m = std::max(hi_x - lo_x, 0.6 * span), height_m = std::max(hi_y - lo_y, 0.6 * span);
  const double px = 480 / width_m;
  const double W = 480, H = height_m * px + 24;
  auto X = [&](double x) { return (x - lo_x) * px; };
  auto Y = [&](double y) { return (hi_y - y) * px; };  // north up
  auto poly = [&](const std::vector<Point>& h) {
    std::string s;
    char buf[48];
    for (const Point& q : h) {
      std::snprintf(buf, sizeof buf, "%.1f,%.1f ", X(q[0]), Y(q[1]));
      s += buf;
    }
    return s;
  };
  std::string svg;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\">"
                "<title>%s: top view at %zu moments, light to dark</title>"
                "<rect width=\"100%%\" height=\"100%%\" fill=\"#f7f7f2\"/>\n",
                W, H, W, H, Escaped(replay.title).c_str(), picks.size());
  svg += buf;
  for (const SceneBox& b : replay.scene->boxes) {
    const std::vector<Point> h = Footprint(b.center, b.rotation, b.half_extents);
    svg += "<polygon points=\"" + poly(h) + "\" fill=\"#d8d8d0\" stroke=\"#b8b8b0\" stroke-width=\"0.5\"/>\n";
  }
  // the head's path
  std::string path;
  for (const Frame& f : replay.frames) {
    std::snprintf(buf, sizeof buf, "%.1f,%.1f ", X(f.positions[0].x()), Y(f.positions[0].y()));
    path += buf;
  }
  svg += "<polyline points=\"" + path + "\" fill=\"none\" stroke=\"#c0392b\" stroke-width=\"1\"/>\n";
  for (size_t s = 0; s < shapes.size(); ++s) {
    const double a = shapes.size() == 1 ? 1 : static_cast<double>(s) / static_cast<double>(shapes.size() - 1);
    const int light = static_cast<int>(std::lround(80 - 50 * a));
    for (size_t i = 0; i < parts; ++i) {
      std::snprintf(buf, sizeof buf,
                    "<polygon points=\"%s\" fill=\"hsl(210,45%%,%d%%)\" fill-opacity=\"%.2f\" stroke=\"#234\" "
                    "stroke-width=\"0.4\"/>\n",
                    poly(shapes[s][i]).c_str(), light, 0.35 + 0.55 * a);
      svg += buf;
    }
  }
  const double t0 = replay.frames[picks.front()].t, t1 = replay.frames[picks.back()].t;
  std::snprintf(buf, sizeof buf,
                "<line x1=\"8\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#000\" stroke-width=\"2\"/>"
                "<text x=\"8\" y=\"%.1f\" font-family=\"sans-serif\" font-size=\"11\">1 m</text>"
                "<text x=\"%.1f\" y=\"%.1f\" font-family=\"sans-serif\" font-size=\"11\" text-anchor=\"end\">"
                "top view, t = %.3g to %.3g s; red: the head's path</text></svg>\n",
                H - 6, 8 + px, H - 6, H - 10, W - 6, H - 6, t0, t1);
  svg += buf;
  return svg;
}

}  // namespace ercs
