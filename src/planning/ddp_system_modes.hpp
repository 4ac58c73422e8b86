// The DDP system's speed modes (high speed, low speed, brake, recovery) and their timed switches on
// the measured speed. Every mode has a timed way out, so no state can hold the robot forever.
#pragma once

#include "planning/ddp_system_config.hpp"

namespace ddpnav {

enum class DdpMode { high_speed, low_speed, brake, recovery };
const char* to_string(DdpMode mode);

/// Speed thresholds resolved for one run (max speed v_max, low-speed max v_low).
struct DdpModeThresholds {
  double high_to_low = 0.0;  // m/s: below it for high_to_low_time -> low speed
  double low_to_high = 0.0;  // m/s: at or above it for low_to_high_time -> high speed
  double low_saturated = 0.0;  // m/s: a low-speed command at or above it is not slowed by clutter
  double low_to_brake = 0.0; // m/s: below it for low_to_brake_time -> brake
  double stopped = 0.0;      // m/s: brake ends below it
  static DdpModeThresholds resolve(const DdpTransitionParameters& p, double v_max, double v_low);
};

class DdpModeMachine {
 public:
  DdpModeMachine(const DdpTransitionParameters& params, const DdpModeThresholds& thresholds,
                 double recovery_max_time);

  void reset();
  /// Advances the timers by dt (s) with the measured speed |v| (m/s) and the planner's last command
  /// |v| (m/s), and applies the timed switches. Returns the mode for this cycle.
  DdpMode update(double measured_speed, double dt, double last_command_speed);
  /// Planner-driven switch (no valid sample, recovery finished); restarts the timers.
  void force(DdpMode mode);

  DdpMode mode() const { return mode_; }
  double time_in_mode() const { return time_in_mode_; }
  const DdpModeThresholds& thresholds() const { return thresholds_; }

 private:
  DdpTransitionParameters params_;
  DdpModeThresholds thresholds_;
  double recovery_max_time_;
  DdpMode mode_ = DdpMode::high_speed;
  double time_in_mode_ = 0.0;
  double below_timer_ = 0.0;   // time the speed has stayed under the mode's down threshold
  double above_timer_ = 0.0;   // time the speed has stayed over the mode's up threshold
  double stuck_timer_ = 0.0;   // time under the brake threshold (low speed)
};

}  // namespace ddpnav
