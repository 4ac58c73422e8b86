#include "planning/rollout.hpp"

#include <bit>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace ddpnav {

void RolloutBatch::allocate(int capacity, int steps) {
  if (capacity < 1 || steps < 1) throw std::invalid_argument("RolloutBatch: capacity and steps must be >= 1");
  if (this->capacity() == capacity && this->steps() == steps) return;
  for (auto* a : {&v_cmd, &w_cmd, &x, &y, &yaw, &v, &w, &cos_yaw, &sin_yaw, &clearance}) a->setZero(capacity, steps);
  min_clearance.setZero(capacity);
  first_invalid.setConstant(capacity, -1);
  scratch_index.setZero(capacity);
  for (auto* a : {&scratch_centre, &scratch_body, &scratch_translation, &scratch_rotation, &scratch_here_centre,
                  &scratch_here_body, &scratch_segment})
    a->setZero(capacity);
  samples_ = std::min(samples_, capacity);
}

void RolloutBatch::set_samples(int n) {
  if (n < 0 || n > capacity())
    throw std::invalid_argument("RolloutBatch: sample count " + std::to_string(n) + " outside [0, " +
                                std::to_string(capacity()) + "]");
  samples_ = n;
}

RolloutEngine::RolloutEngine(const MotionModel& model, FidelitySchedule schedule)
    : model_(&model), schedule_(std::move(schedule)) {
  if (schedule_.steps() < 1) throw std::invalid_argument("RolloutEngine: the schedule has no steps");
  intervals_.resize(schedule_.steps());
  for (int t = 0; t < schedule_.steps(); ++t) intervals_[t] = static_cast<float>(schedule_.step(t).interval);
}

void RolloutEngine::propagate(const RolloutStart& start, RolloutBatch& batch) const {
  if (batch.steps() != steps())
    throw std::invalid_argument("RolloutEngine: batch has " + std::to_string(batch.steps()) + " steps, schedule " +
                                std::to_string(steps()));
  model_->propagate(start, schedule_, batch, batch.samples());
}

namespace {

/// FootprintCollisionChecker::path_bound over a column: min over s in [0, D] of
/// max(ca - s, cb - (D - s)), written to out (vectorised by Eigen across the samples).
template <class A, class B, class D, class Out>
void path_bound_column(const A& ca, const B& cb, const D& travel, Out out) {
  out = (0.5f * (ca - cb + travel)).max(0.0f).min(travel);  // s
  out = (ca - out).max(cb - (travel - out));
}

/// The smallest float f with double(f) - offset >= bound, so that for every float c (NaN
/// included) "double(c) - offset >= bound" is "c >= f" and "double(c) - offset < bound" is
/// "c < f": the double decisions of the scalar passes, made on float lanes. double(f) - offset
/// rounds monotonically in f, so the floats that reach the bound are those from f up. Empty when
/// the bound is not finite (the callers then take the scalar path).
[[maybe_unused]] std::optional<float> float_threshold(double offset, double bound) {
  if (!std::isfinite(bound) || !std::isfinite(offset)) return std::nullopt;
  const auto reaches = [&](float f) { return static_cast<double>(f) - offset >= bound; };
  constexpr float kInf = std::numeric_limits<float>::infinity();
  float f = static_cast<float>(bound + offset);
  for (int i = 0; i < 64 && !reaches(f); ++i) f = std::nextafter(f, kInf);
  for (int i = 0; i < 64 && reaches(std::nextafter(f, -kInf)); ++i) f = std::nextafter(f, -kInf);
  if (!reaches(f) || reaches(std::nextafter(f, -kInf))) return std::nullopt;
  return f;
}

}  // namespace

bool RolloutEngine::has_vector_lanes() {
#if defined(__AVX2__)
  return true;
#else
  return false;
#endif
}

