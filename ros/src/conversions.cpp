#include "conversions.hpp"

#include <algorithm>
#include <cmath>

namespace ddpnav::ros1 {
namespace {

void set_stamp(std_msgs::Header& header, double stamp, const std::string& frame) {
  header.stamp.fromSec(stamp);
  if (header.frame_id != frame) header.frame_id = frame;  // an equal string keeps its storage
}

void line_strip(visualization_msgs::Marker& m, int id, const std::string& frame, double stamp,
                const std::vector<Pose2>& poses, float r, float g, float b, float a, double width) {
  set_stamp(m.header, stamp, frame);
  if (m.ns != "ddpnav_rollouts") m.ns = "ddpnav_rollouts";
  m.id = id;
  m.type = visualization_msgs::Marker::LINE_STRIP;
  m.action = poses.size() >= 2 ? visualization_msgs::Marker::ADD : visualization_msgs::Marker::DELETE;
  m.pose.orientation.w = 1.0;
  m.scale.x = width;
  m.color.r = r;
  m.color.g = g;
  m.color.b = b;
  m.color.a = a;
  m.points.resize(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    m.points[i].x = poses[i].x;
    m.points[i].y = poses[i].y;
    m.points[i].z = 0.05;
  }
}

}  // namespace

double yaw_of(const geometry_msgs::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

geometry_msgs::Quaternion quaternion_of(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(0.5 * yaw);
  q.w = std::cos(0.5 * yaw);
  return q;
}

void from_ros(const sensor_msgs::LaserScan& msg, const Pose2& mount, LaserScan& out) {
  out.stamp = msg.header.stamp.toSec();
  out.angle_min = msg.angle_min;
  out.angle_increment = msg.angle_increment;
  out.range_min = msg.range_min;
  out.range_max = msg.range_max;
  out.ranges.resize(msg.ranges.size());
  std::copy(msg.ranges.begin(), msg.ranges.end(), out.ranges.begin());
  out.mount = mount;
}

void from_ros(const nav_msgs::Odometry& msg, Odometry& out) {
  out.stamp = msg.header.stamp.toSec();
  out.pose = {msg.pose.pose.position.x, msg.pose.pose.position.y, yaw_of(msg.pose.pose.orientation)};
  out.linear_velocity = msg.twist.twist.linear.x;
  out.angular_velocity = msg.twist.twist.angular.z;
}

bool finite_odometry(const Odometry& o) {
  return std::isfinite(o.pose.x) && std::isfinite(o.pose.y) && std::isfinite(o.pose.yaw) &&
         std::isfinite(o.linear_velocity) && std::isfinite(o.angular_velocity);
}

void to_ros(const VelocityCommand& c, geometry_msgs::Twist& out) {
  out.linear.x = c.linear;
  out.linear.y = out.linear.z = 0.0;
  out.angular.x = out.angular.y = 0.0;
  out.angular.z = c.angular;
}

void to_ros(const LaserScan& scan, double stamp, const std::string& frame, sensor_msgs::LaserScan& out) {
  set_stamp(out.header, stamp, frame);
  out.angle_min = static_cast<float>(scan.angle_min);
  out.angle_increment = static_cast<float>(scan.angle_increment);
  out.angle_max = static_cast<float>(scan.angle(scan.ranges.empty() ? 0 : scan.ranges.size() - 1));
  out.range_min = static_cast<float>(scan.range_min);
  out.range_max = static_cast<float>(scan.range_max);
  out.ranges.assign(scan.ranges.begin(), scan.ranges.end());
}

void to_ros(const Odometry& odom, double stamp, const std::string& odom_frame, const std::string& base_frame,
            nav_msgs::Odometry& out) {
  set_stamp(out.header, stamp, odom_frame);
  if (out.child_frame_id != base_frame) out.child_frame_id = base_frame;
  out.pose.pose.position.x = odom.pose.x;
  out.pose.pose.position.y = odom.pose.y;
  out.pose.pose.position.z = 0.0;
  out.pose.pose.orientation = quaternion_of(odom.pose.yaw);
  out.twist.twist.linear.x = odom.linear_velocity;
  out.twist.twist.angular.z = odom.angular_velocity;
}

void path_to_ros(const std::vector<Vec2>& path, const std::string& frame, double stamp, nav_msgs::Path& out) {
  set_stamp(out.header, stamp, frame);
  out.poses.resize(path.size());
  for (std::size_t i = 0; i < path.size(); ++i) {
    geometry_msgs::PoseStamped& p = out.poses[i];
    set_stamp(p.header, stamp, frame);
    p.pose.position.x = path[i].x;
    p.pose.position.y = path[i].y;
    p.pose.orientation.w = 1.0;
  }
}

void rollouts_to_ros(const PlanDiagnostics& d, const std::string& frame, double stamp, int max_samples,
                     visualization_msgs::MarkerArray& out) {
  out.markers.resize(static_cast<std::size_t>(max_samples) + 1);
  line_strip(out.markers[0], 0, frame, stamp, d.chosen, 0.1f, 0.9f, 0.1f, 1.0f, 0.04);
  static const std::vector<Pose2> none;
  const int n = d.rollouts ? static_cast<int>(d.rollouts->size()) : 0;
  for (int i = 0; i < max_samples; ++i) {
    const bool have = i < n;
    const TrajectorySample* s = have ? &(*d.rollouts)[static_cast<std::size_t>(i)] : nullptr;
    const bool valid = have && s->valid;
    line_strip(out.markers[static_cast<std::size_t>(i) + 1], i + 1, frame, stamp, have ? s->poses : none,
               valid ? 0.6f : 0.9f, valid ? 0.6f : 0.2f, valid ? 0.6f : 0.2f, 0.35f, 0.01);
  }
}

}  // namespace ddpnav::ros1
