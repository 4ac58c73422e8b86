// The one interface every local planner implements (DWA, MPPI, Log-MPPI, the DDP system, each under
// any fidelity schedule). The registry that builds them by name is planning/planner_registry.hpp.
// In Nav2's words (docs/ROS.md): our Planner is Nav2's controller (nav2_core::Controller).
#pragma once

#include <cstdint>
#include <limits>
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

/// What mode a cycle ran in. The first five are planning modes; the rest say why the cycle sent a
/// stop without planning (every planner stops, never throws, on a missing or unusable input).
enum class PlanMode : std::uint8_t {
  normal,         // DWA and the MPPI family
  high_speed,     // the DDP system's modes (DdpMode)
  low_speed,
  brake,
  recovery,
  no_goal,        // the navigator has no goal
  bad_odometry,   // the odometry pose is not finite
  bad_goal,       // the local goal is not finite
  missing_input,  // a required input is absent: PlanDiagnostics::missing_input names it
};
/// The mode's name as traces print it ("normal", "high_speed", "missing_input", ...).
const char* to_string(PlanMode mode);
/// True for the modes that mean "stopped without planning" (no_goal and after).
bool is_input_stop(PlanMode mode);

/// What a cycle produced, beyond the command: enough to explain a decision.
struct PlanDiagnostics {
  PlanMode mode = PlanMode::normal;
  const char* missing_input = nullptr;  // mode missing_input: "odometry", "distance field", "costmap"
  int samples_evaluated = 0;
  int samples_valid = 0;
  double best_cost = 0.0;
  std::vector<std::pair<std::string, double>> best_cost_terms;  // per cost term of the chosen sample
  bool fallback = false;            // true when no valid sample existed and a safe fallback was sent
  // The planner judges the way ahead impassable at blocked_point (the DDP system: its recovery
  // began again where earlier ones began, facing it); the navigator then reroutes around it at once.
  bool blocked_ahead = false;
  Vec2 blocked_point;
  std::vector<TrajectorySample>* rollouts = nullptr;  // when non-null, filled with (a subset of) rollouts
  std::vector<Pose2> chosen;        // predicted trajectory of the command

  /// Back to a fresh cycle's state (mode normal, nothing missing, no samples, no fallback, cost
  /// terms zero), keeping storage so that a running loop does not allocate: the term names stay
  /// (rebuilding them allocated once a cycle), `chosen` is emptied. `rollouts` is left as it is:
  /// it is the caller's request to capture them.
  void clear();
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

  /// A runtime speed limit (m/s), as Nav2's Controller::setSpeedLimit: from the next cycle on, the
  /// command's linear speed, forward or reverse, stays within it (rollouts are sampled under it
  /// too), on top of the speed setting the planner was built with. 0 or +inf removes the limit
  /// (Nav2's NO_SPEED_LIMIT is 0). Throws std::invalid_argument for a negative or NaN limit.
  void set_speed_limit(double limit);
  /// The limit in force; +inf when there is none.
  double speed_limit() const { return speed_limit_; }

 private:
  double speed_limit_ = std::numeric_limits<double>::infinity();
};

struct PlannerOptions {
  double max_speed = 1.0;      // m/s: the speed setting (1.0 / 1.5 / 2.0 in the paper)
  std::uint64_t seed = 1;      // sampling seed: same seed, same decisions
  RobotSpec robot;
};

}  // namespace ddpnav
