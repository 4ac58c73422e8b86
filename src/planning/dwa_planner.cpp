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

int capacity_of(const ConfigNode& yaml) {
  const DwaSampling s = read_sampling(yaml);
  return s.linear_samples * (s.angular_samples + 1);
}

// n evenly spaced values over [lo, hi], endpoints included (one value: the middle).
double grid_value(double lo, double hi, int i, int n) { return n == 1 ? 0.5 * (lo + hi) : lo + (hi - lo) * i / (n - 1); }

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
                      capacity_of(yaml)),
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
  const PlannerLimits& L = limits_;
  const double v0 = std::clamp(start_.v, L.min_linear_velocity, L.max_linear_velocity);
  const double w0 = std::clamp(start_.w, -L.max_angular_velocity, L.max_angular_velocity);
  const double v_lo = std::max(v0 - sampling_.window_linear, L.min_linear_velocity);
  const double v_hi = std::min(v0 + sampling_.window_linear, L.max_linear_velocity);
  const double w_lo = std::max(w0 - sampling_.window_angular, -L.max_angular_velocity);
  const double w_hi = std::min(w0 + sampling_.window_angular, L.max_angular_velocity);

  // Straight driving matters most in corridors: add w = 0 when the grid straddles it but misses it.
  const int nw = sampling_.angular_samples;
  bool add_straight = w_lo < 0.0 && w_hi > 0.0;
  for (int j = 0; j < nw && add_straight; ++j) add_straight = std::abs(grid_value(w_lo, w_hi, j, nw)) > 1e-9;
  const int columns = nw + (add_straight ? 1 : 0);
  const int n = sampling_.linear_samples * columns;

  auto v_col = batch_.v_cmd.col(0);
  auto w_col = batch_.w_cmd.col(0);
  int s = 0;
  for (int i = 0; i < sampling_.linear_samples; ++i) {
    const double v = grid_value(v_lo, v_hi, i, sampling_.linear_samples);
    for (int j = 0; j < columns; ++j, ++s) {
      v_col[s] = static_cast<float>(v);
      w_col[s] = static_cast<float>(j < nw ? grid_value(w_lo, w_hi, j, nw) : 0.0);
    }
  }
  for (int t = 1; t < batch_.steps(); ++t) {
    batch_.v_cmd.col(t).head(n) = batch_.v_cmd.col(0).head(n);
    batch_.w_cmd.col(t).head(n) = batch_.w_cmd.col(0).head(n);
  }

  evaluate(request, n);
  const int best = best_sample();
  fill_diagnostics(best, diagnostics);
  if (best < 0) return stop(diagnostics);
  poses_of(batch_, best, start_, diagnostics.chosen);
  return finish({batch_.v_cmd(best, 0), batch_.w_cmd(best, 0)});
}

}  // namespace ddpnav
