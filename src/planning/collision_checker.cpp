#include "planning/collision_checker.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

#include "model/footprint_points.hpp"

namespace ddpnav {
namespace {

constexpr int kCorners = 4;

// Perimeter coordinate of a boundary point, counter-clockwise from the front-right corner.
double perimeter_position(Vec2 p, double hl, double hw) {
  const double eps = 1e-9 * (hl + hw);
  const double W = 2.0 * hw, L = 2.0 * hl;
  if (std::abs(p.x - hl) < eps) return p.y + hw;
  if (std::abs(p.y - hw) < eps) return W + (hl - p.x);
  if (std::abs(p.x + hl) < eps) return W + L + (hw - p.y);
  return 2.0 * W + L + (p.x + hl);
}

// Smallest distance from the segment b_i b_j (length s) to any point outside both disks
// D(b_i, ci) and D(b_j, cj): a lower bound on the segment's clearance when neither end has an
// obstacle nearer than its disk radius. Never above min(ci, cj).
double edge_bound(double ci, double cj, double s) {
  if (s <= 0.0) return std::min(ci, cj);
  if (ci + cj <= s) return 0.5 * (ci + cj - s);  // the disks leave a gap on the segment
  if (std::abs(ci - cj) >= s) return std::min(ci, cj);  // one disk holds the other end: bounded by it
  // The circles cross at X, at x along the segment from b_i and height h off it; every point of
  // the union's boundary near the segment is at least as far as X (the arcs' ends).
  const double x = (s * s + ci * ci - cj * cj) / (2.0 * s);
  if (x <= 0.0) return ci;
  if (x >= s) return cj;
  return std::min({std::sqrt(std::max(0.0, ci * ci - x * x)), ci, cj});
}

constexpr int kMaxPoints = 256;

}  // namespace

const ParamTable<CollisionCheckConfig>& collision_check_params() {
  using C = CollisionCheckConfig;
  static const ParamTable<C> table = {
      {"margin", &C::margin, 0.0, 1.0},
      {"exact_check_distance", &C::exact_check_distance, 0.0, 10.0},
      {"escape_tolerance", &C::escape_tolerance, 0.0, 0.5},
      {"circle_refinement_points", &C::circle_refinement_points, 0, 256},
      {"sweep_subdivisions", &C::sweep_subdivisions, 0, 8},
  };
  return table;
}

CollisionCheckConfig CollisionCheckConfig::from_config(const ConfigNode& section) {
  const CollisionCheckConfig c = read_params(section, collision_check_params());
  if (c.circle_refinement_points > 0 && c.circle_refinement_points < kCorners)
    throw ConfigError(section.file() + ": key '" + section.qualified("circle_refinement_points") +
                      "': must be 0 (circle only) or at least 4 (the corners)");
  return c;
}

FootprintCollisionChecker::FootprintCollisionChecker(const RectangleFootprint& footprint, int footprint_points,
                                                     const CollisionCheckConfig& config)
    : footprint_(footprint), config_(config) {
  if (footprint_points < kCorners || footprint_points > kMaxPoints)
    throw std::invalid_argument("FootprintCollisionChecker: footprint_points must be in [4, 256], got " +
                                std::to_string(footprint_points));
  if (!(config.margin >= 0.0) || !(config.exact_check_distance >= 0.0) || !(config.escape_tolerance >= 0.0))
    throw std::invalid_argument("FootprintCollisionChecker: margin, exact_check_distance and escape_tolerance must be >= 0");
  if (config.circle_refinement_points != 0 && config.circle_refinement_points < kCorners)
    throw std::invalid_argument("FootprintCollisionChecker: circle_refinement_points must be 0 or >= 4");
  if (config.sweep_subdivisions < 0) throw std::invalid_argument("FootprintCollisionChecker: sweep_subdivisions must be >= 0");
  points_ = ordered_footprint_points(footprint, footprint_points);
  circumscribed_radius_ = footprint.circumscribed_radius();
  for (const Vec2& p : points_) {
    radii_.push_back(p.norm());
    points_x_.push_back(static_cast<float>(p.x));
    points_y_.push_back(static_cast<float>(p.y));
  }
  gaps_.assign(static_cast<std::size_t>(footprint_points) + 1, circumscribed_radius_);
  for (int k = kCorners; k <= footprint_points; ++k)
    gaps_[static_cast<std::size_t>(k)] = footprint_prefix_gap(footprint, points_, k);
  // Perimeter neighbours of every prefix (the corners come first, so each pair shares an edge).
  edges_.resize(static_cast<std::size_t>(footprint_points) + 1);
  std::vector<std::pair<double, int>> order;
  for (int k = kCorners; k <= footprint_points; ++k) {
    order.clear();
    for (int i = 0; i < k; ++i)
      order.emplace_back(perimeter_position(points_[static_cast<std::size_t>(i)], footprint.half_length(), footprint.half_width()), i);
    std::sort(order.begin(), order.end());
    auto& e = edges_[static_cast<std::size_t>(k)];
    for (int i = 0; i < k; ++i) {
      const int a = order[static_cast<std::size_t>(i)].second, b = order[static_cast<std::size_t>((i + 1) % k)].second;
      e.push_back({a, b, distance(points_[static_cast<std::size_t>(a)], points_[static_cast<std::size_t>(b)])});
    }
  }
}

double FootprintCollisionChecker::prefix_gap(int k) const {
  k = std::clamp(k, 0, footprint_points());
  return gaps_[static_cast<std::size_t>(k)];
}

PoseClearance FootprintCollisionChecker::pose_clearance(const DistanceField& field, double x, double y, double yaw,
                                                        int k) const {
  return pose_clearance_cs(field, static_cast<float>(x), static_cast<float>(y), static_cast<float>(std::cos(yaw)),
                           static_cast<float>(std::sin(yaw)), k);
}

namespace {

// refine_many's block: point positions and clearances of up to kBlockLookups lookups, on the stack.
constexpr int kBlockLookups = 1024;

// The world position of footprint point (px, py) at a state, for refine_with_points and
// refine_many alike. With FMA the contractions are written out: GCC fuses x + c px - s py as
// below in the scalar code but differently where it vectorises a loop of them, and both paths
// must give the same bits (and the scalar one those it gave before).
inline void place(float x, float y, float c, float s, float px, float py, float& qx, float& qy) {
#if defined(__FMA__)
  qx = std::fma(-s, py, std::fma(c, px, x));
  qy = std::fma(c, py, std::fma(s, px, y));
#else
  qx = x + c * px - s * py;
  qy = y + s * px + c * py;
#endif
}

#if defined(__AVX2__)
// bound_from_points (with edge_bound inlined) for 4 states at once, one per double lane: every
// lane does the scalar code's operations in its order, with the FMAs GCC forms there written out
// and the products it leaves unfused pinned (the empty asm), and the branches made selects in
// their priority order. A lane computes all of an edge's cases (division and square root too),
// which costs less than the scalar code's unpredictable branches. get(j, i) is state j's
// clearance at point i; circle[j] its circle bound; out[j] receives its bound.
inline __m256d unfused_mul(__m256d a, __m256d b) {
  __m256d p = _mm256_mul_pd(a, b);
  asm("" : "+x"(p));
  return p;
}

template <class Edges, class Get>
void bounds_in_lanes(const Edges& edges, int k, int count, Get get, const double* circle, double* out) {
  if (k < kCorners) return;  // never: the callers pass a prefix with its edge table
  const __m256d half = _mm256_set1_pd(0.5), zero = _mm256_setzero_pd();
  const __m256d abs_mask = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7FFFFFFFFFFFFFFFLL));
  for (int j0 = 0; j0 < count; j0 += 4) {
    const int lanes[4] = {j0, std::min(j0 + 1, count - 1), std::min(j0 + 2, count - 1), std::min(j0 + 3, count - 1)};
    double c[kMaxPoints][4];
    for (int i = 0; i < k; ++i)
      for (int l = 0; l < 4; ++l) c[i][l] = get(lanes[l], i);
    __m256d bound = _mm256_loadu_pd(c[0]);
    for (int i = 1; i < k; ++i) bound = _mm256_min_pd(_mm256_loadu_pd(c[i]), bound);  // (c < b) ? c : b
    for (const auto& e : edges) {
      const __m256d ci = _mm256_loadu_pd(c[e.a]), cj = _mm256_loadu_pd(c[e.b]), s = _mm256_set1_pd(e.length);
      const __m256d sum = _mm256_add_pd(ci, cj);
      const __m256d lower = _mm256_mul_pd(_mm256_sub_pd(sum, s), half);
      const __m256d smaller = _mm256_min_pd(cj, ci);  // std::min(ci, cj)
      __m256d r = smaller;
      if (!(e.length <= 0.0)) {
        const __m256d ci2 = unfused_mul(ci, ci);
        const __m256d x = _mm256_div_pd(_mm256_fnmadd_pd(cj, cj, _mm256_fmadd_pd(s, s, ci2)), _mm256_add_pd(s, s));
        const __m256d h2 = _mm256_fnmadd_pd(x, x, ci2);
        const __m256d h = _mm256_and_pd(_mm256_sqrt_pd(h2), _mm256_cmp_pd(h2, zero, _CMP_GT_OQ));  // std::max(0, h2) first
        r = _mm256_min_pd(cj, _mm256_min_pd(ci, h));
        r = _mm256_blendv_pd(r, cj, _mm256_cmp_pd(x, s, _CMP_GE_OQ));
        r = _mm256_blendv_pd(r, ci, _mm256_cmp_pd(x, zero, _CMP_LE_OQ));
        r = _mm256_blendv_pd(r, smaller, _mm256_cmp_pd(_mm256_and_pd(_mm256_sub_pd(ci, cj), abs_mask), s, _CMP_GE_OQ));
        r = _mm256_blendv_pd(r, lower, _mm256_cmp_pd(sum, s, _CMP_LE_OQ));
      }
      // Edges whose cheap lower value cannot beat the running minimum leave it as it is.
      bound = _mm256_blendv_pd(_mm256_min_pd(r, bound), bound, _mm256_cmp_pd(lower, bound, _CMP_GE_OQ));
    }
    double res[4];
    _mm256_storeu_pd(res, bound);
    for (int l = 0; l < 4 && j0 + l < count; ++l) out[j0 + l] = std::max(circle[j0 + l], res[l]);
  }
}
#endif

}  // namespace

