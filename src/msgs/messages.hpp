// The messages that cross the robot boundary, as on a real robot: laser scan and odometry in, a
// velocity command out. The simulator produces and consumes them; the planner side never sees more.
#pragma once

#include <cstdint>
#include <vector>

#include "geometry/geometry.hpp"

namespace ddpnav {

/// A planar laser scan in the sensor frame, with the semantics of sensor_msgs/LaserScan.
/// Beam i points at angle_min + i * angle_increment. A beam that hits nothing reports +infinity,
/// as a Hokuyo driver does; a reading outside [range_min, range_max] is invalid.
struct LaserScan {
  double stamp = 0.0;            // s, simulated or robot clock
  double angle_min = 0.0;        // rad
  double angle_increment = 0.0;  // rad
  double range_min = 0.0;        // m
  double range_max = 0.0;        // m
  std::vector<float> ranges;     // m
  /// Sensor pose in the robot base frame (the static transform base_link -> laser).
  Pose2 mount;

  double angle(std::size_t i) const { return angle_min + angle_increment * static_cast<double>(i); }
};

/// Odometry: the base pose in the odometry frame and the measured body velocities.
struct Odometry {
  double stamp = 0.0;  // s
  Pose2 pose;          // odometry frame
  double linear_velocity = 0.0;   // m/s, body x
  double angular_velocity = 0.0;  // rad/s
};

/// A body-velocity command (geometry_msgs/Twist restricted to the plane).
struct VelocityCommand {
  double linear = 0.0;   // m/s
  double angular = 0.0;  // rad/s
  constexpr bool operator==(const VelocityCommand&) const = default;
};

/// What drives a robot: given the latest scan and odometry, the next command. The navigator is one;
/// scripted drivers in tests are others. The simulator depends only on this interface.
class Controller {
 public:
  virtual ~Controller() = default;
  /// Called once before an episode, with the goal in the odometry frame.
  virtual void reset(Vec2 goal_in_odom) = 0;
  virtual VelocityCommand compute_command(const LaserScan& scan, const Odometry& odom) = 0;
};

}  // namespace ddpnav
