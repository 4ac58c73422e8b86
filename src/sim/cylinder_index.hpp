// A uniform grid over a world's cylinders: exact ray casts (DDA march over the cells, exact
// ray-circle roots) and exact body-rectangle contact, without a loop over every cylinder.
#pragma once

#include <cstdint>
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
  };
  template <typename F>
  bool for_each_in_box(double xmin, double ymin, double xmax, double ymax, F&& f) const;

  double x0_ = 0.0, y0_ = 0.0, h_ = 0.15, inv_h_ = 1.0 / 0.15;
  int nx_ = 0, ny_ = 0;
  std::size_t count_ = 0;
  std::vector<std::uint32_t> start_;  // CSR: cell k holds items_[start_[k] .. start_[k + 1])
  std::vector<Item> items_;
};

}  // namespace ddpnav