double FootprintCollisionChecker::bound_from_points(const double* c, int k, double circle) const {
  double bound = c[0];
  for (int i = 1; i < k; ++i) bound = std::min(bound, c[i]);
  // Each edge's bound lies between its Lipschitz bound (ca + cb - s) / 2 and min(ca, cb): only the
  // edges whose cheap lower value could beat the running minimum need the two-disk formula.
  for (const Edge& e : edges_[static_cast<std::size_t>(k)]) {
    const double ca = c[e.a], cb = c[e.b];
    if (0.5 * (ca + cb - e.length) >= bound) continue;
    bound = std::min(bound, edge_bound(ca, cb, e.length));
  }
  return std::max(circle, bound);
}

void FootprintCollisionChecker::refine_with_points(const DistanceField& field, float x, float y, float cos_yaw,
                                                   float sin_yaw, int k, PoseClearance& r) const {
  k = std::min(k, footprint_points());
  if (k < kCorners) return;
  double c[kMaxPoints];
  const auto query = [&](int first, int end) {
    for (int i = first; i < end; ++i) {
      float qx, qy;
      place(x, y, cos_yaw, sin_yaw, points_x_[static_cast<std::size_t>(i)], points_y_[static_cast<std::size_t>(i)], qx, qy);
      c[i] = field.clearance(qx, qy);
    }
    r.queries += end - first;
  };
  // Corners first: where they alone prove exact_check_distance the other points could only raise
  // a bound that no caller reads more precisely than that (as for the circle shortcut), and the
  // corners settle most poses near, but not at, an obstacle for a quarter of the lookups.
  query(0, kCorners);
  const double by_corners = bound_from_points(c, kCorners, r.body);
  if (k == kCorners || by_corners >= config_.exact_check_distance) {
    r.body = by_corners;
    return;
  }
  query(kCorners, k);
  // Both are lower bounds on the same clearance; neither always dominates the other.
  r.body = std::max(by_corners, bound_from_points(c, k, r.body));
}


