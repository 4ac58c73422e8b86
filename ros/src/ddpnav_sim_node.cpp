// ddpnav_sim_node: ddpnav's simulator as a ROS 1 robot, so the whole graph runs without Gazebo and
// faster than real time. It runs the same episode loop as `ddpnav run` (sim/episode.hpp), with the
// controller on the far side of ROS: at each 20 Hz control cycle it publishes the scan, odometry,
// TF odom -> base_link and ground truth, advances /clock to the cycle's time and waits for the
// /cmd_vel that answers it (lock-step), so a slow machine changes nothing. The odom frame starts at
// the robot's start position with world-aligned axes, as in the BARN harness (goal (0, 10) in odom).
// Odometry and TF carry the plant's own estimate (it drifts from the truth under the gazebo, field
// and ode profiles); ~ground_truth carries the true pose, which the harness client judges.
#include <actionlib_msgs/GoalStatusArray.h>
#include <geometry_msgs/TransformStamped.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <std_msgs/Bool.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <algorithm>
#include <cmath>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <iostream>
#include <mutex>
#include <vector>

#include "bench/episode_job.hpp"
#include "conversions.hpp"
#include "parameters.hpp"
#include "sim/episode.hpp"
#include "sim/lidar.hpp"
#include "sim/simulation_config.hpp"

namespace ddpnav::ros1 {
namespace {

struct SimParameters {
  std::string world = "barn:0";
  std::string barn_dir;
  std::string plant;               // plant profile (config/plants/NAME.yaml, as --plant); empty: plant.yaml's
  EpisodeJob job;                  // world, seed, trial: the seeds `ddpnav run` would use
  double time_origin = 1.0;        // s: ROS time of the episode's t = 0 (ROS time 0 means "unset")
  double answer_timeout = 2.0;     // s of wall time to wait for a /cmd_vel before going on
  double linger = 30.0;            // s of sim time the clock keeps running after the episode
  bool wait_for_goal = true;       // start when move_base reports an active goal
  std::string odom_frame = "odom", base_frame = "base_link", laser_frame = "front_laser";
};

/// The ROS side of the episode loop: a Controller whose commands come over /cmd_vel.
class RosRobot final : public Controller {
 public:
  RosRobot(ros::NodeHandle& nh, ros::NodeHandle& pnh, const SimParameters& p, const World& world)
      : p_(p), origin_(world.start.position()) {
    clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 1);
    scan_pub_ = nh.advertise<sensor_msgs::LaserScan>("front/scan", 1);
    odom_pub_ = nh.advertise<nav_msgs::Odometry>("odometry/filtered", 1);
    truth_pub_ = pnh.advertise<nav_msgs::Odometry>("ground_truth", 100);
    collision_pub_ = nh.advertise<std_msgs::Bool>("collision", 1, true);
    cmd_sub_ = nh.subscribe("cmd_vel", 10, &RosRobot::on_command, this, ros::TransportHints().tcpNoDelay());
    status_sub_ = nh.subscribe("move_base/status", 10, &RosRobot::on_status, this);
    round_trip_ms_.reserve(4096);
  }

  void reset(Vec2) override {}

  /// Publishes the cycle's inputs and clock, then waits for the answering command.
  VelocityCommand compute_command(const LaserScan& scan, const Odometry& odom) override {
    const std::uint64_t before = answers();
    const auto t0 = std::chrono::steady_clock::now();
    publish(scan, odom, truth_, false);
    last_odom_ = odom;
    last_scan_.ranges.assign(scan.ranges.begin(), scan.ranges.end());  // storage kept: no allocation
    last_scan_.stamp = scan.stamp;
    VelocityCommand c = wait_for_answer(before);
    round_trip_ms_.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    return c;
  }