// Column by column (step t over all samples at once): the centre lookups gathered for the whole
// column (DistanceField::clearances), the footprint points only for the live states that the
// whole-body circle cannot clear, the sweep bound vectorised, and a last scalar pass that applies
// it to the live samples (and bisects the rare sweeps that need it). Equal to checking one sample
// at a time with pose_clearance_cs / segment_clearance / swept_clearance up to float rounding
// (tests/planning/rollout_batch_test.cpp compares the two on random batches).
CollisionStatistics RolloutEngine::check_collisions(const FootprintCollisionChecker& checker, const DistanceField& field,
                                                    const RolloutStart& start, RolloutBatch& b) const {
  CollisionStatistics stats;
  const int n = b.samples();
  // The current pose exactly: a boundary check alone cannot see a point already inside the body.
  const PoseClearance at_start = checker.exact_pose_clearance(field, {start.x, start.y, start.yaw});
  stats.field_queries += at_start.queries;
  stats.start_clearance = at_start.body;
  const double required = checker.required_clearance(at_start.body);
  stats.required_clearance = required;
  const double radius = checker.circumscribed_radius();
  const float radius_f = static_cast<float>(radius);
  Eigen::ArrayXf& prev_centre = b.scratch_centre;
  Eigen::ArrayXf& prev_body = b.scratch_body;
  prev_centre.head(n).setConstant(static_cast<float>(at_start.centre));
  prev_body.head(n).setConstant(static_cast<float>(at_start.body));
  b.first_invalid.head(n).setConstant(-1);
  b.min_clearance.head(n).setConstant(std::numeric_limits<float>::max());
  b.valid_count_ = n;
  int alive = n;
  for (int t = 0; t < steps() && alive > 0; ++t) {
    const int k = schedule_.step(t).collision_points;
    // How far the centre moves and the heading turns over the step, for the whole column at once.
    auto tr = b.scratch_translation.head(n);
    auto rot = b.scratch_rotation.head(n);
    if (t == 0) {
      tr = ((b.x.col(0).head(n) - static_cast<float>(start.x)).square() +
            (b.y.col(0).head(n) - static_cast<float>(start.y)).square()).sqrt();
      rot = (b.yaw.col(0).head(n) - static_cast<float>(start.yaw)).abs();
    } else {
      tr = ((b.x.col(t).head(n) - b.x.col(t - 1).head(n)).square() + (b.y.col(t).head(n) - b.y.col(t - 1).head(n)).square()).sqrt();
      rot = (b.yaw.col(t).head(n) - b.yaw.col(t - 1).head(n)).abs();
    }
    // Centre clearances of the whole column (dead samples too: cheaper than compacting), then the
    // whole-body circle bound.
    auto centre = b.scratch_here_centre.head(n);
    auto body = b.scratch_here_body.head(n);
    field.clearances(&b.x(0, t), &b.y(0, t), n, centre.data());
    body = centre - radius_f;
    stats.field_queries += alive;
    stats.states_checked += alive;
    refine_column(checker, field, t, k, stats, b);
    // segment_clearance over the column: the larger of the points' and the circle's path bound.
    auto seg = b.scratch_segment.head(n);
    path_bound_column(prev_body.head(n), body, tr + radius_f * rot, seg);
    rot = seg;  // rot is read no more this step: it holds the points' bound
    path_bound_column(prev_centre.head(n), centre, tr, seg);
    seg = (seg - radius_f).max(rot);
    apply_column(checker, field, start, t, k, required, stats, b);
    alive = b.valid_count_;
  }
  return stats;
}