void FootprintCollisionChecker::refine_many(const DistanceField& field, const float* xs, const float* ys,
                                            const float* cs, const float* ss, const float* centre, const int* idx,
                                            int m, int k, float* body, std::int64_t& queries) const {
  if (k < kCorners) k = config_.circle_refinement_points;
  k = std::min(k, footprint_points());
  if (k < kCorners) {  // the circle alone, rounded as refine's callers store it
    for (int j = 0; j < m; ++j) body[idx[j]] = static_cast<float>(centre[idx[j]] - circumscribed_radius_);
    return;
  }
  constexpr int kMaxStates = kBlockLookups / kCorners;
  float qx[kBlockLookups], qy[kBlockLookups], corner[kBlockLookups], other[kBlockLookups];
  double by_corners[kMaxStates], by_points[kMaxStates], circle[kMaxStates], open_circle[kMaxStates];
  int open[kMaxStates];
  const int per_block = std::max(1, std::min(kMaxStates, kBlockLookups / k));
  const int extra = k - kCorners;
  // bound_from_points for count states (4 at a time in AVX2 lanes; one at a time otherwise).
  const auto bounds = [&](int points, int count, const auto& get, const double* circles, double* out) {
#if defined(__AVX2__)
    bounds_in_lanes(edges_[static_cast<std::size_t>(points)], points, count, get, circles, out);
#else
    double c[kMaxPoints];
    for (int j = 0; j < count; ++j) {
      for (int i = 0; i < points; ++i) c[i] = get(j, i);
      out[j] = bound_from_points(c, points, circles[j]);
    }
#endif
  };
  for (int first = 0; first < m; first += per_block) {
    const int count = std::min(per_block, m - first);
    const int* block = idx + first;
    // The corners of every state of the block, looked up together.
    for (int j = 0; j < count; ++j)
      for (int i = 0; i < kCorners; ++i)
        place(xs[block[j]], ys[block[j]], cs[block[j]], ss[block[j]], points_x_[static_cast<std::size_t>(i)],
              points_y_[static_cast<std::size_t>(i)], qx[j * kCorners + i], qy[j * kCorners + i]);
    field.clearances(qx, qy, count * kCorners, corner);
    for (int j = 0; j < count; ++j) circle[j] = centre[block[j]] - circumscribed_radius_;
    const auto corner_at = [&](int j, int i) { return static_cast<double>(corner[j * kCorners + i]); };
    bounds(kCorners, count, corner_at, circle, by_corners);
    int pending = 0;
    for (int j = 0; j < count; ++j) {
      const int s = block[j];
      queries += kCorners;
      if (k == kCorners || by_corners[j] >= config_.exact_check_distance)
        body[s] = static_cast<float>(by_corners[j]);
      else
        open[pending++] = j;
    }
    // Then the other points of the states the corners left open.
    for (int p = 0; p < pending; ++p) {
      const int s = block[open[p]];
      for (int i = 0; i < extra; ++i)
        place(xs[s], ys[s], cs[s], ss[s], points_x_[static_cast<std::size_t>(kCorners + i)],
              points_y_[static_cast<std::size_t>(kCorners + i)], qx[p * extra + i], qy[p * extra + i]);
    }
    field.clearances(qx, qy, pending * extra, other);
    for (int p = 0; p < pending; ++p) open_circle[p] = circle[open[p]];
    const auto point_at = [&](int p, int i) {
      return static_cast<double>(i < kCorners ? corner[open[p] * kCorners + i] : other[p * extra + i - kCorners]);
    };
    bounds(k, pending, point_at, open_circle, by_points);
    for (int p = 0; p < pending; ++p) {
      const int j = open[p];
      body[block[j]] = static_cast<float>(std::max(by_corners[j], by_points[p]));
      queries += extra;
    }
  }
}

