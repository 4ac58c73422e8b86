// A rolling local costmap built from the scan with an inflation layer (Log-MPPI's collision input,
// as in move_base's local costmap): lethal at obstacles, inscribed within the robot radius.
#pragma once

#include <cstdint>
#include <vector>

#include "geometry/geometry.hpp"

namespace ddpnav {

struct CostmapConfig {
  double resolution = 0.05;        // m per cell
  double half_extent = 5.0;        // m, square window around the robot
  double inscribed_radius = 0.22;  // m: cells closer than this to an obstacle are INSCRIBED
  double inflation_radius = 0.5;   // m: cost decays to 0 at this distance
  double cost_scaling = 10.0;      // 1/m, exponential decay rate
};

class RollingCostmap {
 public:
  static constexpr std::uint8_t kFree = 0;
  static constexpr std::uint8_t kInscribed = 253;
  static constexpr std::uint8_t kLethal = 254;

  explicit RollingCostmap(const CostmapConfig& config = {});
  /// Rebuilds the window centred at `center` from obstacle points. Allocation-free.
  void update(const std::vector<Vec2>& points, Vec2 center);
  /// Cost of the cell holding p; outside the window: free.
  std::uint8_t cost(Vec2 p) const;
  /// Binary obstacle test used by Log-MPPI's centre-point check: cost >= kInscribed.
  bool in_collision(Vec2 p) const { return cost(p) >= kInscribed; }
  const CostmapConfig& config() const { return config_; }

 private:
  CostmapConfig config_;
  int size_ = 0;
  Vec2 origin_;
  std::vector<std::uint8_t> cells_;
  std::vector<float> distance_scratch_;
};

}  // namespace ddpnav
