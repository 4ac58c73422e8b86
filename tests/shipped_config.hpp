// Configurations the tests take from the shipped files (config/), since the config structs carry
// no defaults: the values a test relies on are the ones a user runs with, read by the same
// declarations (src/config/param_table.hpp).
#pragma once

#include <string>

#include "config/config.hpp"
#include "sim/lidar.hpp"
#include "sim/simulation_config.hpp"
#include "shipped_planner_config.hpp"

namespace ddpnav::test {

/// SimulationConfig of the shipped files under plant profile `profile` (ideal, gazebo, field, ode).
inline SimulationConfig shipped_simulation(const std::string& profile) {
  ConfigStore store;
  store.add_override("plant.profile=" + profile);
  return SimulationConfig::from_config(store);
}

/// The exact plant (the `ideal` profile: no lag, latency, slip or noise) with plant.yaml's limits.
inline PlantConfig ideal_plant() { return shipped_simulation("ideal").plant; }

/// plant.yaml's command limits, as the ODE plant takes them.
inline DriveLimits shipped_drive_limits() {
  const PlantConfig p = shipped_simulation("ode").plant;
  return {p.max_linear_velocity, p.max_angular_velocity, p.max_linear_acceleration, p.max_angular_acceleration};
}

/// lidar.yaml as shipped (its Gaussian noise included: no plant profile applied).
inline LidarConfig shipped_lidar() { return LidarConfig::from_config(ConfigStore().get("lidar")); }

}  // namespace ddpnav::test
