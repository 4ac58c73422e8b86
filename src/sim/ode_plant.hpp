// The Jackal as Gazebo classic simulates it in the BARN worlds, rebuilt on ODE 0.16 (Debian
// libode-dev): one lumped base and four wheels on hinge joints, wheel motors driven to the
// diff_drive_controller's wheel speeds every 1 ms, friction-limited wheel-ground contacts, the
// world's cylinders as static geoms, and the odometry the robot's EKF would publish.
// Sources of every number: ../shared/notes/jackal-physics.md; values in config/plants/ode.yaml.
// Only src/sim/ode_*.cpp include ODE headers.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "config/param_table.hpp"
#include "sim/plant_model.hpp"

namespace ddpnav {

struct OdeJackalConfig {
  // Solver (BARN worlds: SDF 1.6 defaults; Gazebo's ODEPhysics).
  double step{};               // s, quick-step size (and the controller period)
  int iterations{};               // quick-step PGS iterations
  double sor{};                  // successive over-relaxation
  double erp{};                  // world ERP (joints)
  double max_correcting_velocity{};  // m/s, contact push-out cap (Gazebo's per-body max_vel)
  double damping{};           // linear and angular world damping
  // Wheel-ground contact.
  double wheel_friction{};       // mu = mu2
  double contact_kp{};      // N/m, wheel 1e7 in series with ground 1e12
  double contact_kd{};           // N s/m, wheel 1 + ground 1
  bool heading_aligned_friction{};  // pyramid axes: false = world x/y (dPlaneSpace), true = robot heading
  // diff_drive_controller.
  double wheel_separation{};       // m, URDF
  double wheel_separation_multiplier{};
  double wheel_radius{};             // m
  int velocity_rolling_window{};        // odometry samples averaged

  // No defaults (members are zero until read): the values are config/plants/ode.yaml's, declared
  // once in ode_jackal_params().
  /// Reads the `ode` section of a profile (every key required and range-checked).
  static OdeJackalConfig from_config(const ConfigNode& ode);
  /// Throws std::invalid_argument naming the key for a value outside ode_jackal_params()' range.
  void validate() const;
};

/// The `ode` section's keys, members and ranges: the one declaration from_config and validate read.
const ParamTable<OdeJackalConfig>& ode_jackal_params();

/// The plan-view box round base_link that holds every robot geom at rest (chassis box, four
/// wheels): the ODE Jackal's collision envelope. plant.yaml's collision_body, which the harness,
/// the fast plant and the pictures use, is this box to the millimetre (tests/sim/ode_plant_test.cpp).
RectangleFootprint ode_jackal_envelope(const OdeJackalConfig& config);

/// The command limits the controller applies (diff_drive_controller, plant.yaml `limits`).
/// No defaults: the values come from plant.yaml (PlantConfig's limits).
struct DriveLimits {
  double max_linear_velocity{};
  double max_angular_velocity{};
  double max_linear_acceleration{};
  double max_angular_acceleration{};
};

class OdeJackalPlant final : public PlantModel {
 public:
  /// Builds the physics world with `cylinders` as static geoms. Throws WorldError for a cylinder
  /// ODE cannot take (radius not positive and finite), std::invalid_argument for a bad config.
  OdeJackalPlant(const OdeJackalConfig& config, const DriveLimits& limits, const std::vector<Circle>& cylinders);
  ~OdeJackalPlant() override;
  OdeJackalPlant(const OdeJackalPlant&) = delete;
  OdeJackalPlant& operator=(const OdeJackalPlant&) = delete;

  void reset(const Pose2& pose) override;
  bool set_target(const VelocityCommand& command) override;
  void step(double dt) override;
  const PlantState& state() const override { return state_; }
  Odometry odometry() const override { return odom_; }
  bool collided(const CylinderIndex& index, const CollisionBody& body, int* which) const override;

  /// The controller's rate-limited (v, w) now (before the wheels).
  VelocityCommand controller_output() const;
  /// Mean wheel spin rates of the left and right sides (rad/s).
  double left_wheel_rate() const;
  double right_wheel_rate() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  PlantState state_;
  Odometry odom_;
  int hit_ = -1;  // cylinder touched in the last step, -1 none
};

}  // namespace ddpnav
