// The fidelity schedule: per rollout step, the integration interval, how many footprint boundary
// points are collision-checked, and whether full (acceleration-limited) dynamics apply. Uniform,
// decremental (DDP) and two-level schedules are the same type, so any planner gets DDP by swapping it.
#pragma once

#include <string>
#include <vector>

#include "config/config.hpp"

namespace ddpnav {

struct StepFidelity {
  double interval = 0.0;     // Delta_t (s)
  double start_time = 0.0;   // cumulative time at the start of the step (s)
  int collision_points = 0;  // footprint points checked at the end of this step; 0 = whole-body circle only
  bool full_dynamics = true; // false = point-mass/kinematic step (commands reached instantly)
};

class FidelitySchedule {
 public:
  /// K steps of dt, every step at full fidelity with all n points: the "full dynamics" baseline.
  static FidelitySchedule uniform(double dt, int steps, int footprint_points);
  /// DDP: Delta_t = T((t+1/K)^p - (t/K)^p); N_t = ceil(n (1 - (t/K)^p)), at least one.
  static FidelitySchedule decremental(double horizon, int steps, double exponent, int footprint_points);
  /// Conventional global/local split: full dynamics and all points up to `full_fidelity_time`, then
  /// a point mass with a whole-body circle check. Intervals are uniform.
  static FidelitySchedule two_level(double horizon, int steps, double full_fidelity_time, int footprint_points);
  /// From a planner's `schedule` section: type: uniform|decremental|two_level and its parameters.
  static FidelitySchedule from_config(const ConfigNode& schedule_section, int footprint_points);

  int steps() const { return static_cast<int>(steps_.size()); }
  const StepFidelity& step(int t) const { return steps_[static_cast<std::size_t>(t)]; }
  const std::vector<StepFidelity>& all_steps() const { return steps_; }
  double horizon() const;
  const std::string& kind() const { return kind_; }

 private:
  std::vector<StepFidelity> steps_;
  std::string kind_;
};

}  // namespace ddpnav
