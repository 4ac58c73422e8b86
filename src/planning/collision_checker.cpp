#include "planning/collision_checker.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "model/footprint_points.hpp"

namespace ddpnav {
namespace {

constexpr int kCorners = 4;

// min over s in [0, D] of max(ca - s, cb - (D - s)): the worst point of a path of length D whose
// ends are known to be at least ca and cb from every obstacle (distance is 1-Lipschitz).
double path_bound(double ca, double cb, double D) {
  const double s = std::clamp(0.5 * (ca - cb + D), 0.0, D);
  return std::max(ca - s, cb - (D - s));
}

}  // namespace

CollisionCheckConfig CollisionCheckConfig::from_config(const ConfigNode& section) {
  CollisionCheckConfig c;
  c.margin = section.get_double("margin", 0.0, 1.0);
  c.exact_check_distance = section.get_double("exact_check_distance", 0.0, 10.0);
  c.escape_tolerance = section.get_double("escape_tolerance", 0.0, 0.5);
  return c;
}

FootprintCollisionChecker::FootprintCollisionChecker(const RectangleFootprint& footprint, int footprint_points,
                                                     const CollisionCheckConfig& config)
    : footprint_(footprint), config_(config) {
  if (footprint_points < kCorners)
    throw std::invalid_argument("FootprintCollisionChecker: footprint_points must be >= 4, got " +
                                std::to_string(footprint_points));
  if (!(config.margin >= 0.0) || !(config.exact_check_distance >= 0.0) || !(config.escape_tolerance >= 0.0))
    throw std::invalid_argument("FootprintCollisionChecker: margin, exact_check_distance and escape_tolerance must be >= 0");
  points_ = ordered_footprint_points(footprint, footprint_points);
  circumscribed_radius_ = footprint.circumscribed_radius();
  gaps_.assign(static_cast<std::size_t>(footprint_points) + 1, circumscribed_radius_);
  for (int k = kCorners; k <= footprint_points; ++k)
    gaps_[static_cast<std::size_t>(k)] = footprint_prefix_gap(footprint, points_, k);
}

double FootprintCollisionChecker::prefix_gap(int k) const {
  k = std::clamp(k, 0, footprint_points());
  return gaps_[static_cast<std::size_t>(k)];
}

PoseClearance FootprintCollisionChecker::pose_clearance(const DistanceField& field, double x, double y, double yaw,
                                                        int k) const {
  return pose_clearance_cs(field, x, y, std::cos(yaw), std::sin(yaw), k);
}

PoseClearance FootprintCollisionChecker::pose_clearance_cs(const DistanceField& field, double x, double y,
                                                           double cos_yaw, double sin_yaw, int k) const {
  PoseClearance r;
  r.centre = field.clearance({x, y});
  r.queries = 1;
  const double circle = r.centre - circumscribed_radius_;
  r.body = circle;
  k = std::min(k, footprint_points());
  if (k < kCorners || circle >= config_.exact_check_distance) return r;
  double nearest = r.centre + circumscribed_radius_;  // no checked point can be farther than this
  for (int i = 0; i < k; ++i) {
    const Vec2 p = points_[static_cast<std::size_t>(i)];
    const Vec2 w{x + cos_yaw * p.x - sin_yaw * p.y, y + sin_yaw * p.x + cos_yaw * p.y};
    nearest = std::min(nearest, field.clearance(w));
  }
  r.queries += k;
  r.body = std::max(circle, nearest - gaps_[static_cast<std::size_t>(k)]);
  return r;
}

double FootprintCollisionChecker::segment_clearance(const PoseClearance& a, const PoseClearance& b, double translation,
                                                    double rotation) const {
  const double body_travel = translation + circumscribed_radius_ * std::abs(rotation);
  const double by_points = path_bound(a.body, b.body, body_travel);
  const double by_circle = path_bound(a.centre, b.centre, translation) - circumscribed_radius_;
  return std::max(by_points, by_circle);
}

double FootprintCollisionChecker::required_clearance(double start_body_clearance) const {
  return std::min(config_.margin, start_body_clearance - config_.escape_tolerance);
}

}  // namespace ddpnav