  /// One cycle's messages; the clock goes last so the inputs are there when the node's timer fires.
  void publish(const LaserScan& scan, const Odometry& odom, const Pose2& truth, bool collided) {
    const double now = p_.time_origin + odom.stamp;
    Odometry in_odom = odom;
    in_odom.pose.x -= origin_.x;
    in_odom.pose.y -= origin_.y;
    to_ros(scan, p_.time_origin + scan.stamp, p_.laser_frame, scan_msg_);
    to_ros(in_odom, now, p_.odom_frame, p_.base_frame, odom_msg_);
    Odometry truth_odom = odom;  // the true pose; the twist is the plant's reported one
    truth_odom.pose = truth;
    to_ros(truth_odom, now, "world", p_.base_frame, truth_msg_);
    tf_.header = odom_msg_.header;
    tf_.child_frame_id = p_.base_frame;
    tf_.transform.translation.x = in_odom.pose.x;
    tf_.transform.translation.y = in_odom.pose.y;
    tf_.transform.rotation = odom_msg_.pose.pose.orientation;
    scan_pub_.publish(scan_msg_);
    odom_pub_.publish(odom_msg_);
    truth_pub_.publish(truth_msg_);
    if (tf_.header.stamp > last_tf_stamp_) broadcaster_.sendTransform(tf_);  // tf2 warns on a repeated stamp
    last_tf_stamp_ = tf_.header.stamp;
    if (collided) {
      std_msgs::Bool hit;
      hit.data = true;
      collision_pub_.publish(hit);
    }
    clock_.clock.fromSec(now);
    clock_pub_.publish(clock_);
  }

  /// Blocks until move_base reports an active goal (or shutdown), publishing the start state.
  void wait_for_goal(const LaserScan& scan, const Odometry& start) {
    Odometry idle = start;
    idle.stamp = -0.05;  // one control period before t = 0: the node's timer fires again at t = 0
    LaserScan idle_scan = scan;
    idle_scan.stamp = idle.stamp;
    while (ros::ok() && p_.wait_for_goal && !goal_active_) {
      publish(idle_scan, idle, start.pose, false);
      ros::WallDuration(0.05).sleep();
    }
  }

  VelocityCommand wait_for_answer(std::uint64_t before) {
    std::unique_lock<std::mutex> lock(mutex_);
    const bool answered = answered_.wait_for(lock, std::chrono::duration<double>(p_.answer_timeout),
                                             [&] { return answers_ > before || !ros::ok(); });
    if (!answered) ROS_WARN_THROTTLE(5.0, "ddpnav_sim_node: no /cmd_vel within %.1f s; going on", p_.answer_timeout);
    return command_;
  }

  std::uint64_t answers() {
    std::lock_guard<std::mutex> lock(mutex_);
    return answers_;
  }
  std::vector<double>& round_trip_ms() { return round_trip_ms_; }
  /// run_episode's truth observer: the true pose of the cycle about to be computed.
  void set_truth(const Pose2& pose) { truth_ = pose; }
  const Pose2& truth() const { return truth_; }
  /// The odometry of the last cycle (the plant's estimate, not the truth).
  const Odometry& last_odometry() const { return last_odom_; }
  /// The scan of the last cycle (geometry fields as the first one's).
  LaserScan& last_scan() { return last_scan_; }

 private:
  void on_command(const geometry_msgs::Twist& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    command_ = {msg.linear.x, msg.angular.z};
    ++answers_;
    answered_.notify_all();
  }
  void on_status(const actionlib_msgs::GoalStatusArray& msg) {
    for (const auto& s : msg.status_list)
      if (s.status == actionlib_msgs::GoalStatus::ACTIVE) goal_active_ = true;
  }