void FootprintCollisionChecker::points_bounds(const double* c, int k, int count, const double* circle, double* out) const {
  k = std::clamp(k, kCorners, footprint_points());
#if defined(__AVX2__)
  const auto at = [&](int j, int i) { return c[static_cast<std::ptrdiff_t>(j) * k + i]; };
  bounds_in_lanes(edges_[static_cast<std::size_t>(k)], k, count, at, circle, out);
#else
  for (int j = 0; j < count; ++j) out[j] = bound_from_points(c + static_cast<std::ptrdiff_t>(j) * k, k, circle[j]);
#endif
}

PoseClearance FootprintCollisionChecker::exact_pose_clearance(const DistanceField& field, const Pose2& pose) const {
  PoseClearance r;
  r.centre = field.clearance(pose.position());
  const double cap = field.config().max_distance;
  const double hl = footprint_.half_length(), hw = footprint_.half_width();
  double best = cap;
  for (const Vec2& p : field.points()) {
    const Vec2 q = pose.inverse_transform(p);
    const double dx = std::abs(q.x) - hl, dy = std::abs(q.y) - hw;
    // Outside: Euclidean distance to the rectangle; inside: minus the depth to its nearest side.
    const double d = (dx > 0.0 || dy > 0.0) ? std::sqrt(std::max(dx, 0.0) * std::max(dx, 0.0) + std::max(dy, 0.0) * std::max(dy, 0.0)) : std::max(dx, dy);
    best = std::min(best, d);
  }
  r.body = best;
  r.queries = 1 + static_cast<int>(field.points().size());
  return r;
}

