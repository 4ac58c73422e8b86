#include "model/actuation_latency.hpp"

#include <algorithm>
#include <cmath>

namespace ddpnav {

const ParamTable<ActuationLatency>& actuation_latency_params() {
  using L = ActuationLatency;
  static const ParamTable<L> table = {
      {"delay", &L::delay, 0.0, 1.0},
      {"velocity_time_constant", &L::velocity_time_constant, 0.0, 2.0},
  };
  return table;
}

ActuationLatency ActuationLatency::from_config(const ConfigNode& section) {
  return read_params(section, actuation_latency_params());
}

void ActuationLatency::predict(MotionState& s, const MotionControl& u, const VelocityLimits& lim,
                               const ActuatorDynamics* rich) const {
  if (!(delay > 0.0)) return;
  const int n = std::max(1, static_cast<int>(std::ceil(delay / 0.01)));
  const double h = delay / n;
  const auto lag = [h](double tau) { return tau > 0.0 ? 1.0 - std::exp(-h / tau) : 1.0; };
  const double gain = lag(velocity_time_constant);
  const double yaw_gain = rich != nullptr ? lag(rich->yaw_time_constant) : gain;
  const double dv = lim.max_linear_acceleration * h, dw = lim.max_angular_acceleration * h;
  for (int i = 0; i < n; ++i) {
    const double w_target = rich != nullptr ? rich->yaw_gain_at(s.v) * u.w_or_steering : u.w_or_steering;
    s.v += std::clamp((u.v - s.v) * gain, -dv, dv);
    s.w += std::clamp((w_target - s.w) * yaw_gain, -dw, dw);
    double turn = s.w;
    if (rich != nullptr && rich->max_lateral_acceleration > 0.0) {
      const double cap = rich->max_lateral_acceleration / std::max(std::abs(s.v), 0.05);
      turn = std::clamp(turn, -cap, cap);
    }
    s.yaw += turn * h;
    s.x += s.v * std::cos(s.yaw) * h;
    s.y += s.v * std::sin(s.yaw) * h;
  }
}

}  // namespace ddpnav
