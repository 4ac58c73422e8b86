#include "perception/distance_field.hpp"

#include <algorithm>
#include <cmath>
#if defined(__AVX2__)
#include <immintrin.h>
#endif
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "perception/feature_transform.hpp"

namespace ddpnav {
namespace {
// Cells around each point that it competes for (see seed_feature_block): with 2, the nearest point
// is found for all but ~7 % of cell centres near cylinder faces, and those are off by < 3 mm.
constexpr int kSeedRadius = 2;
// The block's reach in metres that radius gives at 0.05 m cells: coarser cells (the far layer's
// 0.1 m) need fewer of them to cover a cylinder face, so their radius is this reach in cells (at
// least 1). At 0.05 m and finer the radius stays kSeedRadius.
constexpr double kSeedReach = 0.1;
int seed_radius(double resolution) {
  return std::clamp(static_cast<int>(std::lround(kSeedReach / resolution)), 1, kSeedRadius);
}
// Two layers only when their cells are at most this share of one layer's: each layer seeds every
// point and has fixed costs, so a window barely larger than the near part (the 1 s planners' 2.7 m
// at 2 m/s against 2 m: 80 % of the cells) builds faster in one layer.
constexpr double kTwoLayerCellShare = 0.6;
double cells_a_side(double half_extent, double resolution) { return std::ceil(2.0 * half_extent / resolution - 1e-9); }
// Propagation chains toward a cell run through cells no farther from the feature than the cell
// itself, give or take the seed block: a tile reach of max_distance plus this many cells loses
// nothing within max_distance.
constexpr double kReachSlackCells = 3.0;
// A cell without a feature: the float lookups' distance to it is infinite, so they return the cap.
constexpr detail::LocalFeature kNoFeature{std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity()};
}  // namespace

const ParamTable<DistanceFieldConfig>& distance_field_params() {
  using C = DistanceFieldConfig;
  static const ParamTable<C> table = {
      {"resolution", &C::resolution, 0.005, 1.0},
      {"half_extent", &C::half_extent, 0.5, 50.0},
      {"max_distance", &C::max_distance, 0.05, 50.0},
      // Optional: points reserved up front (a Jackal scan has 720); more still fit, with an allocation.
      {"point_capacity", &C::point_capacity, 16, 1 << 20, {}, {}, true, 4096},
      // Optional: 0 (or >= half_extent) keeps one layer of `resolution` cells.
      {"near_half_extent", &C::near_half_extent, 0.0, 50.0, {}, {}, true, 0.0},
      {"far_resolution", &C::far_resolution, 0.005, 1.0, {}, {}, true, 0.1},
      // Optional: 0 rebuilds on every update().
      {"reuse_tolerance", &C::reuse_tolerance, 0.0, 1.0, {}, {}, true, 0.0},
      {"reuse_after", &C::reuse_after, 0, 1000000, {}, {}, true, 0},
  };
  return table;
}

DistanceFieldConfig DistanceFieldConfig::from_config(const ConfigNode& section) {
  return read_params(section, distance_field_params());
}

DistanceField::DistanceField(const DistanceFieldConfig& config) : config_(config) {
  if (!(config.resolution > 0.0) || !std::isfinite(config.resolution) || !(config.half_extent >= config.resolution) ||
      !std::isfinite(config.half_extent) || !(config.max_distance > 0.0) || !std::isfinite(config.max_distance))
    throw std::invalid_argument("DistanceField: need finite resolution > 0, half_extent >= resolution, max_distance > 0");
  // Two layers when the near part is smaller than the window: this field's own cells cover the
  // near part, a one-layer field of far_resolution cells the whole window.
  double layer_half = config.half_extent;
  const auto share = [&] {
    const double one = cells_a_side(config.half_extent, config.resolution), near = cells_a_side(config.near_half_extent, config.resolution),
                 far = cells_a_side(config.half_extent, config.far_resolution);
    return (near * near + far * far) / (one * one);
  };
  if (config.near_half_extent > 0.0 && config.near_half_extent < config.half_extent && share() <= kTwoLayerCellShare) {
    if (!(config.far_resolution >= config.resolution) || !std::isfinite(config.far_resolution) ||
        !(config.near_half_extent >= config.resolution) || !(config.half_extent >= config.far_resolution))
      throw std::invalid_argument("DistanceField: two layers need far_resolution >= resolution, near_half_extent >= resolution and half_extent >= far_resolution");
    layer_half = config.near_half_extent;
    DistanceFieldConfig far = config;
    far.resolution = config.far_resolution;
    far.near_half_extent = 0.0;
    far_.emplace_back(far);
  }
  size_ = static_cast<int>(std::ceil(2.0 * layer_half / config.resolution - 1e-9));
  if (size_ > 8192) throw std::invalid_argument("DistanceField: grid too large (" + std::to_string(size_) + " cells per side)");
  inv_resolution_ = 1.0 / config.resolution;
  seed_radius_ = seed_radius(config.resolution);
  const std::size_t cells = static_cast<std::size_t>(size_) * static_cast<std::size_t>(size_);
  nearest_index_.assign(cells, -1);
  dist2_.assign(cells, 0.0f);
  cell_feature_.assign(cells, kNoFeature);
  points_.reserve(static_cast<std::size_t>(std::max(config.point_capacity, 16)));
  local_.reserve(points_.capacity());
  if (config.reuse_tolerance > 0.0) input_.reserve(points_.capacity());
  origin_ = {-config.half_extent, -config.half_extent};
  inv_resolution_f_ = static_cast<float>(inv_resolution_);
  size_f_ = static_cast<float>(size_);
  max_distance_f_ = static_cast<float>(config.max_distance);
  origin_xf_ = static_cast<float>(origin_.x);
  origin_yf_ = static_cast<float>(origin_.y);
  tiles_.resize(detail::GridFrame{size_, size_, config.resolution, origin_});
}

void DistanceField::build(const std::vector<Vec2>& points, Vec2 center) {
  valid_input_ = false;
  build_layer(points, center);
  if (!far_.empty()) far_.front().build_layer(points, center);
}

bool DistanceField::update(const std::vector<Vec2>& points, Vec2 center) {
  if (config_.reuse_tolerance > 0.0) {
    if (!can_keep(points, center)) still_updates_ = 0;
    else if (still_updates_ >= config_.reuse_after) return false;
    else ++still_updates_;
  }
  build(points, center);
  if (config_.reuse_tolerance > 0.0) {
    input_.assign(points.begin(), points.end());
    valid_input_ = true;
  }
  return true;
}

Vec2 DistanceField::origin_around(Vec2 center) const {
  const double h = config_.resolution;
  const double half = 0.5 * size_ * h;
  return {std::floor((center.x - half) / h) * h, std::floor((center.y - half) / h) * h};
}

bool DistanceField::can_keep(const std::vector<Vec2>& points, Vec2 center) const {
  if (!valid_input_ || points.size() != input_.size()) return false;
  // The same cells: a moved grid would discretise the same points differently.
  const Vec2 o = origin_around(center);
  if (!(o.x == origin_.x && o.y == origin_.y)) return false;
  if (!far_.empty()) {
    const Vec2 fo = far_.front().origin_around(center);
    if (!(fo.x == far_.front().origin_.x && fo.y == far_.front().origin_.y)) return false;
  }
  const double tol = config_.reuse_tolerance;
  for (std::size_t i = 0; i < points.size(); ++i) {
    // Written so that NaN anywhere fails it (and rebuilds).
    if (!(std::abs(points[i].x - input_[i].x) <= tol && std::abs(points[i].y - input_[i].y) <= tol)) return false;
  }
  return true;
}

void DistanceField::build_layer(const std::vector<Vec2>& points, Vec2 center) {
  center_ = center;
  const double h = config_.resolution;
  origin_ = origin_around(center);
  origin_xf_ = static_cast<float>(origin_.x);
  origin_yf_ = static_cast<float>(origin_.y);
  const detail::GridFrame g{size_, size_, h, origin_};
  // Only the tiles the last build could write (all of them before the first build; tiles_ still
  // marks them, and a build without points writes nothing) need resetting.
  detail::clear_active_tiles(g, tiles_, nearest_index_, dist2_);
  points_.clear();
  local_.clear();
  const double reach = config_.max_distance;
  const double x0 = origin_.x - reach, x1 = origin_.x + size_ * h + reach;
  const double y0 = origin_.y - reach, y1 = origin_.y + size_ * h + reach;
  for (const Vec2& p : points) {
    // Points outside the field but within max_distance still shape the clearances near its border.
    if (!(p.x >= x0 && p.x <= x1 && p.y >= y0 && p.y <= y1)) continue;  // also drops NaN
    int ix, iy;
    g.cell_of(p, ix, iy);
    points_.push_back(p);
    local_.push_back({static_cast<float>(p.x - origin_.x), static_cast<float>(p.y - origin_.y)});
    detail::seed_feature_block(g, ix, iy, p, static_cast<std::int32_t>(points_.size() - 1), seed_radius_, nearest_index_, dist2_);
  }
  point_count_ = points_.size();
  if (point_count_ > 0) {
    tiles_.mark(g, local_.data(), local_.size(), config_.max_distance + kReachSlackCells * h);
    detail::propagate_features(g, local_.data(), nearest_index_, dist2_, &tiles_);
  }
  fill_cell_features();
}

// Over the whole grid, not the active tiles: in an obstacle field nearly every tile is active,
// and the whole grid needs no record of which cells the last build wrote.
void DistanceField::fill_cell_features() {
  const std::size_t cells = nearest_index_.size();
  const std::int32_t* nearest = nearest_index_.data();
  detail::LocalFeature* out = cell_feature_.data();
  std::size_t c = 0;
#if defined(__AVX2__)
  // 4 cells a step: a feature's (x, y) pair is gathered as one 64-bit element.
  static_assert(sizeof(detail::LocalFeature) == sizeof(double));
  const double* pairs = reinterpret_cast<const double*>(local_.data());
  double none;
  std::memcpy(&none, &kNoFeature, sizeof none);
  const __m256d none_v = _mm256_set1_pd(none);
  for (; c + 4 <= cells; c += 4) {
    const __m128i f = _mm_loadu_si128(reinterpret_cast<const __m128i*>(nearest + c));
    const __m128i has = _mm_cmpgt_epi32(f, _mm_set1_epi32(-1));
    const __m256d found = _mm256_castsi256_pd(_mm256_cvtepi32_epi64(has));
    _mm256_storeu_pd(reinterpret_cast<double*>(out + c), _mm256_mask_i32gather_pd(none_v, pairs, _mm_and_si128(f, has), found, 8));
  }
#endif
  for (; c < cells; ++c) out[c] = nearest[c] >= 0 ? local_[static_cast<std::size_t>(nearest[c])] : kNoFeature;
}

bool DistanceField::has_vector_lookups() {
#if defined(__AVX2__)
  return true;
#else
  return false;
#endif
}

#if defined(__AVX2__)
// clearance(float, float) of 8 points in lanes, for one layer: the same steps, with masks for the
// two early returns (outside the layer's grid, or a cell without a feature) and gathers for the
// two table loads. `inside` says which lanes the layer's grid holds.
struct FieldLanes {
  static __m256 lookup(const DistanceField& f, __m256 x, __m256 y, __m256& inside) {
    const __m256 zero = _mm256_setzero_ps(), cap = _mm256_set1_ps(f.max_distance_f_);
    const __m256 lx = _mm256_sub_ps(x, _mm256_set1_ps(f.origin_xf_)), ly = _mm256_sub_ps(y, _mm256_set1_ps(f.origin_yf_));
    const __m256 inv = _mm256_set1_ps(f.inv_resolution_f_), side = _mm256_set1_ps(f.size_f_);
    const __m256 fx = _mm256_mul_ps(lx, inv), fy = _mm256_mul_ps(ly, inv);
    // Ordered compares: NaN fails them, as the scalar !(...) test.
    inside = _mm256_and_ps(_mm256_and_ps(_mm256_cmp_ps(fx, zero, _CMP_GE_OQ), _mm256_cmp_ps(fy, zero, _CMP_GE_OQ)),
                           _mm256_and_ps(_mm256_cmp_ps(fx, side, _CMP_LT_OQ), _mm256_cmp_ps(fy, side, _CMP_LT_OQ)));
    // Lanes outside are zeroed before the cast (their values may not fit an int).
    const __m256i ix = _mm256_cvttps_epi32(_mm256_and_ps(fx, inside)), iy = _mm256_cvttps_epi32(_mm256_and_ps(fy, inside));
    const __m256i cell = _mm256_add_epi32(_mm256_mullo_epi32(iy, _mm256_set1_epi32(f.size_)), ix);
    // The cells' features, each (x, y) pair one 64-bit element (lanes outside read cell 0, and
    // are replaced below): [x0 y0 x1 y1 | x2 y2 x3 y3] and the same for lanes 4 to 7.
    const double* pairs = reinterpret_cast<const double*>(f.cell_feature_.data());
    const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1)), none = _mm256_setzero_pd();
    const __m256 lo = _mm256_castpd_ps(_mm256_mask_i32gather_pd(none, pairs, _mm256_castsi256_si128(cell), all, 8));
    const __m256 hi = _mm256_castpd_ps(_mm256_mask_i32gather_pd(none, pairs, _mm256_extracti128_si256(cell, 1), all, 8));
    // Deinterleaved, then the 64-bit blocks put back in lane order.
    const __m256 px = _mm256_castpd_ps(_mm256_permute4x64_pd(_mm256_castps_pd(_mm256_shuffle_ps(lo, hi, _MM_SHUFFLE(2, 0, 2, 0))), 0xD8));
    const __m256 py = _mm256_castpd_ps(_mm256_permute4x64_pd(_mm256_castps_pd(_mm256_shuffle_ps(lo, hi, _MM_SHUFFLE(3, 1, 3, 1))), 0xD8));
    const __m256 dx = _mm256_sub_ps(lx, px), dy = _mm256_sub_ps(ly, py);
    // A cell without a feature holds infinities: its distance is infinite and min() gives the cap.
    const __m256 d = _mm256_min_ps(_mm256_sqrt_ps(_mm256_fmadd_ps(dx, dx, _mm256_mul_ps(dy, dy))), cap);
    return _mm256_blendv_ps(cap, d, inside);
  }
};
#endif

