#include "controller_core.hpp"

#include <chrono>
#include <cmath>

#include "conversions.hpp"
#include "perception/scan_processing.hpp"
#include "planning/planner_registry.hpp"

namespace ddpnav::ros1 {

const char* to_string(InputProblem p) {
  switch (p) {
    case InputProblem::ok: return "ok";
    case InputProblem::no_scan: return "no scan yet";
    case InputProblem::no_odometry: return "no odometry yet";
    case InputProblem::stale_scan: return "scan older than the watchdog timeout";
    case InputProblem::stale_odometry: return "odometry older than the watchdog timeout";
    case InputProblem::bad_odometry: return "odometry with a non-finite value";
    case InputProblem::bad_scan: return "scan with unusable geometry (non-finite or empty)";
  }
  return "unknown";
}

ControllerCore::ControllerCore(const NodeParameters& params, const ConfigStore& config)
    : params_(params), robot_(RobotSpec::from_config(config.get("robot"))) {
  if (!(params.max_speed > 0.0 && params.max_speed <= robot_.limits.max_linear_velocity))
    throw std::invalid_argument("max_speed " + std::to_string(params.max_speed) + " m/s outside (0, " +
                                std::to_string(robot_.limits.max_linear_velocity) +
                                "] (robot.yaml limits.max_linear_velocity)");
  PlannerOptions options;
  options.max_speed = params.max_speed;
  options.seed = params.seed;
  options.robot = robot_;
  const ConfigNode navigation_yaml = config.get("navigation");
  navigator_ = std::make_unique<Navigator>(make_planner(params.planner, config, options), robot_,
                                           NavigatorConfig::from_config(navigation_yaml), navigation_yaml,
                                           params.max_speed);
  navigator_->planner().set_speed_limit(params.speed_limit);
  scan_.ranges.reserve(4096);
}

void ControllerCore::on_scan(const sensor_msgs::LaserScan& msg, const Pose2& mount, double now) {
  from_ros(msg, mount, scan_);
  have_scan_ = true;
  scan_time_ = msg.header.stamp.isZero() ? now : scan_.stamp;
  if (msg.header.stamp.isZero()) scan_.stamp = now;
  try {
    validate_scan_fields(scan_);  // throws only for a scan the navigator could not read at all
    scan_ok_ = true;
  } catch (const ScanError&) {
    scan_ok_ = false;
  }
}

void ControllerCore::on_odometry(const nav_msgs::Odometry& msg, double now) {
  from_ros(msg, odom_);
  have_odom_ = true;
  odom_time_ = msg.header.stamp.isZero() ? now : odom_.stamp;
  if (msg.header.stamp.isZero()) odom_.stamp = now;
}

void ControllerCore::start_goal(Vec2 goal, double now) {
  goal_ = goal;
  navigator_->reset(goal);
  out_.goal = GoalState::active;
  out_.reason = "";
  best_distance_ = have_odom_ ? distance(odom_.pose.position(), goal) : INFINITY;
  best_time_ = now;
}

void ControllerCore::stop_goal() {
  if (out_.goal == GoalState::active) out_.goal = GoalState::idle;
}

InputProblem ControllerCore::check_inputs(double now) const {
  if (!have_odom_) return InputProblem::no_odometry;
  if (!have_scan_) return InputProblem::no_scan;
  if (!finite_odometry(odom_)) return InputProblem::bad_odometry;
  if (!scan_ok_) return InputProblem::bad_scan;
  // A stamp in the future (clock skew) is no fresher than now; NaN fails the comparison: stale.
  if (!(now - odom_time_ <= params_.watchdog_timeout)) return InputProblem::stale_odometry;
  if (!(now - scan_time_ <= params_.watchdog_timeout)) return InputProblem::stale_scan;
  return InputProblem::ok;
}

void ControllerCore::watch_progress(double now) {
  if (out_.distance_to_goal < best_distance_ - params_.progress_distance || !std::isfinite(best_distance_)) {
    best_distance_ = out_.distance_to_goal;
    best_time_ = now;
  } else if (now - best_time_ > params_.give_up_time) {
    out_.goal = GoalState::aborted;
    out_.goal_ended = true;
    out_.reason = "no progress toward the goal within give_up_time";
    out_.command = {};
  }
}

const CycleOutput& ControllerCore::cycle(double now) {
  const auto t0 = std::chrono::steady_clock::now();
  out_.goal_ended = false;
  out_.command = {};
  out_.input = check_inputs(now);
  if (out_.goal == GoalState::active && out_.input == InputProblem::ok) {
    out_.distance_to_goal = distance(odom_.pose.position(), goal_);
    if (out_.distance_to_goal <= params_.goal_tolerance) {
      out_.goal = GoalState::succeeded;
      out_.goal_ended = true;
    } else {
      out_.command = navigator_->compute_command(scan_, odom_);
      watch_progress(now);
    }
  }
  out_.cycle_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out_;
}

}  // namespace ddpnav::ros1
