// Parameters of the standalone DDP navigation system (planner "ddp"), read from config/ddp.yaml with
// validated ranges. Speeds are stored as fractions of the run's max speed and resolved per run.
#pragma once

#include <array>
#include <string>

#include "config/config.hpp"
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
  double speed_fraction = 1.0;          // max forward speed = speed_fraction * max_speed
  double min_linear_velocity = 0.0;     // m/s; negative lets the mode sample reverse motion
  double max_angular_velocity = 2.0;    // rad/s
  double max_lateral_acceleration = 0;  // m/s^2: |w| <= a / |v| when > 0 (0 = off)
  int samples = 600;
  double margin = 0.05;                 // m: clearance every rollout segment must keep
  double min_length = 0.3;              // m: rollouts that travel less are rejected
  double hard_horizon = 2.0;            // s: collisions before it reject a sample, later ones truncate it
  double lookahead = 0.0;               // m along the global path for the local goal; 0 = the navigator's
  DdpCostVector weights{};
};

struct DdpSelectionParameters {
  int best_count = 10;           // N lowest-cost valid samples averaged
  double temperature = 1.0;      // lambda in exp(-(J - Jmin) / lambda)
  bool rank_factor = true;       // multiply by ((N - k) / N)^2 (the paper's code)
  // Command = weighted mean over the N best of each sequence's time-weighted mean over its first
  // command_horizon seconds (>= the horizon: the paper's whole-sequence mean; 0: the first step).
  double command_horizon = 2.0;  // s
};

struct DdpSamplingParameters {
  double linear_stddev = 0.05;    // m/s, per-step noise around the nominal v
  double angular_stddev = 0.05;   // rad/s
  double window_linear = 1.0;     // m/s: dynamic window half-width around the measured v
  double window_angular = 1.25;   // rad/s
  bool warm_start = true;         // sample 0 repeats the last command, sample 1 drives straight
  double switch_fraction = 0.0;   // share of samples whose turn rate changes at a switch time
  double switch_time_min = 0.2;   // s
  double switch_time_max = 1.2;   // s
  double straighten_fraction = 0.5;  // share of switching samples that go straight after the switch
};

struct DdpCostParameters {
  double obstacle_influence = 1.0;  // m: body clearance beyond which the obstacle cost is zero
  double obstacle_floor = 0.02;     // m: clearances below this count as this (bounded cost)
  double heading_min_distance = 1.0;  // m: poses nearer the goal than this carry no heading cost
  DdpCostVector normalization_floor{};  // per term: min-max range never taken below this
};

/// Timed mode switches, driven by the measured speed (the paper's code: 0.5 s windows).
struct DdpTransitionParameters {
  double high_to_low_gain = 0.5, high_to_low_offset = 0.1, high_to_low_time = 0.5;
  double low_to_high_gain = 0.8, low_to_high_offset = 0.1, low_to_high_time = 0.5;
  double low_to_brake_speed = 0.15, low_to_brake_time = 0.5;
  double brake_stopped_speed = 0.05, brake_max_time = 1.0;
};

struct DdpRecoveryParameters {
  double max_time = 6.0;              // s in recovery before it hands back to low speed regardless
  int success_cycles = 5;             // consecutive planned cycles that end recovery
  double path_lookahead = 1.0;        // m along the path: the direction recovery turns toward
  double aligned_heading = 0.3;       // rad: heading error under which recovery plans instead of turning
  double rotate_speed = 1.0;          // rad/s, in-place rotation
  double rotate_flip_time = 2.5;      // s of rotating without aligning before trying the other way
  double front_blocked_distance = 0.1;  // m: front clearance under which the robot backs up
  double reverse_speed = 0.2;         // m/s (magnitude)
  double reverse_time = 1.0;          // s, longest back-up
  double reverse_distance = 0.3;      // m, longest back-up
  double memory_radius = 1.5;         // m: scan points remembered around the robot (blind rear)
  double memory_fov_half_angle = 2.2; // rad: remembered points inside this laser bearing are dropped
};

/// Speed limit from the body clearance: full speed above `full_speed_clearance`, a linear ramp down
/// to `min_speed_fraction` at `min_speed_clearance`.
struct DdpSlowdownParameters {
  double min_speed_clearance = 0.1;   // m
  double full_speed_clearance = 0.6;  // m
  double min_speed_fraction = 0.4;    // of the mode's max speed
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
  DdpSlowdownParameters slowdown;
  // The command of this cycle takes effect only after the actuation delay, while the previous one
  // still drives the robot: rollouts start from the state predicted over that delay.
  ActuationLatency latency{0.05, 0.05};
  double exact_check_distance = 0.5;  // m: beyond this circle clearance the footprint points are skipped
  double escape_tolerance = 0.02;     // m: see CollisionCheckConfig
  double compute_budget_ms = 0.0;     // wall-clock budget per cycle; 0 = off (reproducible)

  /// Reads ddp.yaml. Throws ConfigError naming file, key and range.
  static DdpSystemConfig from_config(const ConfigNode& ddp_yaml);
};

}  // namespace ddpnav
