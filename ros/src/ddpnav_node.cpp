// ddpnav_node: any ddpnav planner as a ROS 1 navigation stack, the way the BARN Challenge harness
// drives one: a move_base action server, /front/scan and /odometry/filtered in, /cmd_vel out at
// 20 Hz (all names remappable). The logic lives in ControllerCore; this file only wires ROS to it.
#include <actionlib/server/action_server.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <move_base_msgs/MoveBaseAction.h>
#include <ros/ros.h>
#include <std_msgs/Float64.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <cmath>
#include <cstdio>
#include <iostream>

#include "controller_core.hpp"
#include "conversions.hpp"

namespace ddpnav::ros1 {
namespace {

using Server = actionlib::ActionServer<move_base_msgs::MoveBaseAction>;

class Node {
 public:
  Node(ros::NodeHandle& nh, ros::NodeHandle& pnh, const NodeParameters& params, const ConfigStore& config)
      : params_(params), core_(params, config), tf_listener_(tf_), server_(nh, "move_base", false) {
    mount_ = core_.robot().laser_mount;
    scan_sub_ = nh.subscribe("front/scan", 1, &Node::on_scan, this, ros::TransportHints().tcpNoDelay());
    odom_sub_ = nh.subscribe("odometry/filtered", 1, &Node::on_odometry, this, ros::TransportHints().tcpNoDelay());
    limit_sub_ = pnh.subscribe("speed_limit", 1, &Node::on_speed_limit, this);
    cmd_pub_ = nh.advertise<geometry_msgs::Twist>("cmd_vel", 1);
    path_pub_ = pnh.advertise<nav_msgs::Path>("global_path", 1, true);
    rollout_pub_ = pnh.advertise<visualization_msgs::MarkerArray>("rollouts", 1);
    diag_pub_ = nh.advertise<diagnostic_msgs::DiagnosticArray>("diagnostics", 1);
    prepare_diagnostics();
    server_.registerGoalCallback([this](Server::GoalHandle g) { on_goal(g); });
    server_.registerCancelCallback([this](Server::GoalHandle g) { on_cancel(g); });
    server_.start();
    timer_ = nh.createTimer(ros::Duration(1.0 / params.control_rate), &Node::on_timer, this);
    if (params.sync_inputs) fallback_ = nh.createWallTimer(ros::WallDuration(0.01), &Node::on_fallback, this);
    ROS_INFO("ddpnav_node: planner %s, max speed %.2f m/s, %.0f Hz, watchdog %.2f s", params.planner.c_str(),
             params.max_speed, params.control_rate, params.watchdog_timeout);
  }

 private:
  void on_scan(const sensor_msgs::LaserScan& msg) {
    if (!mount_from_tf_) find_laser_mount(msg.header.frame_id);
    core_.on_scan(msg, mount_, ros::Time::now().toSec());
    fresh_scan_ = true;
    try_cycle();
  }
  void on_odometry(const nav_msgs::Odometry& msg) {
    core_.on_odometry(msg, ros::Time::now().toSec());
    try_cycle();
  }
  void on_speed_limit(const std_msgs::Float64& msg) {
    try {
      core_.set_speed_limit(msg.data);
    } catch (const std::invalid_argument& e) {
      ROS_WARN("ddpnav_node: ignored speed limit: %s", e.what());
    }
  }

  /// base_link -> laser from TF (static, so looked up until found); robot.yaml's mount until then.
  void find_laser_mount(const std::string& laser_frame) {
    try {
      const auto t = tf_.lookupTransform(params_.base_frame, laser_frame, ros::Time(0)).transform;
      mount_ = {t.translation.x, t.translation.y, yaw_of(t.rotation)};
      mount_from_tf_ = true;
    } catch (const tf2::TransformException& e) {
      ROS_WARN_THROTTLE(5.0, "ddpnav_node: no TF %s -> %s yet (%s); using robot.yaml laser_mount",
                        params_.base_frame.c_str(), laser_frame.c_str(), e.what());
    }
  }

