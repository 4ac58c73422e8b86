#include "planning/ddp_system_config.hpp"

namespace ddpnav {
namespace {

constexpr const char* kTermNames[kDdpCostTerms] = {"goal", "obstacle", "path", "progress", "smoothness", "heading", "angular"};

DdpCostVector read_terms(const ConfigNode& section, double min, double max) {
  DdpCostVector out{};
  for (int i = 0; i < kDdpCostTerms; ++i) out[static_cast<std::size_t>(i)] = section.get_double(kTermNames[i], min, max);
  return out;
}

DdpModeParameters read_mode(const ConfigNode& m, bool allow_reverse) {
  DdpModeParameters p;
  p.speed_fraction = m.get_double("speed_fraction", 0.05, 1.0);
  p.min_linear_velocity = allow_reverse ? m.get_double("min_linear_velocity", -2.0, 0.0) : 0.0;
  p.max_angular_velocity = m.get_double("max_angular_velocity", 0.1, 20.0);
  p.max_lateral_acceleration = m.get_double("max_lateral_acceleration", 0.0, 100.0);
  p.samples = m.get_int("samples", 16, 20000);
  p.margin = m.get_double("margin", 0.0, 0.5);
  p.min_length = m.get_double("min_length", 0.0, 5.0);
  p.hard_horizon = m.get_double("hard_horizon", 0.0, 60.0);
  p.lookahead = m.get_double("lookahead", 0.0, 20.0);
  p.weights = read_terms(m.child("weights"), 0.0, 100.0);
  return p;
}

}  // namespace

const char* ddp_cost_term_name(DdpCostTerm term) {
  const int i = static_cast<int>(term);
  return i >= 0 && i < kDdpCostTerms ? kTermNames[i] : "?";
}

DdpSystemConfig DdpSystemConfig::from_config(const ConfigNode& y) {
  DdpSystemConfig c;
  c.schedule = y.child("schedule");

  const ConfigNode s = y.child("sampling");
  c.sampling.linear_stddev = s.get_double("linear_stddev", 0.0, 2.0);
  c.sampling.angular_stddev = s.get_double("angular_stddev", 0.0, 5.0);
  c.sampling.window_linear = s.get_double("window_linear", 0.01, 10.0);
  c.sampling.window_angular = s.get_double("window_angular", 0.01, 20.0);
  c.sampling.warm_start = s.get_bool("warm_start");
  c.sampling.switch_fraction = s.get_double("switch_fraction", 0.0, 1.0);
  c.sampling.switch_time_min = s.get_double("switch_time_min", 0.0, 60.0);
  c.sampling.switch_time_max = s.get_double("switch_time_max", 0.0, 60.0);
  c.sampling.straighten_fraction = s.get_double("straighten_fraction", 0.0, 1.0);
  if (c.sampling.switch_time_max < c.sampling.switch_time_min)
    throw ConfigError(s.file() + ": key '" + s.qualified("switch_time_max") + "': must be >= sampling.switch_time_min");

  const ConfigNode sel = y.child("selection");
  c.selection.best_count = sel.get_int("best_count", 1, 1000);
  c.selection.temperature = sel.get_double("temperature", 1e-6, 1e6);
  c.selection.rank_factor = sel.get_bool("rank_factor");
  c.selection.command_horizon = sel.get_double("command_horizon", 0.0, 60.0);

  const ConfigNode costs = y.child("costs");
  c.costs.obstacle_influence = costs.get_double("obstacle_influence", 0.01, 5.0);
  c.costs.obstacle_floor = costs.get_double("obstacle_floor", 0.001, 1.0);
  c.costs.heading_min_distance = costs.get_double("heading_min_distance", 0.0, 10.0);
  c.costs.normalization_floor = read_terms(costs.child("normalization_floor"), 0.0, 1e6);

  const ConfigNode modes = y.child("modes");
  c.high_speed = read_mode(modes.child("high_speed"), false);
  c.low_speed = read_mode(modes.child("low_speed"), false);
  c.recovery_mode = read_mode(modes.child("recovery"), true);

  const ConfigNode t = y.child("transitions");
  c.transitions.high_to_low_gain = t.get_double("high_to_low_gain", 0.0, 1.0);
  c.transitions.high_to_low_offset = t.get_double("high_to_low_offset", -1.0, 2.0);
  c.transitions.high_to_low_time = t.get_double("high_to_low_time", 0.0, 10.0);
  c.transitions.low_to_high_gain = t.get_double("low_to_high_gain", 0.0, 1.0);
  c.transitions.low_to_high_offset = t.get_double("low_to_high_offset", -1.0, 2.0);
  c.transitions.low_to_high_time = t.get_double("low_to_high_time", 0.0, 10.0);
  c.transitions.low_to_brake_speed = t.get_double("low_to_brake_speed", 0.0, 2.0);
  c.transitions.low_to_brake_time = t.get_double("low_to_brake_time", 0.0, 10.0);
  c.transitions.brake_stopped_speed = t.get_double("brake_stopped_speed", 0.001, 1.0);
  c.transitions.brake_max_time = t.get_double("brake_max_time", 0.05, 10.0);

  const ConfigNode r = y.child("recovery");
  c.recovery.max_time = r.get_double("max_time", 0.5, 60.0);
  c.recovery.success_cycles = r.get_int("success_cycles", 1, 1000);
  c.recovery.path_lookahead = r.get_double("path_lookahead", 0.1, 10.0);
  c.recovery.aligned_heading = r.get_double("aligned_heading", 0.01, 3.14);
  c.recovery.rotate_speed = r.get_double("rotate_speed", 0.05, 10.0);
  c.recovery.rotate_flip_time = r.get_double("rotate_flip_time", 0.1, 30.0);
  c.recovery.front_blocked_distance = r.get_double("front_blocked_distance", 0.0, 1.0);
  c.recovery.reverse_speed = r.get_double("reverse_speed", 0.01, 2.0);
  c.recovery.reverse_time = r.get_double("reverse_time", 0.05, 10.0);
  c.recovery.reverse_distance = r.get_double("reverse_distance", 0.01, 5.0);
  c.recovery.memory_radius = r.get_double("memory_radius", 0.5, 5.0);
  c.recovery.memory_fov_half_angle = r.get_double("memory_fov_half_angle", 0.0, 3.14159);

  const ConfigNode sd = y.child("slowdown");
  c.slowdown.min_speed_clearance = sd.get_double("min_speed_clearance", 0.0, 5.0);
  c.slowdown.full_speed_clearance = sd.get_double("full_speed_clearance", 0.0, 10.0);
  c.slowdown.min_speed_fraction = sd.get_double("min_speed_fraction", 0.0, 1.0);
  if (c.slowdown.full_speed_clearance < c.slowdown.min_speed_clearance)
    throw ConfigError(sd.file() + ": key '" + sd.qualified("full_speed_clearance") +
                      "': must be >= slowdown.min_speed_clearance");

  c.latency = ActuationLatency::from_config(y.child("latency"));

  const ConfigNode col = y.child("collision");
  c.exact_check_distance = col.get_double("exact_check_distance", 0.0, 10.0);
  c.escape_tolerance = col.get_double("escape_tolerance", 0.0, 0.5);

  c.compute_budget_ms = y.get_double("compute_budget_ms", 0.0, 1000.0);
  return c;
}

}  // namespace ddpnav
