#include "sim/plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ddpnav {

PlantConfig PlantConfig::from_config(const ConfigNode& y) {
  PlantConfig c;
  const ConfigNode limits = y.child("limits");
  c.max_linear_velocity = limits.get_double("max_linear_velocity", 0.01, 20.0);
  c.max_angular_velocity = limits.get_double("max_angular_velocity", 0.01, 50.0);
  c.max_linear_acceleration = limits.get_double("max_linear_acceleration", 0.01, 1000.0);
  c.max_angular_acceleration = limits.get_double("max_angular_acceleration", 0.01, 1000.0);
  const ConfigNode tracking = y.child("tracking");
  c.velocity_time_constant = tracking.get_double("velocity_time_constant", 0.0, 2.0);
  c.command_latency_cycles = tracking.get_int("command_latency_cycles", 0, 10);
  const ConfigNode slip = y.child("slip");
  c.yaw_rate_efficiency = slip.get_double("yaw_rate_efficiency", 0.5, 1.5);
  c.lateral_slip_coefficient = slip.get_double("lateral_slip_coefficient", 0.0, 0.2);
  const ConfigNode noise = y.child("noise");
  c.linear_velocity_noise = noise.get_double("linear_velocity", 0.0, 0.5);
  c.angular_velocity_noise = noise.get_double("angular_velocity", 0.0, 0.5);
  c.noise_correlation_time = noise.get_double("correlation_time", 0.001, 10.0);
  const ConfigNode odom = y.child("odometry");
  c.odom_position_noise = odom.get_double("position_noise", 0.0, 1.0);
  c.odom_yaw_noise = odom.get_double("yaw_noise", 0.0, 0.5);
  c.odom_linear_velocity_noise = odom.get_double("linear_velocity_noise", 0.0, 1.0);
  c.odom_angular_velocity_noise = odom.get_double("angular_velocity_noise", 0.0, 2.0);
  if (y.get_bool("ideal")) {
    PlantConfig ideal = PlantConfig::ideal();
    ideal.max_linear_velocity = c.max_linear_velocity;
    ideal.max_angular_velocity = c.max_angular_velocity;
    ideal.max_linear_acceleration = c.max_linear_acceleration;
    ideal.max_angular_acceleration = c.max_angular_acceleration;
    return ideal;
  }
  return c;
}

PlantConfig PlantConfig::ideal() {
  PlantConfig c;
  c.velocity_time_constant = 0.0;
  c.command_latency_cycles = 0;
  c.yaw_rate_efficiency = 1.0;
  c.lateral_slip_coefficient = 0.0;
  c.linear_velocity_noise = 0.0;
  c.angular_velocity_noise = 0.0;
  c.odom_position_noise = 0.0;
  c.odom_yaw_noise = 0.0;
  c.odom_linear_velocity_noise = 0.0;
  c.odom_angular_velocity_noise = 0.0;
  return c;
}

void PlantConfig::validate() const {
  const auto check = [](double v, double lo, double hi, const char* name) {
    if (!std::isfinite(v) || v < lo || v > hi)
      throw std::invalid_argument(std::string("PlantConfig: ") + name + " = " + std::to_string(v) + " outside [" +
                                  std::to_string(lo) + ", " + std::to_string(hi) + "]");
  };
  check(max_linear_velocity, 0.01, 20.0, "max_linear_velocity");
  check(max_angular_velocity, 0.01, 50.0, "max_angular_velocity");
  check(max_linear_acceleration, 0.01, 1000.0, "max_linear_acceleration");
  check(max_angular_acceleration, 0.01, 1000.0, "max_angular_acceleration");
  check(velocity_time_constant, 0.0, 2.0, "velocity_time_constant");
  check(command_latency_cycles, 0, 10, "command_latency_cycles");
  check(yaw_rate_efficiency, 0.5, 1.5, "yaw_rate_efficiency");
  check(lateral_slip_coefficient, 0.0, 0.2, "lateral_slip_coefficient");
  check(linear_velocity_noise, 0.0, 0.5, "linear_velocity_noise");
  check(angular_velocity_noise, 0.0, 0.5, "angular_velocity_noise");
  check(noise_correlation_time, 0.001, 10.0, "noise_correlation_time");
  check(odom_position_noise, 0.0, 1.0, "odom_position_noise");
  check(odom_yaw_noise, 0.0, 0.5, "odom_yaw_noise");
  check(odom_linear_velocity_noise, 0.0, 1.0, "odom_linear_velocity_noise");
  check(odom_angular_velocity_noise, 0.0, 2.0, "odom_angular_velocity_noise");
}

