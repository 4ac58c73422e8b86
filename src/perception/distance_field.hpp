// A rolling Euclidean distance field over obstacle points, rebuilt each cycle around the robot, with
// constant-time clearance queries: the shared obstacle-distance input of every planner.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "config/config.hpp"
#include "config/param_table.hpp"
#include "geometry/geometry.hpp"
#include "perception/feature_transform.hpp"

namespace ddpnav {

// No defaults (members are zero until read): navigation.yaml's `distance_field` values, declared
// once in distance_field_params().
struct DistanceFieldConfig {
  double resolution{};    // m per cell
  double half_extent{};   // m: the field covers center +- half_extent in x and y
  double max_distance{};  // m: clearances are capped here (and outside the field)
  int point_capacity{};   // points reserved at construction (more are accepted, with one allocation)
  // Two layers (both optional keys; 0 or near_half_extent >= half_extent: one grid of
  // `resolution` cells over the whole window): cells of `resolution` within center +-
  // near_half_extent, cells of far_resolution over the rest of the window, when the two hold at
  // most 60 % of the cells of one layer (otherwise one layer builds faster). The near cells decide
  // the collision checks of the first part of a horizon; far out a rollout is planned again many
  // times before it is driven, and a quarter of the cells there quarters the propagation.
  double near_half_extent{};  // m
  double far_resolution{};    // m per cell of the far layer
  // update() keeps the last build while the window's cells stay where they are and every input
  // point lies within this many metres (per axis) of the point at its index in the last build's
  // input (optional key; 0: every update() rebuilds). A robot standing still sees the same scan
  // again but for the range noise (1 mm); rebuilding for that noise is most of a stopped cycle.
  double reuse_tolerance{};  // m
  // ... but only once that many updates in a row could each have kept the build before them (each
  // of those rebuilds from its own scan). A short stop stays as it was (a fresh scan each cycle:
  // its range noise can let a planner that found no way see one again); a long one keeps the field.
  int reuse_after{};  // updates
  /// Reads a `distance_field` section (resolution, half_extent, max_distance, point_capacity,
  /// near_half_extent, far_resolution, reuse_tolerance and reuse_after (optional)).
  static DistanceFieldConfig from_config(const ConfigNode& section);
};

/// The `distance_field` keys, members and ranges (one declaration; from_config walks it).
const ParamTable<DistanceFieldConfig>& distance_field_params();

class DistanceField {
 public:
  explicit DistanceField(const DistanceFieldConfig& config);

  /// Rebuilds the field from obstacle points (same frame as later queries), centred at `center`.
  /// Allocation-free after construction.
  void build(const std::vector<Vec2>& points, Vec2 center);
  /// build() unless the last build may stand (config().reuse_tolerance > 0, the last build came
  /// from update(), every layer's grid would keep its origin around `center`, and `points` has as
  /// many entries as that build's input, each within reuse_tolerance per axis of the entry at its
  /// index) and config().reuse_after updates in a row before this one could each have kept the
  /// build before them. A kept field answers exactly as the last build; against a build from `points` its
  /// clearances are those of obstacle points at most reuse_tolerance * sqrt(2) from the current
  /// ones, so each lies within that of the fresh field's truth (plus max_overestimate() above).
  /// Returns whether it rebuilt. Allocation-free after the first build at a point count.
  bool update(const std::vector<Vec2>& points, Vec2 center);

  // Every lookup below answers from the near layer where its grid holds the query point and from
  // the far layer (when there is one) elsewhere: each layer is a plain field of its own cells, so
  // an answer is that of a one-layer field of the layer's resolution and extent, bit for bit.