void RolloutEngine::refine_column(const FootprintCollisionChecker& checker, const DistanceField& field, int t, int k,
                                  CollisionStatistics& stats, RolloutBatch& b) const {
  const int n = b.samples();
  const double radius = checker.circumscribed_radius();
  const double exact = checker.config().exact_check_distance;
  const float* xs = &b.x(0, t);
  const float* ys = &b.y(0, t);
  const float* cs = &b.cos_yaw(0, t);
  const float* ss = &b.sin_yaw(0, t);
  const float* centre = b.scratch_here_centre.data();
  float* body = b.scratch_here_body.data();
  if (!vector_lanes_) {  // one state at a time: the reference the gathered path is tested against
    for (int s = 0; s < n; ++s) {
      if (b.first_invalid[s] >= 0) continue;
      PoseClearance here{centre[s], centre[s] - radius, 0};
      if (here.body >= exact) continue;
      checker.refine(field, xs[s], ys[s], cs[s], ss[s], k, here);
      body[s] = static_cast<float>(here.body);
      stats.field_queries += here.queries;
    }
    return;
  }
  // The live states whose circle cannot prove exact_check_distance, then their footprint points
  // in gathered blocks.
  int* need = b.scratch_index.data();
  int m = 0, s = 0;
#if defined(__AVX2__)
  // 8 samples a step: live (first_invalid < 0, its sign bit) and not cleared by the circle
  // (centre >= the float threshold of "centre - radius >= exact_check_distance" in double).
  if (const auto clear = float_threshold(radius, exact)) {
    const __m256 threshold = _mm256_set1_ps(*clear);
    for (; s + 8 <= n; s += 8) {
      const int live = _mm256_movemask_ps(_mm256_loadu_ps(reinterpret_cast<const float*>(&b.first_invalid[s])));
      const int cleared = _mm256_movemask_ps(_mm256_cmp_ps(_mm256_loadu_ps(centre + s), threshold, _CMP_GE_OQ));
      for (unsigned bits = static_cast<unsigned>(live & ~cleared); bits != 0; bits &= bits - 1)
        need[m++] = s + std::countr_zero(bits);
    }
  }
#endif
  for (; s < n; ++s)
    if (b.first_invalid[s] < 0 && !(centre[s] - radius >= exact)) need[m++] = s;
  checker.refine_many(field, xs, ys, cs, ss, centre, need, m, k, body, stats.field_queries);
}

bool RolloutEngine::apply_sample(const FootprintCollisionChecker& checker, const DistanceField& field,
                                 const RolloutStart& start, int s, int t, int k, double required,
                                 CollisionStatistics& stats, RolloutBatch& b) const {
  double seg = b.scratch_segment[s];
  const PoseClearance before{b.scratch_centre[s], b.scratch_body[s], 0};
  const PoseClearance here{b.scratch_here_centre[s], b.scratch_here_body[s], 0};
  if (seg < required && checker.config().sweep_subdivisions > 0 && before.body >= required && here.body >= required) {
    // Both states are clear but the sweep bound is not: look at the motion between them.
    const Pose2 pa = t == 0 ? Pose2{start.x, start.y, start.yaw} : Pose2{b.x(s, t - 1), b.y(s, t - 1), b.yaw(s, t - 1)};
    int queries = 0;
    seg = checker.swept_clearance(field, pa, before, {b.x(s, t), b.y(s, t), b.yaw(s, t)}, here, std::max(k, 4), required, queries);
    stats.field_queries += queries;
  }
  b.clearance(s, t) = static_cast<float>(seg);
  b.min_clearance[s] = std::min(b.min_clearance[s], static_cast<float>(seg));
  b.scratch_centre[s] = b.scratch_here_centre[s];
  b.scratch_body[s] = b.scratch_here_body[s];
  if (seg < required) {
    b.first_invalid[s] = t;
    return true;
  }
  return false;
}

void RolloutEngine::apply_column(const FootprintCollisionChecker& checker, const DistanceField& field,
                                 const RolloutStart& start, int t, int k, double required, CollisionStatistics& stats,
                                 RolloutBatch& b) const {
  const int n = b.samples();
  int alive = b.valid_count_;
  int s = 0;
#if defined(__AVX2__)
  // 8 samples a step for the live samples that need no bisection: the sweep bound is stored and
  // decides as in apply_sample (float lanes against the float threshold of `required`); the
  // samples to bisect go through apply_sample one by one.
  if (const auto req = float_threshold(0.0, required); req && vector_lanes_) {
    const __m256 threshold = _mm256_set1_ps(*req);
    const bool bisect = checker.config().sweep_subdivisions > 0;
    float* clear = &b.clearance(0, t);
    for (; s + 8 <= n; s += 8) {
      const __m256i fi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(&b.first_invalid[s]));
      const __m256 live = _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_setzero_si256(), fi));
      if (_mm256_movemask_ps(live) == 0) continue;
      const __m256 seg = _mm256_loadu_ps(&b.scratch_segment[s]);
      const __m256 here_body = _mm256_loadu_ps(&b.scratch_here_body[s]);
      const __m256 short_of = _mm256_cmp_ps(seg, threshold, _CMP_LT_OQ);
      __m256 to_bisect = _mm256_setzero_ps();
      if (bisect)
        to_bisect = _mm256_and_ps(_mm256_and_ps(live, short_of),
                                  _mm256_and_ps(_mm256_cmp_ps(_mm256_loadu_ps(&b.scratch_body[s]), threshold, _CMP_GE_OQ),
                                                _mm256_cmp_ps(here_body, threshold, _CMP_GE_OQ)));
      const __m256 plain = _mm256_andnot_ps(to_bisect, live);
      const auto put = [&](float* at, __m256 value) { _mm256_storeu_ps(at, _mm256_blendv_ps(_mm256_loadu_ps(at), value, plain)); };
      put(clear + s, seg);
      put(&b.min_clearance[s], _mm256_min_ps(seg, _mm256_loadu_ps(&b.min_clearance[s])));  // (seg < m) ? seg : m
      put(&b.scratch_centre[s], _mm256_loadu_ps(&b.scratch_here_centre[s]));
      put(&b.scratch_body[s], here_body);
      const __m256 dies = _mm256_and_ps(plain, short_of);
      const __m256i now = _mm256_blendv_epi8(fi, _mm256_set1_epi32(t), _mm256_castps_si256(dies));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(&b.first_invalid[s]), now);
      alive -= std::popcount(static_cast<unsigned>(_mm256_movemask_ps(dies)));
      for (unsigned m = static_cast<unsigned>(_mm256_movemask_ps(to_bisect)); m != 0; m &= m - 1)
        alive -= apply_sample(checker, field, start, s + std::countr_zero(m), t, k, required, stats, b);
    }
  }