  SimParameters p_;
  Vec2 origin_;
  ros::Publisher clock_pub_, scan_pub_, odom_pub_, truth_pub_, collision_pub_;
  ros::Subscriber cmd_sub_, status_sub_;
  tf2_ros::TransformBroadcaster broadcaster_;
  rosgraph_msgs::Clock clock_;
  sensor_msgs::LaserScan scan_msg_;
  nav_msgs::Odometry odom_msg_, truth_msg_;
  geometry_msgs::TransformStamped tf_;
  ros::Time last_tf_stamp_;
  std::mutex mutex_;
  std::condition_variable answered_;
  VelocityCommand command_;
  std::uint64_t answers_ = 0;
  std::atomic<bool> goal_active_{false};
  std::vector<double> round_trip_ms_;
  LaserScan last_scan_;
  Pose2 truth_;
  Odometry last_odom_;
};

SimParameters read_sim_parameters(ros::NodeHandle& pnh) {
  SimParameters p;
  p.world = string_parameter(pnh, "world", p.world);
  p.barn_dir = string_parameter(pnh, "barn_dir", "");
  if (p.barn_dir.empty()) p.barn_dir = DDPNAV_BARN_DIR;
  p.plant = string_parameter(pnh, "plant", p.plant);
  if (p.plant == "default") p.plant.clear();
  p.job.world = p.world;
  p.job.seed = static_cast<std::uint64_t>(number_parameter(pnh, "seed", 1.0, 0.0, 2147483647.0));
  p.job.trial = static_cast<int>(number_parameter(pnh, "trial", 0.0, 0.0, 1e6));
  p.time_origin = number_parameter(pnh, "time_origin", p.time_origin, 1.0, 1e6);
  p.answer_timeout = number_parameter(pnh, "answer_timeout", p.answer_timeout, 0.01, 600.0);
  p.linger = number_parameter(pnh, "linger", p.linger, 0.0, 3600.0);
  pnh.param("wait_for_goal", p.wait_for_goal, p.wait_for_goal);
  return p;
}

/// The laser's view from the start pose (noise-free), for the wait before the episode.
LaserScan start_scan(const World& world, const SimulationConfig& config) {
  const CylinderIndex index(world.cylinders);
  const Lidar lidar(config.lidar);
  LaserScan scan;
  lidar.prepare(scan);
  lidar.scan(index, world.start, 0.0, nullptr, scan);
  return scan;
}

/// The body-frame motion of one period under command c (unicycle, heading at the arc's midpoint).
Pose2 kinematic_step(const VelocityCommand& c, double dt) {
  const double turn = c.angular * dt;
  return {std::cos(0.5 * turn) * c.linear * dt, std::sin(0.5 * turn) * c.linear * dt, turn};
}

/// Where the episode's odometry estimate ends: the last cycle's estimate moved by the true motion
/// from that cycle to the end of the episode.
Pose2 final_estimate(const Pose2& truth_then, const Pose2& truth_end, const Pose2& estimate_then) {
  const Vec2 d = truth_then.inverse_transform(truth_end.position());
  return estimate_then.compose({d.x, d.y, wrap_angle(truth_end.yaw - truth_then.yaw)});
}

/// After the episode the clock goes on (lock-step) for `linger` s, so the harness client and the
/// node see the end. After a success the robot follows its commands kinematically (no collision
/// test: the verdict is in), truth and estimate alike, so the node can reach its own goal
/// tolerance and end the action as succeeded, as a Gazebo robot does after run.py's verdict.
/// After a collision or a timeout it stands still.
void linger(RosRobot& robot, const SimParameters& p, const EpisodeResult& result, const World& world,
            const SimulationConfig& simulation) {
  const CylinderIndex index(world.cylinders);
  const Lidar lidar(simulation.lidar);
  LaserScan& scan = robot.last_scan();
  lidar.prepare(scan);
  Odometry odom = robot.last_odometry();
  odom.pose = final_estimate(robot.truth(), result.final_pose, odom.pose);
  odom.linear_velocity = odom.angular_velocity = 0.0;
  Pose2 truth = result.final_pose;
  const bool collided = result.status == EpisodeStatus::collision;
  const bool moving = result.status == EpisodeStatus::success;
  const double period = 1.0 / simulation.control_rate;
  VelocityCommand command;
  for (double t = result.sim_time; t <= result.sim_time + p.linger && ros::ok(); t += period) {
    if (moving) {
      const Pose2 step = kinematic_step(command, period);
      truth = truth.compose(step);
      odom.pose = odom.pose.compose(step);
      odom.linear_velocity = command.linear;
      odom.angular_velocity = command.angular;
    }
    odom.stamp = t;
    lidar.scan(index, truth, t, nullptr, scan);
    const std::uint64_t before = robot.answers();
    robot.publish(scan, odom, truth, collided);
    command = robot.wait_for_answer(before);
  }
}

/// The episode's verdict as ~result, set in one call so that a reader never sees half of it.
void set_result_parameters(ros::NodeHandle& pnh, const EpisodeResult& r, std::vector<double>& trips) {
  XmlRpc::XmlRpcValue v;
  v["status"] = to_string(r.status);
  v["time"] = r.time;
  v["score"] = r.score;
  v["cycles"] = r.cycles;
  v["distance"] = r.distance_travelled;  // with cycles: how closely `ddpnav run` is matched
  for (int i = 0; i < 3; ++i) v["final_pose"][i] = i == 0 ? r.final_pose.x : i == 1 ? r.final_pose.y : r.final_pose.yaw;
  std::sort(trips.begin(), trips.end());
  v["round_trip_ms_median"] = trips.empty() ? 0.0 : trips[trips.size() / 2];
  v["round_trip_ms_max"] = trips.empty() ? 0.0 : trips.back();
  pnh.setParam("result", v);
  ROS_INFO("ddpnav_sim_node: %s after %.2f s (score %.4f), %d cycles, cmd_vel round trip median %.3f ms, max %.3f ms",
           to_string(r.status).c_str(), r.time, r.score, r.cycles, static_cast<double>(v["round_trip_ms_median"]),
           static_cast<double>(v["round_trip_ms_max"]));
}

int run(ros::NodeHandle& nh, ros::NodeHandle& pnh) {
  const SimParameters p = read_sim_parameters(pnh);
  NodeParameters config_params;
  config_params.config_dir = string_parameter(pnh, "config_dir", "");
  config_params.overrides = read_config_overrides(pnh);
  // ~plant as `ddpnav run --plant`: an unknown profile fails below with the CLI's message.
  if (!p.plant.empty()) config_params.overrides.push_back("plant.profile=" + p.plant);
  const ConfigStore config = make_config(config_params);
  const World world = load_world(p.world, p.barn_dir);
  const SimulationConfig simulation = SimulationConfig::from_config(config);
  const std::uint64_t seed = episode_seed(p.job);
  pnh.setParam("episode_seed", std::to_string(seed));  // the planner seed `ddpnav run` would use
  pnh.setParam("optimal_time", world.optimal_time);
  pnh.setParam("goal_in_odom", std::vector<double>{world.goal.x - world.start.x, world.goal.y - world.start.y});

  tf2_ros::StaticTransformBroadcaster static_tf;
  geometry_msgs::TransformStamped mount;
  mount.header.stamp.fromSec(p.time_origin);
  mount.header.frame_id = p.base_frame;
  mount.child_frame_id = p.laser_frame;
  mount.transform.translation.x = simulation.lidar.mount.x;
  mount.transform.translation.y = simulation.lidar.mount.y;
  mount.transform.rotation = quaternion_of(simulation.lidar.mount.yaw);
  static_tf.sendTransform(mount);

  RosRobot robot(nh, pnh, p, world);
  ros::AsyncSpinner spinner(1);
  spinner.start();
  Odometry start;
  start.pose = world.start;
  const LaserScan first = start_scan(world, simulation);
  robot.last_scan() = first;
  robot.wait_for_goal(first, start);
  if (!ros::ok()) return 0;
  ROS_INFO("ddpnav_sim_node: %s, plant %s, seed %llu: episode starts", p.world.c_str(), simulation.plant_profile.c_str(),
           static_cast<unsigned long long>(seed));
  const EpisodeResult result =
      run_episode(world, robot, simulation, seed, {}, [&robot](double, const Pose2& truth) { robot.set_truth(truth); });
  set_result_parameters(pnh, result, robot.round_trip_ms());
  linger(robot, p, result, world, simulation);
  ros::waitForShutdown();
  return 0;
}

}  // namespace
}  // namespace ddpnav::ros1

int main(int argc, char** argv) {
  ros::init(argc, argv, "ddpnav_sim");
  ros::NodeHandle nh, pnh("~");
  try {
    return ddpnav::ros1::run(nh, pnh);
  } catch (const std::exception& e) {  // bad parameter, world or configuration
    std::cerr << "ddpnav_sim_node: " << e.what() << std::endl;
    return 2;
  }
}