  /// Distance (m) from p to the nearest obstacle point, capped at max_distance. Exact to the
  /// nearest point recorded for p's cell (the cell's feature point), not just cell-quantised.
  /// It is the distance to a real obstacle point, so it never falls below the true clearance; it
  /// can exceed it by at most max_overestimate() (a cell diagonal), far less in practice (near
  /// scanned cylinders: 1.2 cm at the 99th percentile; clearance_refined 1.6 mm). NaN: the cap.
  double clearance(Vec2 p) const {
    const double fx = std::floor((p.x - origin_.x) * inv_resolution_);
    const double fy = std::floor((p.y - origin_.y) * inv_resolution_);
    // Compared as doubles: casting NaN or a huge value to int would be undefined.
    if (!(fx >= 0.0 && fy >= 0.0 && fx < size_ && fy < size_)) return far_.empty() ? config_.max_distance : far_.front().clearance(p);
    const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
    const std::int32_t f = nearest_index_[static_cast<std::size_t>(iy) * static_cast<std::size_t>(size_) + static_cast<std::size_t>(ix)];
    if (f < 0) return config_.max_distance;
    const double dx = p.x - points_[static_cast<std::size_t>(f)].x, dy = p.y - points_[static_cast<std::size_t>(f)].y;
    return std::min(std::sqrt(dx * dx + dy * dy), config_.max_distance);
  }
  /// clearance() in float arithmetic, for rollout states (which are float): the grid-local
  /// position against the float copy of the feature, as the propagation compares them. Differs
  /// from clearance() by float rounding (micrometres in any odometry frame within kilometres).
  float clearance(float x, float y) const {
    const float lx = x - origin_xf_, ly = y - origin_yf_;
    const float fx = lx * inv_resolution_f_, fy = ly * inv_resolution_f_;
    // Compared as floats before the cast: casting NaN or a huge value to int would be undefined.
    if (!(fx >= 0.0f && fy >= 0.0f && fx < size_f_ && fy < size_f_)) return far_.empty() ? max_distance_f_ : far_.front().clearance(x, y);
    const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);  // truncation = floor here
    // The cell's feature itself (one load, not its index then the feature): a cell without one
    // holds infinities, whose distance the cap replaces, as the index lookup returned the cap.
    const detail::LocalFeature q = cell_feature_[static_cast<std::size_t>(iy) * static_cast<std::size_t>(size_) + static_cast<std::size_t>(ix)];
    const float dx = lx - q.x, dy = ly - q.y;
    return std::min(std::sqrt(dx * dx + dy * dy), max_distance_f_);
  }
  /// clearance(float, float) through the cell's feature index (the lookup before the per-cell
  /// feature table): the reference the table is tested against.
  float clearance_by_index(float x, float y) const {
    const float lx = x - origin_xf_, ly = y - origin_yf_;
    const float fx = lx * inv_resolution_f_, fy = ly * inv_resolution_f_;
    if (!(fx >= 0.0f && fy >= 0.0f && fx < size_f_ && fy < size_f_)) return far_.empty() ? max_distance_f_ : far_.front().clearance_by_index(x, y);
    const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
    const std::int32_t f = nearest_index_[static_cast<std::size_t>(iy) * static_cast<std::size_t>(size_) + static_cast<std::size_t>(ix)];
    if (f < 0) return max_distance_f_;
    const float dx = lx - local_[static_cast<std::size_t>(f)].x, dy = ly - local_[static_cast<std::size_t>(f)].y;
    return std::min(std::sqrt(dx * dx + dy * dy), max_distance_f_);
  }
  /// clearance(float, float) of n points at once: out[i] = clearance(x[i], y[i]). Built for AVX2
  /// (x86-64-v3) it runs 8 points a step with gathered grid and feature loads; otherwise, and for
  /// the last n mod 8 points, it is clearances_scalar. The two agree to float rounding (FMA).
  void clearances(const float* x, const float* y, int n, float* out) const;
  /// The scalar path of clearances(), always compiled (tests compare the two).
  void clearances_scalar(const float* x, const float* y, int n, float* out) const {
    for (int i = 0; i < n; ++i) out[i] = clearance(x[i], y[i]);
  }
  /// Whether clearances() has a vector path in this build.
  static bool has_vector_lookups();
  /// Like clearance(), but takes the nearest of the features of the four cells whose centres
  /// surround p: about four times the memory traffic, and the overestimate drops several-fold.
  double clearance_refined(Vec2 p) const;
  /// The nearest obstacle point to p's cell; false if none within max_distance.
  bool nearest_obstacle(Vec2 p, Vec2& nearest) const;