double FootprintCollisionChecker::subdivide(const DistanceField& field, const Pose2& a, const PoseClearance& ca,
                                            const Pose2& b, const PoseClearance& cb, int k, double required, int depth,
                                            int& queries) const {
  const Pose2 m{0.5 * (a.x + b.x), 0.5 * (a.y + b.y), 0.5 * (a.yaw + b.yaw)};
  const PoseClearance cm = pose_clearance(field, m.x, m.y, m.yaw, k);
  queries += cm.queries;
  double halves[2];
  const Pose2* ends[3] = {&a, &m, &b};
  const PoseClearance* cs[3] = {&ca, &cm, &cb};
  for (int h = 0; h < 2; ++h) {
    const Pose2& p = *ends[h];
    const Pose2& q = *ends[h + 1];
    const double dx = q.x - p.x, dy = q.y - p.y;
    halves[h] = segment_clearance(*cs[h], *cs[h + 1], std::sqrt(dx * dx + dy * dy), q.yaw - p.yaw);
    if (halves[h] < required && depth > 1 && cs[h]->body >= required && cs[h + 1]->body >= required)
      halves[h] = subdivide(field, p, *cs[h], q, *cs[h + 1], k, required, depth - 1, queries);
  }
  return std::min(halves[0], halves[1]);
}

double FootprintCollisionChecker::required_clearance(double start_body_clearance) const {
  return std::min(config_.margin, start_body_clearance - config_.escape_tolerance);
}

}  // namespace ddpnav
