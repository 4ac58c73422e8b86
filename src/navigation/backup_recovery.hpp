// The navigator's back-up recovery, the same for every planner (Nav2's behaviour tree and
// move_base run their recoveries around whatever controller is loaded; ours does too, so planner
// comparisons stay like for like). A robot that has stayed within stall_distance of one spot, and
// within stall_heading of one heading, for stall_time while the planner commanded a stop or a
// creep (|v| <= creep_speed) backs up along its own recent path, or straight back when that path
// does not lie behind it, for up to backup_distance, each cycle checking the body's footprint over
// the next part of the move against the scan's points and the points it saw before that are now
// behind the laser; then the planner drives again. Cycles in which the planner runs its own
// recovery (PlanMode::recovery, the DDP system) restart the stall timer: the two never run at once.
#pragma once

#include <vector>

#include "config/config.hpp"
#include "config/param_table.hpp"
#include "geometry/geometry.hpp"
#include "msgs/messages.hpp"
#include "planning/planner.hpp"

namespace ddpnav {

// No defaults (members are zero until read): navigation.yaml's `recovery` section, declared once in
// backup_recovery_params(). stall_time 0 = off (a hand-built NavigatorConfig has it off).
struct BackupRecoveryConfig {
  double stall_time{};       // s of odometry time without progress before backing up; 0 = off
  double stall_distance{};   // m: "no progress" = within this of where the stall began
  double stall_heading{};    // rad: turning farther than this from the stall's heading is progress too
  double creep_speed{};      // m/s: a cycle commanding |v| above this is not a stall
  double backup_distance{};  // m: the most one back-up drives
  double min_distance{};     // m: a back-up shorter than this (blocked behind) is not started
  double backup_speed{};     // m/s (reverse)
  double margin{};           // m: body clearance the back-up keeps to every point it knows
  double check_distance{};   // m: how far ahead of the robot each cycle checks the move
  double time_limit{};       // s: a back-up ends after this even if the robot has not moved
  double lookahead{};        // m: pure-pursuit lookahead along the recent path
  double trail_length{};     // m: how much of its recent path the robot remembers
  double memory_radius{};    // m: points that leave the laser's view are remembered this close
  // At most max_attempts back-ups while the robot stays within attempt_radius of where the first
  // of them started (a planner that cannot use the room it was given is not helped by more);
  // max_attempts 0 = no cap.
  int max_attempts{};
  double attempt_radius{};   // m

  static BackupRecoveryConfig from_config(const ConfigNode& section);
  /// Throws std::invalid_argument naming the first value outside navigation.yaml's range.
  void validate() const;
};

/// The `recovery` keys, members and ranges.
const ParamTable<BackupRecoveryConfig>& backup_recovery_params();

/// Per-episode state of the back-up recovery. Storage is reserved at construction; update() does
/// not allocate.
class BackupRecovery {
 public:
  /// Throws std::invalid_argument for a config outside its ranges.
  BackupRecovery(const BackupRecoveryConfig& config, const RectangleFootprint& footprint, double max_angular_velocity);

  void reset();
  bool enabled() const { return config_.stall_time > 0.0; }
  /// Before the planner runs: remembers the robot's path and the scan points that fall behind the
  /// laser (the laser's field of view comes from the scan). `points` are this cycle's scan points.
  void observe(const Odometry& odom, const LaserScan& scan, const std::vector<Vec2>& points);
  /// True while a back-up is under way; then command() gives this cycle's move (or ends it).
  bool active() const { return active_; }
  /// This cycle's back-up command; ends the back-up (and returns a stop) when it is done, timed out
  /// or blocked. Only when active().
  VelocityCommand command(const Pose2& pose, double stamp, const std::vector<Vec2>& points);
  /// After the planner's command went out: counts the stall and starts a back-up when it is due.
  /// Returns true when a back-up starts (the caller then sends command() instead).
  bool watch(const Pose2& pose, double stamp, const VelocityCommand& sent, PlanMode mode, const std::vector<Vec2>& points);

  int backups_started() const { return started_; }
  /// The last back-up's way: true = along the recent path, false = straight back.
  bool following_trail() const { return use_trail_; }

 private:
  double clearance(const Pose2& pose, const std::vector<Vec2>& points) const;
  /// Clear length (m, up to `length`) of the arc driven by (v, w) from `pose`, in steps.
  double clear_length(const Pose2& pose, VelocityCommand cmd, double length, const std::vector<Vec2>& points) const;
  VelocityCommand trail_command(const Pose2& pose, bool& usable);
  void record_trail(Vec2 position);
  void remember(const Odometry& odom, const LaserScan& scan, const std::vector<Vec2>& points);
  void finish(double stamp);

  BackupRecoveryConfig config_;
  RectangleFootprint footprint_;
  double max_angular_velocity_;
  std::vector<Vec2> trail_;    // the robot's recent positions, oldest first, kTrailSpacing apart
  std::vector<Vec2> memory_;   // scan points now outside the laser's view, near the robot
  std::vector<Vec2> scratch_;
  int max_trail_ = 0;
  Vec2 anchor_;
  double anchor_yaw_ = 0.0;
  double anchor_stamp_ = 0.0;
  bool have_anchor_ = false;
  bool active_ = false;
  bool use_trail_ = false;
  Vec2 start_position_;
  double start_stamp_ = 0.0;
  double planned_distance_ = 0.0;
  int started_ = 0;
  int attempts_ = 0;           // back-ups started near series_start_
  Vec2 series_start_;
};

}  // namespace ddpnav
