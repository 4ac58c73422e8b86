// The robot's body as the harness judges contact: the plan view of its collision geoms, tested the
// way Gazebo (and our ODE plant) tests them. For the Jackal that is the chassis box and the four
// wheels, not the rectangle that holds them: the rectangle also fills the gaps between the wheels
// and the 2 cm in front of the box, and so touches cylinders the real robot passes (docs/PLANT.md).
#pragma once

#include <array>
#include <cstddef>
#include <span>

#include "geometry/geometry.hpp"

namespace ddpnav {

class CylinderIndex;

/// One collision geom in plan view: a rectangle, axis-aligned in the body frame, centred at `centre`.
struct BodyPart {
  Vec2 centre;
  RectangleFootprint rect;
};

/// A body of a few parts with fixed storage, so that a contact test never allocates.
class CollisionBody {
 public:
  static constexpr std::size_t kMaxParts = 8;

  /// One rectangle centred on base_link.
  static CollisionBody rectangle(const RectangleFootprint& rect);
  /// A chassis box centred on base_link and four wheels whose plan view (a cylinder whose axis is
  /// the body y axis, seen from above) is 2 * wheel_radius long and wheel_width wide, centred at
  /// (+-wheel_x, +-wheel_y). Throws std::invalid_argument on a non-positive or non-finite size.
  static CollisionBody chassis_and_wheels(const RectangleFootprint& chassis, double wheel_x, double wheel_y,
                                          double wheel_radius, double wheel_width);

  std::span<const BodyPart> parts() const { return {parts_.data(), count_}; }
  /// The smallest rectangle centred on base_link that holds every part.
  RectangleFootprint envelope() const;

  /// True when any part at `pose` overlaps or touches a cylinder; `which` (if given) gets one such
  /// cylinder's index in the index's original list.
  bool intersects(const CylinderIndex& index, const Pose2& pose, int* which = nullptr) const;
  /// Smallest distance from any part at `pose` to a cylinder surface within `search_radius` of it
  /// (negative inside; +infinity when none is that close).
  double clearance(const CylinderIndex& index, const Pose2& pose, double search_radius) const;
  /// Distance from a world point to the body at `pose` (0 inside).
  double distance_to(Vec2 point, const Pose2& pose) const;

 private:
  void add(Vec2 centre, const RectangleFootprint& rect);
  std::array<BodyPart, kMaxParts> parts_{};
  std::size_t count_ = 0;
};

}  // namespace ddpnav