  /// The goal in the odometry frame, or a reason to reject it.
  bool goal_in_odom(const geometry_msgs::PoseStamped& target, Vec2& goal, std::string& reason) {
    const std::string& frame = target.header.frame_id;
    const auto& p = target.pose.position;
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return reason = "goal position is not finite", false;
    if (frame.empty()) return reason = "goal has no frame_id (expected '" + params_.odom_frame + "')", false;
    if (frame == params_.odom_frame) return goal = {p.x, p.y}, true;
    try {
      const auto t = tf_.lookupTransform(params_.odom_frame, frame, ros::Time(0)).transform;
      const double yaw = yaw_of(t.rotation), c = std::cos(yaw), s = std::sin(yaw);
      goal = {t.translation.x + c * p.x - s * p.y, t.translation.y + s * p.x + c * p.y};
      return true;
    } catch (const tf2::TransformException& e) {
      reason = "goal frame '" + frame + "' cannot be transformed to '" + params_.odom_frame + "': " + e.what();
      return false;
    }
  }

  void on_goal(Server::GoalHandle g) {
    Vec2 goal;
    std::string reason;
    if (!goal_in_odom(g.getGoal()->target_pose, goal, reason)) {
      ROS_WARN("ddpnav_node: goal rejected: %s", reason.c_str());
      g.setRejected(move_base_msgs::MoveBaseResult(), reason);
      return;
    }
    if (has_goal_) active_.setCanceled(move_base_msgs::MoveBaseResult(), "preempted by a newer goal");
    active_ = g;
    has_goal_ = true;
    active_.setAccepted("goal accepted");
    core_.start_goal(goal, ros::Time::now().toSec());
    ROS_INFO("ddpnav_node: goal (%.2f, %.2f) in %s", goal.x, goal.y, params_.odom_frame.c_str());
  }

  void on_cancel(Server::GoalHandle g) {
    if (!has_goal_ || g != active_) return;
    core_.stop_goal();  // the next cycle sends a zero command
    active_.setCanceled(move_base_msgs::MoveBaseResult(), "canceled: stopping");
    has_goal_ = false;
  }

  // With ~sync_inputs (a lock-step simulator), a cycle that is due runs once this cycle's odometry
  // and a new scan are in, whichever of them and the timer comes last: the messages travel on
  // separate connections, so the clock may overtake them. A wall-clock fallback runs it anyway
  // after 40 ms (inputs that never come are then judged by the watchdog).
  void on_timer(const ros::TimerEvent&) {
    if (pending_) run_cycle();  // the inputs of the last one never came
    due_ = ros::Time::now();
    pending_ = true;
    pending_since_ = ros::WallTime::now();
    if (!params_.sync_inputs) run_cycle();
    else try_cycle();
  }
  void try_cycle() {
    if (pending_ && params_.sync_inputs && fresh_scan_ && core_.odometry().stamp >= due_.toSec() - 1e-9) run_cycle();
  }
  void on_fallback(const ros::WallTimerEvent&) {
    if (pending_ && (ros::WallTime::now() - pending_since_).toSec() > 0.04) run_cycle();
  }

  void run_cycle() {
    pending_ = false;
    fresh_scan_ = false;
    const ros::Time now = due_;
    const CycleOutput& out = core_.cycle(now.toSec());
    to_ros(out.command, twist_);
    cmd_pub_.publish(twist_);
    if (has_goal_) report_goal(out, now);
    if (out.input != InputProblem::ok && has_goal_)
      ROS_WARN_THROTTLE(1.0, "ddpnav_node: %s: zero velocity until it recovers", to_string(out.input));
    if (out.input != last_input_ && out.input == InputProblem::ok && has_goal_)
      ROS_INFO("ddpnav_node: inputs back, navigating again");
    last_input_ = out.input;
    publish_visuals(now);
    add_to_diagnostics(out, now);
  }

  void report_goal(const CycleOutput& out, const ros::Time& now) {
    const Odometry& o = core_.odometry();
    feedback_.base_position.header.stamp = now;
    feedback_.base_position.header.frame_id = params_.odom_frame;
    feedback_.base_position.pose.position.x = o.pose.x;
    feedback_.base_position.pose.position.y = o.pose.y;
    feedback_.base_position.pose.orientation = quaternion_of(o.pose.yaw);
    active_.publishFeedback(feedback_);
    if (!out.goal_ended) return;
    if (out.goal == GoalState::succeeded) active_.setSucceeded(move_base_msgs::MoveBaseResult(), "reached the goal");
    else active_.setAborted(move_base_msgs::MoveBaseResult(), out.reason);
    has_goal_ = false;
  }

