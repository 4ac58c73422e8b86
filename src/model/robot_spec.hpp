// The robot as the planner models it: footprint and velocity/acceleration limits, read from
// robot.yaml. The simulator's plant has its own, separate parameters (plant.yaml).
#pragma once

#include "config/config.hpp"
#include "config/param_table.hpp"
#include "geometry/geometry.hpp"

namespace ddpnav {

// No defaults (members are zero until read): robot.yaml's `limits` values, declared once in
// robot_spec_params(). Code that narrows them (PlannerLimits) sets every member.
struct VelocityLimits {
  double max_linear_velocity{};       // m/s (forward)
  double min_linear_velocity{};       // m/s (reverse, negative)
  double max_angular_velocity{};      // rad/s (symmetric)
  double max_linear_acceleration{};   // m/s^2
  double max_angular_acceleration{};  // rad/s^2
};

// No defaults either: robot.yaml, declared once in robot_spec_params().
struct RobotSpec {
  RectangleFootprint footprint;  // planner footprint (m)
  VelocityLimits limits;
  Pose2 laser_mount;             // base_link -> laser
  /// Boundary points the planners may check (ordered_footprint_points); robot.yaml ships 16 = 4
  /// corners + 12 edge points (a coverage gap of 0.064 m on the 0.508 x 0.430 m footprint).
  int footprint_points{};

  /// Reads robot.yaml (keys footprint.length, footprint.width, footprint.points (optional),
  /// limits.*, laser_mount.x/y/yaw). Throws ConfigError naming the key and its range.
  static RobotSpec from_config(const ConfigNode& robot_yaml);
  /// Throws std::invalid_argument naming the first value of a hand-built spec outside the range
  /// robot.yaml is held to (the same declarations).
  void validate() const;
};

/// robot.yaml's keys, members and ranges (one declaration; from_config and validate walk it).
const ParamTable<RobotSpec>& robot_spec_params();

}  // namespace ddpnav
