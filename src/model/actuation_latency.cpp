#include "model/actuation_latency.hpp"

#include <algorithm>
#include <cmath>

namespace ddpnav {

ActuationLatency ActuationLatency::from_config(const ConfigNode& section) {
  ActuationLatency l;
  l.delay = section.get_double("delay", 0.0, 1.0);
  l.velocity_time_constant = section.get_double("velocity_time_constant", 0.0, 2.0);
  return l;
}

void ActuationLatency::predict(MotionState& s, const MotionControl& u, const VelocityLimits& lim) const {
  if (delay <= 0.0) return;
  const int n = std::max(1, static_cast<int>(std::ceil(delay / 0.01)));
  const double h = delay / n;
  const double gain = velocity_time_constant > 0.0 ? 1.0 - std::exp(-h / velocity_time_constant) : 1.0;
  const double dv = lim.max_linear_acceleration * h, dw = lim.max_angular_acceleration * h;
  for (int i = 0; i < n; ++i) {
    s.v += std::clamp((u.v - s.v) * gain, -dv, dv);
    s.w += std::clamp((u.w_or_steering - s.w) * gain, -dw, dw);
    s.yaw += s.w * h;
    s.x += s.v * std::cos(s.yaw) * h;
    s.y += s.v * std::sin(s.yaw) * h;
  }
}

}  // namespace ddpnav
