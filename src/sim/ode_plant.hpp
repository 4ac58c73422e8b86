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
#include "sim/plant_model.hpp"

namespace ddpnav {

struct OdeJackalConfig {
  // Solver (BARN worlds: SDF 1.6 defaults; Gazebo's ODEPhysics).
  double step = 0.001;               // s, quick-step size (and the controller period)
  int iterations = 50;               // quick-step PGS iterations
  double sor = 1.3;                  // successive over-relaxation
  double erp = 0.2;                  // world ERP (joints)
  double max_correcting_velocity = 0.01;  // m/s, contact push-out cap (Gazebo's per-body max_vel)
  double damping = 0.0001;           // linear and angular world damping
  // Wheel-ground contact.
  double wheel_friction = 0.5;       // mu = mu2
  double contact_kp = 9.9999e6;      // N/m, wheel 1e7 in series with ground 1e12
  double contact_kd = 2.0;           // N s/m, wheel 1 + ground 1
  bool heading_aligned_friction = false;  // pyramid axes: false = world x/y (dPlaneSpace), true = robot heading
  // diff_drive_controller.
  double wheel_separation = 0.37559;       // m, URDF
  double wheel_separation_multiplier = 1.5;
  double wheel_radius = 0.098;             // m
  int velocity_rolling_window = 10;        // odometry samples averaged

  /// Reads the `ode` section of a profile (every key required and range-checked).
  static OdeJackalConfig from_config(const ConfigNode& ode);
  void validate() const;
};

/// The command limits the controller applies (diff_drive_controller, plant.yaml `limits`).
struct DriveLimits {
  double max_linear_velocity = 2.0;
  double max_angular_velocity = 4.0;
  double max_linear_acceleration = 20.0;
  double max_angular_acceleration = 25.0;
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
