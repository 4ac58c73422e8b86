#include "planning/path_projection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#define DDPNAV_PATH_PROJECTION_LANES 1
#endif

namespace ddpnav {

PathProjection project_on_points(const Vec2* path, std::size_t n, double spacing, Vec2 p) {
  std::size_t best_i = 0;
  double best = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < n; ++i) {
    const double d = (path[i] - p).squared_norm();
    if (d < best) {
      best = d;
      best_i = i;
    }
  }
  PathProjection r{std::sqrt(best), static_cast<double>(best_i) * spacing};
  // Refine on the neighbouring segments so that progress is not quantised to the spacing.
  for (int side = -1; side <= 1; side += 2) {
    const long j = static_cast<long>(best_i) + side;
    if (j < 0 || j >= static_cast<long>(n)) continue;
    const std::size_t lo = std::min(best_i, static_cast<std::size_t>(j));
    const Vec2 a = path[lo], b = path[lo + 1];
    const Vec2 q = closest_point_on_segment(p, a, b);
    const double d = distance(p, q);
    if (d < r.distance) {
      r.distance = d;
      r.arc = static_cast<double>(lo) * spacing + distance(a, q);
    }
  }
  return r;
}

bool has_vector_path_projection() {
#if defined(DDPNAV_PATH_PROJECTION_LANES)
  return true;
#else
  return false;
#endif
}

#if defined(DDPNAV_PATH_PROJECTION_LANES)
namespace {
/// a * b rounded on its own: GCC contracts an intrinsic product and a following addition into one
/// FMA (-ffp-contract=fast), where closest_point_on_segment's compiled a + ab t is not fused.
inline __m256d unfused_mul(__m256d a, __m256d b) {
  __m256d r = _mm256_mul_pd(a, b);
  asm("" : "+x"(r));
  return r;
}
/// (x - qx)^2 + (y - qy)^2 as GCC compiles squared_norm(): the x product fused, the y one not.
inline __m256d squared_distance(__m256d x, __m256d y, __m256d qx, __m256d qy) {
  const __m256d dx = _mm256_sub_pd(x, qx), dy = _mm256_sub_pd(y, qy);
  return _mm256_fmadd_pd(dx, dx, _mm256_mul_pd(dy, dy));
}

struct Lanes {
  __m256d best, index;
};

/// The nearest point per lane: two running minima (even and odd points) shorten the dependency
/// chain, then the lower distance wins and, between equal ones, the lower index, which is the
/// scalar loop's first-of-equals.
Lanes nearest_in_lanes(const Vec2* path, std::size_t n, __m256d px, __m256d py) {
  const __m256d max = _mm256_set1_pd(std::numeric_limits<double>::max());
  Lanes e{max, _mm256_setzero_pd()}, o{max, _mm256_setzero_pd()};
  const auto offer = [&](Lanes& l, std::size_t i) {
    const __m256d d = squared_distance(_mm256_set1_pd(path[i].x), _mm256_set1_pd(path[i].y), px, py);
    const __m256d closer = _mm256_cmp_pd(d, l.best, _CMP_LT_OQ);  // false for NaN, as d < best
    l.best = _mm256_min_pd(d, l.best);                             // d < best ? d : best
    l.index = _mm256_blendv_pd(l.index, _mm256_set1_pd(static_cast<double>(i)), closer);
  };
  std::size_t i = 0;
  for (; i + 2 <= n; i += 2) {
    offer(e, i);
    offer(o, i + 1);
  }
  if (i < n) offer(e, i);
  const __m256d odd_wins = _mm256_or_pd(_mm256_cmp_pd(o.best, e.best, _CMP_LT_OQ),
                                        _mm256_and_pd(_mm256_cmp_pd(o.best, e.best, _CMP_EQ_OQ),
                                                      _mm256_cmp_pd(o.index, e.index, _CMP_LT_OQ)));
  return {_mm256_blendv_pd(e.best, o.best, odd_wins), _mm256_blendv_pd(e.index, o.index, odd_wins)};
}

/// One side's refinement (the segment from point lo to lo + 1) in every lane where `valid`.
void refine_in_lanes(const Vec2* path, const long lo[4], __m256d valid, double spacing, __m256d px, __m256d py,
                     __m256d& dist, __m256d& arc) {
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
  const Vec2 *a0 = path + lo[0], *a1 = path + lo[1], *a2 = path + lo[2], *a3 = path + lo[3];
  const __m256d ax = _mm256_setr_pd(a0[0].x, a1[0].x, a2[0].x, a3[0].x);
  const __m256d ay = _mm256_setr_pd(a0[0].y, a1[0].y, a2[0].y, a3[0].y);
  const __m256d abx = _mm256_sub_pd(_mm256_setr_pd(a0[1].x, a1[1].x, a2[1].x, a3[1].x), ax);
  const __m256d aby = _mm256_sub_pd(_mm256_setr_pd(a0[1].y, a1[1].y, a2[1].y, a3[1].y), ay);
  // closest_point_on_segment: t = (p - a).(b - a) / |b - a|^2 clamped to [0, 1] (a NaN t stays);
  // a itself where |b - a|^2 <= 0.
  const __m256d len2 = _mm256_fmadd_pd(abx, abx, _mm256_mul_pd(aby, aby));
  const __m256d dot = _mm256_fmadd_pd(_mm256_sub_pd(px, ax), abx, _mm256_mul_pd(_mm256_sub_pd(py, ay), aby));
  __m256d t = _mm256_div_pd(dot, len2);
  t = _mm256_blendv_pd(t, zero, _mm256_cmp_pd(t, zero, _CMP_LT_OQ));
  t = _mm256_blendv_pd(t, one, _mm256_cmp_pd(one, t, _CMP_LT_OQ));
  const __m256d degenerate = _mm256_cmp_pd(len2, zero, _CMP_LE_OQ);
  const __m256d qx = _mm256_blendv_pd(_mm256_add_pd(ax, unfused_mul(abx, t)), ax, degenerate);
  const __m256d qy = _mm256_blendv_pd(_mm256_add_pd(ay, unfused_mul(aby, t)), ay, degenerate);
  const __m256d d = _mm256_sqrt_pd(squared_distance(px, py, qx, qy));
  const __m256d closer = _mm256_and_pd(valid, _mm256_cmp_pd(d, dist, _CMP_LT_OQ));
  const __m256d lo_d = _mm256_setr_pd(static_cast<double>(lo[0]), static_cast<double>(lo[1]),
                                      static_cast<double>(lo[2]), static_cast<double>(lo[3]));
  // lo * spacing + |a - q|, the FMA GCC forms there.
  const __m256d a_to_q = _mm256_sqrt_pd(squared_distance(ax, ay, qx, qy));
  dist = _mm256_blendv_pd(dist, d, closer);
  arc = _mm256_blendv_pd(arc, _mm256_fmadd_pd(lo_d, _mm256_set1_pd(spacing), a_to_q), closer);
}
}  // namespace
#endif