#endif
  for (; s < n; ++s)
    if (b.first_invalid[s] < 0) alive -= apply_sample(checker, field, start, s, t, k, required, stats, b);
  b.valid_count_ = alive;
}

namespace {
// A point's excess over the half-length and half-width in the body frame (positive: outside that
// pair of sides). One compiled instance for clearance() and comes_closer_than() (noipa: never
// inlined or cloned), so both see the same bits whatever the compiler contracts into FMAs; the
// start's clearance and a state's must compare exactly when the state is the start.
[[gnu::noipa]] void body_frame_excess(Vec2 p, double x, double y, double c, double s, double hl, double hw, double& ex,
                                      double& ey) {
  const double dx = p.x - x, dy = p.y - y;
  ex = std::abs(c * dx + s * dy) - hl;
  ey = std::abs(-s * dx + c * dy) - hw;
}
}  // namespace

double CostmapEscapeDepth::clearance(double x, double y, double c, double s) const {
  const double hl = footprint.half_length(), hw = footprint.half_width();
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < count; ++i) {
    double ex, ey;
    body_frame_excess(points[i], x, y, c, s, hl, hw, ex, ey);
    const double d = (ex > 0.0 || ey > 0.0) ? std::hypot(std::max(ex, 0.0), std::max(ey, 0.0)) : std::max(ex, ey);
    best = std::min(best, d);
  }
  return best;
}

bool CostmapEscapeDepth::comes_closer_than(double x, double y, double c, double s, double limit) const {
  // The minimum is below `limit` exactly when one point's distance is. Outside the body a point's
  // distance is hypot(mx, my) >= 0, so it can only come closer than a positive limit, and one whose
  // squared distance exceeds limit^2 by more than the roundings of the square and of hypot (well
  // under 1e-12 relative) is farther for hypot too: those skip the library call.
  const double hl = footprint.half_length(), hw = footprint.half_width();
  const double far2 = limit > 0.0 ? limit * limit * (1.0 + 1e-12) : 0.0;
  // A point beyond the circumscribed circle by more than the limit is farther than the limit from
  // the rectangle too; the 1e-9 m keeps that true of the computed distances (errors ~1e-15 m).
  const double ring = footprint.circumscribed_radius() + std::max(limit, 0.0) + 1e-9;
  const double ring2 = std::isfinite(ring) ? ring * ring : std::numeric_limits<double>::infinity();
  for (int i = 0; i < count; ++i) {
    const double px = points[i].x - x, py = points[i].y - y;
    if (px * px + py * py > ring2) continue;
    double ex, ey;
    body_frame_excess(points[i], x, y, c, s, hl, hw, ex, ey);
    if (ex > 0.0 || ey > 0.0) {
      if (limit <= 0.0) continue;
      const double mx = std::max(ex, 0.0), my = std::max(ey, 0.0);
      if (mx * mx + my * my > far2) continue;
      if (std::hypot(mx, my) < limit) return true;
    } else if (std::max(ex, ey) < limit) {
      return true;
    }
  }
  return false;
}

