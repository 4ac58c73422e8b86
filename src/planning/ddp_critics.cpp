#include "planning/ddp_critics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#define DDPNAV_CRITIC_LANES 1
#endif

namespace ddpnav {

void DdpCritic::score4(const DdpCriticContext& c, const int* s, const int* end, double* out) const {
  for (int k = 0; k < 4; ++k) out[k] = score(c, s[k], end[k]);
}

#if defined(DDPNAV_CRITIC_LANES)
namespace {
/// Four samples' values of one batch array at step t, as doubles (the conversion is exact).
template <typename Get>
inline __m256d four(const int* s, int t, Get get) {
  return _mm256_setr_pd(get(s[0], t), get(s[1], t), get(s[2], t), get(s[3], t));
}
/// Lanes k with lo[k] <= t < hi[k] (all bits set) as a blendv mask.
inline __m256d in_range(__m256i lo, __m256i hi, int t) {
  const __m256i tt = _mm256_set1_epi64x(t);
  const __m256i inside = _mm256_andnot_si256(_mm256_cmpgt_epi64(lo, tt), _mm256_cmpgt_epi64(hi, tt));
  return _mm256_castsi256_pd(inside);
}
inline __m256i four_ints(const int* v) { return _mm256_setr_epi64x(v[0], v[1], v[2], v[3]); }
}  // namespace
#endif

double ClosestApproachCritic::score(const DdpCriticContext& c, int s, int end) const {
  const RolloutBatch& b = *c.batch;
  double best = std::numeric_limits<double>::max();
  for (int t = 0; t < end; ++t) {
    const double dx = c.goal.x - b.x(s, t), dy = c.goal.y - b.y(s, t);
    best = std::min(best, dx * dx + dy * dy);
  }
  return std::sqrt(best);
}

double ObstacleProximityCritic::score(const DdpCriticContext& c, int s, int end) const {
  const RolloutBatch& b = *c.batch;
  const double inv_influence = 1.0 / c.costs.obstacle_influence;
  const double truncated_step_cost = c.costs.truncated_step_cost * (1.0 / c.costs.obstacle_floor - inv_influence);
  double cost = truncated_step_cost * (b.steps() - end);
  for (int t = 0; t < end; ++t) {
    const double clearance = std::max(static_cast<double>(b.clearance(s, t)), c.costs.obstacle_floor);
    if (clearance < c.costs.obstacle_influence) cost += 1.0 / clearance - inv_influence;
  }
  return cost;
}

// Each lane as score(): dx dx + (dy dy) with the FMA GCC forms there, the running minimum as its
// minsd (d < best ? d : best); steps past a lane's end are masked out.
void ClosestApproachCritic::score4(const DdpCriticContext& c, const int* s, const int* end, double* out) const {
#if defined(DDPNAV_CRITIC_LANES)
  const RolloutBatch& b = *c.batch;
  const __m256d gx = _mm256_set1_pd(c.goal.x), gy = _mm256_set1_pd(c.goal.y);
  const __m256i zero = _mm256_setzero_si256(), ends = four_ints(end);
  __m256d best = _mm256_set1_pd(std::numeric_limits<double>::max());
  const int last = std::max({end[0], end[1], end[2], end[3]});
  for (int t = 0; t < last; ++t) {
    const __m256d dx = _mm256_sub_pd(gx, four(s, t, [&](int i, int j) { return static_cast<double>(b.x(i, j)); }));
    const __m256d dy = _mm256_sub_pd(gy, four(s, t, [&](int i, int j) { return static_cast<double>(b.y(i, j)); }));
    const __m256d d2 = _mm256_fmadd_pd(dx, dx, _mm256_mul_pd(dy, dy));
    best = _mm256_blendv_pd(best, _mm256_min_pd(d2, best), in_range(zero, ends, t));
  }
  _mm256_storeu_pd(out, _mm256_sqrt_pd(best));
#else
  DdpCritic::score4(c, s, end, out);
#endif
}

// Each lane does score()'s operations in its order (max(floor, c) as its maxsd, the compare, the
// division and subtraction unfused as there); steps past a lane's end are masked out.
void ObstacleProximityCritic::score4(const DdpCriticContext& c, const int* s, const int* end, double* out) const {
#if defined(DDPNAV_CRITIC_LANES)
  const RolloutBatch& b = *c.batch;
  const double inv_influence = 1.0 / c.costs.obstacle_influence;
  const double truncated_step_cost = c.costs.truncated_step_cost * (1.0 / c.costs.obstacle_floor - inv_influence);
  __m256d cost = _mm256_setr_pd(truncated_step_cost * (b.steps() - end[0]), truncated_step_cost * (b.steps() - end[1]),
                                truncated_step_cost * (b.steps() - end[2]), truncated_step_cost * (b.steps() - end[3]));
  const __m256d floor = _mm256_set1_pd(c.costs.obstacle_floor), influence = _mm256_set1_pd(c.costs.obstacle_influence);
  const __m256d inv = _mm256_set1_pd(inv_influence), one = _mm256_set1_pd(1.0);
  const __m256i zero = _mm256_setzero_si256(), ends = four_ints(end);
  const int last = std::max({end[0], end[1], end[2], end[3]});
  for (int t = 0; t < last; ++t) {
    const __m256d raw = four(s, t, [&](int i, int j) { return static_cast<double>(b.clearance(i, j)); });
    const __m256d clearance = _mm256_max_pd(floor, raw);
    const __m256d counts = _mm256_and_pd(in_range(zero, ends, t), _mm256_cmp_pd(clearance, influence, _CMP_LT_OQ));
    cost = _mm256_blendv_pd(cost, _mm256_add_pd(cost, _mm256_sub_pd(_mm256_div_pd(one, clearance), inv)), counts);
  }
  _mm256_storeu_pd(out, cost);
#else
  DdpCritic::score4(c, s, end, out);
#endif
}

double PathDistanceCritic::score(const DdpCriticContext& c, int s, int /*end*/) const {
  if (!c.path_valid) return 0.0;
  const DdpPathMeasure& m = c.path[s];
  if (m.count == 0) return 0.0;
  double sum = 0.0;
  for (int i = 0; i < m.count; ++i) sum += m.distance[static_cast<std::size_t>(i)];
  return sum / m.count;
}

double PathProgressCritic::score(const DdpCriticContext& c, int s, int /*end*/) const {
  if (!c.path_valid || c.path[s].count == 0) return 0.0;
  return -c.path[s].end_arc;
}

double CommandChangeCritic::score(const DdpCriticContext& c, int s, int /*end*/) const {
  const double dv = (c.nominal_v[s] - c.previous_command.linear) / c.linear_scale;
  const double dw = (c.nominal_w[s] - c.previous_command.angular) / c.angular_scale;
  return dv * dv + dw * dw;
}

double GoalHeadingCritic::score(const DdpCriticContext& c, int s, int end) const {
  const RolloutBatch& b = *c.batch;
  const double skip2 = c.costs.heading_min_distance * c.costs.heading_min_distance;
  const int begin = std::min(c.heading_begin, end - 1);
  double sum = 0.0;
  for (int t = begin; t < end; ++t) {
    const double dx = c.goal.x - b.x(s, t), dy = c.goal.y - b.y(s, t);
    const double d2 = dx * dx + dy * dy;
    if (d2 < skip2) continue;
    const double d = std::sqrt(d2);
    sum += 0.5 * (1.0 - (b.cos_yaw(s, t) * dx + b.sin_yaw(s, t) * dy) / d);
  }
  return sum / std::max(1, end - begin);
}

// Each lane as score(): dx dx + (dy dy) and cos dx + (sin dy) with the FMAs GCC forms there, the
// skip test as d2 < skip2 (a NaN is not skipped), the sum as 0.5 (1 - q) + sum fused.
void GoalHeadingCritic::score4(const DdpCriticContext& c, const int* s, const int* end, double* out) const {
#if defined(DDPNAV_CRITIC_LANES)
  const RolloutBatch& b = *c.batch;
  const double skip2 = c.costs.heading_min_distance * c.costs.heading_min_distance;
  int begin[4];
  for (int k = 0; k < 4; ++k) begin[k] = std::min(c.heading_begin, end[k] - 1);
  const __m256i first = four_ints(begin), ends = four_ints(end);
  const __m256d gx = _mm256_set1_pd(c.goal.x), gy = _mm256_set1_pd(c.goal.y), skip = _mm256_set1_pd(skip2);
  const __m256d one = _mm256_set1_pd(1.0), half = _mm256_set1_pd(0.5);
  __m256d sum = _mm256_setzero_pd();
  const int t0 = std::min({begin[0], begin[1], begin[2], begin[3]});
  const int t1 = std::max({end[0], end[1], end[2], end[3]});
  for (int t = std::max(t0, 0); t < t1; ++t) {
    const __m256d dx = _mm256_sub_pd(gx, four(s, t, [&](int i, int j) { return static_cast<double>(b.x(i, j)); }));
    const __m256d dy = _mm256_sub_pd(gy, four(s, t, [&](int i, int j) { return static_cast<double>(b.y(i, j)); }));
    const __m256d d2 = _mm256_fmadd_pd(dx, dx, _mm256_mul_pd(dy, dy));
    const __m256d counts = _mm256_andnot_pd(_mm256_cmp_pd(d2, skip, _CMP_LT_OQ), in_range(first, ends, t));
    const __m256d cs = four(s, t, [&](int i, int j) { return static_cast<double>(b.cos_yaw(i, j)); });
    const __m256d sn = four(s, t, [&](int i, int j) { return static_cast<double>(b.sin_yaw(i, j)); });
    const __m256d q = _mm256_div_pd(_mm256_fmadd_pd(dx, cs, _mm256_mul_pd(sn, dy)), _mm256_sqrt_pd(d2));
    sum = _mm256_blendv_pd(sum, _mm256_fmadd_pd(_mm256_sub_pd(one, q), half, sum), counts);
  }
  alignas(32) double total[4];
  _mm256_store_pd(total, sum);
  for (int k = 0; k < 4; ++k) out[k] = total[k] / std::max(1, end[k] - begin[k]);
#else
  DdpCritic::score4(c, s, end, out);
#endif
}

double AngularEffortCritic::score(const DdpCriticContext& c, int s, int end) const {
  const RolloutBatch& b = *c.batch;
  double sum = 0.0;
  for (int t = 0; t < end; ++t) sum += std::abs(b.w(s, t)) * c.intervals[t];
  return sum / c.horizon;
}

// Each lane as score(): |w| interval + sum fused; steps past a lane's end are masked out.
void AngularEffortCritic::score4(const DdpCriticContext& c, const int* s, const int* end, double* out) const {
#if defined(DDPNAV_CRITIC_LANES)
  const RolloutBatch& b = *c.batch;
  const __m256i zero = _mm256_setzero_si256(), ends = four_ints(end);
  __m256d sum = _mm256_setzero_pd();
  const int last = std::max({end[0], end[1], end[2], end[3]});
  for (int t = 0; t < last; ++t) {
    const __m256d w = four(s, t, [&](int i, int j) { return static_cast<double>(std::abs(b.w(i, j))); });
    sum = _mm256_blendv_pd(sum, _mm256_fmadd_pd(w, _mm256_set1_pd(c.intervals[t]), sum), in_range(zero, ends, t));
  }
  _mm256_storeu_pd(out, _mm256_div_pd(sum, _mm256_set1_pd(c.horizon)));
#else
  DdpCritic::score4(c, s, end, out);
#endif
}

double travelled_length(const RolloutBatch& b, const double* intervals, int s, int end) {
  double length = 0.0;
  for (int t = 0; t < end; ++t) length += std::abs(b.v(s, t)) * intervals[t];
  return length;
}

bool DdpCostFunction::has_vector_lanes() {
#if defined(DDPNAV_CRITIC_LANES)
  return true;
#else
  return false;
#endif
}

void DdpCostFunction::score4(const DdpCriticContext& c, const int* s, const int* end) {
  for (int i = 0; i < size(); ++i) {
    double out[4];
    critics_[static_cast<std::size_t>(i)]->score4(c, s, end, out);
    for (int k = 0; k < 4; ++k) raw_[static_cast<std::size_t>(s[k])][static_cast<std::size_t>(i)] = out[k];
  }
}

DdpCostFunction::DdpCostFunction(int capacity) {
  if (capacity < 1) throw std::invalid_argument("DdpCostFunction: capacity must be >= 1");
  // DdpCostTerm order: the order of the weights, the normalisation floors and the diagnostics.
  critics_.push_back(std::make_unique<ClosestApproachCritic>());
  critics_.push_back(std::make_unique<ObstacleProximityCritic>());
  critics_.push_back(std::make_unique<PathDistanceCritic>());
  critics_.push_back(std::make_unique<PathProgressCritic>());
  critics_.push_back(std::make_unique<CommandChangeCritic>());
  critics_.push_back(std::make_unique<GoalHeadingCritic>());
  critics_.push_back(std::make_unique<AngularEffortCritic>());
  for (int i = 0; i < size(); ++i)
    if (static_cast<int>(critic(i).term()) != i) throw std::logic_error("DdpCostFunction: critics out of term order");
  raw_.assign(static_cast<std::size_t>(capacity), DdpCostVector{});
  total_.assign(static_cast<std::size_t>(capacity), 0.0);
}

void DdpCostFunction::score(const DdpCriticContext& c, int s, int end) {
  DdpCostVector& raw = raw_[static_cast<std::size_t>(s)];
  for (int i = 0; i < size(); ++i) raw[static_cast<std::size_t>(i)] = critics_[static_cast<std::size_t>(i)]->score(c, s, end);
}

void DdpCostFunction::normalise(const std::vector<int>& samples, const DdpCostVector& weights,
                                const DdpCostVector& range_floor) {
  DdpCostVector hi;
  lo_.fill(std::numeric_limits<double>::max());
  hi.fill(std::numeric_limits<double>::lowest());
  for (int s : samples)
    for (std::size_t i = 0; i < lo_.size(); ++i) {
      lo_[i] = std::min(lo_[i], raw_[static_cast<std::size_t>(s)][i]);
      hi[i] = std::max(hi[i], raw_[static_cast<std::size_t>(s)][i]);
    }
  weight_ = weights;
  for (std::size_t i = 0; i < lo_.size(); ++i) range_[i] = std::max(hi[i] - lo_[i], range_floor[i]);
  for (int s : samples) {
    double j = 0.0;
    for (int i = 0; i < size(); ++i) j += term(s, i);
    total_[static_cast<std::size_t>(s)] = j;
  }
}

double DdpCostFunction::term(int s, int i) const {
  const auto k = static_cast<std::size_t>(i);
  return range_[k] > 0.0 ? weight_[k] * (raw_[static_cast<std::size_t>(s)][k] - lo_[k]) / range_[k] : 0.0;
}

}  // namespace ddpnav
