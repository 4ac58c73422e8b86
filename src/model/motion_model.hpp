// Motion models behind one interface, integrated under any fidelity schedule. Differential drive is
// the Jackal; the kinematic bicycle proves the interface admits car-like robots.
#pragma once

#include "geometry/geometry.hpp"
#include "model/robot_spec.hpp"

namespace ddpnav {

/// Generic planar state. Differential drive uses (v, w) as body velocities; the bicycle uses
/// v as speed and `steering` as the front-wheel angle (w is then derived, v tan(steering)/L).
struct MotionState {
  double x = 0.0, y = 0.0, yaw = 0.0;
  double v = 0.0;         // m/s
  double w = 0.0;         // rad/s
  double steering = 0.0;  // rad (car-like models only)
  Pose2 pose() const { return {x, y, yaw}; }
};

/// A control target: for differential drive (v, w) targets; for the bicycle (v, steering) targets.
struct MotionControl {
  double v = 0.0;
  double w_or_steering = 0.0;
};

class MotionModel {
 public:
  virtual ~MotionModel() = default;
  /// Advances `s` by dt toward control `u`. With full_dynamics the velocity targets are reached under
  /// the acceleration (and steering-rate) limits; without, they apply at once (point-mass step).
  virtual void step(MotionState& s, const MotionControl& u, double dt, bool full_dynamics) const = 0;
  /// Clamps a control into the model's limits.
  virtual MotionControl clamp(const MotionControl& u) const = 0;
};

/// Unicycle with acceleration-limited first-order velocity tracking (heading updated first, as in
/// the paper's code: semi-implicit Euler).
class DiffDriveModel final : public MotionModel {
 public:
  explicit DiffDriveModel(const VelocityLimits& limits) : limits_(limits) {}
  void step(MotionState& s, const MotionControl& u, double dt, bool full_dynamics) const override;
  MotionControl clamp(const MotionControl& u) const override;
  const VelocityLimits& limits() const { return limits_; }

 private:
  VelocityLimits limits_;
};

struct BicycleLimits {
  double wheelbase = 0.33;              // m
  double max_speed = 2.0;               // m/s
  double min_speed = -1.0;              // m/s
  double max_acceleration = 3.0;        // m/s^2
  double max_steering_angle = 0.5;      // rad
  double max_steering_rate = 2.0;       // rad/s
};

/// Kinematic bicycle (Ackermann): speed and steering angle tracked under acceleration and
/// steering-rate limits; yaw rate = v tan(steering) / wheelbase.
class BicycleModel final : public MotionModel {
 public:
  explicit BicycleModel(const BicycleLimits& limits) : limits_(limits) {}
  void step(MotionState& s, const MotionControl& u, double dt, bool full_dynamics) const override;
  MotionControl clamp(const MotionControl& u) const override;
  const BicycleLimits& limits() const { return limits_; }

 private:
  BicycleLimits limits_;
};

}  // namespace ddpnav
