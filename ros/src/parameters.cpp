#include "parameters.hpp"

#include <ros/ros.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace ddpnav::ros1 {
namespace {

std::string name_of(const ros::NodeHandle& nh, const std::string& key) { return nh.getNamespace() + "/" + key; }

bool is_number(const XmlRpc::XmlRpcValue& v) {
  return v.getType() == XmlRpc::XmlRpcValue::TypeDouble || v.getType() == XmlRpc::XmlRpcValue::TypeInt;
}

}  // namespace

double number_parameter(ros::NodeHandle& nh, const std::string& key, double fallback, double min, double max) {
  XmlRpc::XmlRpcValue v;
  if (!nh.getParam(key, v)) return fallback;
  const double x = !is_number(v) ? std::nan("")
                   : v.getType() == XmlRpc::XmlRpcValue::TypeInt ? static_cast<double>(static_cast<int>(v))
                                                                 : static_cast<double>(v);
  if (!(x >= min && x <= max)) {
    std::ostringstream s;
    s << "parameter " << name_of(nh, key) << " = " << v.toXml() << ": must be a number in [" << min << ", " << max << "]";
    throw ParameterError(s.str());
  }
  return x;
}

std::string string_parameter(ros::NodeHandle& nh, const std::string& key, const std::string& fallback) {
  XmlRpc::XmlRpcValue v;
  if (!nh.getParam(key, v)) return fallback;
  if (v.getType() != XmlRpc::XmlRpcValue::TypeString)
    throw ParameterError("parameter " + name_of(nh, key) + ": must be a string");
  return static_cast<std::string>(v);
}

namespace {

std::uint64_t seed_parameter(ros::NodeHandle& nh, const std::string& key) {
  XmlRpc::XmlRpcValue v;
  if (!nh.getParam(key, v)) return 1;
  if (v.getType() == XmlRpc::XmlRpcValue::TypeInt && static_cast<int>(v) >= 0) return static_cast<std::uint64_t>(static_cast<int>(v));
  if (v.getType() == XmlRpc::XmlRpcValue::TypeString) {
    const std::string digits = static_cast<std::string>(v);
    if (!digits.empty() && digits.size() <= 20 && digits.find_first_not_of("0123456789") == std::string::npos)
      return std::stoull(digits);
  }
  throw ParameterError("parameter " + name_of(nh, key) + " = " + v.toXml() + ": must be an integer >= 0 (or a string of digits)");
}

}  // namespace

std::string yaml_text(XmlRpc::XmlRpcValue& v) {
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean: return static_cast<bool>(v) ? "true" : "false";
    case XmlRpc::XmlRpcValue::TypeInt: return std::to_string(static_cast<int>(v));
    case XmlRpc::XmlRpcValue::TypeDouble: {
      // The shortest text that reads back as the same double (1.4, not 1.3999999999999999).
      const double x = static_cast<double>(v);
      char buffer[32];
      for (int digits = 15; digits <= 17; ++digits) {
        std::snprintf(buffer, sizeof buffer, "%.*g", digits, x);
        if (std::strtod(buffer, nullptr) == x) break;
      }
      return buffer;
    }
    case XmlRpc::XmlRpcValue::TypeString: return static_cast<std::string>(v);
    case XmlRpc::XmlRpcValue::TypeArray: {
      std::string out = "[";
      for (int i = 0; i < v.size(); ++i) out += (i ? ", " : "") + yaml_text(v[i]);
      return out + "]";
    }
    default: throw ParameterError("unsupported parameter type (use numbers, booleans, strings or lists)");
  }
}

std::string override_from_parameter(const std::string& relative_name, XmlRpc::XmlRpcValue& value) {
  // "config/ddp/schedule/exponent" -> "ddp.schedule.exponent"
  const std::string prefix = "config/";
  std::string rest = relative_name.rfind(prefix, 0) == 0 ? relative_name.substr(prefix.size()) : relative_name;
  const auto slash = rest.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == rest.size())
    throw ParameterError("parameter ~" + relative_name + ": expected ~config/FILE/KEY (e.g. ~config/ddp/schedule/exponent)");
  for (char& c : rest)
    if (c == '/') c = '.';
  try {
    return rest + "=" + yaml_text(value);
  } catch (const ParameterError& e) {
    throw ParameterError("parameter ~" + relative_name + ": " + e.what());
  }
}

ConfigStore make_config(const NodeParameters& params) {
  ConfigStore store = params.config_dir.empty() ? ConfigStore() : ConfigStore(params.config_dir);
  for (const std::string& o : params.overrides) store.add_override(o);
  return store;
}

NodeParameters read_node_parameters(ros::NodeHandle& nh) {
  NodeParameters p;
  p.planner = string_parameter(nh, "planner", p.planner);
  p.max_speed = number_parameter(nh, "max_speed", p.max_speed, 1e-3, 10.0);
  const std::string seed_from = string_parameter(nh, "seed_from", "");
  if (seed_from.empty()) {
    p.seed = seed_parameter(nh, "seed");
  } else {
    const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(10.0);
    while (!nh.hasParam(seed_from) && ros::WallTime::now() < give_up && ros::ok()) ros::WallDuration(0.02).sleep();
    if (!nh.hasParam(seed_from)) throw ParameterError("parameter ~seed_from: '" + seed_from + "' did not appear within 10 s");
    p.seed = seed_parameter(nh, seed_from);
  }
  p.config_dir = string_parameter(nh, "config_dir", p.config_dir);
  p.control_rate = number_parameter(nh, "control_rate", p.control_rate, 1.0, 200.0);
  p.watchdog_timeout = number_parameter(nh, "watchdog_timeout", p.watchdog_timeout, 0.01, 10.0);
  p.goal_tolerance = number_parameter(nh, "goal_tolerance", p.goal_tolerance, 0.01, 10.0);
  p.give_up_time = number_parameter(nh, "give_up_time", p.give_up_time, 1.0, 3600.0);
  p.progress_distance = number_parameter(nh, "progress_distance", p.progress_distance, 0.0, 100.0);
  p.speed_limit = number_parameter(nh, "speed_limit", p.speed_limit, 0.0, 10.0);
  p.base_frame = string_parameter(nh, "base_frame", p.base_frame);
  p.odom_frame = string_parameter(nh, "odom_frame", p.odom_frame);
  p.max_rollout_markers = static_cast<int>(number_parameter(nh, "max_rollout_markers", p.max_rollout_markers, 0, 10000));
  XmlRpc::XmlRpcValue sync;
  if (nh.getParam("sync_inputs", sync)) {
    if (sync.getType() != XmlRpc::XmlRpcValue::TypeBoolean)
      throw ParameterError("parameter " + name_of(nh, "sync_inputs") + ": must be true or false");
    p.sync_inputs = static_cast<bool>(sync);
  }
  p.overrides = read_config_overrides(nh);
  return p;
}

std::vector<std::string> read_config_overrides(ros::NodeHandle& nh) {
  std::vector<std::string> names, overrides;
  ros::param::getParamNames(names);
  const std::string config_ns = nh.getNamespace() + "/config/";
  for (const std::string& full : names) {
    if (full.rfind(config_ns, 0) != 0) continue;
    XmlRpc::XmlRpcValue v;
    nh.getParam(full, v);
    overrides.push_back(override_from_parameter(full.substr(nh.getNamespace().size() + 1), v));
  }
  return overrides;
}

}  // namespace ddpnav::ros1
