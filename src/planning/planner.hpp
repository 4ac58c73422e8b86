// The one interface every local planner implements (DWA, MPPI, Log-MPPI, the DDP system, each under
// any fidelity schedule), and the registry that builds them by name for the command line.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "model/robot_spec.hpp"
#include "msgs/messages.hpp"
#include "perception/costmap.hpp"
#include "perception/distance_field.hpp"

namespace ddpnav {

/// Everything a planner may look at in one cycle: sensor-derived data only, all in the odometry frame.
struct PlanningRequest {
  const Odometry* odometry = nullptr;
  const DistanceField* distance_field = nullptr;  // from the current scan
  const RollingCostmap* costmap = nullptr;        // from the current scan (Log-MPPI)
  const std::vector<Vec2>* obstacle_points = nullptr;  // the current scan's points
  Vec2 local_goal;                                // on the global path, ~2 v_max + 1 m ahead
  Vec2 global_goal;
  const std::vector<Vec2>* global_path = nullptr; // odom frame, from the robot to the goal
  double time_step = 0.05;                        // s, control period
};

/// A rolled-out candidate, kept for tracing and drawing.
struct TrajectorySample {
  std::vector<Pose2> poses;
  double cost = 0.0;
  bool valid = true;
};

/// What a cycle produced, beyond the command: enough to explain a decision.
struct PlanDiagnostics {
  std::string mode;                 // planner mode ("normal", "low_speed", "brake", "recovery", ...)
  int samples_evaluated = 0;
  int samples_valid = 0;
  double best_cost = 0.0;
  std::vector<std::pair<std::string, double>> best_cost_terms;  // per cost term of the chosen sample
  bool fallback = false;            // true when no valid sample existed and a safe fallback was sent
  std::vector<TrajectorySample>* rollouts = nullptr;  // when non-null, filled with (a subset of) rollouts
  std::vector<Pose2> chosen;        // predicted trajectory of the command
};

class Planner {
 public:
  virtual ~Planner() = default;
  virtual const std::string& name() const = 0;
  /// Clears warm starts and modes before a new episode.
  virtual void reset() = 0;
  /// One control cycle. The returned command is always finite and within the robot's limits.
  virtual VelocityCommand plan(const PlanningRequest& request, PlanDiagnostics& diagnostics) = 0;
  /// Whether plan() reads PlanningRequest::costmap. The rolling costmap costs as much to build as
  /// the distance field, so the navigator builds it only for planners that say so.
  virtual bool uses_costmap() const { return false; }
  /// Whether plan() reads PlanningRequest::distance_field; the navigator skips building it for
  /// planners that do not (Log-MPPI and Log-MPPI-DDP check the costmap only).
  virtual bool uses_distance_field() const { return true; }
  /// How far ahead in time (s) plan()'s rollouts reach, the actuation delay they start after
  /// included: the navigator sizes the distance field and costmap to it (at the speed setting).
  /// 0 = not known; the navigator then uses its local_reach_time.
  virtual double rollout_reach_time() const { return 0.0; }
};

struct PlannerOptions {
  double max_speed = 1.0;      // m/s: the speed setting (1.0 / 1.5 / 2.0 in the paper)
  std::uint64_t seed = 1;      // sampling seed: same seed, same decisions
  RobotSpec robot;
};

/// Names accepted by make_planner, in a stable order.
const std::vector<std::string>& planner_names();
/// Builds a planner by name from the configuration store (one YAML per planner family).
/// Throws ConfigError for a bad configuration and std::invalid_argument for an unknown name.
std::unique_ptr<Planner> make_planner(const std::string& name, const ConfigStore& config, const PlannerOptions& options);

/// Builds one planner; `name` is the registry name it was asked for.
using PlannerFactory =
    std::function<std::unique_ptr<Planner>(const std::string& name, const ConfigStore& config, const PlannerOptions& options)>;
/// Installs the factory for a name of planner_names() (the hook for "ddp", which has none until the
/// DDP system planner registers itself). Throws std::invalid_argument for a name not in the list.
void register_planner(const std::string& name, PlannerFactory factory);

/// Throws ConfigError listing keys of `yaml` that no planner read, except those under
/// `schedule.<variant>` sections of other variants (each planner reads only its own schedule).
void reject_unused_planner_keys(const ConfigNode& yaml, const std::string& variant);

}  // namespace ddpnav
