// The standalone DDP navigation system (planner "ddp"): random (v, w) samples with per-step noise,
// rolled out under the decremental fidelity schedule, scored, the best N averaged; plus speed modes.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "model/fidelity_schedule.hpp"
#include "model/motion_model.hpp"
#include "planning/collision_checker.hpp"
#include "planning/ddp_critics.hpp"
#include "planning/ddp_system_config.hpp"
#include "planning/ddp_system_modes.hpp"
#include "planning/planner.hpp"
#include "planning/rollout.hpp"
#include "planning/sampling.hpp"
#include "planning/sampling_distribution.hpp"

namespace ddpnav {

class DdpSystemPlanner final : public Planner {
 public:
  DdpSystemPlanner(const DdpSystemConfig& config, const PlannerOptions& options);

  const std::string& name() const override { return name_; }
  void reset() override;
  VelocityCommand plan(const PlanningRequest& request, PlanDiagnostics& diagnostics) override;

  DdpMode mode() const { return modes_.mode(); }
  const FidelitySchedule& schedule() const { return engine_.schedule(); }
  /// The max forward speed of each mode after resolving fractions against the run's max speed.
  double mode_max_speed(DdpMode mode) const;

 private:
  /// A sampling mode with speeds resolved for this run.
  struct ModeSetup {
    DdpModeParameters params;
    double v_max = 0.0, v_min = 0.0, w_max = 0.0;
    int hard_steps = 0;  // steps starting before the hard horizon: a collision there rejects
    std::unique_ptr<FootprintCollisionChecker> checker;
  };
  struct Start {
    double x = 0, y = 0, yaw = 0, v = 0, w = 0;
    double body_clearance = 0.0;  // lower bound at the current pose, all footprint points
    double memory_clearance = 0.0;  // body to the nearest remembered point at the current pose
  };
  /// Outcome of one sampling pass.
  struct SampleOutcome {
    bool found = false;
    VelocityCommand command;
    double best_cost = 0.0;
    DdpCostVector best_terms{};
    int evaluated = 0;
    int valid = 0;
  };
  struct RecoveryState {
    double elapsed = 0.0;
    int successes = 0;
    int direction = 0;        // rotation sense chosen (+1 left, -1 right, 0 undecided)
    double rotate_time = 0.0; // time rotating in the current sense since the error last shrank
    double best_error = 0.0;  // smallest |heading error| reached in the current sense
    int flips = 0;            // sense changes since the heading error last shrank
    bool reversing = false;
    double reverse_time = 0.0;
    Vec2 reverse_start;
    double reverse_length = 0.0;  // m this back-up may run (reverse_distance, or less when short_reverse_distance cut it)
  };

  /// A turn in place outside recovery (turn_in_place): its state between cycles.
  struct TurnState {
    bool active = false;
    bool armed = true;        // false after a turn timed out, until the robot is aligned again
    int direction = 0;        // +1 left, -1 right
    double elapsed = 0.0;     // s turning in this stint
  };

