// A uniform grid over a world's cylinders: exact ray casts (a DDA march over the cells with
// empty-space skipping, or an angular sweep for a whole laser fan) and exact body-rectangle contact.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "geometry/geometry.hpp"

namespace ddpnav {

class CylinderIndex {
 public:
  /// `cell_size` 0.15 m matches the BARN lattice: each BARN cylinder then fills exactly one cell
  /// (and touches its four edge neighbours). Any cylinder set works; a cylinder is listed in every
  /// cell its disc overlaps or touches.
  explicit CylinderIndex(const std::vector<Circle>& cylinders, double cell_size = 0.15);

  /// Distance from `origin` along the unit vector `direction` to the first cylinder surface, or
  /// +infinity when nothing is hit within `max_range`. 0 when `origin` is inside a cylinder.
  /// A tangent ray counts as a hit.
  double raycast(Vec2 origin, Vec2 direction, double max_range) const;

  /// The same answers as raycast() for a fan of rays from one origin, bit for bit, computed by an
  /// angular sweep: each cylinder within range is visited once (through the grid cells that can
  /// reach the origin) and tested exactly against the few rays its angular extent covers. Ray i
  /// has the unit direction (dir_x[i], dir_y[i]) at world angle first_angle + i * increment
  /// (increment > 0, fan span at most 2 pi). For 720 beams this costs a fraction of 720 marches.
  void raycast_fan(Vec2 origin, double first_angle, double increment, std::span<const double> dir_x,
                   std::span<const double> dir_y, double max_range, std::span<double> out) const;

  /// True when the rectangle at `pose` overlaps or touches any cylinder; `which` (if given) gets the
  /// index of one such cylinder in the original list.
  bool intersects_rectangle(const Pose2& pose, const RectangleFootprint& rect, int* which = nullptr) const;

  /// Smallest distance from the rectangle at `pose` to any cylinder surface within `search_radius`
  /// of its boundary (negative inside; +infinity when none is that close).
  double clearance(const Pose2& pose, const RectangleFootprint& rect, double search_radius) const;

  std::size_t size() const { return count_; }
  double cell_size() const { return h_; }
  int cells_x() const { return nx_; }
  int cells_y() const { return ny_; }
  /// Entries over all cells (>= size()).
  std::size_t entries() const { return items_.size(); }

 private:
  struct Item {
    double x, y, r, r2;
    int index;
    bool home;  // this entry sits in the cell holding the cylinder's centre (one per cylinder)
  };
  template <typename F>
  bool for_each_in_box(double xmin, double ymin, double xmax, double ymax, F&& f) const;
  // The constructor's steps: the grid's box and cell size, each cylinder listed in every cell
  // it touches, then each cell's clearance (for the ray's empty-space leaps).
  void fit_grid(const std::vector<Circle>& cylinders);
  template <typename F>
  void for_each_cell_touching(const Circle& c, F&& emit) const;
  void list_cylinders(const std::vector<Circle>& cylinders);
  void compute_clearance();

  double x0_ = 0.0, y0_ = 0.0, h_ = 0.15, inv_h_ = 1.0 / 0.15;
  int nx_ = 0, ny_ = 0;
  std::size_t count_ = 0;
  std::vector<std::uint32_t> start_;  // CSR: cell k holds items_[start_[k] .. start_[k + 1])
  std::vector<Item> items_;
  std::vector<Item> unique_;  // each cylinder once, in the original order
  double max_radius_ = 0.0;
  std::vector<float> clear_;  // per cell: a lower bound on the distance to any surface (m)
  float leap_min_ = 0.15f;    // leap only where that saves at least about a cell
};

}  // namespace ddpnav
