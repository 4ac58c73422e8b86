#include "sim/simulation_config.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace ddpnav {

const ParamTable<SimulationConfig>& simulation_params() {
  using C = SimulationConfig;
  static const ParamTable<C> table = {
      {"rates.physics", &C::physics_rate, 100.0, 10000.0},
      {"rates.control", &C::control_rate, 1.0, 200.0},
      {"harness.timeout", &C::timeout, 1.0, 3600.0},
      {"harness.goal_tolerance", &C::goal_tolerance, 0.01, 10.0},
      {"harness.motion_threshold", &C::motion_threshold, 0.0, 5.0},
      {"harness.poll_period", &C::poll_period, 0.0, 10.0},
      {"collision_body.chassis_length", +[](C& c) -> double& { return c.body_geometry.chassis_length; }, 0.05, 5.0},
      {"collision_body.chassis_width", +[](C& c) -> double& { return c.body_geometry.chassis_width; }, 0.05, 5.0},
      {"collision_body.wheel_x", +[](C& c) -> double& { return c.body_geometry.wheel_x; }, 0.01, 5.0},
      {"collision_body.wheel_y", +[](C& c) -> double& { return c.body_geometry.wheel_y; }, 0.01, 5.0},
      {"collision_body.wheel_radius", +[](C& c) -> double& { return c.body_geometry.wheel_radius; }, 0.01, 1.0},
      {"collision_body.wheel_width", +[](C& c) -> double& { return c.body_geometry.wheel_width; }, 0.01, 1.0},
  };
  return table;
}

SimulationConfig SimulationConfig::from_config(const ConfigStore& store) {
  const ConfigNode plant = store.get("plant");
  SimulationConfig c = read_params(plant, simulation_params());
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

void SimulationConfig::validate() const {
  check_params(simulation_params(), *this, "SimulationConfig");
  const auto at_most_physics = [&](double v, const char* name) {
    if (!(v <= physics_rate))
      throw std::invalid_argument(std::string("SimulationConfig: ") + name + " = " + std::to_string(v) +
                                  " exceeds physics_rate " + std::to_string(physics_rate));
  };
  at_most_physics(control_rate, "control_rate");
  at_most_physics(lidar.rate, "lidar.rate");
  if (plant_model == PlantModelKind::ode) {
    plant.validate_shared();  // the rest of `plant` is the fast plant's, unused (zero)
    ode.validate();
  } else {
    plant.validate();
  }
  lidar.validate();
}

std::vector<std::string> plant_profile_names(const ConfigStore& store) {
  std::vector<std::string> names;
  for (const std::string& stem : store.stems())
    if (stem.starts_with("plants/") && stem.find('/', 7) == std::string::npos) names.push_back(stem.substr(7));
  return names;  // stems() is sorted
}

ConfigNode load_plant_profile(const ConfigStore& store, const std::string& name, const std::string& where) {
  const bool is_path = name.find('/') != std::string::npos || name.ends_with(".yaml");
  if (is_path) return store.get_path(name);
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
