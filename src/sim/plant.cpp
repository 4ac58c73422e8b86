#include "sim/plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "sim/cylinder_index.hpp"

namespace ddpnav {

const ParamTable<PlantConfig>& plant_limit_params() {
  using C = PlantConfig;
  static const ParamTable<C> table = {
      {"max_linear_velocity", &C::max_linear_velocity, 0.01, 20.0},
      {"max_angular_velocity", &C::max_angular_velocity, 0.01, 50.0},
      {"max_linear_acceleration", &C::max_linear_acceleration, 0.01, 1000.0},
      {"max_angular_acceleration", &C::max_angular_acceleration, 0.01, 1000.0},
  };
  return table;
}

const ParamTable<PlantConfig>& plant_shared_params() {
  using C = PlantConfig;
  static const ParamTable<C> table = {
      {"tracking.command_latency_cycles", &C::command_latency_cycles, 0, 10},
      {"odometry.position_noise", &C::odom_position_noise, 0.0, 1.0},
      {"odometry.yaw_noise", &C::odom_yaw_noise, 0.0, 0.5},
      {"odometry.linear_velocity_noise", &C::odom_linear_velocity_noise, 0.0, 1.0},
      {"odometry.angular_velocity_noise", &C::odom_angular_velocity_noise, 0.0, 2.0},
  };
  return table;
}

const ParamTable<PlantConfig>& plant_fast_params() {
  using C = PlantConfig;
  static const ParamTable<C> table = {
      {"tracking.velocity_time_constant", &C::velocity_time_constant, 0.0, 2.0},
      {"slip.yaw_rate_efficiency", &C::yaw_rate_efficiency, 0.5, 1.5},
      {"slip.yaw_rate_gain_at_speed", &C::yaw_rate_gain_at_speed, 0.3, 3.0},
      {"slip.yaw_rate_speed_scale", &C::yaw_rate_speed_scale, 0.01, 10.0},
      {"slip.lateral_slip_coefficient", &C::lateral_slip_coefficient, 0.0, 0.2},
      {"slip.max_lateral_acceleration", &C::max_lateral_acceleration, 0.0, 100.0},
      {"slip.lateral_slip_velocity", &C::lateral_slip_velocity, 0.001, 2.0},
      {"skid.friction", &C::skid_friction, 0.0, 5.0},
      {"skid.slip_velocity", &C::skid_slip_velocity, 0.005, 1.0},
      {"skid.yaw_inertia_ratio", &C::skid_yaw_inertia_ratio, 0.005, 0.5},
      {"skid.contact_track", &C::skid_contact_track, 0.1, 1.0},
      {"skid.contact_wheelbase", &C::skid_contact_wheelbase, 0.0, 1.0},
      {"skid.wheel_separation", &C::skid_wheel_separation, 0.1, 2.0},
      {"skid.friction_axes", &C::skid_world_axes, 0, 0, {"world", "isotropic"}, "world"},
      {"noise.linear_velocity", &C::linear_velocity_noise, 0.0, 0.5},
      {"noise.angular_velocity", &C::angular_velocity_noise, 0.0, 0.5},
      {"noise.correlation_time", &C::noise_correlation_time, 0.001, 10.0},
      {"odometry.linear_scale_error", &C::odom_linear_scale_error, -0.2, 0.2},
      {"odometry.yaw_drift_rate", &C::odom_yaw_drift_rate, -0.1, 0.1},
  };
  return table;
}

PlantConfig PlantConfig::shared_from_config(const ConfigNode& limits, const ConfigNode& y) {
  PlantConfig c = read_params(limits, plant_limit_params());
  read_params(y, plant_shared_params(), c);
  return c;
}

PlantConfig PlantConfig::from_config(const ConfigNode& limits, const ConfigNode& y) {
  PlantConfig c = shared_from_config(limits, y);
  read_params(y, plant_fast_params(), c);
  return c;
}

void PlantConfig::validate_shared() const {
  check_params(plant_limit_params(), *this, "PlantConfig");
  check_params(plant_shared_params(), *this, "PlantConfig");
}

void PlantConfig::validate() const {
  validate_shared();
  check_params(plant_fast_params(), *this, "PlantConfig");
}

Plant::Plant(const PlantConfig& config, std::uint64_t seed) : config_(config), rng_(seed, 1) {
  config_.validate();
  // Without slip, velocity noise or odometry errors the wheels see exactly what the body does.
  exact_odometry_ = config_.lateral_slip_coefficient == 0.0 && config_.max_lateral_acceleration == 0.0 &&
                    config_.linear_velocity_noise == 0.0 && config_.odom_linear_scale_error == 0.0 &&
                    config_.odom_yaw_drift_rate == 0.0 && config_.skid_friction == 0.0;
  if (config_.skid_friction > 0.0) {
    // Explicit steps stay stable while each is under about half the friction law's fastest time
    // constant: slip_velocity / (mu g) for translation, scaled by inertia over arm^2 for yaw.
    const double g = 9.8, arm2 = 0.25 * (config_.skid_contact_track * config_.skid_contact_track +
                                         config_.skid_contact_wheelbase * config_.skid_contact_wheelbase);
    const double tau = config_.skid_slip_velocity / (config_.skid_friction * g) *
                       std::min(1.0, config_.skid_yaw_inertia_ratio / arm2);
    skid_substeps_per_second_ = static_cast<int>(std::ceil(2.0 / tau));
  }
}

void Plant::reset(const Pose2& pose) {
  state_ = PlantState{};
  state_.pose = pose;
  target_ = {};
  v_ = w_ = 0.0;
  noise_v_ = noise_w_ = 0.0;
  slide_ = 0.0;
  vx_ = vy_ = omega_ = 0.0;
  odom_ = Odometry{};
  odom_.pose = pose;
  odom_yaw_offset_ = 0.0;
}

void Plant::reset_moving(const PlantState& state) {
  reset(state.pose);
  state_ = state;
  v_ = state.linear_velocity;
  w_ = state.angular_velocity / yaw_efficiency(state.linear_velocity);
  // The lateral velocity is the kinematic slide plus the friction-limited one.
  const double kinematic = -config_.lateral_slip_coefficient * state.linear_velocity * state.angular_velocity;
  slide_ = config_.max_lateral_acceleration > 0.0 ? state.lateral_velocity - kinematic : 0.0;
  if (config_.skid_friction > 0.0) {
    const double c = std::cos(state.pose.yaw), s = std::sin(state.pose.yaw);
    vx_ = c * state.linear_velocity - s * state.lateral_velocity;
    vy_ = s * state.linear_velocity + c * state.lateral_velocity;
    omega_ = state.angular_velocity;
    w_ = state.angular_velocity;
    target_ = {v_, w_};
  }
  target_ = {v_, w_};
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

  // Body motion over the step from the mean tracked velocity (exact for constant acceleration).
  const double v_mean = 0.5 * (v_old + v_), w_mean = 0.5 * (w_old + w_);
  const double yaw_before = state_.pose.yaw;
  if (config_.skid_friction > 0.0) {
    skid_motion(dt, v_mean * (1.0 + noise_v_), w_mean * (1.0 + noise_w_));
  } else {
    const double wb = yaw_efficiency(v_mean) * w_mean * (1.0 + noise_w_);
    kinematic_motion(dt, v_mean * (1.0 + noise_v_), wb, state_.pose.yaw + 0.5 * wb * dt);
    state_.linear_velocity = v_ * (1.0 + noise_v_);
    state_.angular_velocity = yaw_efficiency(v_) * w_ * (1.0 + noise_w_);
    state_.lateral_velocity = -config_.lateral_slip_coefficient * state_.linear_velocity * state_.angular_velocity + slide_;
  }
  const Pose2& p = state_.pose;
  const double yaw_mid = yaw_before + 0.5 * wrap_angle(p.yaw - yaw_before);

  // Odometry as the robot's EKF reports it: forward speed from the wheels (the tracked speed, with
  // the encoder scale error), yaw from the IMU (true yaw plus drift); the position is integrated
  // from those, so it drifts from the true pose under slip and velocity noise.
  const double v_wheels = v_mean * (1.0 + config_.odom_linear_scale_error);
  odom_yaw_offset_ += config_.odom_yaw_drift_rate * dt;
  const double odom_yaw_mid = yaw_mid + odom_yaw_offset_;
  odom_.pose.x += std::cos(odom_yaw_mid) * v_wheels * dt;
  odom_.pose.y += std::sin(odom_yaw_mid) * v_wheels * dt;
  odom_.pose.yaw = wrap_angle(p.yaw + odom_yaw_offset_);
  odom_.linear_velocity = v_ * (1.0 + config_.odom_linear_scale_error);
  odom_.angular_velocity = state_.angular_velocity + config_.odom_yaw_drift_rate;
}

void Plant::kinematic_motion(double dt, double vb, double wb, double yaw_mid) {
  // Skid steering loses some yaw rate (changing with speed), and the body slides outward in turns.
  if (config_.max_lateral_acceleration > 0.0) {
    // Semi-implicit in the friction term (one linearisation), so a stiff slip law stays stable.
    const double a = config_.max_lateral_acceleration, vs = config_.lateral_slip_velocity;
    const double th = std::tanh(slide_ / vs);
    const double slope = a / vs * (1.0 - th * th);
    slide_ += dt * (-vb * wb - a * th) / (1.0 + dt * slope);
  }
  const double vl = -config_.lateral_slip_coefficient * vb * wb + slide_;
  Pose2& p = state_.pose;
  const double c = std::cos(yaw_mid), s = std::sin(yaw_mid);
  p.x += (c * vb - s * vl) * dt;
  p.y += (s * vb + c * vl) * dt;
  p.yaw = wrap_angle(p.yaw + wb * dt);
}

void Plant::skid_motion(double dt, double vc, double wc) {
  const PlantConfig& k = config_;
  const int n = std::max(1, static_cast<int>(std::ceil(dt * skid_substeps_per_second_)));
  const double h = dt / n;
  const double f = 0.25 * k.skid_friction * 9.8;  // per-contact friction force / total mass
  const double eps2 = k.skid_slip_velocity * k.skid_slip_velocity;
  const double half_l = 0.5 * k.skid_contact_wheelbase, half_t = 0.5 * k.skid_contact_track;
  const double u_left = vc - 0.5 * wc * k.skid_wheel_separation, u_right = vc + 0.5 * wc * k.skid_wheel_separation;
  Pose2& p = state_.pose;
  for (int i = 0; i < n; ++i) {
    const double c = std::cos(p.yaw), s = std::sin(p.yaw);
    double fx = 0.0, fy = 0.0, moment = 0.0;
    for (int wheel = 0; wheel < 4; ++wheel) {
      const double bx = (wheel & 1) ? -half_l : half_l, by = (wheel & 2) ? -half_t : half_t;
      const double rx = c * bx - s * by, ry = s * bx + c * by;
      const double u = by > 0.0 ? u_left : u_right;
      // Slip = contact point velocity - wheel surface velocity; Coulomb friction opposes it.
      const double sx = vx_ - omega_ * ry - u * c, sy = vy_ + omega_ * rx - u * s;
      double gx, gy;
      if (k.skid_world_axes) {
        gx = -f * sx / std::sqrt(sx * sx + eps2);
        gy = -f * sy / std::sqrt(sy * sy + eps2);
      } else {
        const double norm = std::sqrt(sx * sx + sy * sy + eps2);
        gx = -f * sx / norm;
        gy = -f * sy / norm;
      }
      fx += gx;
      fy += gy;
      moment += rx * gy - ry * gx;
    }
    vx_ += h * fx;
    vy_ += h * fy;
    omega_ += h * moment / k.skid_yaw_inertia_ratio;
    p.x += h * vx_;
    p.y += h * vy_;
    p.yaw = wrap_angle(p.yaw + h * omega_);
  }
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  state_.linear_velocity = c * vx_ + s * vy_;
  state_.lateral_velocity = -s * vx_ + c * vy_;
  state_.angular_velocity = omega_;
}

double Plant::yaw_efficiency(double v) const {
  const double e0 = config_.yaw_rate_efficiency, g = config_.yaw_rate_gain_at_speed;
  if (g == 1.0) return e0;
  return e0 * (1.0 + (g - 1.0) * -std::expm1(-std::abs(v) / config_.yaw_rate_speed_scale));
}

Odometry Plant::odometry() const {
  // An exact plant reports the true pose itself (no integration round-off).
  if (exact_odometry_) {
    Odometry o = odom_;
    o.pose = state_.pose;
    o.linear_velocity = state_.linear_velocity;
    o.angular_velocity = state_.angular_velocity;
    return o;
  }
  return odom_;
}

bool Plant::collided(const CylinderIndex& index, const CollisionBody& body, int* which) const {
  return body.intersects(index, state_.pose, which);
}

}  // namespace ddpnav
