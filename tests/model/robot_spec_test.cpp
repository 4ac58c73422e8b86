#include "model/robot_spec.hpp"

#include <gtest/gtest.h>

namespace ddpnav {
namespace {

TEST(RobotSpec, ShippedConfigIsTheJackal) {
  const auto spec = RobotSpec::from_config(ConfigNode::load_file(std::string(DDPNAV_SOURCE_DIR) + "/config/robot.yaml"));
  EXPECT_DOUBLE_EQ(spec.footprint.length, 0.508);
  EXPECT_DOUBLE_EQ(spec.footprint.width, 0.430);
  EXPECT_NEAR(spec.footprint.circumscribed_radius(), 0.3328, 1e-4);
  EXPECT_EQ(spec.footprint_points, 16);
  EXPECT_DOUBLE_EQ(spec.limits.max_linear_velocity, 2.0);
  EXPECT_DOUBLE_EQ(spec.limits.max_angular_velocity, 3.0);
  EXPECT_DOUBLE_EQ(spec.limits.max_linear_acceleration, 20.0);
  EXPECT_DOUBLE_EQ(spec.limits.max_angular_acceleration, 25.0);
  EXPECT_DOUBLE_EQ(spec.laser_mount.x, 0.055);
}

TEST(RobotSpec, OutOfRangeValueNamesFileAndKey) {
  const std::string yaml =
      "footprint: {length: 0.5, width: -1}\nlimits: {max_linear_velocity: 1, min_linear_velocity: 0,"
      " max_angular_velocity: 1, max_linear_acceleration: 1, max_angular_acceleration: 1}\n"
      "laser_mount: {x: 0, y: 0, yaw: 0}\n";
  try {
    RobotSpec::from_config(ConfigNode::load_string(yaml, "robot.yaml"));
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("robot.yaml"), std::string::npos) << m;
    EXPECT_NE(m.find("footprint.width"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace ddpnav
