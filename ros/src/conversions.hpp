// Between ROS 1 messages and ddpnav's robot-boundary messages (src/msgs): scan and odometry in, the
// command out, the path and rollouts for RViz. Every function writes into storage the caller keeps,
// so a running node converts without allocating once the sizes have settled.
#pragma once

#include <geometry_msgs/Quaternion.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <sensor_msgs/LaserScan.h>
#include <visualization_msgs/MarkerArray.h>

#include <string>
#include <vector>

#include "msgs/messages.hpp"
#include "planning/planner.hpp"

namespace ddpnav::ros1 {

/// Yaw of a (planar) orientation; atan2 form, so a non-unit quaternion still gives its heading.
double yaw_of(const geometry_msgs::Quaternion& q);
geometry_msgs::Quaternion quaternion_of(double yaw);

/// msg -> out: ranges copied (resized only when the beam count changes), stamp in seconds, the
/// laser's mount on the base as given (from TF or robot.yaml).
void from_ros(const sensor_msgs::LaserScan& msg, const Pose2& mount, LaserScan& out);
/// Pose and body velocities; NaN and inf pass through (the caller's watchdog judges them).
void from_ros(const nav_msgs::Odometry& msg, Odometry& out);
/// True when pose and twist are all finite.
bool finite_odometry(const Odometry& odom);

void to_ros(const VelocityCommand& command, geometry_msgs::Twist& out);
/// The other way, for the simulator node. `stamp` is ROS time in seconds.
void to_ros(const LaserScan& scan, double stamp, const std::string& frame, sensor_msgs::LaserScan& out);
void to_ros(const Odometry& odom, double stamp, const std::string& odom_frame, const std::string& base_frame,
            nav_msgs::Odometry& out);

/// The global path as a nav_msgs/Path in `frame` (poses storage reused).
void path_to_ros(const std::vector<Vec2>& path, const std::string& frame, double stamp, nav_msgs::Path& out);
/// Rollouts for RViz: marker 0 is the chosen trajectory (green), then up to `max_samples` sampled
/// rollouts (grey; red when invalid). Markers beyond this cycle's count are sent as DELETE so the
/// array keeps its size and nothing stale stays on screen.
void rollouts_to_ros(const PlanDiagnostics& diagnostics, const std::string& frame, double stamp, int max_samples,
                     visualization_msgs::MarkerArray& out);

}  // namespace ddpnav::ros1
