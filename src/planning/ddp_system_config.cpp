#include "planning/ddp_system_config.hpp"

#include <algorithm>

namespace ddpnav {

double DdpCostParameters::resolved_truncated_step_cost(double v_max) const {
  // A linear ramp over [from, at]; from >= at is a step at `at`.
  const double lo = truncated_full_cost_from, hi = truncated_full_cost_at;
  const double f = hi <= lo ? (v_max >= hi ? 1.0 : 0.0) : std::clamp((v_max - lo) / (hi - lo), 0.0, 1.0);
  return truncated_step_cost + (1.0 - truncated_step_cost) * f;
}

namespace {

constexpr const char* kTermNames[kDdpCostTerms] = {"goal", "obstacle", "path", "progress", "smoothness", "heading", "angular"};

DdpCostVector read_terms(const ConfigNode& section, double min, double max) {
  DdpCostVector out{};
  for (int i = 0; i < kDdpCostTerms; ++i) out[static_cast<std::size_t>(i)] = section.get_double(kTermNames[i], min, max);
  return out;
}

DdpModeParameters read_mode(const ConfigNode& m, const ParamTable<DdpModeParameters>& table) {
  DdpModeParameters p = read_params(m, table);
  p.weights = read_terms(m.child("weights"), 0.0, 100.0);
  return p;
}

// Each parameter of ddp.yaml once: key, member, range (the ranges the file's comments give).
DdpParamTables make_tables() {
  using Mode = DdpModeParameters;
  using Sampling = DdpSamplingParameters;
  using Transitions = DdpTransitionParameters;
  using Recovery = DdpRecoveryParameters;
  DdpParamTables t;
  t.sampling = {{"linear_stddev", &Sampling::linear_stddev, 0.0, 2.0},
                {"angular_stddev", &Sampling::angular_stddev, 0.0, 5.0},
                {"window_linear", &Sampling::window_linear, 0.01, 10.0},
                {"window_angular", &Sampling::window_angular, 0.01, 20.0},
                {"warm_start", &Sampling::warm_start},
                {"switch_fraction", &Sampling::switch_fraction, 0.0, 1.0},
                {"switch_time_min", &Sampling::switch_time_min, 0.0, 60.0},
                {"switch_time_max", &Sampling::switch_time_max, 0.0, 60.0},
                {"straighten_fraction", &Sampling::straighten_fraction, 0.0, 1.0},
                {"slow_fraction", &Sampling::slow_fraction, 0.0, 1.0}};
  t.selection = {{"best_count", &DdpSelectionParameters::best_count, 1, 1000},
                 {"temperature", &DdpSelectionParameters::temperature, 1e-6, 1e6},
                 {"rank_factor", &DdpSelectionParameters::rank_factor},
                 {"command_horizon", &DdpSelectionParameters::command_horizon, 0.0, 60.0}};
  t.costs = {{"obstacle_influence", &DdpCostParameters::obstacle_influence, 0.01, 5.0},
             {"obstacle_floor", &DdpCostParameters::obstacle_floor, 0.001, 1.0},
             {"heading_min_distance", &DdpCostParameters::heading_min_distance, 0.0, 10.0},
             {"truncated_step_cost", &DdpCostParameters::truncated_step_cost, 0.0, 1.0},
             {"truncated_full_cost_from", &DdpCostParameters::truncated_full_cost_from, 0.0, 10.0},
             {"truncated_full_cost_at", &DdpCostParameters::truncated_full_cost_at, 0.0, 10.0}};
  t.mode = {{"speed_fraction", &Mode::speed_fraction, 0.05, 1.0},
            {"max_angular_velocity", &Mode::max_angular_velocity, 0.1, 20.0},
            {"max_lateral_acceleration", &Mode::max_lateral_acceleration, 0.0, 100.0},
            {"samples", &Mode::samples, 16, 20000},
            {"margin", &Mode::margin, 0.0, 0.5},
            {"min_length", &Mode::min_length, 0.0, 5.0},
            {"hard_horizon", &Mode::hard_horizon, 0.0, 60.0},
            {"lookahead", &Mode::lookahead, 0.0, 20.0}};
  t.recovery_mode = t.mode;  // recovery may back up: the only mode with min_linear_velocity
  t.recovery_mode.push_back({"min_linear_velocity", &Mode::min_linear_velocity, -2.0, 0.0});
  t.transitions = {{"high_to_low_gain", &Transitions::high_to_low_gain, 0.0, 1.0},
                   {"high_to_low_offset", &Transitions::high_to_low_offset, -1.0, 2.0},
                   {"high_to_low_time", &Transitions::high_to_low_time, 0.0, 10.0},
                   {"low_to_high_gain", &Transitions::low_to_high_gain, 0.0, 1.0},
                   {"low_to_high_offset", &Transitions::low_to_high_offset, -1.0, 2.0},
                   {"low_to_high_time", &Transitions::low_to_high_time, 0.0, 10.0},
                   {"low_to_high_command_gain", &Transitions::low_to_high_command_gain, 0.0, 1.0},
                   {"low_to_high_saturation", &Transitions::low_to_high_saturation, 0.0, 2.0},
                   {"low_to_brake_speed", &Transitions::low_to_brake_speed, 0.0, 2.0},
                   {"low_to_brake_time", &Transitions::low_to_brake_time, 0.0, 10.0},
                   {"brake_stopped_speed", &Transitions::brake_stopped_speed, 0.001, 1.0},
                   {"brake_max_time", &Transitions::brake_max_time, 0.05, 10.0}};
  t.recovery = {{"max_time", &Recovery::max_time, 0.5, 60.0},
                {"success_cycles", &Recovery::success_cycles, 1, 1000},
                {"path_lookahead", &Recovery::path_lookahead, 0.1, 10.0},
                {"aligned_heading", &Recovery::aligned_heading, 0.01, 3.14},
                {"rotate_speed", &Recovery::rotate_speed, 0.05, 10.0},
                {"rotate_flip_time", &Recovery::rotate_flip_time, 0.1, 30.0},
                {"front_blocked_distance", &Recovery::front_blocked_distance, 0.0, 1.0},
                {"reverse_speed", &Recovery::reverse_speed, 0.01, 2.0},
                {"reverse_time", &Recovery::reverse_time, 0.05, 10.0},
                {"reverse_distance", &Recovery::reverse_distance, 0.01, 5.0},
                {"short_reverse_distance", &Recovery::short_reverse_distance, 0.0, 5.0},
                {"memory_radius", &Recovery::memory_radius, 0.5, 5.0},
                {"memory_fov_half_angle", &Recovery::memory_fov_half_angle, 0.0, 3.14159},
                {"repeat_radius", &Recovery::repeat_radius, 0.0, 5.0},
                {"repeat_visits", &Recovery::repeat_visits, 1, 3},
                {"dense_move_check", &Recovery::dense_move_check}};
  t.turn = {{"heading_error", &DdpTurnParameters::heading_error, 0.0, 3.14},
            {"max_speed", &DdpTurnParameters::max_speed, 0.0, 2.0},
            {"max_time", &DdpTurnParameters::max_time, 0.1, 30.0}};
  t.slowdown = {{"min_speed_clearance", &DdpSlowdownParameters::min_speed_clearance, 0.0, 5.0},
                {"full_speed_clearance", &DdpSlowdownParameters::full_speed_clearance, 0.0, 10.0},
                {"min_speed_fraction", &DdpSlowdownParameters::min_speed_fraction, 0.0, 1.0},
                {"min_speed", &DdpSlowdownParameters::min_speed, 0.0, 10.0}};
  t.collision = {{"exact_check_distance", &DdpSystemConfig::exact_check_distance, 0.0, 10.0},
                 {"escape_tolerance", &DdpSystemConfig::escape_tolerance, 0.0, 0.5}};
  t.top_level = {{"compute_budget_ms", &DdpSystemConfig::compute_budget_ms, 0.0, 1000.0}};
  return t;
}

}  // namespace

const char* ddp_cost_term_name(DdpCostTerm term) {
  const int i = static_cast<int>(term);
  return i >= 0 && i < kDdpCostTerms ? kTermNames[i] : "?";
}

const DdpParamTables& ddp_param_tables() {
  static const DdpParamTables tables = make_tables();
  return tables;
}

DdpSystemConfig DdpSystemConfig::from_config(const ConfigNode& y) {
  const DdpParamTables& t = ddp_param_tables();
  DdpSystemConfig c{};
  c.schedule = y.child("schedule");

  const ConfigNode s = y.child("sampling");
  read_params(s, t.sampling, c.sampling);
  if (c.sampling.switch_time_max < c.sampling.switch_time_min)
    throw ConfigError(s.file() + ": key '" + s.qualified("switch_time_max") + "': must be >= sampling.switch_time_min");

  read_params(y.child("selection"), t.selection, c.selection);
  const ConfigNode costs = y.child("costs");
  read_params(costs, t.costs, c.costs);
  c.costs.normalization_floor = read_terms(costs.child("normalization_floor"), 0.0, 1e6);

  const ConfigNode modes = y.child("modes");
  c.high_speed = read_mode(modes.child("high_speed"), t.mode);
  c.low_speed = read_mode(modes.child("low_speed"), t.mode);
  c.recovery_mode = read_mode(modes.child("recovery"), t.recovery_mode);

  read_params(y.child("transitions"), t.transitions, c.transitions);
  read_params(y.child("recovery"), t.recovery, c.recovery);
  read_params(y.child("turn_in_place"), t.turn, c.turn);

  const ConfigNode sd = y.child("slowdown");
  read_params(sd, t.slowdown, c.slowdown);
  if (c.slowdown.full_speed_clearance < c.slowdown.min_speed_clearance)
    throw ConfigError(sd.file() + ": key '" + sd.qualified("full_speed_clearance") +
                      "': must be >= slowdown.min_speed_clearance");

  c.latency = ActuationLatency::from_config(y.child("latency"));
  read_params(y.child("collision"), t.collision, c);
  read_params(y, t.top_level, c);
  return c;
}

}  // namespace ddpnav
