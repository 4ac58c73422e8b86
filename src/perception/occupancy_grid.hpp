// An occupancy grid accumulated from scans in the odometry frame: the global planner's map.
// Hits raise log-odds, rays clear free space, so a map corrects itself as the robot moves.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "config/config.hpp"
#include "config/param_table.hpp"
#include "geometry/geometry.hpp"
#include "msgs/messages.hpp"

namespace ddpnav {

// No defaults (members are zero until read): navigation.yaml's `occupancy_grid` values, declared
// once in occupancy_grid_params().
struct OccupancyGridConfig {
  double resolution{};   // m per cell
  double width{};       // m, along x
  double height{};      // m, along y
  Vec2 origin{};  // odom-frame position of cell (0,0)'s corner; set relative to the start by the navigator
  double max_ray_range{};  // m: rays (and hits) beyond this are ignored
  double hit_log_odds{};
  double miss_log_odds{};
  double occupied_threshold{};  // log-odds above which a cell is an obstacle
  double min_log_odds{};       // clamping keeps the map able to change its mind (OctoMap's 0.12)
  double max_log_odds{};        // ... and 0.97
  /// Reads an `occupancy_grid` section (every field but origin, which the navigator sets).
  static OccupancyGridConfig from_config(const ConfigNode& section);
};

/// The `occupancy_grid` keys, members and ranges (one declaration; from_config walks it).
const ParamTable<OccupancyGridConfig>& occupancy_grid_params();

class OccupancyGrid {
 public:
  explicit OccupancyGrid(const OccupancyGridConfig& config);
  void clear();
  /// Clears the grid and moves it so that its centre is at `center` (no allocation).
  void recenter(Vec2 center);
  /// Ray-casts every beam from the laser pose (base_pose composed with scan.mount). Cells a ray
  /// crosses get one miss per scan, a beam's end cell one hit; a cell both hit and crossed in the same
  /// scan counts as hit (so grazing rays do not erase thin obstacles). +inf / >= range_max beams
  /// clear out to min(range_max, max_ray_range); NaN, negative and below-range_min beams are ignored.
  /// Throws ScanError for unusable scan geometry (validate_scan_fields); a non-finite base pose
  /// is ignored (the map is left as it was). Allocation-free.
  void integrate_scan(const LaserScan& scan, const Pose2& base_pose);

  int width_cells() const { return nx_; }
  int height_cells() const { return ny_; }
  double resolution() const { return config_.resolution; }
  Vec2 origin() const { return config_.origin; }
  bool in_bounds(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < nx_ && iy < ny_; }
  bool occupied(int ix, int iy) const { return in_bounds(ix, iy) && log_odds_[index(ix, iy)] > threshold_; }
  /// occupied() by row-major cell index (iy * width_cells() + ix), which must be in the grid.
  bool occupied_cell(std::size_t cell) const { return log_odds_[cell] > threshold_; }
  /// Cell index of a point; false if outside the grid.
  bool to_cell(Vec2 p, int& ix, int& iy) const;
  Vec2 cell_center(int ix, int iy) const;
  /// Calls f(cell index, squared distance in m^2) for every cell whose centre lies within `radius`
  /// of `centre`; nothing when the centre is outside the grid.
  template <class F>
  void for_each_cell_within(Vec2 centre, double radius, F&& f) const {
    int cx, cy;
    if (!(radius >= 0.0) || !to_cell(centre, cx, cy)) return;
    // A cell k columns away has its centre at least (k - 1/2) cells off: k <= ceil(radius / h).
    const int r = static_cast<int>(std::ceil(radius / config_.resolution));
    for (int y = std::max(cy - r, 0); y <= std::min(cy + r, ny_ - 1); ++y)
      for (int x = std::max(cx - r, 0); x <= std::min(cx + r, nx_ - 1); ++x)
        if (const double d2 = (cell_center(x, y) - centre).squared_norm(); d2 <= radius * radius) f(index(x, y), d2);
  }
  const OccupancyGridConfig& config() const { return config_; }
  float log_odds(int ix, int iy) const { return log_odds_[index(ix, iy)]; }
  /// Sets a cell's log-odds directly (tests, and maps loaded from elsewhere).
  void set_log_odds(int ix, int iy, float value);
  /// Incremented by every change of the cells, so that users can tell when to recompute.
  std::uint64_t revision() const { return revision_; }
  /// Changes whenever occupied() may have changed for some cell (or the grid moved), and never
  /// repeats across grids in the process: equal stamps mean equal obstacles, so a planner may keep
  /// what it derived from them. Log-odds changes that flip no cell keep the stamp.
  std::uint64_t occupancy_stamp() const { return occupancy_stamp_; }
  /// Cells (row-major index) whose occupied() state flipped in the last integrate_scan(), either
  /// way. Bounded: when more flipped than were kept, changed_cells_overflowed() is true.
  const std::vector<std::int32_t>& changed_cells() const { return changed_; }
  bool changed_cells_overflowed() const { return changed_overflow_; }
  /// The smallest cell box holding every cell occupied since the last clear() (a superset of the
  /// cells occupied now); false when there has been none. Obstacle-distance work can stop there.
  bool occupied_bounds(int& x0, int& y0, int& x1, int& y1) const;
  /// Whether beam ends turn precomputed beam directions by the laser's yaw (the default) or call
  /// cos and sin per beam; both give the same cells (the tests compare them).
  void set_turned_beams(bool on) { turned_beams_ = on; }

 private:
  std::size_t index(int ix, int iy) const { return static_cast<std::size_t>(iy) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(ix); }
  void trace_ray(int x0, int y0, int x1, int y1, bool skip_last);
  void note_flip(std::size_t cell);
  void grow_bounds(std::size_t cell);
  void new_stamp();
  // integrate_scan's steps, in order: where each beam ends, the free space along the beams (hit
  // cells marked first so that no ray clears them), then the hits.
  void find_beam_ends(const LaserScan& scan, const Pose2& laser, double inv_resolution);
  void trace_free_space(int laser_x, int laser_y);
  void apply_hits();

  OccupancyGridConfig config_;
  int nx_ = 0, ny_ = 0;
  std::vector<float> log_odds_;
  // Per cell, what the current scan did to it: hit_mark() = a hit beam ends there (not applied
  // yet), done_mark() = updated (missed, or hit applied); anything smaller = untouched so far.
  std::vector<std::uint32_t> visit_;
  std::uint32_t hit_mark() const { return 2 * scan_id_; }
  std::uint32_t done_mark() const { return 2 * scan_id_ + 1; }
  struct BeamCell {
    int x = 0, y = 0;
    int kind = 0;
  };
  std::vector<BeamCell> beam_cells_;
  // cos and sin of every beam's scan angle (scan.angle(i)), for the scan geometry below: a scan's
  // beams keep their angles from scan to scan, so find_beam_ends turns them by the laser's yaw
  // instead of calling cos and sin per beam.
  std::vector<double> beam_cos_, beam_sin_;
  double beam_angle_min_ = 0.0, beam_angle_increment_ = 0.0;
  bool turned_beams_ = true;
  std::uint32_t scan_id_ = 0;
  std::uint64_t revision_ = 0;
  float threshold_ = 0.0f;  // config_.occupied_threshold as the cells store it
  std::uint64_t occupancy_stamp_ = 0;
  std::vector<std::int32_t> changed_;  // capacity fixed at construction: filling it never allocates
  bool changed_overflow_ = false;
  int bound_x0_ = 0, bound_y0_ = 0, bound_x1_ = -1, bound_y1_ = -1;  // empty when x1 < x0
};

}  // namespace ddpnav
