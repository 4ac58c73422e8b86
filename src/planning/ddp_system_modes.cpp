#include "planning/ddp_system_modes.hpp"

#include <algorithm>
#include <cmath>

namespace ddpnav {
namespace {

// Timers add up 0.05 s steps; the tolerance keeps ten of them equal to 0.5 s.
constexpr double kTimeTolerance = 1e-9;

}  // namespace

const char* to_string(DdpMode mode) {
  switch (mode) {
    case DdpMode::high_speed: return "high_speed";
    case DdpMode::low_speed: return "low_speed";
    case DdpMode::brake: return "brake";
    case DdpMode::recovery: return "recovery";
  }
  return "?";
}

DdpModeThresholds DdpModeThresholds::resolve(const DdpTransitionParameters& p, double v_max, double v_low) {
  DdpModeThresholds t;
  t.high_to_low = p.high_to_low_gain * v_max + p.high_to_low_offset;
  // The paper's formula (0.8 v_low + 0.1) equals v_low at v_max = 1 m/s, where a plant that settles
  // a hair under its command would never leave low speed: keep the way up reachable.
  t.low_to_high = std::min(p.low_to_high_gain * v_low + p.low_to_high_offset, 0.95 * v_low);
  t.low_saturated = p.low_to_high_saturation * v_low;
  t.low_to_brake = p.low_to_brake_speed;
  t.stopped = p.brake_stopped_speed;
  return t;
}

DdpModeMachine::DdpModeMachine(const DdpTransitionParameters& params, const DdpModeThresholds& thresholds,
                               double recovery_max_time)
    : params_(params), thresholds_(thresholds), recovery_max_time_(recovery_max_time) {}

void DdpModeMachine::reset() { force(DdpMode::high_speed); }

void DdpModeMachine::force(DdpMode mode) {
  mode_ = mode;
  time_in_mode_ = 0.0;
  below_timer_ = above_timer_ = stuck_timer_ = 0.0;
}

DdpMode DdpModeMachine::update(double measured_speed, double dt, double last_command_speed) {
  const double v = std::isfinite(measured_speed) ? std::abs(measured_speed) : 0.0;
  const double command = std::isfinite(last_command_speed) ? std::abs(last_command_speed) : 0.0;
  dt = std::isfinite(dt) ? std::max(dt, 0.0) : 0.0;
  time_in_mode_ += dt;
  switch (mode_) {
    case DdpMode::high_speed:
      below_timer_ = v < thresholds_.high_to_low ? below_timer_ + dt : 0.0;
      if (below_timer_ + kTimeTolerance >= params_.high_to_low_time) force(DdpMode::low_speed);
      break;
    case DdpMode::low_speed: {
      // The fixed threshold alone can sit above what low speed itself commands (its best-N mean lies
      // inside the window, a few percent under v_low), which kept the robot slow in open stretches:
      // leaving also when the robot drives the low mode's own near-cap command fixes that.
      const bool driving_own_command = params_.low_to_high_command_gain > 0.0 && command > 0.0 &&
                                       command >= thresholds_.low_saturated &&
                                       v >= params_.low_to_high_command_gain * command;
      above_timer_ = v >= thresholds_.low_to_high || driving_own_command ? above_timer_ + dt : 0.0;
      stuck_timer_ = v < thresholds_.low_to_brake ? stuck_timer_ + dt : 0.0;
      if (above_timer_ + kTimeTolerance >= params_.low_to_high_time)
        force(DdpMode::high_speed);
      else if (stuck_timer_ + kTimeTolerance >= params_.low_to_brake_time)
        force(DdpMode::brake);
      break;
    }
    case DdpMode::brake:
      if (v < thresholds_.stopped || time_in_mode_ + kTimeTolerance >= params_.brake_max_time) force(DdpMode::recovery);
      break;
    case DdpMode::recovery:
      // The planner ends recovery when it plans again; this is the backstop.
      if (time_in_mode_ + kTimeTolerance >= recovery_max_time_) force(DdpMode::low_speed);
      break;
  }
  return mode_;
}

}  // namespace ddpnav
