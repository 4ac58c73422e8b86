// Everything one simulated episode runs under: rates, the BARN harness's rules, the collision body,
// the plant and the laser. Defaults live in config/plant.yaml and config/lidar.yaml.
#pragma once

#include "config/config.hpp"
#include "geometry/geometry.hpp"
#include "sim/lidar.hpp"
#include "sim/plant.hpp"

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
  PlantConfig plant;
  LidarConfig lidar;  // lidar.rate is the laser rate (Hz)

  /// Reads plant.yaml (rates, harness, collision body, plant) and lidar.yaml.
  static SimulationConfig from_config(const ConfigStore& store);
  /// Exact plant and sensors (no lag, latency, slip or noise; limits kept), harness rules unchanged.
  static SimulationConfig ideal();
  /// Throws std::invalid_argument naming the field for an unusable hand-built configuration.
  void validate() const;
};

}  // namespace ddpnav