  /// The state the new command will act from: the odometry advanced over the actuation delay.
  Start predict_start(const Odometry& odom, const DistanceField& field) const;
  /// Body clearance bound at a pose with every footprint point.
  PoseClearance pose_clearance(const DistanceField& field, const Pose2& pose) const;
  /// The same with recovery's dense outline (move_checker_): the bound its fixed moves are checked with.
  PoseClearance move_clearance(const DistanceField& field, const Pose2& pose) const;
  using CheckpointReach = std::array<double, DdpPathMeasure::kMaxCheckpoints>;
  /// One sampling pass of a mode: controls, rollouts, collision check, critics, best-N selection and
  /// re-verification of the chosen command.
  SampleOutcome sample_and_select(const ModeSetup& mode, const Start& start, Vec2 goal, const DistanceField& field,
                                  PlanDiagnostics& diagnostics);
  /// Samples this cycle: the mode's count, cut by the compute budget when one is set.
  int sample_budget(const ModeSetup& mode) const;
  /// The highest forward speed sampled: the mode's, capped by the clearance slowdown.
  double top_speed(const ModeSetup& mode, const Start& start) const;
  /// Control sequences of the first S rows of batch_ (sampling_ keeps their nominal commands and
  /// command-window means).
  void fill_controls(const ModeSetup& mode, const Start& start, int S);
  /// Path distance at the checkpoints and the arc reached, for samples[k] scored over ends[k]
  /// steps (k < count <= 4).
  void measure_paths(const int* samples, const int* ends, int count, const CheckpointReach& reach);
  /// valid_index_ = the samples worth scoring; their raw costs, normalised totals in costs_.
  void score_samples(const ModeSetup& mode, const Start& start, Vec2 goal, int S);
  void fill_rollouts(const Start& start, int S, std::vector<TrajectorySample>& rollouts);
  /// Best-N weighted command, re-verified (check_batch_); fills out and the chosen trajectory.
  void select_command(const ModeSetup& mode, const Start& start, const DistanceField& field, SampleOutcome& out,
                      PlanDiagnostics& diagnostics);
  /// The first row of check_batch_ that is clear over the hard horizon (field and memory), or -1.
  int first_safe_row(const ModeSetup& mode, const Start& start) const;
  /// Recovery: back up when the front is blocked, turn in place toward the path, else sample.
  VelocityCommand run_recovery(const Start& start, Vec2 goal, const DistanceField& field, double dt,
                               PlanDiagnostics& diagnostics);
  /// Starts a back-up when the way back is clear.
  bool start_reverse(const DistanceField& field, const Start& start, bool allow_short = false);
  /// One cycle of turning in place toward heading_error; false when neither sense is clear.
  bool rotate_toward(double heading_error, const DistanceField& field, const Start& start, double dt);
  /// This cycle's command in `mode` (the mode machine already updated).
  VelocityCommand plan_in_mode(DdpMode mode, const Start& start, Vec2 local_goal, const DistanceField& field, double dt,
                               PlanDiagnostics& diagnostics);
  /// High or low speed: true (and `command`, a turn in place) while the path lies far off the heading
  /// of a slow robot and turning is clear (turn_in_place).
  bool turn_in_place(const Start& start, Vec2 goal, const DistanceField& field, double dt, VelocityCommand& command);
  /// A recovery begins: fresh state, and the way reported blocked when it begins where others did.
  void begin_recovery(const Pose2& pose, PlanDiagnostics& diagnostics);
  /// Remembers where a recovery begins; true when repeat_visits earlier ones began within repeat_radius.
  bool note_recovery_start(Vec2 position);
  void update_local_path(const PlanningRequest& request, Vec2 robot);
  Vec2 path_point_at(double arc_length, Vec2 fallback) const;
  /// How many local-path points a projection within max_arc metres searches: max_arc / spacing
  /// plus two, at most all.
  std::size_t path_points_within(double max_arc) const;
  void update_memory(const PlanningRequest& request, const Pose2& pose);
  /// Smallest distance from the body at `pose` to a remembered point (exact rectangle distance).
  double memory_clearance(const Pose2& pose) const;
  /// True when the body can go through `poses` (from the current pose) keeping `required` clearance,
  /// against both the scan's field and the remembered points.
  bool poses_clear(const DistanceField& field, const FootprintCollisionChecker& checker, const Pose2* poses, int count,
                   double required) const;
  bool rotation_clear(const DistanceField& field, const Start& start, int direction) const;
  bool reverse_clear(const DistanceField& field, const Start& start, double length) const;
  /// The longest back-up from start checked clear, in kReverseStep steps up to reverse_distance (0 when none).
  double clear_reverse_length(const DistanceField& field, const Start& start) const;
  /// Clearance a fixed move must keep: recovery's margin, or the dense bound at the start less the
  /// escape tolerance when the robot is already closer.
  double move_required_clearance(const DistanceField& field, const Start& start) const;
  double front_clearance(const DistanceField& field, const Start& start) const;
  /// Recovery's last resort: a short creep forward, back or turning, whichever keeps the most
  /// clearance; a stop when every one would touch.
  VelocityCommand escape_command(const DistanceField& field, const Start& start) const;
  /// Clearance of the rectangle's outline (dense samples) and of the remembered points, at pose.
  double perimeter_clearance(const DistanceField& field, const Pose2& pose) const;
  double speed_cap(const ModeSetup& mode, double body_clearance) const;
  void record(const SampleOutcome& outcome, PlanDiagnostics& diagnostics) const;
  VelocityCommand finish(VelocityCommand command, PlanDiagnostics& diagnostics, bool fallback);
  void fill_chosen_constant(const Start& start, VelocityCommand command, PlanDiagnostics& diagnostics) const;

  std::string name_ = "ddp";
  DdpSystemConfig config_;
  PlannerOptions options_;
  double v_max_ = 1.0;
  DiffDriveModel model_;
  RolloutEngine engine_;
  ModeSetup high_, low_, recovery_;
  // Recovery's fixed moves (back up, turn in place) checked against a denser outline
  // (recovery.dense_move_check); null = the footprint points of the modes' checkers.
  std::unique_ptr<FootprintCollisionChecker> move_checker_;
  const FootprintCollisionChecker& move_checker() const { return move_checker_ ? *move_checker_ : *recovery_.checker; }
  DdpModeMachine modes_;
  NormalSampler rng_;

  // Per-cycle buffers, sized once at construction (capacity = the largest sample count).
  RolloutBatch batch_;
  RolloutBatch check_batch_;  // the few candidate commands that are re-verified before sending
  NominalJitterSampling sampling_;  // the dynamic window, in two segments (make_ddp_nominal_source)
  DdpCostFunction costs_;
  std::vector<DdpPathMeasure> path_measure_;
  std::vector<double> selection_weight_;  // best-N weights, by rank
  std::vector<int> valid_index_;
  std::vector<int> valid_end_;      // steps scored, per valid_index_ entry
  std::vector<double> dt_;          // schedule intervals
  int last_quarter_begin_ = 0;
  std::vector<int> checkpoints_;    // steps whose end states measure path distance

  // Local path: the global path from the robot's nearest point on, resampled every kPathSpacing.
  std::vector<Vec2> path_;
  bool path_valid_ = false;

  // Scan points remembered around the robot; only those outside the laser's field of view are kept.
  std::vector<Vec2> memory_;
  std::vector<Vec2> memory_scratch_;

  RecoveryState recovery_state_;
  TurnState turn_state_;
  // Where the last kRecoverySpots recoveries began (oldest overwritten): a recovery that begins
  // near one of them has driven back into a place it already failed to pass.
  static constexpr int kRecoverySpots = 4;
  std::array<Vec2, kRecoverySpots> recovery_spots_{};
  int recovery_spot_count_ = 0;
  int recovery_spot_next_ = 0;
  VelocityCommand last_command_;
  bool rollouts_filled_ = false;
  double sample_time_ms_ = 0.0;  // measured cost of one sample (compute budget)
  double last_stamp_ = 0.0;
  bool have_stamp_ = false;
  DdpMode last_mode_ = DdpMode::high_speed;
};

/// Builds the planner from ddp.yaml (the registry's "ddp" entry).
std::unique_ptr<Planner> make_ddp_system_planner(const ConfigStore& config, const PlannerOptions& options);

}  // namespace ddpnav
