// Everything one simulated episode runs under: rates, the BARN harness's rules, the collision body,
// the plant and the laser. The values live in config/plant.yaml and config/lidar.yaml.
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
#include "sim/collision_body.hpp"
#include "sim/world.hpp"

namespace ddpnav {

/// The Jackal's collision geoms in plan view (plant.yaml `collision_body`; jackal.urdf.xacro).
/// No defaults: plant.yaml's values, declared once in simulation_params().
struct BodyGeometry {
  double chassis_length{};  // m, box along body x
  double chassis_width{};   // m, box along body y
  double wheel_x{};         // m, wheel centres at (+-wheel_x, +-wheel_y)
  double wheel_y{};         // m
  double wheel_radius{};    // m
  double wheel_width{};     // m
  CollisionBody body() const {
    return CollisionBody::chassis_and_wheels({chassis_length, chassis_width}, wheel_x, wheel_y, wheel_radius, wheel_width);
  }
};

// No defaults (members are zero until read): plant.yaml's values, declared once in
// simulation_params(); tests take them from the shipped files (e.g. the `ideal` profile).
struct SimulationConfig {
  double physics_rate{};  // Hz: plant integration and collision checks (>= 100)
  double control_rate{};   // Hz: controller calls
  // Harness rules (the-barn-challenge run.py).
  double timeout{};          // s, counted from the start of motion
  double goal_tolerance{};     // m, robot centre to goal
  double motion_threshold{};   // m from the start: the clock starts
  double poll_period{};        // s: run.py samples goal and timeout every 0.1 s; 0 = every physics step
  // The harness's contact test: the plan view of the Jackal's collision geoms (plant.yaml).
  BodyGeometry body_geometry{};
  // The plant profile: which model moves the body and its parameters. For the ODE model `plant`
  // holds only the limits, the command latency and the odometry noise.
  std::string plant_profile;  // profile name or file it came from
  enum class PlantModelKind { fast, ode } plant_model = PlantModelKind::fast;
  PlantConfig plant;
  OdeJackalConfig ode;
  LidarConfig lidar;  // lidar.rate is the laser rate (Hz)

  /// Reads plant.yaml (rates, harness, collision body, limits, the profile it names) and
  /// lidar.yaml; a profile may set the laser's range noise (its optional `laser` section).
  static SimulationConfig from_config(const ConfigStore& store);
  /// Throws std::invalid_argument naming the key for an unusable hand-built configuration.
  void validate() const;
};

/// plant.yaml's rates, harness and collision_body: keys, members and ranges (from_config, validate).
const ParamTable<SimulationConfig>& simulation_params();

/// Names of the shipped plant profiles (config/plants/NAME.yaml in the store's directory), sorted.
std::vector<std::string> plant_profile_names(const ConfigStore& store);
/// A profile by name (config/plants/NAME.yaml, --set overrides of plants/NAME applied) or by
/// path (it contains '/' or ends in .yaml). Throws ConfigError naming `where` and the profile.
ConfigNode load_plant_profile(const ConfigStore& store, const std::string& name_or_path, const std::string& where);
/// The plant a configuration asks for, at rest at the origin (the episode resets it).
std::unique_ptr<PlantModel> make_plant(const SimulationConfig& config, const World& world, std::uint64_t seed);

}  // namespace ddpnav
