// Footprint collision checks over the scan's distance field: a lower bound on the body's clearance
// at a pose from a prefix of the ordered boundary points, and over the sweep between two checked poses.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "config/config.hpp"
#include "config/param_table.hpp"
#include "geometry/geometry.hpp"
#include "perception/distance_field.hpp"

namespace ddpnav {

// No defaults (members are zero until read): a planner file's `collision` section, declared once
// in collision_check_params().
struct CollisionCheckConfig {
  /// Required clearance (m) of the body, over every segment between checked states.
  double margin{};
  /// When the whole-body circle alone already proves at least this clearance (m), the footprint
  /// points are not queried, and when the four corners prove it the other points are not: far
  /// from obstacles they could only raise the bound, never lower it.
  double exact_check_distance{};
  /// If the robot is already closer than `margin` (a disturbance pushed it there), rollouts that
  /// keep at least its current clearance minus this tolerance (m) stay valid, so it can back out.
  double escape_tolerance{};
  /// A step the schedule gives only the whole-body circle (collision_points 0) is checked with
  /// this many footprint points (corners first) when the circle cannot prove exact_check_distance:
  /// the circumscribed circle of a 0.508 x 0.430 m body is 0.67 m across, so alone it would declare
  /// every rollout that ends in a 0.5 m gap a collision. 0 = the circle alone. The paper's code does
  /// the same two-tier test (circle for far obstacles, the rectangle for near ones).
  int circle_refinement_points{};
  /// Where the sweep bound between two checked states falls below the required clearance although
  /// both states meet it, the motion is bisected (the middle pose checked) up to this many times:
  /// moving past an obstacle at D per step otherwise costs D / 2 of clearance. 0 = never.
  int sweep_subdivisions{};

  /// Reads a planner's `collision` section (keys margin, exact_check_distance, escape_tolerance,
  /// circle_refinement_points, sweep_subdivisions).
  static CollisionCheckConfig from_config(const ConfigNode& section);
};

/// The `collision` keys, members and ranges (one declaration; from_config walks it).
const ParamTable<CollisionCheckConfig>& collision_check_params();

/// Clearance bounds at one pose.
struct PoseClearance {
  double centre = 0.0;  // clearance of the body centre point (m)
  double body = 0.0;    // lower bound on the clearance of the whole rectangle (m); <= 0 may overlap
  int queries = 0;      // distance-field lookups spent
};

class FootprintCollisionChecker {
 public:
  /// `footprint_points` >= 4 ordered boundary points (model/footprint_points.hpp) are prepared, with
  /// the coverage gap of every prefix.
  FootprintCollisionChecker(const RectangleFootprint& footprint, int footprint_points, const CollisionCheckConfig& config);

  /// Lower bound on the body's clearance at (x, y, yaw) from the centre and the first k ordered
  /// points, and never less than the centre clearance minus the circumscribed radius. k = 0 (or
  /// k < 4) is that circle, refined with circle_refinement_points points when it cannot prove
  /// exact_check_distance; k is capped at footprint_points(). With k >= 4 the corners are
  /// checked, so consecutive checked points (along the perimeter) share a straight edge; no obstacle
  /// lies within c_i of point i or c_j of point j, so the edge between them is at least as far from
  /// every obstacle as the nearest point outside both disks (exact for two disks). That is never
  /// less than the plain rule "min over points of c_i minus the prefix gap", and much tighter when
  /// the obstacle is near a checked point.
  PoseClearance pose_clearance(const DistanceField& field, double x, double y, double yaw, int k) const;
  /// The same with the heading given as cos/sin (rollouts have them already), in float lookups
  /// (DistanceField::clearance(float, float)): rollout states are float. The centre lookup and
  /// the whole-body-circle shortcut are inline; only the footprint points go out of line.
  PoseClearance pose_clearance_cs(const DistanceField& field, float x, float y, float cos_yaw, float sin_yaw, int k) const {
    PoseClearance r;
    r.centre = field.clearance(x, y);
    r.queries = 1;
    r.body = r.centre - circumscribed_radius_;
    refine(field, x, y, cos_yaw, sin_yaw, k, r);
    return r;
  }
  /// The footprint-point part of pose_clearance_cs: r holds the centre clearance and the circle
  /// bound (centre - circumscribed radius); where that cannot prove exact_check_distance, the
  /// first k points (circle_refinement_points for k < 4) raise r.body and add to r.queries. The
  /// batched rollout check looks the centres up for a whole column first and calls this only for
  /// the states near an obstacle.
  void refine(const DistanceField& field, float x, float y, float cos_yaw, float sin_yaw, int k, PoseClearance& r) const {
    if (r.body >= config_.exact_check_distance) return;
    if (k < 4) k = config_.circle_refinement_points;
    if (k >= 4) refine_with_points(field, x, y, cos_yaw, sin_yaw, k, r);
  }

  /// refine() for m states of a rollout column at once: state idx[j] has position (xs, ys),
  /// heading (cs, ss) and centre clearance centre[], and its circle bound cannot prove
  /// exact_check_distance (the caller culled the others). Writes each state's body bound (as float;
  /// the circle bound centre - radius in double where no points are checked) to body[idx[j]] and
  /// adds the lookups to queries. Equal to refine() one state at a time, bit
  /// for bit: the same point positions and bounds, with the lookups of up to 64 states gathered
  /// into one DistanceField::clearances call (corners first, then the other points of the states
  /// whose corners could not prove exact_check_distance).
  void refine_many(const DistanceField& field, const float* xs, const float* ys, const float* cs, const float* ss,
                   const float* centre, const int* idx, int m, int k, float* body, std::int64_t& queries) const;

