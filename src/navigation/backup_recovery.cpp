#include "navigation/backup_recovery.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "planning/collision_checker.hpp"

namespace ddpnav {

namespace {

constexpr double kTrailSpacing = 0.05;    // m between remembered path points
constexpr double kMemorySpacing = 0.03;   // m: scan points closer than this to the last kept one are thinned
constexpr std::size_t kMemoryCapacity = 2048;
constexpr double kCheckStep = 0.02;       // m of travel between checked poses (the sweep bound dips by half of it)
constexpr double kTrailMaxAngle = 1.0;    // rad: a trail point more than this off the rear axis is not followed
constexpr double kEscapeTolerance = 0.01; // m: a robot nearer than margin may back out keeping its clearance minus this
constexpr double kMinRequired = 0.002;    // m: never plan a move through contact
// s: the plant goes on reversing for about this long after the stop (the field profile's two
// periods of latency and its velocity lag), so each check reaches this much farther than the plan.
constexpr double kStopTime = 0.25;

bool finite2(Vec2 p) { return std::isfinite(p.x) && std::isfinite(p.y); }

}  // namespace

const ParamTable<BackupRecoveryConfig>& backup_recovery_params() {
  using C = BackupRecoveryConfig;
  static const ParamTable<C> table = {
      {"stall_time", &C::stall_time, 0.0, 1000.0},
      {"stall_distance", &C::stall_distance, 0.0, 10.0},
      {"stall_heading", &C::stall_heading, 0.0, 10.0},
      {"creep_speed", &C::creep_speed, 0.0, 2.0},
      {"backup_distance", &C::backup_distance, 0.0, 5.0},
      {"min_distance", &C::min_distance, 0.0, 5.0},
      {"backup_speed", &C::backup_speed, 0.0, 2.0},
      {"margin", &C::margin, 0.0, 1.0},
      {"check_distance", &C::check_distance, 0.0, 5.0},
      {"time_limit", &C::time_limit, 0.0, 100.0},
      {"lookahead", &C::lookahead, 0.0, 5.0},
      {"trail_length", &C::trail_length, 0.0, 20.0},
      {"memory_radius", &C::memory_radius, 0.0, 10.0},
      {"max_attempts", &C::max_attempts, 0, 1000},
      {"attempt_radius", &C::attempt_radius, 0.0, 100.0},
  };
  return table;
}

BackupRecoveryConfig BackupRecoveryConfig::from_config(const ConfigNode& section) {
  BackupRecoveryConfig c = read_params(section, backup_recovery_params());
  // Ranges that depend on each other, for an enabled recovery (one line naming the keys).
  if (c.stall_time > 0.0) {
    if (c.backup_speed <= 0.0 || c.backup_distance <= 0.0 || c.check_distance <= 0.0 || c.time_limit <= 0.0 ||
        c.lookahead <= 0.0 || c.trail_length <= 0.0)
      throw ConfigError(section.file() + ": key '" + section.qualified("stall_time") +
                        "' > 0 needs backup_speed, backup_distance, check_distance, time_limit, lookahead and trail_length > 0");
    if (c.min_distance > c.backup_distance)
      throw ConfigError(section.file() + ": key '" + section.qualified("min_distance") + "' must be <= backup_distance");
  }
  return c;
}

void BackupRecoveryConfig::validate() const {
  check_params(backup_recovery_params(), *this, "BackupRecoveryConfig");
  if (stall_time > 0.0 && (backup_speed <= 0.0 || backup_distance <= 0.0 || check_distance <= 0.0 || time_limit <= 0.0 ||
                           lookahead <= 0.0 || trail_length <= 0.0 || min_distance > backup_distance))
    throw std::invalid_argument(
        "BackupRecoveryConfig: with stall_time > 0, backup_speed, backup_distance, check_distance, time_limit, lookahead "
        "and trail_length must be > 0 and min_distance <= backup_distance");
}

BackupRecovery::BackupRecovery(const BackupRecoveryConfig& config, const RectangleFootprint& footprint,
                               double max_angular_velocity)
    : config_(config), footprint_(footprint), max_angular_velocity_(max_angular_velocity) {
  config_.validate();
  max_trail_ = static_cast<int>(std::ceil(config_.trail_length / kTrailSpacing)) + 1;
  trail_.reserve(static_cast<std::size_t>(max_trail_));
  memory_.reserve(kMemoryCapacity);
  scratch_.reserve(kMemoryCapacity);
}

void BackupRecovery::reset() {
  trail_.clear();
  memory_.clear();
  have_anchor_ = false;
  active_ = false;
  use_trail_ = false;
  started_ = 0;
  attempts_ = 0;
}

void BackupRecovery::record_trail(Vec2 position) {
  if (!finite2(position) || (!trail_.empty() && distance(trail_.back(), position) < kTrailSpacing)) return;
  if (static_cast<int>(trail_.size()) >= max_trail_)  // keep the newer half; erase never reallocates
    trail_.erase(trail_.begin(), trail_.begin() + static_cast<long>(trail_.size() / 2));
  trail_.push_back(position);
}

void BackupRecovery::remember(const Odometry& odom, const LaserScan& scan, const std::vector<Vec2>& points) {
  // The laser sees 270 degrees: what is behind the robot is known only from earlier scans. Points
  // inside the view come back with this scan (or are gone), so only those outside it are kept;
  // every point of this scan near the robot is added, so that it is known once it leaves the view.
  const Vec2 robot = odom.pose.position();
  const Pose2 laser = odom.pose.compose(scan.mount);
  const double half_beam = 0.5 * std::abs(scan.angle_increment);
  const double lo = scan.angle_min - half_beam;
  const double hi = scan.angle_min + scan.angle_increment * static_cast<double>(scan.ranges.size()) - half_beam;
  const double r2 = config_.memory_radius * config_.memory_radius;
  scratch_.clear();
  for (const Vec2& p : memory_) {
    if ((p - robot).squared_norm() > r2) continue;
    const Vec2 l = laser.inverse_transform(p);
    const double bearing = std::atan2(l.y, l.x);
    if (bearing > lo && bearing < hi) continue;
    scratch_.push_back(p);
  }
  memory_.swap(scratch_);
  Vec2 last{std::numeric_limits<double>::max(), 0.0};
  for (const Vec2& p : points) {
    if (memory_.size() >= kMemoryCapacity) break;
    if (!finite2(p) || (p - robot).squared_norm() > r2 || (p - last).squared_norm() < kMemorySpacing * kMemorySpacing) continue;
    memory_.push_back(p);
    last = p;
  }
}

void BackupRecovery::observe(const Odometry& odom, const LaserScan& scan, const std::vector<Vec2>& points) {
  if (!enabled()) return;
  if (!active_) record_trail(odom.pose.position());
  remember(odom, scan, points);
}

double BackupRecovery::clearance(const Pose2& pose, const std::vector<Vec2>& points) const {
  // Exact distance from the body rectangle to every known point near it (0 = touching or inside).
  const double reach = footprint_.circumscribed_radius() + config_.margin + kCheckStep;
  const double reach2 = reach * reach;
  double best = std::numeric_limits<double>::max();
  const auto scan = [&](const std::vector<Vec2>& set) {
    for (const Vec2& p : set)
      if ((p - pose.position()).squared_norm() <= reach2) best = std::min(best, distance_to_rectangle(p, pose, footprint_));
  };
  scan(points);
  scan(memory_);
  return best;
}

double BackupRecovery::clear_length(const Pose2& start, VelocityCommand cmd, double length,
                                    const std::vector<Vec2>& points) const {
  const double speed = std::abs(cmd.linear);
  if (speed <= 0.0 || length <= 0.0) return 0.0;
  const double c0 = clearance(start, points);
  // A robot already nearer than the margin may still back out, keeping most of what it has.
  const double required = std::max(std::min(config_.margin, c0 - kEscapeTolerance), kMinRequired);
  const double radius = footprint_.circumscribed_radius();
  const int steps = static_cast<int>(std::ceil(length / kCheckStep));
  const double dt = length / steps / speed;
  Pose2 pose = start;
  double prev = c0, clear = 0.0;
  for (int i = 1; i <= steps; ++i) {
    const double dyaw = cmd.angular * dt;
    const double mid = pose.yaw + 0.5 * dyaw;
    pose = {pose.x + cmd.linear * dt * std::cos(mid), pose.y + cmd.linear * dt * std::sin(mid), pose.yaw + dyaw};
    const double here = clearance(pose, points);
    const double travel = speed * dt + radius * std::abs(dyaw);
    if (FootprintCollisionChecker::path_bound(prev, here, travel) < required) break;
    clear = length * i / steps;
    prev = here;
  }
  return clear;
}

VelocityCommand BackupRecovery::trail_command(const Pose2& pose, bool& usable) {
  // Pure pursuit in reverse: the newest remembered point at least `lookahead` away is the target;
  // the points newer than it have been passed and are dropped.
  usable = false;
  const Vec2 robot = pose.position();
  while (trail_.size() > 1 && distance(trail_.back(), robot) < config_.lookahead) trail_.pop_back();
  if (trail_.empty() || distance(trail_.back(), robot) < kTrailSpacing) return {};
  const Vec2 l = pose.inverse_transform(trail_.back());
  if (l.x >= 0.0 || std::abs(std::atan2(l.y, -l.x)) > kTrailMaxAngle) return {};
  usable = true;
  const double curvature = 2.0 * l.y / l.squared_norm();
  double v = -config_.backup_speed;
  double w = v * curvature;
  if (std::abs(w) > max_angular_velocity_) {  // keep the arc, slow down along it
    v *= max_angular_velocity_ / std::abs(w);
    w = std::copysign(max_angular_velocity_, w);
  }
  return {v, w};
}

void BackupRecovery::finish(double stamp) {
  active_ = false;
  if (!use_trail_) trail_.clear();  // a straight back-up left the trail: it no longer leads back
  anchor_stamp_ = stamp;            // the next verdict waits a full stall_time
}

VelocityCommand BackupRecovery::command(const Pose2& pose, double stamp, const std::vector<Vec2>& points) {
  if (!active_) return {};
  const double travelled = distance(start_position_, pose.position());
  const double remaining = planned_distance_ - travelled;
  if (remaining <= 0.5 * kTrailSpacing || stamp - start_stamp_ >= config_.time_limit || !std::isfinite(stamp)) {
    finish(stamp);
    return {};
  }
  const double overshoot = config_.backup_speed * kStopTime;
  const double check = std::min(remaining + overshoot, config_.check_distance);
  VelocityCommand cmd{-config_.backup_speed, 0.0};
  if (use_trail_) {
    bool usable = false;
    const VelocityCommand follow = trail_command(pose, usable);
    if (usable && clear_length(pose, follow, check, points) >= check) return follow;
    use_trail_ = false;  // the path is used up, no longer behind, or blocked: straight back instead
  }
  const double clear = clear_length(pose, cmd, check, points);
  if (clear < check) {
    // Blocked further back than this: stop where it is clear (min_distance only gates the start).
    if (clear - overshoot <= kCheckStep) {
      finish(stamp);
      return {};
    }
    planned_distance_ = travelled + clear - overshoot;
  }
  return cmd;
}

bool BackupRecovery::watch(const Pose2& pose, double stamp, const VelocityCommand& sent, PlanMode mode,
                           const std::vector<Vec2>& points) {
  if (!enabled() || active_ || !std::isfinite(stamp)) return false;
  const Vec2 position = pose.position();
  const bool moving = std::abs(sent.linear) > config_.creep_speed;
  if (!have_anchor_ || moving || mode == PlanMode::recovery || stamp < anchor_stamp_ ||
      distance(position, anchor_) > config_.stall_distance || std::abs(wrap_angle(pose.yaw - anchor_yaw_)) > config_.stall_heading) {
    anchor_ = position;
    anchor_yaw_ = pose.yaw;
    anchor_stamp_ = stamp;
    have_anchor_ = true;
    return false;
  }
  if (stamp - anchor_stamp_ < config_.stall_time) return false;
  anchor_stamp_ = stamp;  // whatever happens now, the next verdict waits another stall_time
  if (attempts_ == 0 || distance(position, series_start_) > config_.attempt_radius) {
    attempts_ = 0;  // a new place: a new series
    series_start_ = position;
  }
  if (config_.max_attempts > 0 && attempts_ >= config_.max_attempts) return false;
  bool usable = false;
  const VelocityCommand follow = trail_command(pose, usable);
  use_trail_ = usable && clear_length(pose, follow, std::min(config_.check_distance, config_.backup_distance), points) >=
                             std::min(config_.check_distance, config_.backup_distance);
  const double overshoot = config_.backup_speed * kStopTime;
  planned_distance_ =
      use_trail_ ? config_.backup_distance
                 : clear_length(pose, {-config_.backup_speed, 0.0}, config_.backup_distance + overshoot, points) - overshoot;
  if (planned_distance_ < config_.min_distance || planned_distance_ <= kCheckStep) return false;
  active_ = true;
  ++attempts_;
  start_position_ = position;
  start_stamp_ = stamp;
  ++started_;
  return true;
}

}  // namespace ddpnav
