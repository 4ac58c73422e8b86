// Parameters of the standalone DDP navigation system (planner "ddp"), read from config/ddp.yaml with
// validated ranges. Speeds are stored as fractions of the run's max speed and resolved per run.
#pragma once

#include <array>
#include <string>

#include "config/config.hpp"
#include "config/param_table.hpp"
#include "model/actuation_latency.hpp"

namespace ddpnav {

/// The cost terms of the DDP system, in a fixed order (diagnostics list them in this order).
enum class DdpCostTerm { goal, obstacle, path, progress, smoothness, heading, angular, count };
inline constexpr int kDdpCostTerms = static_cast<int>(DdpCostTerm::count);
/// Short names (fit the small-string buffer, so filling diagnostics never allocates).
const char* ddp_cost_term_name(DdpCostTerm term);

using DdpCostVector = std::array<double, kDdpCostTerms>;

/// Everything that differs between the sampling modes (high speed, low speed, recovery).
struct DdpModeParameters {
  double speed_fraction{};          // max forward speed = speed_fraction * max_speed
  double min_linear_velocity{};     // m/s; negative lets the mode sample reverse motion
  double max_angular_velocity{};    // rad/s
  double max_lateral_acceleration{};  // m/s^2: |w| <= a / |v| when > 0 (0 = off)
  int samples{};
  double margin{};                 // m: clearance every rollout segment must keep
  double min_length{};              // m: rollouts that travel less are rejected
  double hard_horizon{};            // s: collisions before it reject a sample, later ones truncate it
  double lookahead{};               // m along the global path for the local goal; 0 = the navigator's
  DdpCostVector weights{};
};

struct DdpSelectionParameters {
  int best_count{};           // N lowest-cost valid samples averaged
  double temperature{};      // lambda in exp(-(J - Jmin) / lambda)
  bool rank_factor{};       // multiply by ((N - k) / N)^2 (the paper's code)
  // Command = weighted mean over the N best of each sequence's time-weighted mean over its first
  // command_horizon seconds (>= the horizon: the paper's whole-sequence mean; 0: the first step).
  double command_horizon{};  // s
};

struct DdpSamplingParameters {
  double linear_stddev{};    // m/s, per-step noise around the nominal v
  double angular_stddev{};   // rad/s
  double window_linear{};     // m/s: dynamic window half-width around the measured v
  double window_angular{};   // rad/s
  bool warm_start{};         // sample 0 repeats the last command, sample 1 drives straight
  double switch_fraction{};   // share of samples whose turn rate changes at a switch time
  double switch_time_min{};   // s
  double switch_time_max{};   // s
  double straighten_fraction{};  // share of switching samples that go straight after the switch
  double slow_fraction{};     // share of switching samples that also slow down at the switch
};

struct DdpCostParameters {
  double obstacle_influence{};  // m: body clearance beyond which the obstacle cost is zero
  double obstacle_floor{};     // m: clearances below this count as this (bounded cost)
  double heading_min_distance{};  // m: poses nearer the goal than this carry no heading cost
  // Cost of a step lost to a late collision, as a fraction of touching: truncated_step_cost at a max
  // speed up to truncated_full_cost_from, rising linearly to 1 at truncated_full_cost_at (m/s).
  // DdpSystemPlanner stores the resolved fraction for its max speed in truncated_step_cost.
  double truncated_step_cost{1.0};
  double truncated_full_cost_from{0.0};
  double truncated_full_cost_at{0.0};
  /// The fraction at a run's max speed v_max.
  double resolved_truncated_step_cost(double v_max) const;
  DdpCostVector normalization_floor{};  // per term: min-max range never taken below this
};

/// Timed mode switches, driven by the measured speed (the paper's code: 0.5 s windows).
struct DdpTransitionParameters {
  double high_to_low_gain{}, high_to_low_offset{}, high_to_low_time{};
  double low_to_high_gain{}, low_to_high_offset{}, low_to_high_time{};
  // The second way up: |v| >= low_to_high_command_gain x the low mode's own last command while that
  // command is at least low_to_high_saturation x v_low (low speed is not holding the robot back).
  double low_to_high_command_gain{}, low_to_high_saturation{};
  double low_to_brake_speed{}, low_to_brake_time{};
  double brake_stopped_speed{}, brake_max_time{};
};

struct DdpRecoveryParameters {
  double max_time{};              // s in recovery before it hands back to low speed regardless
  int success_cycles{};             // consecutive planned cycles that end recovery
  double path_lookahead{};        // m along the path: the direction recovery turns toward
  double aligned_heading{};       // rad: heading error under which recovery plans instead of turning
  double rotate_speed{};          // rad/s, in-place rotation
  double rotate_flip_time{};      // s of rotating without aligning before trying the other way
  double front_blocked_distance{};  // m: front clearance under which the robot backs up
  double reverse_speed{};         // m/s (magnitude)
  double reverse_time{};          // s, longest back-up
  double reverse_distance{};      // m, longest back-up
  double short_reverse_distance{}; // m: a back-up blocked short of reverse_distance runs as far as checked clear, if at least this (0 = off)
  double memory_radius{};         // m: scan points remembered around the robot (blind rear)
  double memory_fov_half_angle{}; // rad: remembered points inside this laser bearing are dropped
  double repeat_radius{};         // m: recovery begun this near repeat_visits earlier beginnings reports the way blocked (0 = off)
  int repeat_visits{};            // earlier recovery beginnings (of the last four) within repeat_radius that make it blocked
  bool dense_move_check{};        // back-ups and turns in place checked with a dense outline (64 points), not the footprint's
};

/// A turn in place outside recovery (ours, issue 11): in high or low speed, when the path point
/// recovery.path_lookahead ahead lies more than heading_error off the heading and the robot is slower
/// than max_speed, it turns toward it in place (recovery.rotate_speed, checked as recovery's turns)
/// until within recovery.aligned_heading, for at most max_time; the sampled modes cannot turn in
/// place (a sample must travel min_length), so without it the robot went low speed -> brake -> recovery.
struct DdpTurnParameters {
  double heading_error{};  // rad: 0 = off
  double max_speed{};      // m/s: measured |v| at or below which a turn may begin
  double max_time{};       // s: the longest turn; one that times out waits until the robot is aligned again
};

/// Speed limit from the body clearance: full speed above `full_speed_clearance`, a linear ramp down
/// to `min_speed_fraction` at `min_speed_clearance`, never below `min_speed` (or the mode's max speed
/// if that is lower).
struct DdpSlowdownParameters {
  double min_speed_clearance{};   // m
  double full_speed_clearance{};  // m
  double min_speed_fraction{};    // of the mode's max speed
  double min_speed{};             // m/s: the cap never goes below this
};

struct DdpSystemConfig {
  // Schedule section, handed to FidelitySchedule::from_config (decremental T = 2.0, K = 20, p = 1.7).
  ConfigNode schedule;
  DdpSamplingParameters sampling;
  DdpSelectionParameters selection;
  DdpCostParameters costs;
  DdpModeParameters high_speed, low_speed, recovery_mode;
  DdpTransitionParameters transitions;
  DdpRecoveryParameters recovery;
  DdpTurnParameters turn;
  DdpSlowdownParameters slowdown;
  // The command of this cycle takes effect only after the actuation delay, while the previous one
  // still drives the robot: rollouts start from the state predicted over that delay.
  ActuationLatency latency{};
  double exact_check_distance{};  // m: beyond this circle clearance the footprint points are skipped
  double escape_tolerance{};      // m: see CollisionCheckConfig
  double compute_budget_ms{};     // wall-clock budget per cycle; 0 = off (reproducible)

  /// Reads ddp.yaml. Throws ConfigError naming file, key and range.
  static DdpSystemConfig from_config(const ConfigNode& ddp_yaml);
};

/// The declarations that read ddp.yaml (key, member, range per parameter): the one source of these
/// values. The structs above have no defaults (a default-constructed one is all zeros); the values
/// come from the YAML through these tables only. Sections: sampling, selection, costs, modes.<mode>
/// (recovery adds min_linear_velocity), transitions, recovery, turn_in_place, slowdown, collision (+ the top level).
struct DdpParamTables {
  ParamTable<DdpSamplingParameters> sampling;
  ParamTable<DdpSelectionParameters> selection;
  ParamTable<DdpCostParameters> costs;
  ParamTable<DdpModeParameters> mode, recovery_mode;
  ParamTable<DdpTransitionParameters> transitions;
  ParamTable<DdpRecoveryParameters> recovery;
  ParamTable<DdpTurnParameters> turn;
  ParamTable<DdpSlowdownParameters> slowdown;
  ParamTable<DdpSystemConfig> collision, top_level;
};
const DdpParamTables& ddp_param_tables();

}  // namespace ddpnav
