// Shared fixtures for the planning tests: synthetic scenes built from obstacle points directly (no
// simulator), the shipped configuration, an ideal kinematic robot and an allocation counter.
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <vector>

#include "config/config.hpp"
#include "model/robot_spec.hpp"
#include "perception/costmap.hpp"
#include "perception/distance_field.hpp"
#include "planning/collision_checker.hpp"
#include "planning/planner.hpp"
#include "../shipped_planner_config.hpp"

namespace ddpnav::test {

/// Counts heap allocations (malloc family and operator new) made by this thread while enabled.
struct AllocationCounter {
  AllocationCounter();
  ~AllocationCounter();
  std::int64_t count() const;
};

/// The Jackal's velocity and acceleration limits (config/robot.yaml), for engine-level tests.
inline VelocityLimits jackal_limits() {
  VelocityLimits l;
  l.max_linear_velocity = 2.0;
  l.min_linear_velocity = -0.5;
  l.max_angular_velocity = 3.0;
  l.max_linear_acceleration = 20.0;
  l.max_angular_acceleration = 25.0;
  return l;
}

/// The collision settings the engine-level tests were written against (CollisionCheckConfig has no
/// defaults): 2 cm margin and escape tolerance, the footprint points queried within 0.5 m, the
/// circle alone where a step gives no points, no sweep bisection.
inline CollisionCheckConfig test_collision_config() { return {0.02, 0.5, 0.02, 0, 0}; }

/// The distance field the tests were written against (DistanceFieldConfig has no defaults):
/// 0.05 m cells, +-6 m, clearances capped at 3 m.
inline DistanceFieldConfig test_field_config() { return {0.05, 6.0, 3.0, 4096}; }

inline ConfigStore shipped_config() { return ConfigStore(std::string(DDPNAV_SOURCE_DIR) + "/config"); }

inline PlannerOptions options(double max_speed = 1.0, std::uint64_t seed = 1) {
  PlannerOptions o;
  o.max_speed = max_speed;
  o.seed = seed;
  o.robot = shipped_robot();
  return o;
}

/// Obstacle points, the perception products built from them, and a request over them.
struct Scene {
  std::vector<Vec2> points;
  DistanceField field{test_field_config()};
  // The costmap the planning tests were written against (CostmapConfig has no defaults): 0.05 m
  // cells, +-5 m, inscribed 0.22 m, inflation 0.5 m, scaling 10.
  RollingCostmap costmap{CostmapConfig{0.05, 5.0, 0.22, 0.5, 10.0, 4096}};
  Odometry odometry;
  std::vector<Vec2> path;
  Vec2 goal{5.0, 0.0};

  void add_circle(Vec2 c, double r, double spacing = 0.02) {
    const int n = std::max(8, static_cast<int>(std::ceil(2.0 * std::numbers::pi * r / spacing)));
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * std::numbers::pi * i / n;
      points.push_back({c.x + r * std::cos(a), c.y + r * std::sin(a)});
    }
  }
  void add_segment(Vec2 a, Vec2 b, double spacing = 0.02) {
    const int n = std::max(1, static_cast<int>(std::ceil(distance(a, b) / spacing)));
    for (int i = 0; i <= n; ++i) points.push_back(a + (b - a) * (static_cast<double>(i) / n));
  }
  /// Straight path from the robot to the goal, one point every 0.1 m.
  void straight_path() {
    path.clear();
    const Vec2 a = odometry.pose.position();
    const int n = std::max(1, static_cast<int>(std::ceil(distance(a, goal) / 0.1)));
    for (int i = 0; i <= n; ++i) path.push_back(a + (goal - a) * (static_cast<double>(i) / n));
  }
  void build() {
    field.build(points, odometry.pose.position());
    costmap.update(points, odometry.pose.position());
  }
  PlanningRequest request() const {
    PlanningRequest r;
    r.odometry = &odometry;
    r.distance_field = &field;
    r.costmap = &costmap;
    r.obstacle_points = &points;
    r.local_goal = goal;
    r.global_goal = goal;
    r.global_path = path.empty() ? nullptr : &path;
    r.time_step = 0.05;
    return r;
  }
};

/// Exact distance from the robot's rectangle at `pose` to the nearest obstacle point (brute force).
inline double true_clearance(const std::vector<Vec2>& points, const Pose2& pose, const RectangleFootprint& fp) {
  double best = 1e9;
  for (const Vec2& p : points) best = std::min(best, distance_to_rectangle(p, pose, fp));
  return best;
}

/// A robot that does exactly what it is told at 20 Hz (velocities reached at once).
struct IdealRobot {
  Pose2 pose;
  double v = 0.0, w = 0.0;
  void step(const VelocityCommand& c, double dt = 0.05) {
    v = c.linear;
    w = c.angular;
    pose.yaw += w * dt;
    pose.x += v * std::cos(pose.yaw) * dt;
    pose.y += v * std::sin(pose.yaw) * dt;
  }
  Odometry odometry() const {
    Odometry o;
    o.pose = {pose.x, pose.y, wrap_angle(pose.yaw)};
    o.linear_velocity = v;
    o.angular_velocity = w;
    return o;
  }
};

inline const std::vector<std::string>& built_planners() {
  static const std::vector<std::string> names{"dwa", "dwa-ddp", "mppi", "mppi-ddp", "log-mppi", "log-mppi-ddp"};
  return names;
}

}  // namespace ddpnav::test
