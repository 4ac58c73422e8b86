// The planner side's shipped configuration (robot.yaml, navigation.yaml) for tests, which take
// their values from the files a user runs with since the config structs carry no defaults. No
// simulator header here: navigation, perception and planning tests include it too.
#pragma once

#include <string>

#include "config/config.hpp"
#include "model/robot_spec.hpp"

namespace ddpnav::test {

/// robot.yaml: the Jackal's planner footprint, limits and laser mount.
inline RobotSpec shipped_robot() { return RobotSpec::from_config(ConfigStore().get("robot")); }

/// robot.yaml's velocity and acceleration limits.
inline VelocityLimits shipped_velocity_limits() { return shipped_robot().limits; }

/// A navigation.yaml section of the shipped file (costmap, occupancy_grid, global_planner, ...).
inline ConfigNode shipped_navigation_section(const std::string& section) {
  return ConfigStore().get("navigation").child(section);
}

}  // namespace ddpnav::test
