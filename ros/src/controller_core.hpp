// The node's logic without its ROS wiring: the latest scan and odometry, the watchdog, the goal's
// life (active, succeeded, aborted with a reason) and one control cycle through the Navigator. The
// node (ddpnav_node.cpp) only moves messages in and out; tests drive this class directly.
#pragma once

#include <nav_msgs/Odometry.h>
#include <sensor_msgs/LaserScan.h>

#include <memory>

#include "navigation/navigator.hpp"
#include "parameters.hpp"

namespace ddpnav::ros1 {

/// Why a cycle sent a zero command instead of planning (ok: it planned).
enum class InputProblem { ok, no_scan, no_odometry, stale_scan, stale_odometry, bad_odometry, bad_scan };
const char* to_string(InputProblem problem);

enum class GoalState { idle, active, succeeded, aborted };

struct CycleOutput {
  VelocityCommand command;
  InputProblem input = InputProblem::ok;
  GoalState goal = GoalState::idle;
  bool goal_ended = false;          // this cycle ended the goal (succeeded or aborted)
  const char* reason = "";          // why it was aborted (static text)
  double distance_to_goal = 0.0;    // m, in the odometry frame
  double cycle_ms = 0.0;            // wall time of the cycle
};

class ControllerCore {
 public:
  /// Builds the planner and navigator from `config`. Throws ConfigError / std::invalid_argument.
  ControllerCore(const NodeParameters& params, const ConfigStore& config);

  /// Keeps the latest messages (converted into preallocated storage). `now` is the ROS time (s)
  /// of arrival; a message without a stamp is taken as stamped then.
  void on_scan(const sensor_msgs::LaserScan& msg, const Pose2& laser_mount, double now);
  void on_odometry(const nav_msgs::Odometry& msg, double now);

  /// A new goal in the odometry frame (replaces any active one).
  void start_goal(Vec2 goal_in_odom, double now);
  /// Preempt or cancel: the next cycles send zero commands.
  void stop_goal();

  /// One control cycle at ROS time `now` (s): a zero command without an active goal or with a
  /// stale or non-finite input, otherwise the navigator's command.
  const CycleOutput& cycle(double now);

  void set_speed_limit(double limit) { navigator_->planner().set_speed_limit(limit); }
  const Navigator& navigator() const { return *navigator_; }
  Navigator& navigator() { return *navigator_; }
  const Odometry& odometry() const { return odom_; }
  Vec2 goal() const { return goal_; }
  GoalState goal_state() const { return out_.goal; }
  const RobotSpec& robot() const { return robot_; }

 private:
  InputProblem check_inputs(double now) const;
  void watch_progress(double now);

  NodeParameters params_;
  RobotSpec robot_;
  std::unique_ptr<Navigator> navigator_;
  LaserScan scan_;
  Odometry odom_;
  bool have_scan_ = false, have_odom_ = false, scan_ok_ = false;
  double scan_time_ = 0.0, odom_time_ = 0.0;  // ROS time the watchdog compares with now
  Vec2 goal_;
  double best_distance_ = 0.0, best_time_ = 0.0;  // progress watch
  CycleOutput out_;
};

}  // namespace ddpnav::ros1
