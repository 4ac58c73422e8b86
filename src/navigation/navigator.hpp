// The navigator runs one control cycle as a robot would: scan + odometry in, command out. It builds
// the perception products, keeps the accumulated occupancy grid, plans the global path, picks the
// local goal ~2 v_max + 1 m along it and asks the planner for the command.
#pragma once

#include <memory>
#include <vector>

#include "config/config.hpp"
#include "model/robot_spec.hpp"
#include "msgs/messages.hpp"
#include "navigation/global_planner.hpp"
#include "perception/costmap.hpp"
#include "perception/distance_field.hpp"
#include "perception/occupancy_grid.hpp"
#include "perception/scan_processing.hpp"
#include "planning/planner.hpp"

namespace ddpnav {

struct NavigatorConfig {
  double local_goal_base = 1.0;        // m: local goal at arc length local_goal_speed_gain * v_max + base
  double local_goal_speed_gain = 2.0;  // s
  int replan_every_cycles = 1;         // global path replanning period (cycles)
  double obstacle_range = 6.0;         // m: scan returns farther than this are ignored for local planning
  double global_inflation_radius = 0.30;  // m: C-space inflation of the occupancy grid for A*
  double control_period = 0.05;        // s: the cycle the planner is told it runs at (20 Hz)
  double min_partial_path = 0.3;       // m: a partial path shorter than this is ignored (aim at the goal)
  GlobalPlannerConfig global_planner;  // A* costs; its inflation_radius is global_inflation_radius
  /// Reads navigation.yaml: the `navigator` and `global_planner` sections. Perception grids take
  /// their own sections of the same file (distance_field, costmap, occupancy_grid).
  static NavigatorConfig from_config(const ConfigNode& navigation_yaml);
};

/// Everything one cycle did, for --trace and for tests.
struct CycleTrace {
  double stamp = 0.0;
  VelocityCommand command;
  Vec2 local_goal;
  bool global_path_found = false;   // the global path reaches the goal
  bool global_path_partial = false; // the goal is unreachable on the map: best partial path used
  bool replanned = false;           // the global path was recomputed this cycle
  int global_expansions = 0;        // A* expansions of the last plan
  bool command_sanitized = false;   // the planner's command was non-finite or outside the limits
  ScanStatistics scan;
  PlanDiagnostics diagnostics;  // diagnostics.rollouts points into the navigator when capture is on
};

class Navigator final : public Controller {
 public:
  /// Perception sections missing from navigation_yaml (e.g. an empty ConfigNode in tests) take the
  /// struct defaults. Throws std::invalid_argument for a null planner or a non-positive max_speed.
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
  /// This cycle's perception products (odometry frame), for drawing and tests.
  const DistanceField& distance_field() const;
  const RollingCostmap& costmap() const;
  const OccupancyGrid& occupancy_grid() const;
  const std::vector<Vec2>& obstacle_points() const;

 private:
  struct Impl;
  std::unique_ptr<Planner> planner_;
  std::unique_ptr<Impl> impl_;
  CycleTrace trace_;
};

}  // namespace ddpnav
