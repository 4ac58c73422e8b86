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

  /// Reads robot.yaml (keys footprint.length, footprint.width, limits.*, laser_mount.x/y/yaw).
  static RobotSpec from_config(const ConfigNode& robot_yaml);
};

}  // namespace ddpnav
