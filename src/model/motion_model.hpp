// Motion models behind one interface, integrated under any fidelity schedule. Differential drive is
// the Jackal; the kinematic bicycle proves the interface admits car-like robots.
#pragma once

#include <Eigen/Core>

#include "geometry/geometry.hpp"
#include "model/actuator_dynamics.hpp"
#include "model/fidelity_schedule.hpp"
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

/// A batch of control sequences and the states they lead to, as structure-of-arrays: every array is
/// capacity x steps, column-major, so column t (time step t) is contiguous over the samples. States
/// are those at the END of step t, with cos/sin of the heading (what collision checks and costs read).
struct MotionBatch {
  // Controls (inputs): diff drive (v, w) targets; car-like (v, steering) targets.
  Eigen::ArrayXXf v_cmd, w_cmd;
  Eigen::ArrayXXf x, y, yaw, v, w, cos_yaw, sin_yaw;
};

class MotionModel {
 public:
  virtual ~MotionModel() = default;
  /// Advances `s` by dt toward control `u`. With full_dynamics the velocity targets are reached under
  /// the acceleration (and steering-rate) limits; without, they apply at once (point-mass step).
  virtual void step(MotionState& s, const MotionControl& u, double dt, bool full_dynamics) const = 0;
  /// Clamps a control into the model's limits.
  virtual MotionControl clamp(const MotionControl& u) const = 0;
  /// Integrates the first `samples` control rows of `batch` from `start` under `schedule` (one column
  /// per step, batch.x.cols() == schedule.steps()). The base steps each sample through step() in
  /// double and stores floats; a model may override it with a vectorised form of the same step
  /// (DiffDriveModel does), which is what the rollout engine calls for every model.
  virtual void propagate(const MotionState& start, const FidelitySchedule& schedule, MotionBatch& batch,
                         int samples) const;
};

/// Unicycle with acceleration-limited first-order velocity tracking (heading updated first, as in
/// the paper's code: semi-implicit Euler).
class DiffDriveModel final : public MotionModel {
 public:
  explicit DiffDriveModel(const VelocityLimits& limits) : limits_(limits) {}
  void step(MotionState& s, const MotionControl& u, double dt, bool full_dynamics) const override;
  MotionControl clamp(const MotionControl& u) const override;
  /// step() for a whole column of samples at once, in float (the rollouts' precision).
  void propagate(const MotionState& start, const FidelitySchedule& schedule, MotionBatch& batch,
                 int samples) const override;
  const VelocityLimits& limits() const { return limits_; }
  /// The decremental model schedule: in propagate(), steps that start before `rich_horizon` (s)
  /// use the rich model of `dynamics` (velocity and yaw-rate lags, the yaw-rate gain at the current
  /// speed, the path's curvature capped by max_lateral_acceleration / |v|, then the acceleration
  /// limits); later steps stay the unicycle. rich_horizon 0 (the default) = unicycle throughout.
  void set_rich_dynamics(const ActuatorDynamics& dynamics, double rich_horizon);
  double rich_horizon() const { return rich_horizon_; }

 private:
  VelocityLimits limits_;
  ActuatorDynamics rich_;
  double rich_horizon_ = 0.0;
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
