// DWA (Fox, Burgard, Thrun 1997): a (v, w) grid over the dynamic window, constant-command rollouts
// under the fidelity schedule, critics, argmin. "dwa" and "dwa-ddp" differ only in the schedule.
#pragma once

#include "planning/sampling_planner.hpp"

namespace ddpnav {

struct DwaSampling {
  int linear_samples = 20;    // grid points over the v window (endpoints included)
  int angular_samples = 18;   // grid points over the w window; w = 0 is added when it lies inside
  double window_linear = 1.0;   // m/s: v0 +- this (the paper's code: 20 m/s^2 x 0.05 s)
  double window_angular = 1.25; // rad/s: w0 +- this (25 rad/s^2 x 0.05 s)
  static DwaSampling from_config(const ConfigNode& section);
};

class DwaPlanner final : public SamplingPlanner {
 public:
  /// `yaml` is dwa.yaml; `variant` names the schedule section used ("baseline" or "ddp").
  DwaPlanner(std::string name, const ConfigNode& yaml, const std::string& variant, const PlannerOptions& options);
  VelocityCommand plan(const PlanningRequest& request, PlanDiagnostics& diagnostics) override;
  const DwaSampling& sampling() const { return sampling_; }

 private:
  DwaSampling sampling_;
};

}  // namespace ddpnav
