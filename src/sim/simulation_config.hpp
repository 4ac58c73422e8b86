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
#include "sim/collision_body.hpp"
#include "sim/world.hpp"

namespace ddpnav {

/// The Jackal's collision geoms in plan view (plant.yaml `collision_body`; jackal.urdf.xacro).
struct BodyGeometry {
  double chassis_length = 0.420;  // m, box along body x
  double chassis_width = 0.310;   // m, box along body y
  double wheel_x = 0.131;         // m, wheel centres at (+-wheel_x, +-wheel_y)
  double wheel_y = 0.187795;      // m
  double wheel_radius = 0.098;    // m
  double wheel_width = 0.040;     // m
  CollisionBody body() const {
    return CollisionBody::chassis_and_wheels({chassis_length, chassis_width}, wheel_x, wheel_y, wheel_radius, wheel_width);
  }
};

struct SimulationConfig {
  double physics_rate = 200.0;  // Hz: plant integration and collision checks (>= 100)
  double control_rate = 20.0;   // Hz: controller calls
  // Harness rules (the-barn-challenge run.py).
  double timeout = 100.0;          // s, counted from the start of motion
  double goal_tolerance = 1.0;     // m, robot centre to goal
  double motion_threshold = 0.1;   // m from the start: the clock starts
  double poll_period = 0.1;        // s: run.py samples goal and timeout every 0.1 s; 0 = every physics step
  // The harness's contact test: the plan view of the Jackal's collision geoms (plant.yaml).
  BodyGeometry body_geometry;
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
