#include "model/footprint_points.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ddpnav {
namespace {

// The boundary walked counter-clockwise from the front-right corner, by arc length s:
// front edge (width), left edge (length), rear edge (width), right edge (length).
struct Perimeter {
  double hl, hw, length, width;
  double total() const { return 2.0 * (length + width); }
  Vec2 at(double s) const {
    s = std::fmod(s, total());
    if (s < 0.0) s += total();
    if (s <= width) return {hl, -hw + s};
    s -= width;
    if (s <= length) return {hl - s, hw};
    s -= length;
    if (s <= width) return {-hl, hw - s};
    s -= width;
    return {-hl + s, -hw};
  }
};

bool valid_footprint(const RectangleFootprint& f) {
  return std::isfinite(f.length) && std::isfinite(f.width) && f.length > 0.0 && f.width > 0.0;
}

}  // namespace

std::vector<Vec2> ordered_footprint_points(const RectangleFootprint& footprint, int n) {
  if (!valid_footprint(footprint))
    throw std::invalid_argument("ordered_footprint_points: footprint length and width must be finite and > 0");
  if (n < 4) throw std::invalid_argument("ordered_footprint_points: n must be >= 4 (the corners), got " + std::to_string(n));
  const Perimeter per{footprint.half_length(), footprint.half_width(), footprint.length, footprint.width};

  // Selected arc positions, kept sorted; each new point bisects the currently largest gap, so every
  // prefix is as evenly spread as a prefix can be. Ties go to the gap further forward (the robot
  // mostly drives forward), then further left, which also makes the order deterministic.
  std::vector<double> arcs{0.0, per.width, per.width + per.length, 2.0 * per.width + per.length};
  std::vector<Vec2> out{per.at(arcs[1]), per.at(arcs[0]), per.at(arcs[2]), per.at(arcs[3])};  // FL, FR, RL, RR
  out.reserve(static_cast<std::size_t>(n));
  while (static_cast<int>(out.size()) < n) {
    std::size_t best = 0;
    double best_len = -1.0;
    Vec2 best_mid;
    for (std::size_t i = 0; i < arcs.size(); ++i) {
      const double a = arcs[i];
      const double b = i + 1 < arcs.size() ? arcs[i + 1] : arcs[0] + per.total();
      const double len = b - a;
      const Vec2 mid = per.at(0.5 * (a + b));
      const double tol = 1e-9 * per.total();
      const bool longer = len > best_len + tol;
      const bool tie = std::abs(len - best_len) <= tol;
      if (longer || (tie && (mid.x > best_mid.x + tol || (std::abs(mid.x - best_mid.x) <= tol && mid.y > best_mid.y + tol)))) {
        best = i;
        best_len = len;
        best_mid = mid;
      }
    }
    const double s = std::fmod(arcs[best] + 0.5 * best_len, per.total());
    out.push_back(per.at(s));
    arcs.insert(std::upper_bound(arcs.begin(), arcs.end(), s), s);
  }
  return out;
}

double footprint_prefix_gap(const RectangleFootprint& footprint, const std::vector<Vec2>& ordered, int k) {
  if (!valid_footprint(footprint))
    throw std::invalid_argument("footprint_prefix_gap: footprint length and width must be finite and > 0");
  if (k < 1 || k > static_cast<int>(ordered.size()))
    throw std::invalid_argument("footprint_prefix_gap: k must be in [1, " + std::to_string(ordered.size()) + "], got " +
                                std::to_string(k));
  const double hl = footprint.half_length(), hw = footprint.half_width();
  const Vec2 corners[4] = {{hl, -hw}, {hl, hw}, {-hl, hw}, {-hl, -hw}};
  const auto nearest = [&](Vec2 q) {
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < k; ++i) best = std::min(best, distance(q, ordered[static_cast<std::size_t>(i)]));
    return best;
  };
  // Along an edge the distance to one point is convex, so the distance to the nearest of k points
  // peaks only at the edge's ends or where two points are equally near (their bisector crosses it).
  double gap = 0.0;
  for (int e = 0; e < 4; ++e) {
    const Vec2 e0 = corners[e], e1 = corners[(e + 1) % 4], d = e1 - e0;
    gap = std::max({gap, nearest(e0), nearest(e1)});
    for (int i = 0; i < k; ++i) {
      for (int j = i + 1; j < k; ++j) {
        const Vec2 a = ordered[static_cast<std::size_t>(i)], b = ordered[static_cast<std::size_t>(j)];
        const double denom = 2.0 * d.dot(b - a);
        if (std::abs(denom) < 1e-15) continue;
        const double u = (b.squared_norm() - a.squared_norm() - 2.0 * e0.dot(b - a)) / denom;
        if (u > 0.0 && u < 1.0) gap = std::max(gap, nearest(e0 + d * u));
      }
    }
  }
  return gap;
}

}  // namespace ddpnav
