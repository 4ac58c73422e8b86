// A rolling local costmap built from the scan with an inflation layer (Log-MPPI's collision input,
// as in move_base's local costmap): lethal at obstacles, inscribed within the robot radius.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "config/config.hpp"
#include "config/param_table.hpp"
#include "geometry/geometry.hpp"
#include "perception/feature_transform.hpp"

namespace ddpnav {

// No defaults (members are zero until read): navigation.yaml's `costmap` values, declared once in
// costmap_params().
struct CostmapConfig {
  double resolution{};        // m per cell
  double half_extent{};        // m, square window around the robot
  double inscribed_radius{};  // m: cells closer than this to an obstacle are INSCRIBED
  double inflation_radius{};   // m: cost decays to 0 at this distance
  double cost_scaling{};      // 1/m, exponential decay rate
  int point_capacity{};       // points reserved at construction
  /// Reads a `costmap` section (resolution, half_extent, inscribed_radius, inflation_radius,
  /// cost_scaling, point_capacity).
  static CostmapConfig from_config(const ConfigNode& section);
};

/// The `costmap` keys, members and ranges (one declaration; from_config walks it).
const ParamTable<CostmapConfig>& costmap_params();

class RollingCostmap {
 public:
  static constexpr std::uint8_t kFree = 0;
  static constexpr std::uint8_t kInscribed = 253;
  static constexpr std::uint8_t kLethal = 254;

  explicit RollingCostmap(const CostmapConfig& config);
  /// Rebuilds the window centred at `center` from obstacle points. Allocation-free. A cell holding
  /// a point is LETHAL; cells whose centre is within inscribed_radius of a point are INSCRIBED;
  /// beyond, (kInscribed - 1) exp(-cost_scaling (d - inscribed_radius)) up to inflation_radius,
  /// as move_base's inflation layer computes it (d: cell centre to the nearest point).
  void update(const std::vector<Vec2>& points, Vec2 center);
  /// Cost of the cell holding p; outside the window (or NaN): free.
  std::uint8_t cost(Vec2 p) const {
    std::size_t c;
    return cell_index(p, c) ? cells_[c] : kFree;
  }
  /// Cell access for drawing and tests: cells_per_side() x cells_per_side(), row-major from origin().
  int cells_per_side() const { return size_; }
  Vec2 origin() const { return origin_; }
  std::uint8_t cell(int ix, int iy) const {
    return cells_[static_cast<std::size_t>(iy) * static_cast<std::size_t>(size_) + static_cast<std::size_t>(ix)];
  }
  /// Binary obstacle test used by Log-MPPI's centre-point check: cost >= kInscribed.
  bool in_collision(Vec2 p) const { return cost(p) >= kInscribed; }
  const CostmapConfig& config() const { return config_; }

  /// How far (m) a point lying in a cell of at least `threshold` cost can be from the nearest
  /// obstacle point: a cell diagonal for LETHAL (the cell holds one), else the distance below which
  /// a cell centre gets that cost plus half a diagonal.
  double cost_reach(std::uint8_t threshold) const;
  /// The cell holding p: its cost, and the squared distance from its centre to its nearest
  /// obstacle point as the last update's feature transform found it (+inf wherever that is farther
  /// than inflation_radius plus three cells; the transform can overestimate it by well under a
  /// cell). Outside the window (or NaN): free, at distance 0 (unknown, never "far"). One index
  /// computation for both, for rollout checks that need the two.
  struct Cell {
    std::uint8_t cost = kFree;
    float obstacle_distance2 = 0.0f;
  };
  Cell cell_at(Vec2 p) const {
    std::size_t c;
    if (!cell_index(p, c)) return {};
    return {cells_[c], distance_scratch_[c]};
  }

 private:
  /// Row-major index of the cell holding p; false outside the window (or NaN).
  bool cell_index(Vec2 p, std::size_t& index) const {
    const double fx = std::floor((p.x - origin_.x) * inv_resolution_);
    const double fy = std::floor((p.y - origin_.y) * inv_resolution_);
    if (!(fx >= 0.0 && fy >= 0.0 && fx < size_ && fy < size_)) return false;
    index = static_cast<std::size_t>(fy) * static_cast<std::size_t>(size_) + static_cast<std::size_t>(fx);
    return true;
  }

  CostmapConfig config_;
  int size_ = 0;
  Vec2 origin_;
  double inv_resolution_ = 20.0;
  std::vector<std::uint8_t> cells_;
  std::vector<float> distance_scratch_;  // per cell: squared distance to its nearest point
  std::vector<std::int32_t> nearest_;    // per cell: index into points_
  std::vector<Vec2> points_;
  std::vector<detail::LocalFeature> local_;  // points_ relative to origin_, for the propagation
  detail::ActiveTiles tiles_;                // where the propagation runs: within inflation_radius
};

}  // namespace ddpnav
