// The navigator runs one control cycle as a robot would: scan + odometry in, command out. It builds
// the perception products, keeps the accumulated occupancy grid, plans the global path, picks the
// local goal ~2 v_max + 1 m along it and asks the planner for the command.
#pragma once

#include <memory>
#include <vector>

#include "config/config.hpp"
#include "config/param_table.hpp"
#include "model/robot_spec.hpp"
#include "msgs/messages.hpp"
#include "navigation/backup_recovery.hpp"
#include "navigation/global_planner.hpp"
#include "perception/costmap.hpp"
#include "perception/distance_field.hpp"
#include "perception/occupancy_grid.hpp"
#include "perception/scan_processing.hpp"
#include "planning/planner.hpp"

namespace ddpnav {

/// When the navigator builds the rolling costmap (Log-MPPI's input, costly and unused by the others).
enum class CostmapPolicy {
  automatic,  // when the planner reads it (see Navigator::builds_costmap())
  always,
  never,      // PlanningRequest::costmap is null; a planner that needs it reports so
};

/// Why the global path was recomputed in a cycle.
enum class ReplanReason { none, no_path, periodic, partial, blocked, deviated, stuck };
const char* to_string(ReplanReason reason);

// No defaults (members are zero until read): navigation.yaml's `navigator` values, declared once in
// navigator_params(), and its `global_planner` section.
struct NavigatorConfig {
  double local_goal_base{};        // m: local goal at arc length local_goal_speed_gain * v_max + base
  double local_goal_speed_gain{};  // s
  // The global path is recomputed at least every replan_every_cycles cycles, and at once when a cell
  // on its way became an obstacle, the robot is more than replan_deviation from it, or it does
  // not reach the goal and the map changed.
  int replan_every_cycles{};       // cycles
  double replan_deviation{};       // m
  double obstacle_range{};         // m: scan returns farther than this are ignored for local planning
  double global_inflation_radius{};  // m: C-space inflation of the occupancy grid for A* (global_planner.inflation_radius)
  double control_period{};         // s: the cycle the planner is told it runs at
  double min_partial_path{};       // m: a partial path shorter than this is ignored (aim at the goal)
  // Stuck handling, for every planner: a robot that stays within stuck_distance of one spot for
  // stuck_time has failed to pass the global path's way; the narrowest point of the path within
  // keep_out_search ahead becomes a keep-out zone of keep_out_radius for A*, which then routes
  // another way. Zones that leave the goal unreachable are dropped. stuck_time 0 = off.
  double stuck_time{};             // s of simulated (odometry) time
  double stuck_distance{};         // m
  double keep_out_radius{};        // m
  double keep_out_search{};        // m along the path from the robot
  int max_keep_outs{};             // zones kept at once; the oldest go first
  // The distance field and costmap cover what a rollout can reach: half extent
  // reach_time * max_speed + local_reach_margin (at most their configured half_extent), where
  // reach_time is the planner's Planner::rollout_reach_time() plus local_reach_slack, or
  // local_reach_time for a planner that does not report one.
  double local_reach_time{};       // s (the longest rollout horizon and the actuation delay)
  double local_reach_slack{};      // s
  double local_reach_margin{};     // m (the footprint's half diagonal and some slack)
  CostmapPolicy costmap{};         // navigator.costmap: auto | always | never
  GlobalPlannerConfig global_planner;  // A* costs; its inflation_radius is global_inflation_radius
  BackupRecoveryConfig recovery;       // navigation.yaml's `recovery`: the back-up for every planner
  /// Reads navigation.yaml: the `navigator`, `global_planner` and `recovery` sections. Perception grids take
  /// their own sections of the same file (distance_field, costmap, occupancy_grid).
  static NavigatorConfig from_config(const ConfigNode& navigation_yaml);
  /// Throws std::invalid_argument naming the first `navigator` (or `recovery`) value of a hand-built
  /// config outside the range navigation.yaml is held to (the same declarations).
  void validate() const;
};

/// The `navigator` keys, members and ranges (one declaration; from_config and validate walk it).
/// `costmap` (three words) is read beside it.
const ParamTable<NavigatorConfig>& navigator_params();

/// Everything one cycle did, for --trace and for tests.
struct CycleTrace {
  double stamp = 0.0;
  VelocityCommand command;
  Vec2 local_goal;
  bool global_path_found = false;   // the global path reaches the goal
  bool global_path_partial = false; // the goal is unreachable on the map: best partial path used
  bool replanned = false;           // the global path was recomputed this cycle
  ReplanReason replan_reason = ReplanReason::none;
  int global_expansions = 0;        // A* expansions of the last plan
  int keep_outs = 0;                // keep-out zones the global planner honours (stuck handling)
  bool command_sanitized = false;   // the planner's command was non-finite or outside the limits
  bool backing_up = false;          // the command is the navigator's back-up recovery, not the planner's
  int backups = 0;                  // back-ups started this episode
  ScanStatistics scan;
  PlanDiagnostics diagnostics;  // diagnostics.rollouts points into the navigator when capture is on
};

class Navigator final : public Controller {
 public:
  /// `navigation_yaml` must hold the distance_field, costmap and occupancy_grid sections (a missing
  /// one is a ConfigError naming the file and key). Throws std::invalid_argument for a null
  /// planner, a non-positive max_speed, or a robot or config outside its declared ranges.
  Navigator(std::unique_ptr<Planner> planner, const RobotSpec& robot, const NavigatorConfig& config,
            const ConfigNode& navigation_yaml, double max_speed);
  ~Navigator() override;

  void reset(Vec2 goal_in_odom) override;
  /// Never throws for bad sensor values (they are dropped and counted); throws ScanError only for a
  /// scan whose geometry fields are unusable. The command is finite and within limits.
  VelocityCommand compute_command(const LaserScan& scan, const Odometry& odom) override;

  const CycleTrace& last_cycle() const { return trace_; }
  /// When on, every cycle's rollouts are kept in last_cycle().diagnostics.rollouts.
  void capture_rollouts(bool on);
  const std::vector<Vec2>& global_path() const;
  Planner& planner() { return *planner_; }
  /// This cycle's perception products (odometry frame), for drawing and tests. The distance field
  /// is built only for planners that read it (builds_distance_field()).
  const DistanceField& distance_field() const;
  bool builds_distance_field() const;
  /// The costmap of the last cycle that built one (see builds_costmap()).
  const RollingCostmap& costmap() const;
  /// Whether each cycle builds the costmap: CostmapPolicy::always, or automatic and the planner
  /// reads it (Planner::uses_costmap(): Log-MPPI and Log-MPPI-DDP).
  bool builds_costmap() const;
  const OccupancyGrid& occupancy_grid() const;
  const std::vector<Vec2>& obstacle_points() const;

 private:
  /// The cycle's command: the back-up recovery's while one runs, else the planner's (limited).
  VelocityCommand drive(const Odometry& odom, Vec2 local_goal);
  struct Impl;
  std::unique_ptr<Planner> planner_;
  std::unique_ptr<Impl> impl_;
  CycleTrace trace_;
};

}  // namespace ddpnav
