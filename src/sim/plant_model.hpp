// What the episode runner needs from a simulated robot body, whichever model stands behind it: the
// fast kinematic plant (plant.hpp) or the ODE rigid-body Jackal (ode_plant.hpp).
#pragma once

#include "geometry/geometry.hpp"
#include "msgs/messages.hpp"
#include "sim/collision_body.hpp"

namespace ddpnav {

class CylinderIndex;

/// What the body is doing: pose in the world, body-frame velocities actually achieved.
struct PlantState {
  Pose2 pose;
  double linear_velocity = 0.0;   // m/s, body x
  double lateral_velocity = 0.0;  // m/s, body y (slip)
  double angular_velocity = 0.0;  // rad/s
};

class PlantModel {
 public:
  virtual ~PlantModel() = default;

  /// Puts the body at rest at `pose`.
  virtual void reset(const Pose2& pose) = 0;
  /// The velocity the wheel controller now tracks (clamped to the limits). Returns false, and
  /// tracks a stop instead, when the command is not finite.
  virtual bool set_target(const VelocityCommand& command) = 0;
  /// Advances the body by dt seconds (the episode's physics step; a model may sub-step).
  virtual void step(double dt) = 0;
  /// The true state, which the harness judges.
  virtual const PlantState& state() const = 0;
  /// What the robot's own state estimate reports before sensor noise (pose, forward speed, yaw
  /// rate; stamp left 0): it may drift from state() under slip.
  virtual Odometry odometry() const = 0;
  /// True when the robot touched an obstacle during the last step(); `which` gets the cylinder's
  /// index. `body` is the harness's plan-view collision geoms (the fast plant's whole body; the
  /// ODE plant tests its own geoms, the same chassis and wheels in 3D).
  virtual bool collided(const CylinderIndex& index, const CollisionBody& body, int* which) const = 0;
};

}  // namespace ddpnav
