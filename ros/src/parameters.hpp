// The node's settings from the ROS parameter server. Planner parameters take the same path as the
// YAML files: ~config_dir picks a config directory (default: the shipped config/), and every
// ~config/FILE/KEY/... parameter becomes the override FILE.KEY...=VALUE, validated by the same code
// with the same messages (file, key, allowed range) as `ddpnav run --set`.
#pragma once

#include <xmlrpcpp/XmlRpcValue.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "config/config.hpp"

namespace ros {
class NodeHandle;
}

namespace ddpnav::ros1 {

/// A parameter with a bad value: what() names the parameter and the allowed values.
class ParameterError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct NodeParameters {
  std::string planner = "ddp";          // a name of planner_names()
  double max_speed = 1.5;               // m/s, the speed setting, (0, robot.yaml max_linear_velocity]
  std::uint64_t seed = 1;               // sampling seed
  std::string config_dir;               // empty: the shipped config/
  std::vector<std::string> overrides;   // FILE.KEY=VALUE, from ~config/...
  double control_rate = 20.0;           // Hz
  double watchdog_timeout = 0.25;       // s: older scan or odometry gives a zero command
  double goal_tolerance = 0.5;          // m: the goal succeeds within this distance
  double give_up_time = 60.0;           // s without progress_distance of progress: aborted
  double progress_distance = 0.5;       // m
  double speed_limit = 0.0;             // m/s, 0 = none (Planner::set_speed_limit)
  std::string base_frame = "base_link";
  std::string odom_frame = "odom";
  int max_rollout_markers = 30;         // sampled rollouts drawn in RViz
  bool sync_inputs = false;             // lock-step simulators: a cycle waits for its inputs (node)
};

/// YAML text of a parameter value (numbers, booleans, strings, lists).
std::string yaml_text(XmlRpc::XmlRpcValue& value);
/// "~config/ddp/schedule/exponent" relative name (without the node's namespace) and value ->
/// "ddp.schedule.exponent=1.4". Throws ParameterError for a name without FILE/KEY.
std::string override_from_parameter(const std::string& relative_name, XmlRpc::XmlRpcValue& value);
/// The configuration store of `params` (directory + overrides). Throws ConfigError as the YAML
/// path does (naming file and key).
ConfigStore make_config(const NodeParameters& params);
/// Reads the private parameters of the node. Throws ParameterError or ConfigError. `~seed` is a
/// number or a string of digits (64-bit seeds); `~seed_from` names another parameter to take the
/// seed from, waited for up to 10 s (the simulator node publishes the episode's seed there).
NodeParameters read_node_parameters(ros::NodeHandle& private_nh);
/// The ~config/FILE/KEY/... parameters under `private_nh` as FILE.KEY=VALUE overrides.
std::vector<std::string> read_config_overrides(ros::NodeHandle& private_nh);
/// A number parameter within [min, max] (fallback when absent); ParameterError names it.
double number_parameter(ros::NodeHandle& nh, const std::string& key, double fallback, double min, double max);
/// A string parameter (fallback when absent); ParameterError when it is not a string.
std::string string_parameter(ros::NodeHandle& nh, const std::string& key, const std::string& fallback);

}  // namespace ddpnav::ros1
