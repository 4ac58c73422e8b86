// What every sampling planner shares: limits, the schedule and rollout engine, the collision check,
// the critics, the cycle's start state and local path, fallbacks and diagnostics, and the sampling
// distribution the candidates are drawn from. DWA and the MPPI family differ only in which
// distribution fills the control batch and how they pick the command from it.
#pragma once

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "config/param_table.hpp"
#include "model/actuation_latency.hpp"
#include "model/fidelity_schedule.hpp"
#include "model/motion_model.hpp"
#include "model/robot_spec.hpp"
#include "planning/collision_checker.hpp"
#include "planning/critics.hpp"
#include "planning/planner.hpp"
#include "planning/rollout.hpp"
#include "planning/sampling.hpp"
#include "planning/sampling_distribution.hpp"

namespace ddpnav {

/// The planner's velocity box for this run: the robot's limits, the speed setting and the planner's
/// own (tighter) choices. Commands are always clamped into it.
/// No defaults (members are zero until made): make() sets every one.
struct PlannerLimits {
  double min_linear_velocity{};   // m/s
  double max_linear_velocity{};   // m/s
  double max_angular_velocity{};  // rad/s
  double max_linear_acceleration{};
  double max_angular_acceleration{};

  /// From the robot, the speed setting (capped by the robot's maximum) and a planner's `limits`
  /// section (min_linear_velocity, max_angular_velocity; each capped by the robot's).
  static PlannerLimits make(const RobotSpec& robot, double max_speed, const ConfigNode& limits_section);
  VelocityLimits velocity_limits() const;
  /// Clamps into the box; a non-finite component becomes 0 (then clamped).
  VelocityCommand clamp(VelocityCommand u) const;
};

/// The keys of a planner file's `limits` section, their members and ranges (one declaration; make()
/// reads them, then caps each by the robot's).
const ParamTable<PlannerLimits>& planner_limit_params();

/// The rollout start from odometry; false when the pose is not finite (the planner must stop).
/// Non-finite velocities are read as 0.
bool rollout_start_from(const Odometry& odometry, RolloutStart& start);

/// Which collision input a planner uses.
enum class CollisionSource { distance_field, costmap };

class SamplingPlanner : public Planner {
 public:
  const std::string& name() const override { return name_; }
  void reset() override;
  bool uses_costmap() const override { return source_ == CollisionSource::costmap; }
  bool uses_distance_field() const override { return source_ == CollisionSource::distance_field; }
  double rollout_reach_time() const override { return engine_.schedule().horizon() + latency_.delay; }

  const FidelitySchedule& schedule() const { return engine_.schedule(); }
  const PlannerLimits& limits() const { return limits_; }
  const RolloutBatch& batch() const { return batch_; }
  const CostFunction& costs() const { return costs_; }
  const FootprintCollisionChecker& checker() const { return checker_; }
  /// Work done by the last cycle's collision pass.
  const CollisionStatistics& collision_statistics() const { return collision_stats_; }

 protected:
  /// Reads the common sections of `yaml`: limits, collision, schedule.<variant>, critics, and
  /// diagnostics. `capacity` is the largest batch the planner will use; `distribution` is where its
  /// candidates come from (sized here, drawn with a generator seeded by options.seed).
  SamplingPlanner(std::string name, const ConfigNode& yaml, const std::string& variant, const PlannerOptions& options,
                  CollisionSource source, const std::vector<std::string>& allowed_critics, int capacity,
                  std::unique_ptr<SamplingDistribution> distribution);

