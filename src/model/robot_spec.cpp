#include "model/robot_spec.hpp"

namespace ddpnav {

const ParamTable<RobotSpec>& robot_spec_params() {
  using R = RobotSpec;
  static const ParamTable<R> table = {
      {"footprint.length", +[](R& r) -> double& { return r.footprint.length; }, 0.05, 5.0},
      {"footprint.width", +[](R& r) -> double& { return r.footprint.width; }, 0.05, 5.0},
      // Optional: 16 = 4 corners + 12 edge points when the file does not say.
      {"footprint.points", &R::footprint_points, 4, 256, {}, {}, true, 16},
      {"limits.max_linear_velocity", +[](R& r) -> double& { return r.limits.max_linear_velocity; }, 0.01, 10.0},
      {"limits.min_linear_velocity", +[](R& r) -> double& { return r.limits.min_linear_velocity; }, -10.0, 0.0},
      {"limits.max_angular_velocity", +[](R& r) -> double& { return r.limits.max_angular_velocity; }, 0.01, 20.0},
      {"limits.max_linear_acceleration", +[](R& r) -> double& { return r.limits.max_linear_acceleration; }, 0.01, 100.0},
      {"limits.max_angular_acceleration", +[](R& r) -> double& { return r.limits.max_angular_acceleration; }, 0.01, 200.0},
      {"laser_mount.x", +[](R& r) -> double& { return r.laser_mount.x; }, -2.0, 2.0},
      {"laser_mount.y", +[](R& r) -> double& { return r.laser_mount.y; }, -2.0, 2.0},
      {"laser_mount.yaw", +[](R& r) -> double& { return r.laser_mount.yaw; }, -3.141593, 3.141593},
  };
  return table;
}

RobotSpec RobotSpec::from_config(const ConfigNode& robot_yaml) { return read_params(robot_yaml, robot_spec_params()); }

void RobotSpec::validate() const { check_params(robot_spec_params(), *this, "RobotSpec"); }

}  // namespace ddpnav
