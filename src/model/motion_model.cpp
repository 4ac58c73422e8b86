#include "model/motion_model.hpp"

#include <algorithm>
#include <cmath>

namespace ddpnav {
namespace {

// First-order tracking under a rate limit: move toward the target by at most max_step.
inline double approach(double current, double target, double max_step) {
  return current + std::clamp(target - current, -max_step, max_step);
}

}  // namespace

MotionControl DiffDriveModel::clamp(const MotionControl& u) const {
  return {std::clamp(u.v, limits_.min_linear_velocity, limits_.max_linear_velocity),
          std::clamp(u.w_or_steering, -limits_.max_angular_velocity, limits_.max_angular_velocity)};
}

void DiffDriveModel::step(MotionState& s, const MotionControl& u, double dt, bool full_dynamics) const {
  const MotionControl target = clamp(u);
  if (full_dynamics) {
    s.v = approach(s.v, target.v, limits_.max_linear_acceleration * dt);
    s.w = approach(s.w, target.w_or_steering, limits_.max_angular_acceleration * dt);
  } else {
    s.v = target.v;
    s.w = target.w_or_steering;
  }
  // Semi-implicit Euler with the heading first, as the paper's rollouts do; yaw is left unwrapped
  // (consumers compare headings through wrap_angle), which keeps the step free of fmod.
  s.yaw += s.w * dt;
  s.x += s.v * std::cos(s.yaw) * dt;
  s.y += s.v * std::sin(s.yaw) * dt;
}

MotionControl BicycleModel::clamp(const MotionControl& u) const {
  return {std::clamp(u.v, limits_.min_speed, limits_.max_speed),
          std::clamp(u.w_or_steering, -limits_.max_steering_angle, limits_.max_steering_angle)};
}

void BicycleModel::step(MotionState& s, const MotionControl& u, double dt, bool full_dynamics) const {
  const MotionControl target = clamp(u);
  if (full_dynamics) {
    s.v = approach(s.v, target.v, limits_.max_acceleration * dt);
    s.steering = approach(s.steering, target.w_or_steering, limits_.max_steering_rate * dt);
  } else {
    s.v = target.v;
    s.steering = target.w_or_steering;
  }
  s.w = s.v * std::tan(s.steering) / limits_.wheelbase;
  s.yaw += s.w * dt;
  s.x += s.v * std::cos(s.yaw) * dt;
  s.y += s.v * std::sin(s.yaw) * dt;
}

}  // namespace ddpnav