  /// Checks the request, reads the start state and prepares the local path. False: the planner
  /// cannot plan this cycle (an input is missing or not finite: diagnostics.mode says which) and
  /// must send a safe stop (the caller fills diagnostics via stop()).
  bool begin_cycle(const PlanningRequest& request, PlanDiagnostics& diagnostics);
  /// This cycle's box, schedule and start velocity, for the distribution (no mean sequence).
  SamplingRequest sampling_request() const;
  /// Fills the control rows of batch_ from the distribution (at most `capacity` rows); returns how many.
  int draw_controls(const SamplingRequest& request, int capacity);
  /// Propagates, collision-checks and scores the first `samples` rows of batch_.
  void evaluate(const PlanningRequest& request, int samples);
  /// Between the collision check and the costs (e.g. DWA's admissible-velocity rule).
  virtual void after_collision_check() {}
  /// Lowest-cost valid sample, or -1.
  int best_sample() const;
  /// Diagnostics for the chosen sample `best` (costs, terms, rollouts); the caller fills `chosen`.
  void fill_diagnostics(int best, PlanDiagnostics& diagnostics) const;
  /// Feeds the identifier this cycle's odometry and last cycle's command, then sets the latency
  /// prediction and the model schedule's rich model from its estimate (the YAML's while it has none).
  void update_dynamics(const Odometry& odometry, double period);
  /// Advances start_ over the actuation delay under the commands that will still act in it.
  void predict_over_delay(double period);
  /// Sample s stays valid with its states from step f on frozen at step f - 1 (speed zero), as
  /// braking to a stop there: DWA's admissible arcs and admit_late_collisions() share it.
  void freeze_after(int s, int f);
  /// Collisions the schedule finds after `collision.hard_horizon` + v / braking_deceleration (v the
  /// speed at the last clear state) truncate a sample instead of rejecting it: late coarse steps
  /// must guide, not veto (as the DDP system's hard_horizon). Off when the key is absent or 0.
  void admit_late_collisions();
  /// Costmap planners: the collision pass over `batch`, with this cycle's escape window and, while
  /// stuck (see adapt_escape_time), the depth rule.
  CollisionStatistics check_costmap(const PlanningRequest& request, RolloutBatch& batch) const;
  /// Costmap planners with collision.stuck_escape_time: after a cycle whose start hits and that
  /// left no valid sample the escape window doubles (up to stuck_escape_time) and escaping states
  /// must keep the start's exact clearance; back to escape_time once the start is clear.
  void adapt_escape_time();
  /// The scan points within reach of this cycle's escape window, and the start's exact clearance.
  void prepare_escape_depth(const PlanningRequest& request);
  /// The safe stop with fallback set.
  VelocityCommand stop(PlanDiagnostics& diagnostics);
  /// Clamps, remembers it as the previous command and returns it.
  VelocityCommand finish(VelocityCommand command);
  /// Poses of sample s of `batch` (start pose first) into out, reusing its storage.
  static void poses_of(const RolloutBatch& batch, int s, const RolloutStart& start, std::vector<Pose2>& out);

  std::string name_;
  PlannerOptions options_;
  PlannerLimits limits_;        // this cycle's box: built_limits_ narrowed by the speed limit
  PlannerLimits built_limits_;  // the box the planner was built with
  DiffDriveModel model_;
  RolloutEngine engine_;
  FootprintCollisionChecker checker_;
  CollisionSource source_;
  std::uint8_t costmap_point_threshold_ = RollingCostmap::kLethal;
  double costmap_escape_time_{};  // collision.escape_time (costmap planners only)
  double stuck_escape_time_ = 0.0;  // collision.stuck_escape_time; 0 = off
  double escape_time_now_ = 0.0;    // this cycle's window: escape_time, longer while stuck
  std::vector<Vec2> escape_points_;  // the scan points the depth rule checks (reserved)
  CostmapEscapeDepth escape_depth_;
  bool use_escape_depth_ = false;   // this cycle applies the depth rule
  CostFunction costs_;
  std::unique_ptr<SamplingDistribution> distribution_;
  NormalSampler rng_;
  LocalPath path_;
  RolloutBatch batch_;
  RolloutStart start_;
  CostContext context_;
  CollisionStatistics collision_stats_;
  ActuationLatency latency_;
  double hard_horizon_ = 0.0;           // s, 0 = every collision rejects
  double braking_deceleration_{};       // m/s^2, collision.braking_deceleration (read with hard_horizon)
  // The model schedule (`dynamics` section): the rich model of the near steps and its identifier.
  ModelScheduleConfig model_schedule_;
  ActuatorIdentifier identifier_;
  ActuatorDynamics dynamics_;
  VelocityCommand previous_command_;
  int max_diagnostic_rollouts_ = 0;
};

}  // namespace ddpnav
