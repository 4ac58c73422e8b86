// The command planned now acts only after the actuation delay; until then the previous command
// drives the robot. Every planner starts its rollouts from the state predicted over that delay, and
// this is the one place that prediction is made.
#pragma once

#include "config/config.hpp"
#include "config/param_table.hpp"
#include "model/actuator_dynamics.hpp"
#include "model/motion_model.hpp"
#include "model/robot_spec.hpp"

namespace ddpnav {

// No defaults (members are zero until read): a planner file's `latency` section, declared once in
// actuation_latency_params() (the model schedule's prior reads it through from_config too).
struct ActuationLatency {
  double delay{};                   // s, 0 = plan from the measured state
  double velocity_time_constant{};  // s, 0 = velocities jump to the command

  /// Reads a planner's `latency` section (delay [0, 1], velocity_time_constant [0, 2]).
  static ActuationLatency from_config(const ConfigNode& section);

  /// Advances `s` by `delay` under the previous `command`, in steps of at most 10 ms: velocities
  /// follow the command with a first-order lag whose change per step is capped by the acceleration
  /// limits (as the base's speed limiter caps it: the plant of src/sim does the same), then the
  /// heading and position move (semi-implicit Euler, heading first). No-op when delay is 0.
  /// With `rich` (the model schedule's rich model), the yaw rate follows rich->yaw_rate_gain at the
  /// current speed times the command with rich->yaw_time_constant, and the heading's rate is capped
  /// by rich->max_lateral_acceleration / |v|, as the rollouts' rich steps do.
  void predict(MotionState& s, const MotionControl& command, const VelocityLimits& limits,
               const ActuatorDynamics* rich = nullptr) const;
};

/// The `latency` keys, members and ranges (one declaration; from_config walks it).
const ParamTable<ActuationLatency>& actuation_latency_params();

}  // namespace ddpnav
