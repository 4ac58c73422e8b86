// The robot as a physical body (not the planner's model): velocity tracking with lag and
// acceleration limits, turning slip and velocity noise; integrated at the physics rate.
#pragma once

#include <cstdint>

#include "config/config.hpp"
#include "msgs/messages.hpp"
#include "sim/random.hpp"

namespace ddpnav {

struct PlantConfig {
  // Jackal diff_drive_controller limits (jackal_control/config/control.yaml).
  double max_linear_velocity = 2.0;        // m/s (both directions)
  double max_angular_velocity = 4.0;       // rad/s
  double max_linear_acceleration = 20.0;   // m/s^2
  double max_angular_acceleration = 25.0;  // rad/s^2
  double velocity_time_constant = 0.05;    // s, first-order lag of the wheel velocity loop (0 = none)
  int command_latency_cycles = 1;          // control periods between a command and its effect
  double yaw_rate_efficiency = 0.95;       // achieved / commanded yaw rate (skid steering)
  double lateral_slip_coefficient = 0.01;  // s: sideways velocity = -k v w (outward in a turn)
  double linear_velocity_noise = 0.02;     // relative std of the achieved forward speed
  double angular_velocity_noise = 0.02;    // relative std of the achieved yaw rate
  double noise_correlation_time = 0.2;     // s, Gauss-Markov correlation (rate independent)
  // Odometry (odom frame = world frame here): white Gaussian noise per reading.
  double odom_position_noise = 0.0;          // m
  double odom_yaw_noise = 0.0;               // rad
  double odom_linear_velocity_noise = 0.01;  // m/s
  double odom_angular_velocity_noise = 0.01; // rad/s

  /// Reads plant.yaml (sections limits, tracking, slip, noise, odometry; `ideal: true` gives
  /// ideal() with the file's limits). Every value is range-checked.
  static PlantConfig from_config(const ConfigNode& plant_yaml);
  /// Exact: no lag, latency, slip or noise; the velocity and acceleration limits still apply.
  static PlantConfig ideal();
  /// Throws std::invalid_argument naming the field for values a hand-built config got wrong.
  void validate() const;
};

/// What the body is doing: pose in the world, body-frame velocities actually achieved.
struct PlantState {
  Pose2 pose;
  double linear_velocity = 0.0;   // m/s, body x
  double lateral_velocity = 0.0;  // m/s, body y (slip)
  double angular_velocity = 0.0;  // rad/s
};

class Plant {
 public:
  Plant(const PlantConfig& config, std::uint64_t seed);

  void reset(const Pose2& pose);
  /// The velocity the wheel controller now tracks (clamped to the limits). Returns false, and
  /// tracks a stop instead, when the command is not finite.
  bool set_target(const VelocityCommand& command);
  /// Advances the body by dt seconds.
  void step(double dt);

  const PlantState& state() const { return state_; }
  /// The tracked wheel-controller velocities (before slip and noise).
  double tracked_linear() const { return v_; }
  double tracked_angular() const { return w_; }
  const PlantConfig& config() const { return config_; }

 private:
  PlantConfig config_;
  RandomStream rng_;
  PlantState state_;
  VelocityCommand target_;
  double v_ = 0.0, w_ = 0.0;              // tracked velocities
  double noise_v_ = 0.0, noise_w_ = 0.0;  // Gauss-Markov states (relative)
};

}  // namespace ddpnav
