// The fidelity schedule: per rollout step, the integration interval, how many footprint boundary
// points are collision-checked, and whether full (acceleration-limited) dynamics apply. Uniform,
// decremental (DDP) and two-level schedules are the same type, so any planner gets DDP by swapping it.
#pragma once

#include <string>
#include <vector>

#include "config/config.hpp"

namespace ddpnav {

/// One rollout step's fidelity. collision_points is the length of the prefix of
/// ordered_footprint_points() to check at the end of the step. Because a prefix shorter than the four
/// corners no longer bounds the body, any count below kMinPolygonPoints is stored as 0, which means:
/// check the centre point against the circumscribed radius (a whole-body circle, never less safe
/// than the rectangle it encloses).
struct StepFidelity {
  double interval = 0.0;     // Delta_t (s)
  double start_time = 0.0;   // cumulative time at the start of the step (s)
  int collision_points = 0;  // footprint points checked at the end of this step; 0 = whole-body circle only
  bool full_dynamics = true; // false = point-mass/kinematic step (commands reached instantly)

  double end_time() const { return start_time + interval; }
  bool circle_check() const { return collision_points == 0; }
};

class FidelitySchedule {
 public:
  /// The four corners: fewer boundary points than this degrade to the whole-body circle (0).
  static constexpr int kMinPolygonPoints = 4;
  /// The rule shared by every schedule: counts below the corners become the circle check (0).
  static int points_or_circle(int count) { return count >= kMinPolygonPoints ? count : 0; }

  /// K steps of dt, every step at full fidelity with all n points: the "full dynamics" baseline.
  static FidelitySchedule uniform(double dt, int steps, int footprint_points);
  /// DDP: Delta_t = T(((t+1)/K)^p - (t/K)^p); N_t = ceil(n (1 - (t/K)^p)), at least one, and
  /// below four (the corners) the whole-body circle (0). All steps use full dynamics.
  static FidelitySchedule decremental(double horizon, int steps, double exponent, int footprint_points);
  /// Conventional global/local split: full dynamics and all points up to `full_fidelity_time`, then
  /// a point mass with a whole-body circle check. Intervals are uniform.
  /// Switching happens per step: a step that starts before full_fidelity_time is at full fidelity.
  static FidelitySchedule two_level(double horizon, int steps, double full_fidelity_time, int footprint_points);
  /// From a planner's `schedule` section: type: uniform|decremental|two_level and its parameters
  /// (uniform: steps and dt, or horizon/steps when dt is absent; decremental: horizon, steps, exponent;
  /// two_level: horizon, steps, full_fidelity_time). Keys of the other types may be present (so that
  /// an override can switch the type) and are range-checked too. Throws ConfigError naming the key.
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
