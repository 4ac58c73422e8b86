#include "sim/simulation_config.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ddpnav {

SimulationConfig SimulationConfig::from_config(const ConfigStore& store) {
  SimulationConfig c;
  const ConfigNode plant = store.get("plant");
  const ConfigNode rates = plant.child("rates");
  c.physics_rate = rates.get_double("physics", 100.0, 10000.0);
  c.control_rate = rates.get_double("control", 1.0, 200.0);
  const ConfigNode harness = plant.child("harness");
  c.timeout = harness.get_double("timeout", 1.0, 3600.0);
  c.goal_tolerance = harness.get_double("goal_tolerance", 0.01, 10.0);
  c.motion_threshold = harness.get_double("motion_threshold", 0.0, 5.0);
  c.poll_period = harness.get_double("poll_period", 0.0, 10.0);
  const ConfigNode body = plant.child("collision_body");
  c.collision_body = {body.get_double("length", 0.05, 5.0), body.get_double("width", 0.05, 5.0)};
  c.plant = PlantConfig::from_config(plant);
  c.lidar = LidarConfig::from_config(store.get("lidar"));
  if (c.control_rate > c.physics_rate)
    throw ConfigError(plant.file() + ": key 'rates.control' must not exceed 'rates.physics'");
  if (c.lidar.rate > c.physics_rate)
    throw ConfigError(store.directory() + "/lidar.yaml: key 'rate' must not exceed plant.yaml's 'rates.physics'");
  return c;
}

SimulationConfig SimulationConfig::ideal() {
  SimulationConfig c;
  c.plant = PlantConfig::ideal();
  c.lidar.range_noise_stddev = 0.0;
  return c;
}

void SimulationConfig::validate() const {
  const auto check = [](double v, double lo, double hi, const char* name) {
    if (!std::isfinite(v) || v < lo || v > hi)
      throw std::invalid_argument(std::string("SimulationConfig: ") + name + " = " + std::to_string(v) +
                                  " outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  };
  check(physics_rate, 100.0, 10000.0, "physics_rate");
  check(control_rate, 1.0, physics_rate, "control_rate (at most physics_rate)");
  check(lidar.rate, 1.0, physics_rate, "lidar.rate (at most physics_rate)");
  check(timeout, 1.0, 3600.0, "timeout");
  check(goal_tolerance, 0.01, 10.0, "goal_tolerance");
  check(motion_threshold, 0.0, 5.0, "motion_threshold");
  check(poll_period, 0.0, 10.0, "poll_period");
  check(collision_body.length, 0.05, 5.0, "collision_body.length");
  check(collision_body.width, 0.05, 5.0, "collision_body.width");
  plant.validate();
  lidar.validate();
}

}  // namespace ddpnav
