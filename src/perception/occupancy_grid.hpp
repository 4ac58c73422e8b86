// An occupancy grid accumulated from scans in the odometry frame: the global planner's map.
// Hits raise log-odds, rays clear free space, so a map corrects itself as the robot moves.
#pragma once

#include <cstdint>
#include <vector>

#include "geometry/geometry.hpp"
#include "msgs/messages.hpp"

namespace ddpnav {

struct OccupancyGridConfig {
  double resolution = 0.1;   // m per cell
  double width = 30.0;       // m, along x
  double height = 40.0;      // m, along y
  Vec2 origin{-15.0, -10.0}; // odom-frame position of cell (0,0)'s corner; set relative to the start by the navigator
  double max_ray_range = 8.0;  // m: rays (and hits) beyond this are ignored
  double hit_log_odds = 0.85;
  double miss_log_odds = -0.4;
  double occupied_threshold = 0.0;  // log-odds above which a cell is an obstacle
};

class OccupancyGrid {
 public:
  explicit OccupancyGrid(const OccupancyGridConfig& config = {});
  void clear();
  /// Ray-casts every beam from the laser pose (base_pose composed with scan.mount).
  void integrate_scan(const LaserScan& scan, const Pose2& base_pose);

  int width_cells() const { return nx_; }
  int height_cells() const { return ny_; }
  double resolution() const { return config_.resolution; }
  Vec2 origin() const { return config_.origin; }
  bool in_bounds(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < nx_ && iy < ny_; }
  bool occupied(int ix, int iy) const;
  /// Cell index of a point; false if outside the grid.
  bool to_cell(Vec2 p, int& ix, int& iy) const;
  Vec2 cell_center(int ix, int iy) const;
  const OccupancyGridConfig& config() const { return config_; }

 private:
  OccupancyGridConfig config_;
  int nx_ = 0, ny_ = 0;
  std::vector<float> log_odds_;
};

}  // namespace ddpnav
