#include "model/robot_spec.hpp"

namespace ddpnav {

RobotSpec RobotSpec::from_config(const ConfigNode& robot_yaml) {
  RobotSpec spec;
  const ConfigNode footprint = robot_yaml.child("footprint");
  spec.footprint.length = footprint.get_double("length", 0.05, 5.0);
  spec.footprint.width = footprint.get_double("width", 0.05, 5.0);
  spec.footprint_points = footprint.get_int_or("points", spec.footprint_points, 4, 256);

  const ConfigNode limits = robot_yaml.child("limits");
  spec.limits.max_linear_velocity = limits.get_double("max_linear_velocity", 0.01, 10.0);
  spec.limits.min_linear_velocity = limits.get_double("min_linear_velocity", -10.0, 0.0);
  spec.limits.max_angular_velocity = limits.get_double("max_angular_velocity", 0.01, 20.0);
  spec.limits.max_linear_acceleration = limits.get_double("max_linear_acceleration", 0.01, 100.0);
  spec.limits.max_angular_acceleration = limits.get_double("max_angular_acceleration", 0.01, 200.0);

  const ConfigNode mount = robot_yaml.child("laser_mount");
  spec.laser_mount.x = mount.get_double("x", -2.0, 2.0);
  spec.laser_mount.y = mount.get_double("y", -2.0, 2.0);
  spec.laser_mount.yaw = mount.get_double("yaw", -3.141593, 3.141593);
  return spec;
}

}  // namespace ddpnav