  const DistanceFieldConfig& config() const { return config_; }
  Vec2 center() const { return center_; }
  bool empty() const { return outer().point_count_ == 0; }
  /// Worst-case excess of clearance() over the true distance: one cell diagonal of the coarser
  /// layer. A strictly conservative check subtracts it (or folds it into its margin).
  double max_overestimate() const { return outer().config_.resolution * std::numbers::sqrt2; }
  /// Cells a side of the near layer (of the whole field when it has one layer).
  int cells_per_side() const { return size_; }
  /// Whether this layer's grid holds p (as clearance(Vec2) decides between the layers).
  bool holds(Vec2 p) const {
    const double fx = std::floor((p.x - origin_.x) * inv_resolution_), fy = std::floor((p.y - origin_.y) * inv_resolution_);
    return fx >= 0.0 && fy >= 0.0 && fx < size_ && fy < size_;
  }
  /// The far layer, or null for a one-layer field.
  const DistanceField* far_layer() const { return far_.empty() ? nullptr : &far_.front(); }
  /// Half the side (m) of the square the field covers: its outer layer's cells.
  double covered_half_extent() const { return 0.5 * outer().size_ * outer().config_.resolution; }
  /// World position of the near layer's grid corner (snapped to its resolution, so the field does
  /// not alias differently from cycle to cycle as the robot moves).
  Vec2 origin() const { return origin_; }
  /// The points the last build kept (those inside the field or within max_distance of it).
  const std::vector<Vec2>& points() const { return outer().points_; }

 private:
  // The layer that covers the whole window: the far one, or this field itself.
  const DistanceField& outer() const { return far_.empty() ? *this : far_.front(); }
  // build() for this layer alone.
  void build_layer(const std::vector<Vec2>& points, Vec2 center);
  // The grid corner a build around `center` gives this layer (snapped to its resolution).
  Vec2 origin_around(Vec2 center) const;
  // Whether update() may keep the last build for these points around `center`.
  bool can_keep(const std::vector<Vec2>& points, Vec2 center) const;
  // Writes every cell's feature (local_[nearest_index_]) into cell_feature_, infinities where none.
  void fill_cell_features();
#if defined(__AVX2__)
  friend struct FieldLanes;  // clearances()' 8-lane lookups (distance_field.cpp)
#endif

  DistanceFieldConfig config_;
  int size_ = 0;  // cells per side
  Vec2 origin_;   // world position of cell (0, 0)'s lower-left corner
  Vec2 center_;
  std::size_t point_count_ = 0;
  double inv_resolution_ = 20.0;
  int seed_radius_ = 2;  // cells around a point that it competes for (seed_feature_block)
  // The same in float, for clearance(float, float); the origin is refreshed by every build.
  float origin_xf_ = 0.0f, origin_yf_ = 0.0f, inv_resolution_f_ = 20.0f, size_f_ = 0.0f, max_distance_f_ = 3.0f;
  std::vector<std::int32_t> nearest_index_;  // per cell: index into points_, -1 none
  std::vector<Vec2> points_;
  std::vector<detail::LocalFeature> local_;  // points_ relative to origin_, for the propagation
  std::vector<float> dist2_;           // per cell: squared distance from its centre to its feature
  // Per cell: its feature's local_ entry, or infinities: the float lookups read this table, one
  // load (one 64-bit gather a lane) where the index needed a second dependent one.
  std::vector<detail::LocalFeature> cell_feature_;
  detail::ActiveTiles tiles_;          // where the propagation runs: within max_distance of a point
  // The last update()'s input when it rebuilt (valid_input_ false after a plain build()).
  std::vector<Vec2> input_;
  bool valid_input_ = false;
  int still_updates_ = 0;  // updates in a row that could have kept the build before them
  // The far layer: none, or one one-layer field of far_resolution cells over the whole window (a
  // vector so that copying a field copies it).
  std::vector<DistanceField> far_;
};

}  // namespace ddpnav