Plant::Plant(const PlantConfig& config, std::uint64_t seed) : config_(config), rng_(seed, 1) { config_.validate(); }

void Plant::reset(const Pose2& pose) {
  state_ = PlantState{};
  state_.pose = pose;
  target_ = {};
  v_ = w_ = 0.0;
  noise_v_ = noise_w_ = 0.0;
}

bool Plant::set_target(const VelocityCommand& command) {
  if (!std::isfinite(command.linear) || !std::isfinite(command.angular)) {
    target_ = {};
    return false;
  }
  target_.linear = std::clamp(command.linear, -config_.max_linear_velocity, config_.max_linear_velocity);
  target_.angular = std::clamp(command.angular, -config_.max_angular_velocity, config_.max_angular_velocity);
  return true;
}

void Plant::step(double dt) {
  // Wheel velocity loop: a first-order lag toward the target (exact discretisation), its change
  // per step capped by the acceleration limits (the diff_drive_controller's speed limiter).
  const double gain = config_.velocity_time_constant > 0.0 ? -std::expm1(-dt / config_.velocity_time_constant) : 1.0;
  const double dv_max = config_.max_linear_acceleration * dt, dw_max = config_.max_angular_acceleration * dt;
  const double v_old = v_, w_old = w_;
  v_ += std::clamp(gain * (target_.linear - v_), -dv_max, dv_max);
  w_ += std::clamp(gain * (target_.angular - w_), -dw_max, dw_max);

  // Gauss-Markov multiplicative noise: its spread does not depend on the physics rate.
  if (config_.linear_velocity_noise > 0.0 || config_.angular_velocity_noise > 0.0) {
    const double a = std::exp(-dt / config_.noise_correlation_time);
    const double b = std::sqrt(1.0 - a * a);
    noise_v_ = a * noise_v_ + b * config_.linear_velocity_noise * rng_.gaussian();
    noise_w_ = a * noise_w_ + b * config_.angular_velocity_noise * rng_.gaussian();
  }

  // Body motion over the step from the mean tracked velocity (exact for constant acceleration):
  // skid steering loses some yaw rate, and the body slides outward in proportion to v w.
  const double v_mean = 0.5 * (v_old + v_), w_mean = 0.5 * (w_old + w_);
  const double vb = v_mean * (1.0 + noise_v_);
  const double wb = config_.yaw_rate_efficiency * w_mean * (1.0 + noise_w_);
  const double vl = -config_.lateral_slip_coefficient * vb * wb;
  Pose2& p = state_.pose;
  const double yaw_mid = p.yaw + 0.5 * wb * dt;
  const double c = std::cos(yaw_mid), s = std::sin(yaw_mid);
  p.x += (c * vb - s * vl) * dt;
  p.y += (s * vb + c * vl) * dt;
  p.yaw = wrap_angle(p.yaw + wb * dt);

  state_.linear_velocity = v_ * (1.0 + noise_v_);
  state_.angular_velocity = config_.yaw_rate_efficiency * w_ * (1.0 + noise_w_);
  state_.lateral_velocity = -config_.lateral_slip_coefficient * state_.linear_velocity * state_.angular_velocity;
}

}  // namespace ddpnav