  void publish_visuals(const ros::Time& now) {
    const CycleTrace& trace = core_.navigator().last_cycle();
    if (trace.replanned && path_pub_.getNumSubscribers() > 0) {
      path_to_ros(core_.navigator().global_path(), params_.odom_frame, now.toSec(), path_);
      path_pub_.publish(path_);
    }
    const bool want_rollouts = rollout_pub_.getNumSubscribers() > 0;
    core_.navigator().capture_rollouts(want_rollouts);
    if (want_rollouts) {
      rollouts_to_ros(trace.diagnostics, params_.odom_frame, now.toSec(), params_.max_rollout_markers, markers_);
      rollout_pub_.publish(markers_);
    }
  }

  void prepare_diagnostics() {
    auto& s = diagnostics_.status.emplace_back();
    s.name = "ddpnav_node: control cycle";
    s.hardware_id = "ddpnav";
    for (const char* key : {"planner", "cycle_ms_mean", "cycle_ms_max", "mode", "input", "distance_to_goal"}) {
      auto& kv = s.values.emplace_back();
      kv.key = key;
      kv.value.reserve(64);
    }
    s.values[0].value = params_.planner;
    s.message.reserve(64);
  }

  void set_value(int i, const char* format, double x) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, format, x);
    diagnostics_.status[0].values[static_cast<std::size_t>(i)].value.assign(buffer);
  }

  /// The cycle time as a diagnostic (diagnostic_msgs on /diagnostics), once a second of ROS time.
  void add_to_diagnostics(const CycleOutput& out, const ros::Time& now) {
    cycle_ms_sum_ += out.cycle_ms;
    cycle_ms_max_ = std::max(cycle_ms_max_, out.cycle_ms);
    ++cycles_;
    if ((now - last_diagnostics_).toSec() < 1.0) return;
    auto& s = diagnostics_.status[0];
    s.level = out.input == InputProblem::ok ? diagnostic_msgs::DiagnosticStatus::OK : diagnostic_msgs::DiagnosticStatus::WARN;
    s.message.assign(to_string(out.input));
    set_value(1, "%.3f", cycle_ms_sum_ / cycles_);
    set_value(2, "%.3f", cycle_ms_max_);
    s.values[3].value.assign(to_string(core_.navigator().last_cycle().diagnostics.mode));
    s.values[4].value.assign(to_string(out.input));
    set_value(5, "%.3f", out.distance_to_goal);
    diagnostics_.header.stamp = now;
    diag_pub_.publish(diagnostics_);
    last_diagnostics_ = now;
    cycle_ms_sum_ = cycle_ms_max_ = 0.0;
    cycles_ = 0;
  }

  NodeParameters params_;
  ControllerCore core_;
  tf2_ros::Buffer tf_;
  tf2_ros::TransformListener tf_listener_;
  Server server_;
  Server::GoalHandle active_;
  bool has_goal_ = false;
  Pose2 mount_;
  bool mount_from_tf_ = false;
  InputProblem last_input_ = InputProblem::ok;
  ros::Subscriber scan_sub_, odom_sub_, limit_sub_;
  ros::Publisher cmd_pub_, path_pub_, rollout_pub_, diag_pub_;
  ros::Timer timer_;
  ros::WallTimer fallback_;
  ros::Time due_;  // when the pending cycle was due
  ros::WallTime pending_since_;
  bool pending_ = false, fresh_scan_ = false;
  geometry_msgs::Twist twist_;
  move_base_msgs::MoveBaseFeedback feedback_;
  nav_msgs::Path path_;
  visualization_msgs::MarkerArray markers_;
  diagnostic_msgs::DiagnosticArray diagnostics_;
  ros::Time last_diagnostics_;
  double cycle_ms_sum_ = 0.0, cycle_ms_max_ = 0.0;
  int cycles_ = 0;
};

}  // namespace
}  // namespace ddpnav::ros1

int main(int argc, char** argv) {
  ros::init(argc, argv, "ddpnav_node");
  ros::NodeHandle nh, pnh("~");
  std::unique_ptr<ddpnav::ros1::Node> node;
  try {
    const ddpnav::ros1::NodeParameters params = ddpnav::ros1::read_node_parameters(pnh);
    node = std::make_unique<ddpnav::ros1::Node>(nh, pnh, params, ddpnav::ros1::make_config(params));
  } catch (const std::exception& e) {  // ParameterError, ConfigError, unknown planner, bad speed
    std::cerr << "ddpnav_node: " << e.what() << std::endl;
    return 2;
  }
  ros::spin();
  return 0;
}