void DistanceField::clearances(const float* x, const float* y, int n, float* out) const {
  int i = 0;
#if defined(__AVX2__)
  const DistanceField* far = far_layer();
  for (; i + 8 <= n; i += 8) {
    const __m256 xs = _mm256_loadu_ps(x + i), ys = _mm256_loadu_ps(y + i);
    __m256 inside;
    __m256 d = FieldLanes::lookup(*this, xs, ys, inside);
    // Lanes the near grid does not hold take the far layer's answer (rollouts mostly stay near:
    // the far lookups run only for a block with a lane outside).
    if (far != nullptr && _mm256_movemask_ps(inside) != 0xff) {
      __m256 far_inside;
      d = _mm256_blendv_ps(FieldLanes::lookup(*far, xs, ys, far_inside), d, inside);
    }
    _mm256_storeu_ps(out + i, d);
  }
#endif
  clearances_scalar(x + i, y + i, n - i, out + i);
}

double DistanceField::clearance_refined(Vec2 p) const {
  // Cells (ix, iy) .. (ix + 1, iy + 1) have the centres around p.
  const double fx = std::floor((p.x - origin_.x) * inv_resolution_ - 0.5);
  const double fy = std::floor((p.y - origin_.y) * inv_resolution_ - 0.5);
  if (!far_.empty() && !holds(p)) return far_.front().clearance_refined(p);
  if (!(fx >= -1.0 && fy >= -1.0 && fx < size_ && fy < size_)) return config_.max_distance;
  const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
  double best2 = config_.max_distance * config_.max_distance;
  for (int dy = 0; dy <= 1; ++dy) {
    for (int dx = 0; dx <= 1; ++dx) {
      const int x = ix + dx, y = iy + dy;
      if (x < 0 || y < 0 || x >= size_ || y >= size_) continue;
      const std::int32_t f = nearest_index_[static_cast<std::size_t>(y) * static_cast<std::size_t>(size_) + static_cast<std::size_t>(x)];
      if (f < 0) continue;
      best2 = std::min(best2, (p - points_[static_cast<std::size_t>(f)]).squared_norm());
    }
  }
  return std::sqrt(best2);
}

bool DistanceField::nearest_obstacle(Vec2 p, Vec2& nearest) const {
  const double fx = std::floor((p.x - origin_.x) * inv_resolution_);
  const double fy = std::floor((p.y - origin_.y) * inv_resolution_);
  if (!(fx >= 0.0 && fy >= 0.0 && fx < size_ && fy < size_)) return !far_.empty() && far_.front().nearest_obstacle(p, nearest);
  const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
  const std::int32_t f = nearest_index_[static_cast<std::size_t>(iy) * static_cast<std::size_t>(size_) + static_cast<std::size_t>(ix)];
  if (f < 0) return false;
  const Vec2 q = points_[static_cast<std::size_t>(f)];
  if (distance(p, q) > config_.max_distance) return false;
  nearest = q;
  return true;
}

}  // namespace ddpnav
