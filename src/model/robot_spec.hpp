// The robot as the planner models it: footprint and velocity/acceleration limits, read from
// robot.yaml. The simulator's plant has its own, separate parameters (plant.yaml).
#pragma once

#include "config/config.hpp"
#include "geometry/geometry.hpp"

namespace ddpnav {

struct VelocityLimits {
  double max_linear_velocity = 2.0;       // m/s (forward)
  double min_linear_velocity = -0.5;      // m/s (reverse, negative)
  double max_angular_velocity = 3.0;      // rad/s (symmetric)
  double max_linear_acceleration = 20.0;  // m/s^2
  double max_angular_acceleration = 25.0; // rad/s^2
};

struct RobotSpec {
  RectangleFootprint footprint{0.508, 0.430};  // planner footprint (m)
  VelocityLimits limits;
  Pose2 laser_mount{0.055, 0.0, 0.0};          // base_link -> laser
  /// Boundary points the planners may check (ordered_footprint_points); 16 = 4 corners + 12 edge
  /// points, which leaves a coverage gap of 0.064 m on the 0.508 x 0.430 m footprint.
  int footprint_points = 16;

  /// Reads robot.yaml (keys footprint.length, footprint.width, footprint.points (optional),
  /// limits.*, laser_mount.x/y/yaw). Throws ConfigError naming the key and its range..
  static RobotSpec from_config(const ConfigNode& robot_yaml);
};

}  // namespace ddpnav
