#include "planning/dwa_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ddpnav {
namespace {

const std::vector<std::string>& dwa_critics() {
  static const std::vector<std::string> names{"goal", "progress", "obstacle", "path", "path_angle", "heading", "angular_velocity", "smoothness", "speed", "costmap"};
  return names;
}

DwaSampling read_sampling(const ConfigNode& yaml) { return DwaSampling::from_config(yaml.child("sampling")); }

std::unique_ptr<DynamicWindowGrid> make_grid(const DwaSampling& s) {
  return std::make_unique<DynamicWindowGrid>(s.linear_samples, s.angular_samples, s.window_linear, s.window_angular);
}

}  // namespace

const ParamTable<DwaSampling>& dwa_sampling_params() {
  static const ParamTable<DwaSampling> table = {
      {"linear_samples", &DwaSampling::linear_samples, 1, 1000},
      {"angular_samples", &DwaSampling::angular_samples, 1, 1000},
      {"window_linear", &DwaSampling::window_linear, 0.0, 20.0},
      {"window_angular", &DwaSampling::window_angular, 0.0, 50.0},
      {"braking_deceleration", &DwaSampling::braking_deceleration, 0.0, 100.0},
      {"min_free_time", &DwaSampling::min_free_time, 0.0, 60.0}};
  return table;
}

DwaSampling DwaSampling::from_config(const ConfigNode& section) { return read_params(section, dwa_sampling_params()); }

DwaPlanner::DwaPlanner(std::string name, const ConfigNode& yaml, const std::string& variant, const PlannerOptions& options)
    : SamplingPlanner(std::move(name), yaml, variant, options, CollisionSource::distance_field, dwa_critics(),
                      make_grid(read_sampling(yaml))->capacity(), make_grid(read_sampling(yaml))),
      sampling_(read_sampling(yaml)) {}

void DwaPlanner::after_collision_check() {
  if (sampling_.braking_deceleration <= 0.0) return;
  RolloutBatch& b = batch_;
  for (int s = 0; s < b.samples(); ++s) {
    const int f = b.first_invalid[s];
    if (f <= 0) continue;
    const double free_time = schedule().step(f - 1).end_time();
    const double v = std::abs(b.v_cmd(s, 0));
    if (free_time < sampling_.min_free_time + v / sampling_.braking_deceleration) continue;
    // Admissible: the robot can stop before the obstacle.
    freeze_after(s, f);
  }
}

VelocityCommand DwaPlanner::plan(const PlanningRequest& request, PlanDiagnostics& diagnostics) {
  if (!begin_cycle(request, diagnostics)) return stop(diagnostics);
  const int n = draw_controls(sampling_request(), batch_.capacity());
  evaluate(request, n);
  const int best = best_sample();
  fill_diagnostics(best, diagnostics);
  if (best < 0) return stop(diagnostics);
  poses_of(batch_, best, start_, diagnostics.chosen);
  return finish({batch_.v_cmd(best, 0), batch_.w_cmd(best, 0)});
}

}  // namespace ddpnav
