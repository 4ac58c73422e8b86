#include "model/fidelity_schedule.hpp"

#include <cmath>
#include <stdexcept>

namespace ddpnav {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("FidelitySchedule: " + what);
}

void check_common(double horizon, int steps, int footprint_points) {
  require(std::isfinite(horizon) && horizon > 0.0, "horizon must be finite and > 0");
  require(steps >= 1, "steps must be >= 1");
  require(footprint_points >= 0, "footprint_points must be >= 0");
}

// ceil() of a product that should be an integer can land just above it in floating point
// (20 * 0.9 = 18.000000000000004); the tolerance keeps the count at the formula's value.
int ceil_tolerant(double x) { return static_cast<int>(std::ceil(x - 1e-9)); }

}  // namespace

FidelitySchedule FidelitySchedule::uniform(double dt, int steps, int footprint_points) {
  require(std::isfinite(dt) && dt > 0.0, "dt must be finite and > 0");
  check_common(dt * steps, steps, footprint_points);
  FidelitySchedule s;
  s.kind_ = "uniform";
  s.steps_.resize(static_cast<std::size_t>(steps));
  for (int t = 0; t < steps; ++t) {
    auto& st = s.steps_[static_cast<std::size_t>(t)];
    st.interval = dt;
    st.start_time = dt * t;
    st.collision_points = points_or_circle(footprint_points);
    st.full_dynamics = true;
  }
  return s;
}

FidelitySchedule FidelitySchedule::decremental(double horizon, int steps, double exponent, int footprint_points) {
  check_common(horizon, steps, footprint_points);
  require(std::isfinite(exponent) && exponent > 0.0, "exponent must be finite and > 0");
  FidelitySchedule s;
  s.kind_ = "decremental";
  s.steps_.resize(static_cast<std::size_t>(steps));
  const double k = steps;
  for (int t = 0; t < steps; ++t) {
    const double f0 = std::pow(t / k, exponent);
    const double f1 = std::pow((t + 1) / k, exponent);
    auto& st = s.steps_[static_cast<std::size_t>(t)];
    st.start_time = horizon * f0;
    st.interval = horizon * (f1 - f0);
    // 1 - (t/K)^p > 0 for t < K, so the count is at least one before the circle rule applies.
    const int count = footprint_points == 0 ? 0 : std::max(1, ceil_tolerant(footprint_points * (1.0 - f0)));
    st.collision_points = points_or_circle(count);
    st.full_dynamics = true;
  }
  return s;
}

FidelitySchedule FidelitySchedule::two_level(double horizon, int steps, double full_fidelity_time, int footprint_points) {
  check_common(horizon, steps, footprint_points);
  require(std::isfinite(full_fidelity_time) && full_fidelity_time >= 0.0, "full_fidelity_time must be finite and >= 0");
  FidelitySchedule s;
  s.kind_ = "two_level";
  s.steps_.resize(static_cast<std::size_t>(steps));
  const double dt = horizon / steps;
  for (int t = 0; t < steps; ++t) {
    auto& st = s.steps_[static_cast<std::size_t>(t)];
    st.interval = dt;
    st.start_time = dt * t;
    // The step that straddles the threshold stays at full fidelity: the near part is never degraded.
    const bool full = st.start_time < full_fidelity_time - 1e-12;
    st.full_dynamics = full;
    st.collision_points = full ? points_or_circle(footprint_points) : 0;
  }
  return s;
}

FidelitySchedule FidelitySchedule::from_config(const ConfigNode& section, int footprint_points) {
  const std::string type = section.get_string("type", {"uniform", "decremental", "two_level"});
  const int steps = section.get_int("steps", 1, 1000);
  // Every present key is validated, whichever type uses it, so a typo or a bad value never hides.
  const double horizon = section.get_double_or("horizon", 0.0, 0.01, 60.0);
  const double exponent = section.get_double_or("exponent", 1.0, 0.1, 10.0);
  const double full_time = section.get_double_or("full_fidelity_time", 0.0, 0.0, 60.0);
  const double dt = section.get_double_or("dt", 0.0, 0.001, 10.0);
  auto need = [&](const char* key) {
    if (!section.has(key))
      throw ConfigError(section.file() + ": key '" + section.qualified(key) + "': missing (required by type " + type + ")");
  };
  if (type == "uniform") {
    if (section.has("dt")) return uniform(dt, steps, footprint_points);
    need("horizon");
    return uniform(horizon / steps, steps, footprint_points);
  }
  need("horizon");
  if (type == "decremental") {
    need("exponent");
    return decremental(horizon, steps, exponent, footprint_points);
  }
  need("full_fidelity_time");
  if (full_time > horizon)
    throw ConfigError(section.file() + ": key '" + section.qualified("full_fidelity_time") +
                      "': must not exceed horizon");
  return two_level(horizon, steps, full_time, footprint_points);
}

double FidelitySchedule::horizon() const {
  double sum = 0.0;
  for (const auto& s : steps_) sum += s.interval;
  return sum;
}

}  // namespace ddpnav
