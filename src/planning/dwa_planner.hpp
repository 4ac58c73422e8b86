// DWA (Fox, Burgard, Thrun 1997): a (v, w) grid over the dynamic window, constant-command rollouts
// under the fidelity schedule, critics, argmin. "dwa" and "dwa-ddp" differ only in the schedule.
#pragma once

#include "config/param_table.hpp"
#include "planning/sampling_planner.hpp"

namespace ddpnav {

struct DwaSampling {
  int linear_samples{};    // grid points over the v window (endpoints included)
  int angular_samples{};   // grid points over the w window; w = 0 is added when it lies inside
  double window_linear{};   // m/s: v0 +- this (the paper's code: 20 m/s^2 x 0.05 s)
  double window_angular{}; // rad/s: w0 +- this (25 rad/s^2 x 0.05 s)
  /// Fox et al.'s admissible velocities: a (v, w) whose arc meets an obstacle is still admissible
  /// when its collision-free run lasts at least min_free_time + v / braking_deceleration; it is
  /// then scored as braking to a stop at its last clear state. 0 = every rollout must be clear
  /// over the whole horizon (DWB's rule).
  double braking_deceleration{};  // m/s^2
  double min_free_time{};         // s
  static DwaSampling from_config(const ConfigNode& section);
};

/// The one declaration (key, member, range) of each `sampling` key of dwa.yaml; DwaSampling has no
/// defaults.
const ParamTable<DwaSampling>& dwa_sampling_params();

class DwaPlanner final : public SamplingPlanner {
 public:
  /// `yaml` is dwa.yaml; `variant` names the schedule section used ("baseline" or "ddp").
  DwaPlanner(std::string name, const ConfigNode& yaml, const std::string& variant, const PlannerOptions& options);
  VelocityCommand plan(const PlanningRequest& request, PlanDiagnostics& diagnostics) override;
  const DwaSampling& sampling() const { return sampling_; }

 private:
  void after_collision_check() override;

  DwaSampling sampling_;
};

}  // namespace ddpnav
