#include "sim/simulation_config.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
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
  c.body_geometry.chassis_length = body.get_double("chassis_length", 0.05, 5.0);
  c.body_geometry.chassis_width = body.get_double("chassis_width", 0.05, 5.0);
  c.body_geometry.wheel_x = body.get_double("wheel_x", 0.01, 5.0);
  c.body_geometry.wheel_y = body.get_double("wheel_y", 0.01, 5.0);
  c.body_geometry.wheel_radius = body.get_double("wheel_radius", 0.01, 1.0);
  c.body_geometry.wheel_width = body.get_double("wheel_width", 0.01, 1.0);
  c.lidar = LidarConfig::from_config(store.get("lidar"));
  c.plant_profile = plant.get_string("profile");
  const ConfigNode profile = load_plant_profile(store, c.plant_profile, plant.file() + ": key 'profile'");
  const ConfigNode limits = plant.child("limits");
  if (profile.get_string("model", {"fast", "ode"}) == "ode") {
    c.plant_model = PlantModelKind::ode;
    c.plant = PlantConfig::shared_from_config(limits, profile);
    c.ode = OdeJackalConfig::from_config(profile.child("ode"));
  } else {
    c.plant = PlantConfig::from_config(limits, profile);
  }
  if (profile.has("laser")) c.lidar.range_noise_stddev = profile.child("laser").get_double("range_noise_stddev", 0.0, 1.0);
  profile.reject_unused_keys();  // a typo in a profile is an error, not a silent default
  if (c.control_rate > c.physics_rate)
    throw ConfigError(plant.file() + ": key 'rates.control' must not exceed 'rates.physics'");
  if (c.lidar.rate > c.physics_rate)
    throw ConfigError(store.directory() + "/lidar.yaml: key 'rate' must not exceed plant.yaml's 'rates.physics'");
  return c;
}

SimulationConfig SimulationConfig::ideal() {
  SimulationConfig c;
  c.plant_profile = "ideal";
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
  check(body_geometry.chassis_length, 0.05, 5.0, "collision_body.chassis_length");
  check(body_geometry.chassis_width, 0.05, 5.0, "collision_body.chassis_width");
  check(body_geometry.wheel_x, 0.01, 5.0, "collision_body.wheel_x");
  check(body_geometry.wheel_y, 0.01, 5.0, "collision_body.wheel_y");
  check(body_geometry.wheel_radius, 0.01, 1.0, "collision_body.wheel_radius");
  check(body_geometry.wheel_width, 0.01, 1.0, "collision_body.wheel_width");
  plant.validate();
  if (plant_model == PlantModelKind::ode) ode.validate();
  lidar.validate();
}

std::vector<std::string> plant_profile_names(const ConfigStore& store) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(store.directory() + "/plants", ec))
    if (entry.is_regular_file() && entry.path().extension() == ".yaml") names.push_back(entry.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

ConfigNode load_plant_profile(const ConfigStore& store, const std::string& name, const std::string& where) {
  const bool is_path = name.find('/') != std::string::npos || name.ends_with(".yaml");
  if (is_path) return ConfigNode::load_file(name);
  if (name.empty() || !store.exists("plants/" + name)) {
    std::string known;
    for (const auto& n : plant_profile_names(store)) known += (known.empty() ? "" : ", ") + n;
    throw ConfigError(where + ": unknown plant profile '" + name + "' (known: " + known + "; or a path to a .yaml file)");
  }
  return store.get("plants/" + name);
}

std::unique_ptr<PlantModel> make_plant(const SimulationConfig& config, const World& world, std::uint64_t seed) {
  if (config.plant_model == SimulationConfig::PlantModelKind::ode) {
    const PlantConfig& p = config.plant;
    const DriveLimits limits{p.max_linear_velocity, p.max_angular_velocity, p.max_linear_acceleration,
                             p.max_angular_acceleration};
    return std::make_unique<OdeJackalPlant>(config.ode, limits, world.cylinders);
  }
  return std::make_unique<Plant>(config.plant, seed);
}

}  // namespace ddpnav
