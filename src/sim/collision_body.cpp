#include "sim/collision_body.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "sim/cylinder_index.hpp"

namespace ddpnav {
namespace {

void require_size(double value, const char* name) {
  if (!std::isfinite(value) || value <= 0.0)
    throw std::invalid_argument(std::string("CollisionBody: ") + name + " = " + std::to_string(value) +
                                " must be positive and finite");
}

Pose2 part_pose(const Pose2& pose, const BodyPart& part) {
  const Vec2 p = pose.transform(part.centre);
  return {p.x, p.y, pose.yaw};
}

}  // namespace

void CollisionBody::add(Vec2 centre, const RectangleFootprint& rect) {
  if (count_ == kMaxParts) throw std::invalid_argument("CollisionBody: more than 8 parts");
  parts_[count_++] = {centre, rect};
}

CollisionBody CollisionBody::rectangle(const RectangleFootprint& rect) {
  require_size(rect.length, "length");
  require_size(rect.width, "width");
  CollisionBody body;
  body.add({0.0, 0.0}, rect);
  return body;
}

CollisionBody CollisionBody::chassis_and_wheels(const RectangleFootprint& chassis, double wheel_x, double wheel_y,
                                                double wheel_radius, double wheel_width) {
  require_size(chassis.length, "chassis length");
  require_size(chassis.width, "chassis width");
  require_size(wheel_x, "wheel_x");
  require_size(wheel_y, "wheel_y");
  require_size(wheel_radius, "wheel_radius");
  require_size(wheel_width, "wheel_width");
  CollisionBody body;
  body.add({0.0, 0.0}, chassis);
  const RectangleFootprint wheel{2.0 * wheel_radius, wheel_width};
  for (const double sx : {1.0, -1.0})
    for (const double sy : {1.0, -1.0}) body.add({sx * wheel_x, sy * wheel_y}, wheel);
  return body;
}

RectangleFootprint CollisionBody::envelope() const {
  double hx = 0.0, hy = 0.0;
  for (const BodyPart& part : parts()) {
    hx = std::max(hx, std::abs(part.centre.x) + part.rect.half_length());
    hy = std::max(hy, std::abs(part.centre.y) + part.rect.half_width());
  }
  return {2.0 * hx, 2.0 * hy};
}

bool CollisionBody::intersects(const CylinderIndex& index, const Pose2& pose, int* which) const {
  for (const BodyPart& part : parts())
    if (index.intersects_rectangle(part_pose(pose, part), part.rect, which)) return true;
  return false;
}

double CollisionBody::clearance(const CylinderIndex& index, const Pose2& pose, double search_radius) const {
  double best = std::numeric_limits<double>::infinity();
  for (const BodyPart& part : parts())
    best = std::min(best, index.clearance(part_pose(pose, part), part.rect, search_radius));
  return best;
}

double CollisionBody::distance_to(Vec2 point, const Pose2& pose) const {
  double best = std::numeric_limits<double>::infinity();
  for (const BodyPart& part : parts()) best = std::min(best, distance_to_rectangle(point, part_pose(pose, part), part.rect));
  return best;
}

}  // namespace ddpnav
