#include "node_replica.hpp"

#include "conversions.hpp"
#include "sim/simulation_config.hpp"

namespace ddpnav::ros1 {
namespace {

/// A Controller that does per cycle what ddpnav_sim_node publishes and ddpnav_node reads.
class NodeReplica final : public Controller {
 public:
  NodeReplica(const NodeParameters& node, const ConfigStore& config, const World& world, const Pose2& lidar_mount,
              double time_origin)
      : core_(node, config), origin_(world.start.position()), time_origin_(time_origin) {
    const geometry_msgs::Quaternion q = quaternion_of(lidar_mount.yaw);  // the static TF base -> laser
    mount_ = {lidar_mount.x, lidar_mount.y, yaw_of(q)};
    goal_ = {world.goal.x - world.start.x, world.goal.y - world.start.y};  // ~goal_in_odom
  }

  void reset(Vec2) override {}

  VelocityCommand compute_command(const LaserScan& scan, const Odometry& odom) override {
    const double now = time_origin_ + odom.stamp;
    Odometry in_odom = odom;
    in_odom.pose.x -= origin_.x;
    in_odom.pose.y -= origin_.y;
    to_ros(scan, time_origin_ + scan.stamp, "front_laser", scan_msg_);
    to_ros(in_odom, now, "odom", "base_link", odom_msg_);
    ros::Time stamp;
    stamp.fromSec(now);
    const double ros_now = stamp.toSec();  // the node's clock, from /clock
    if (first_) {
      // The goal arrives while the simulator publishes the start state one period before t = 0.
      Odometry idle = in_odom;
      idle.stamp = -0.05;
      to_ros(idle, time_origin_ + idle.stamp, "odom", "base_link", idle_msg_);
      core_.on_odometry(idle_msg_, idle_msg_.header.stamp.toSec());
      core_.start_goal(goal_, idle_msg_.header.stamp.toSec());
      first_ = false;
    }
    core_.on_scan(scan_msg_, mount_, ros_now);
    core_.on_odometry(odom_msg_, ros_now);
    VelocityCommand c = core_.cycle(ros_now).command;
    core_.navigator().capture_rollouts(true);  // the graph test subscribes to the rollout markers
    geometry_msgs::Twist twist;
    to_ros(c, twist);
    return {twist.linear.x, twist.angular.z};
  }

 private:
  ControllerCore core_;
  Vec2 origin_;
  double time_origin_;
  Pose2 mount_;
  Vec2 goal_;
  bool first_ = true;
  sensor_msgs::LaserScan scan_msg_;
  nav_msgs::Odometry odom_msg_, idle_msg_;
};

}  // namespace

nlohmann::json run_through_nodes(const EpisodeJob& job, const NodeParameters& node,
                                 const std::vector<std::string>& simulation_overrides, const std::string& barn_dir,
                                 double time_origin) {
  const World world = load_world(job.world, barn_dir);
  NodeParameters simulator;
  simulator.overrides = simulation_overrides;
  const SimulationConfig simulation = SimulationConfig::from_config(make_config(simulator));
  NodeReplica replica(node, make_config(node), world, simulation.lidar.mount, time_origin);
  const EpisodeResult r = run_episode(world, replica, simulation, episode_seed(job));
  return {{"status", to_string(r.status)}, {"cycles", r.cycles}, {"time", r.time},
          {"distance", r.distance_travelled}, {"x", r.final_pose.x}, {"y", r.final_pose.y}, {"yaw", r.final_pose.yaw}};
}

}  // namespace ddpnav::ros1
