// A rolling Euclidean distance field over obstacle points, rebuilt each cycle around the robot, with
// constant-time clearance queries: the shared obstacle-distance input of every planner.
#pragma once

#include <cstdint>
#include <vector>

#include "geometry/geometry.hpp"

namespace ddpnav {

struct DistanceFieldConfig {
  double resolution = 0.05;   // m per cell
  double half_extent = 6.0;   // m: the field covers center +- half_extent in x and y
  double max_distance = 3.0;  // m: clearances are capped here (and outside the field)
};

class DistanceField {
 public:
  explicit DistanceField(const DistanceFieldConfig& config = {});

  /// Rebuilds the field from obstacle points (same frame as later queries), centred at `center`.
  /// Allocation-free after construction.
  void build(const std::vector<Vec2>& points, Vec2 center);

  /// Distance (m) from p to the nearest obstacle point, capped at max_distance. Exact to the
  /// nearest point recorded for p's cell (the cell's feature point), not just cell-quantised.
  double clearance(Vec2 p) const;
  /// The nearest obstacle point to p's cell; false if none within max_distance.
  bool nearest_obstacle(Vec2 p, Vec2& nearest) const;

  const DistanceFieldConfig& config() const { return config_; }
  Vec2 center() const { return center_; }
  bool empty() const { return point_count_ == 0; }

 private:
  DistanceFieldConfig config_;
  int size_ = 0;  // cells per side
  Vec2 origin_;   // world position of cell (0, 0)'s lower-left corner
  Vec2 center_;
  std::size_t point_count_ = 0;
  std::vector<std::int32_t> nearest_index_;  // per cell: index into points_, -1 none
  std::vector<Vec2> points_;
  std::vector<std::int32_t> scratch_;
};

}  // namespace ddpnav
