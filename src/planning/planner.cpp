// The parts of the Planner interface every planner shares: mode names, diagnostics reset and the
// runtime speed limit.
#include "planning/planner.hpp"

#include <cmath>
#include <stdexcept>

namespace ddpnav {

const char* to_string(PlanMode mode) {
  switch (mode) {
    case PlanMode::normal: return "normal";
    case PlanMode::high_speed: return "high_speed";
    case PlanMode::low_speed: return "low_speed";
    case PlanMode::brake: return "brake";
    case PlanMode::recovery: return "recovery";
    case PlanMode::no_goal: return "no_goal";
    case PlanMode::bad_odometry: return "bad_odometry";
    case PlanMode::bad_goal: return "bad_goal";
    case PlanMode::missing_input: return "missing_input";
  }
  return "unknown";
}

bool is_input_stop(PlanMode mode) { return mode >= PlanMode::no_goal; }

void PlanDiagnostics::clear() {
  mode = PlanMode::normal;
  missing_input = nullptr;
  samples_evaluated = 0;
  samples_valid = 0;
  best_cost = 0.0;
  for (auto& term : best_cost_terms) term.second = 0.0;  // names keep their storage
  fallback = false;
  blocked_ahead = false;
  chosen.clear();
}

void Planner::set_speed_limit(double limit) {
  if (std::isnan(limit) || limit < 0.0)
    throw std::invalid_argument(name() + ": speed limit must be >= 0 m/s (0 = none), got " + std::to_string(limit));
  speed_limit_ = limit == 0.0 ? std::numeric_limits<double>::infinity() : limit;
}

}  // namespace ddpnav