  /// The body bound from the clearances of the first k points (k >= 4, state-major: c[j * k + i])
  /// and the circle bound of each of `count` states, as refine_many computes it (AVX2: 4 states
  /// in double lanes), and one state as refine computes it: public for the tests that compare them.
  void points_bounds(const double* c, int k, int count, const double* circle, double* out) const;
  double points_bound(const double* c, int k, double circle) const { return bound_from_points(c, k, circle); }

  /// Lower bound on the body's clearance during the motion from pose a to pose b, where the centre
  /// moves `translation` (m) and the heading turns `rotation` (rad). Every boundary point travels at
  /// most D = translation + R |rotation| (R the circumscribed radius), so a point of the path at arc
  /// length s from a is at least max(a.body - s, b.body - (D - s)) from any obstacle; the bound is
  /// the minimum of that over s. The circumscribed circle does not care about rotation, which gives
  /// a second bound from the centre clearances; the larger of the two is returned. A thin obstacle
  /// between two far-apart checked states therefore cannot hide between them.
  double segment_clearance(const PoseClearance& a, const PoseClearance& b, double translation, double rotation) const {
    const double body_travel = translation + circumscribed_radius_ * std::abs(rotation);
    const double by_points = path_bound(a.body, b.body, body_travel);
    const double by_circle = path_bound(a.centre, b.centre, translation) - circumscribed_radius_;
    return std::max(by_points, by_circle);
  }
  /// min over s in [0, D] of max(ca - s, cb - (D - s)): the worst point of a path of length D whose
  /// ends are known to be at least ca and cb from every obstacle (distance is 1-Lipschitz).
  static double path_bound(double ca, double cb, double D) {
    const double s = std::clamp(0.5 * (ca - cb + D), 0.0, D);
    return std::max(ca - s, cb - (D - s));
  }

  /// Exact clearance of the rectangle at `pose` to the points the field holds (negative: depth of
  /// the deepest point inside the body), capped at the field's max_distance. O(points): used once
  /// per cycle for the current pose, where a boundary check alone would miss points already inside.
  PoseClearance exact_pose_clearance(const DistanceField& field, const Pose2& pose) const;

  /// segment_clearance from pose a to pose b (clearances ca, cb, k points per check), bisecting
  /// the motion up to config().sweep_subdivisions times while the bound is below `required` and
  /// both ends meet it. The middle pose interpolates position and heading linearly. Adds the
  /// lookups spent to `queries`.
  double swept_clearance(const DistanceField& field, const Pose2& a, const PoseClearance& ca, const Pose2& b,
                         const PoseClearance& cb, int k, double required, int& queries) const {
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double seg = segment_clearance(ca, cb, std::sqrt(dx * dx + dy * dy), b.yaw - a.yaw);
    if (seg >= required || config_.sweep_subdivisions == 0 || ca.body < required || cb.body < required) return seg;
    return subdivide(field, a, ca, b, cb, k, required, config_.sweep_subdivisions, queries);
  }

  /// The clearance a segment needs to be valid, given the robot's clearance now: the margin, or,
  /// when the robot is already inside the margin, its current clearance minus the escape tolerance.
  double required_clearance(double start_body_clearance) const;

  int footprint_points() const { return static_cast<int>(points_.size()); }
  const std::vector<Vec2>& points() const { return points_; }
  /// Coverage gap of the first k points (k >= 4), or the circumscribed radius for k < 4.
  double prefix_gap(int k) const;
  double circumscribed_radius() const { return circumscribed_radius_; }
  const RectangleFootprint& footprint() const { return footprint_; }
  const CollisionCheckConfig& config() const { return config_; }

 private:
  double subdivide(const DistanceField& field, const Pose2& a, const PoseClearance& ca, const Pose2& b,
                   const PoseClearance& cb, int k, double required, int depth, int& queries) const;
  /// Adds the first k footprint points to r (whose centre and circle bound are set).
  void refine_with_points(const DistanceField& field, float x, float y, float cos_yaw, float sin_yaw, int k,
                          PoseClearance& r) const;
  /// Body bound from the point clearances c[0..k) (k >= 4, a prefix with its edge table) and the
  /// circle bound.
  double bound_from_points(const double* c, int k, double circle) const;

  RectangleFootprint footprint_;
  CollisionCheckConfig config_;
  std::vector<Vec2> points_;
  std::vector<float> points_x_, points_y_;  // points_ in float, for the lookups
  std::vector<double> radii_;  // |point|: how far each point is from the centre
  std::vector<double> gaps_;  // gaps_[k] for k = 0..n; below 4 the circle radius
  struct Edge {
    int a, b;       // indices into points_
    double length;  // straight distance between them (they share a rectangle edge)
  };
  std::vector<std::vector<Edge>> edges_;  // edges_[k]: the perimeter neighbours among the first k points
  double circumscribed_radius_ = 0.0;
};

}  // namespace ddpnav
