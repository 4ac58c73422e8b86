// Everything one simulated episode runs under: rates, the BARN harness's rules, the collision body,
// the plant and the laser. Defaults live in config/plant.yaml and config/lidar.yaml.
#pragma once

#include "config/config.hpp"
#include "geometry/geometry.hpp"
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sim/lidar.hpp"
#include "sim/ode_plant.hpp"
#include "sim/plant.hpp"
#include "sim/world.hpp"

namespace ddpnav {

struct SimulationConfig {
  double physics_rate = 200.0;  // Hz: plant integration and collision checks (>= 100)
  double control_rate = 20.0;   // Hz: controller calls
  // Harness rules (the-barn-challenge run.py).
  double timeout = 100.0;          // s, counted from the start of motion
  double goal_tolerance = 1.0;     // m, robot centre to goal
  double motion_threshold = 0.1;   // m from the start: the clock starts
  double poll_period = 0.1;        // s: run.py samples goal and timeout every 0.1 s; 0 = every physics step
  RectangleFootprint collision_body{0.458, 0.416};  // Jackal chassis + wheels envelope (m)
  // The plant profile: which model moves the body and its parameters. For the ODE model `plant`
  // holds only the limits, the command latency and the odometry noise.
  std::string plant_profile = "default";  // profile name or file it came from
  enum class PlantModelKind { fast, ode } plant_model = PlantModelKind::fast;
  PlantConfig plant;
  OdeJackalConfig ode;
  LidarConfig lidar;  // lidar.rate is the laser rate (Hz)

  /// Reads plant.yaml (rates, harness, collision body, limits, the profile it names) and
  /// lidar.yaml; a profile may set the laser's range noise (its optional `laser` section).
  static SimulationConfig from_config(const ConfigStore& store);
  /// Exact plant and sensors (no lag, latency, slip or noise; limits kept), harness rules unchanged.
  static SimulationConfig ideal();
  /// Throws std::invalid_argument naming the field for an unusable hand-built configuration.
  void validate() const;
};

/// Names of the shipped plant profiles (config/plants/NAME.yaml in the store's directory), sorted.
std::vector<std::string> plant_profile_names(const ConfigStore& store);
/// A profile by name (config/plants/NAME.yaml, --set overrides of plants/NAME applied) or by
/// path (it contains '/' or ends in .yaml). Throws ConfigError naming `where` and the profile.
ConfigNode load_plant_profile(const ConfigStore& store, const std::string& name_or_path, const std::string& where);
/// The plant a configuration asks for, at rest at the origin (the episode resets it).
std::unique_ptr<PlantModel> make_plant(const SimulationConfig& config, const World& world, std::uint64_t seed);

}  // namespace ddpnav