CollisionStatistics RolloutEngine::check_costmap(const RollingCostmap& costmap, const FootprintCollisionChecker& checker,
                                                 std::uint8_t point_cost_threshold, const RolloutStart& start,
                                                 RolloutBatch& b, double escape_time,
                                                 const CostmapEscapeDepth* depth) const {
  CollisionStatistics stats;
  const int n = b.samples();
  const auto& pts = checker.points();
  // No footprint point can lie on a cell of point_cost_threshold or more while the centre's cell is
  // farther than this from every obstacle point (the points are within the circumscribed radius of
  // the centre, the centre within half a diagonal of its cell's, plus a cell for the transform's
  // overestimate): those states need the centre lookup alone. Exact; usable only where the
  // costmap still holds distances (within its inflation radius).
  const double skip_distance = checker.circumscribed_radius() + costmap.cost_reach(point_cost_threshold) +
                               (0.5 * std::sqrt(2.0) + 1.0) * costmap.config().resolution;
  const float skip_distance2 = skip_distance < costmap.config().inflation_radius
                                   ? static_cast<float>(skip_distance * skip_distance)
                                   : std::numeric_limits<float>::infinity();
  const auto hits = [&](double x, double y, double c, double sn, int k, int& queries) {
    const RollingCostmap::Cell centre = costmap.cell_at({x, y});
    bool hit = centre.cost >= RollingCostmap::kInscribed;  // as in_collision()
    queries = 1;
    if (k > 0 && !hit && centre.obstacle_distance2 > skip_distance2) return false;
    for (int i = 0; i < k && !hit; ++i) {
      const Vec2 p = pts[static_cast<std::size_t>(i)];
      hit = costmap.cost({x + c * p.x - sn * p.y, y + sn * p.x + c * p.y}) >= point_cost_threshold;
      ++queries;
    }
    return hit;
  };
  // A robot that already stands in a colliding cell (pushed there, or a new return next to it) may
  // drive out: hits are ignored until a sample's first clear state, as long as that comes within
  // escape_time and the centre never enters a lethal (obstacle) cell, which would be driving
  // through the obstacle rather than out of its inflation; with `depth`, no forgiven state comes
  // closer to the scan points than the start (a longer window must not let a turn swing a corner
  // in, or a creep along the wall end in contact).
  int queries = 0;
  const int k0 = std::min<int>(schedule_.step(0).collision_points, static_cast<int>(pts.size()));
  const bool start_hit = hits(start.x, start.y, std::cos(start.yaw), std::sin(start.yaw), k0, queries);
  stats.field_queries += queries;
  stats.start_clearance = start_hit ? 0.0 : 1.0;
  auto escaping = b.scratch_body.head(n);
  escaping.setConstant(start_hit ? 1.0f : 0.0f);
  b.first_invalid.head(n).setConstant(-1);
  b.min_clearance.head(n).setConstant(1.0f);
  int alive = n;
  for (int t = 0; t < steps() && alive > 0; ++t) {
    const int k = std::min<int>(schedule_.step(t).collision_points, static_cast<int>(pts.size()));
    for (int s = 0; s < n; ++s) {
      if (b.first_invalid[s] >= 0) continue;
      const bool hit = hits(b.x(s, t), b.y(s, t), b.cos_yaw(s, t), b.sin_yaw(s, t), k, queries);
      stats.field_queries += queries;
      ++stats.states_checked;
      b.clearance(s, t) = hit ? 0.0f : 1.0f;
      if (!hit) {
        escaping[s] = 0.0f;
      } else if (escaping[s] == 0.0f || schedule_.step(t).end_time() > escape_time ||
                 costmap.cost({b.x(s, t), b.y(s, t)}) >= RollingCostmap::kLethal ||
                 (depth != nullptr && depth->comes_closer_than(b.x(s, t), b.y(s, t), b.cos_yaw(s, t), b.sin_yaw(s, t),
                                                               depth->start_clearance - depth->tolerance))) {
        b.first_invalid[s] = t;
        b.min_clearance[s] = 0.0f;
        --alive;
      }
    }
  }
  b.valid_count_ = alive;
  return stats;
}

}  // namespace ddpnav