void project_on_points4(const Vec2* path, std::size_t n, double spacing, const Vec2 p[4], PathProjection out[4]) {
#if defined(DDPNAV_PATH_PROJECTION_LANES)
  const __m256d px = _mm256_setr_pd(p[0].x, p[1].x, p[2].x, p[3].x);
  const __m256d py = _mm256_setr_pd(p[0].y, p[1].y, p[2].y, p[3].y);
  const Lanes nearest = nearest_in_lanes(path, n, px, py);
  __m256d dist = _mm256_sqrt_pd(nearest.best);
  __m256d arc = _mm256_mul_pd(nearest.index, _mm256_set1_pd(spacing));
  if (n >= 2) {
    alignas(32) double index[4];
    _mm256_store_pd(index, nearest.index);
    for (int side = -1; side <= 1; side += 2) {
      long lo[4];
      alignas(32) double valid[4];
      for (int k = 0; k < 4; ++k) {
        const long i = static_cast<long>(index[k]), j = i + side;
        const bool ok = j >= 0 && j < static_cast<long>(n);
        lo[k] = ok ? std::min(i, j) : 0;  // an unused lane reads the first segment
        valid[k] = ok ? -1.0 : 0.0;       // sign bit set: blendv's mask
      }
      refine_in_lanes(path, lo, _mm256_load_pd(valid), spacing, px, py, dist, arc);
    }
  }
  alignas(32) double d[4], s[4];
  _mm256_store_pd(d, dist);
  _mm256_store_pd(s, arc);
  for (int k = 0; k < 4; ++k) out[k] = {d[k], s[k]};
#else
  for (int k = 0; k < 4; ++k) out[k] = project_on_points(path, n, spacing, p[k]);
#endif
}

}  // namespace ddpnav
