#include "planning/ddp_system_planner.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "planning/path_projection.hpp"
#include "planning/selection.hpp"

namespace ddpnav {
namespace {

constexpr double kPathSpacing = 0.1;      // m between resampled local-path points
constexpr std::size_t kPathCapacity = 256; // 25.6 m of local path
constexpr std::size_t kMemoryCapacity = 2048;
constexpr double kMemorySpacing = 0.05;   // m: scan points closer than this to the last kept are skipped
constexpr int kValidationRows = 3;
constexpr double kRotationStep = 0.1;     // rad between checked poses of an in-place rotation
constexpr double kRotationLookahead = 0.6;  // rad of rotation that must be clear before turning
constexpr double kReverseStep = 0.05;     // m between checked poses of a back-up
constexpr double kRotationProgress = 0.05;  // rad: a turn in place that closes this much is progressing
constexpr int kMaxRotationFlips = 2;      // sense changes without progress before backing up
// The last resort of recovery, when no turn, back-up or sample is clear: a short creep (m, rad) in
// whichever of four directions keeps the most clearance, as long as it keeps more than this (m).
constexpr double kEscapeDistance = 0.1;
constexpr double kEscapeAngle = 0.2;
constexpr double kEscapeContact = 0.005;
constexpr int kEscapePoses = 4;
constexpr int kEscapePerimeterPoints = 16;  // per side of the rectangle
// Outline points of recovery.dense_move_check: 64 leave a 1.6 cm coverage gap, so 5 cm from a wall
// the bound is within 2 mm of the true clearance, where the 16 footprint points (6.4 cm gap) lose
// up to 6 cm. A turn or back-up checks at most 13 poses: ~1,000 lookups (our choice).
constexpr int kMoveCheckPoints = 64;
// m beyond the front of the body: where a recovery that keeps beginning at one spot failed to pass
// (our choice: about the keep-out radius the navigator closes around it).
constexpr double kBlockedAhead = 0.2;
// rad: a turn in place (turn_in_place) keeps its sense while the error is within this of pi, where
// its sign is not telling (our choice).
constexpr double kTurnSenseHold = 0.5;
constexpr int kMinBudgetSamples = 32;     // a compute budget never cuts sampling below this
constexpr double kPathSearchSlack = 1.0;  // m beyond a checkpoint's travel bound searched on the path

bool finite(double v) { return std::isfinite(v); }

PlanMode plan_mode(DdpMode mode) {
  switch (mode) {
    case DdpMode::high_speed: return PlanMode::high_speed;
    case DdpMode::low_speed: return PlanMode::low_speed;
    case DdpMode::brake: return PlanMode::brake;
    case DdpMode::recovery: return PlanMode::recovery;
  }
  return PlanMode::brake;
}

double ramp(double x, double lo, double hi) {
  if (hi <= lo) return x >= hi ? 1.0 : 0.0;
  return std::clamp((x - lo) / (hi - lo), 0.0, 1.0);
}

}  // namespace

DdpSystemPlanner::DdpSystemPlanner(const DdpSystemConfig& config, const PlannerOptions& options)
    : config_(config),
      options_(options),
      v_max_(std::min(options.max_speed, options.robot.limits.max_linear_velocity)),
      model_(options.robot.limits),
      engine_(model_, FidelitySchedule::from_config(config.schedule, options.robot.footprint_points)),
      modes_(config.transitions, {}, config.recovery.max_time),
      rng_(options.seed),
      sampling_(make_ddp_nominal_source(config.sampling), config.sampling.linear_stddev, config.sampling.angular_stddev,
                config.selection.command_horizon),
      costs_(std::max({config.high_speed.samples, config.low_speed.samples, config.recovery_mode.samples})) {
  if (!finite(options.max_speed) || options.max_speed <= 0.0)
    throw std::invalid_argument("ddp: max_speed must be finite and > 0, got " + std::to_string(options.max_speed));
  config_.costs.truncated_step_cost = config.costs.resolved_truncated_step_cost(v_max_);
  const VelocityLimits& lim = options.robot.limits;
  auto setup = [&](ModeSetup& m, const DdpModeParameters& p) {
    m.params = p;
    m.v_max = std::max(p.speed_fraction * v_max_, 0.0);
    m.v_min = std::clamp(p.min_linear_velocity, lim.min_linear_velocity, 0.0);
    m.w_max = std::min(p.max_angular_velocity, lim.max_angular_velocity);
    CollisionCheckConfig cc{};  // circle_refinement_points, sweep_subdivisions 0: the modes' schedules decide
    cc.margin = p.margin;
    cc.exact_check_distance = config.exact_check_distance;
    cc.escape_tolerance = config.escape_tolerance;
    m.checker = std::make_unique<FootprintCollisionChecker>(options.robot.footprint, options.robot.footprint_points, cc);
    m.hard_steps = 0;
    for (const StepFidelity& st : engine_.schedule().all_steps())
      if (st.start_time < p.hard_horizon - 1e-9) ++m.hard_steps;
  };
  setup(high_, config.high_speed);
  setup(low_, config.low_speed);
  setup(recovery_, config.recovery_mode);
  if (config.recovery.dense_move_check)
    move_checker_ = std::make_unique<FootprintCollisionChecker>(options.robot.footprint, kMoveCheckPoints,
                                                                recovery_.checker->config());
  modes_ = DdpModeMachine(config.transitions, DdpModeThresholds::resolve(config.transitions, v_max_, low_.v_max),
                          config.recovery.max_time);

  const int K = engine_.steps();
  const int capacity = std::max({high_.params.samples, low_.params.samples, recovery_.params.samples});
  batch_.allocate(capacity, K);
  check_batch_.allocate(kValidationRows, K);
  sampling_.allocate(capacity, K);
  path_measure_.assign(static_cast<std::size_t>(capacity), DdpPathMeasure{});
  selection_weight_.assign(static_cast<std::size_t>(capacity), 0.0);
  valid_index_.reserve(static_cast<std::size_t>(capacity));
  valid_end_.reserve(static_cast<std::size_t>(capacity));
  dt_.resize(static_cast<std::size_t>(K));
  for (int t = 0; t < K; ++t) dt_[static_cast<std::size_t>(t)] = engine_.schedule().step(t).interval;
  last_quarter_begin_ = std::min(K - 1, (3 * K) / 4);
  for (int q = 1; q <= DdpPathMeasure::kMaxCheckpoints; ++q) {
    const int t = std::max(0, (q * K) / 4 - 1);
    if (checkpoints_.empty() || checkpoints_.back() != t) checkpoints_.push_back(t);
  }
  path_.reserve(kPathCapacity);
  memory_.reserve(kMemoryCapacity);
  memory_scratch_.reserve(kMemoryCapacity);
  reset();
}

double DdpSystemPlanner::mode_max_speed(DdpMode mode) const {
  switch (mode) {
    case DdpMode::high_speed: return high_.v_max;
    case DdpMode::low_speed: return low_.v_max;
    case DdpMode::recovery: return recovery_.v_max;
    case DdpMode::brake: return 0.0;
  }
  return 0.0;
}

void DdpSystemPlanner::reset() {
  modes_.reset();
  rng_.seed(options_.seed);
  recovery_state_ = {};
  turn_state_ = {};
  recovery_spot_count_ = recovery_spot_next_ = 0;
  last_command_ = {};
  have_stamp_ = false;
  last_stamp_ = 0.0;
  last_mode_ = DdpMode::high_speed;
  memory_.clear();
  path_.clear();
  path_valid_ = false;
}

double DdpSystemPlanner::speed_cap(const ModeSetup& mode, double body_clearance) const {
  const auto& s = config_.slowdown;
  const double f = ramp(body_clearance, s.min_speed_clearance, s.full_speed_clearance);
  const double cap = mode.v_max * (s.min_speed_fraction + (1.0 - s.min_speed_fraction) * f);
  return std::max(cap, std::min(mode.v_max, s.min_speed));
}

DdpSystemPlanner::Start DdpSystemPlanner::predict_start(const Odometry& odom, const DistanceField& field) const {
  // The last command acts until this cycle's command arrives.
  MotionState m{odom.pose.x, odom.pose.y, odom.pose.yaw, odom.linear_velocity, odom.angular_velocity, 0.0};
  config_.latency.predict(m, {last_command_.linear, last_command_.angular}, options_.robot.limits);
  Start s;
  s.x = m.x;
  s.y = m.y;
  s.yaw = m.yaw;
  s.v = m.v;
  s.w = m.w;
  s.body_clearance = pose_clearance(field, {s.x, s.y, s.yaw}).body;
  return s;
}

PoseClearance DdpSystemPlanner::pose_clearance(const DistanceField& field, const Pose2& pose) const {
  const auto& checker = *high_.checker;
  return checker.pose_clearance(field, pose.x, pose.y, pose.yaw, checker.footprint_points());
}

PoseClearance DdpSystemPlanner::move_clearance(const DistanceField& field, const Pose2& pose) const {
  if (move_checker_ == nullptr) return pose_clearance(field, pose);
  return move_checker_->pose_clearance(field, pose.x, pose.y, pose.yaw, move_checker_->footprint_points());
}

// ---------------------------------------------------------------------------------------------
// Local path and obstacle memory

void DdpSystemPlanner::update_local_path(const PlanningRequest& request, Vec2 robot) {
  path_.clear();
  path_valid_ = false;
  if (request.global_path == nullptr || request.global_path->empty()) return;
  const std::vector<Vec2>& gp = *request.global_path;
  for (const Vec2& p : gp)
    if (!finite(p.x) || !finite(p.y)) return;
  // Nearest point of the polyline to the robot: the path may start behind it.
  std::size_t seg = 0;
  Vec2 foot = gp.front();
  double best = distance(robot, foot);
  for (std::size_t i = 0; i + 1 < gp.size(); ++i) {
    const Vec2 q = closest_point_on_segment(robot, gp[i], gp[i + 1]);
    const double d = distance(robot, q);
    if (d < best) {
      best = d;
      seg = i;
      foot = q;
    }
  }
  const double max_length = std::max(v_max_ * engine_.schedule().horizon() * 1.2 + 1.0,
                                     std::max({high_.params.lookahead, low_.params.lookahead, recovery_.params.lookahead,
                                               config_.recovery.path_lookahead}) + 0.5);
  path_.push_back(foot);
  double need = kPathSpacing;  // distance still to walk before the next sample
  Vec2 from = foot;
  for (std::size_t i = seg + 1; i < gp.size() && path_.size() < kPathCapacity; ++i) {
    const Vec2 to = gp[i];
    double len = distance(from, to);
    while (len >= need && path_.size() < kPathCapacity) {
      from = from + (to - from) * (need / len);
      path_.push_back(from);
      len -= need;
      need = kPathSpacing;
      if (static_cast<double>(path_.size() - 1) * kPathSpacing >= max_length) {
        path_valid_ = path_.size() >= 2;
        return;
      }
    }
    need -= len;
    from = to;
  }
  if (path_.size() < kPathCapacity && distance(path_.back(), gp.back()) > 1e-6) path_.push_back(gp.back());
  path_valid_ = path_.size() >= 2;
}

Vec2 DdpSystemPlanner::path_point_at(double arc_length, Vec2 fallback) const {
  if (!path_valid_) return fallback;
  const auto i = static_cast<std::size_t>(std::clamp(arc_length / kPathSpacing, 0.0, static_cast<double>(path_.size() - 1)));
  return path_[i];
}

std::size_t DdpSystemPlanner::path_points_within(double max_arc) const {
  return std::min(path_.size(), static_cast<std::size_t>(max_arc / kPathSpacing) + 2);
}

void DdpSystemPlanner::update_memory(const PlanningRequest& request, const Pose2& pose) {
  const double r2 = config_.recovery.memory_radius * config_.recovery.memory_radius;
  const Pose2 laser = pose.compose(options_.robot.laser_mount);
  // Points the laser sees now come back with this scan; only those behind it must be remembered.
  const double blind_from = config_.recovery.memory_fov_half_angle;
  memory_scratch_.clear();
  for (const Vec2& p : memory_) {
    if ((p - pose.position()).squared_norm() > r2) continue;
    const Vec2 l = laser.inverse_transform(p);
    if (std::abs(std::atan2(l.y, l.x)) < blind_from) continue;
    memory_scratch_.push_back(p);
  }
  memory_.swap(memory_scratch_);
  if (request.obstacle_points == nullptr) return;
  Vec2 last{std::numeric_limits<double>::max(), 0.0};
  for (const Vec2& p : *request.obstacle_points) {
    if (memory_.size() >= kMemoryCapacity) break;
    if (!finite(p.x) || !finite(p.y)) continue;
    if ((p - pose.position()).squared_norm() > r2) continue;
    if ((p - last).squared_norm() < kMemorySpacing * kMemorySpacing) continue;
    memory_.push_back(p);
    last = p;
  }
}

double DdpSystemPlanner::memory_clearance(const Pose2& pose) const {
  double best = std::numeric_limits<double>::max();
  const double reach = options_.robot.footprint.circumscribed_radius() + 1.0;
  // distance_to_rectangle(p, pose, footprint) with the pose's cos and sin taken once, not per point.
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  for (const Vec2& p : memory_) {
    if ((p - pose.position()).squared_norm() > reach * reach) continue;
    best = std::min(best, distance_to_rectangle_local(pose.inverse_transform(p, c, s), options_.robot.footprint));
  }
  return best;
}

bool DdpSystemPlanner::poses_clear(const DistanceField& field, const FootprintCollisionChecker& checker,
                                   const Pose2* poses, int count, double required) const {
  PoseClearance prev = move_clearance(field, poses[0]);
  prev.body = std::min(prev.body, memory_clearance(poses[0]));
  for (int i = 1; i < count; ++i) {
    PoseClearance here = move_clearance(field, poses[i]);
    const double mem = memory_clearance(poses[i]);
    here.body = std::min(here.body, mem);
    // The circle bound would ignore remembered points; fold them into the centre clearance too.
    here.centre = std::min(here.centre, mem + checker.circumscribed_radius());
    const double seg = checker.segment_clearance(prev, here, distance(poses[i - 1].position(), poses[i].position()),
                                                 poses[i].yaw - poses[i - 1].yaw);
    if (seg < required) return false;
    prev = here;
  }
  return true;
}

bool DdpSystemPlanner::rotation_clear(const DistanceField& field, const Start& start, int direction) const {
  constexpr int kPoses = static_cast<int>(kRotationLookahead / kRotationStep) + 1;
  Pose2 poses[kPoses + 1];
  for (int i = 0; i <= kPoses; ++i) poses[i] = {start.x, start.y, start.yaw + direction * kRotationStep * i};
  return poses_clear(field, move_checker(), poses, kPoses + 1, move_required_clearance(field, start));
}

bool DdpSystemPlanner::reverse_clear(const DistanceField& field, const Start& start, double length) const {
  const int count = static_cast<int>(std::ceil(length / kReverseStep)) + 1;
  constexpr int kMax = 64;
  Pose2 poses[kMax];
  const int n = std::min(count, kMax);
  const double c = std::cos(start.yaw), s = std::sin(start.yaw);
  for (int i = 0; i < n; ++i) poses[i] = {start.x - c * kReverseStep * i, start.y - s * kReverseStep * i, start.yaw};
  return poses_clear(field, move_checker(), poses, n, move_required_clearance(field, start));
}

double DdpSystemPlanner::clear_reverse_length(const DistanceField& field, const Start& start) const {
  const double full = config_.recovery.reverse_distance;
  if (reverse_clear(field, start, full)) return full;
  for (int k = static_cast<int>(std::ceil(full / kReverseStep - 1e-9)) - 1; k >= 1; --k)
    if (reverse_clear(field, start, kReverseStep * k)) return kReverseStep * k;
  return 0.0;
}

double DdpSystemPlanner::move_required_clearance(const DistanceField& field, const Start& start) const {
  // The margin, or what the robot has now less the escape tolerance, on the bound the move is checked with.
  if (move_checker_ == nullptr) return recovery_.checker->required_clearance(start.body_clearance);
  const double here = std::min(move_clearance(field, {start.x, start.y, start.yaw}).body, start.memory_clearance);
  return move_checker_->required_clearance(here);
}

double DdpSystemPlanner::perimeter_clearance(const DistanceField& field, const Pose2& pose) const {
  // Dense samples of the rectangle's outline: the checker's body bound subtracts the gap between
  // its footprint points, which at a few centimetres from a cylinder reads as contact for every
  // small move and cannot rank them.
  const RectangleFootprint& rect = options_.robot.footprint;
  const double hl = rect.half_length(), hw = rect.half_width();
  double best = memory_clearance(pose);
  for (int i = 0; i < kEscapePerimeterPoints; ++i) {
    const double u = (i + 0.5) / kEscapePerimeterPoints * 2.0 - 1.0;  // (-1, 1) along each side
    const Vec2 local[4] = {{hl, u * hw}, {-hl, u * hw}, {u * hl, hw}, {u * hl, -hw}};
    for (const Vec2& p : local) best = std::min(best, field.clearance(pose.transform(p)));
  }
  return best;
}

VelocityCommand DdpSystemPlanner::escape_command(const DistanceField& field, const Start& start) const {
  // Pinned within the escape tolerance of obstacles on several sides (the turn and back-up checks
  // ask for 0.6 rad and 0.3 m), the robot used to stay put until the episode timed out.
  const auto& rp = config_.recovery;
  const VelocityCommand moves[4] = {{rp.reverse_speed, 0.0}, {-rp.reverse_speed, 0.0}, {0.0, rp.rotate_speed}, {0.0, -rp.rotate_speed}};
  const double c = std::cos(start.yaw), s = std::sin(start.yaw);
  double best_clearance = kEscapeContact;
  VelocityCommand best{0.0, 0.0};
  for (int m = 0; m < 4; ++m) {
    double worst = std::numeric_limits<double>::max();
    for (int i = 1; i <= kEscapePoses; ++i) {
      const double f = static_cast<double>(i) / kEscapePoses;
      const double d = m < 2 ? (m == 0 ? 1.0 : -1.0) * kEscapeDistance * f : 0.0;
      const double turn = m < 2 ? 0.0 : (m == 2 ? 1.0 : -1.0) * kEscapeAngle * f;
      worst = std::min(worst, perimeter_clearance(field, {start.x + c * d, start.y + s * d, start.yaw + turn}));
    }
    if (worst > best_clearance) {
      best_clearance = worst;
      best = moves[m];
    }
  }
  return best;
}

double DdpSystemPlanner::front_clearance(const DistanceField& field, const Start& start) const {
  const Pose2 pose{start.x, start.y, start.yaw};
  const double hl = options_.robot.footprint.half_length();
  double best = std::numeric_limits<double>::max();
  for (const Vec2& p : recovery_.checker->points()) {
    if (p.x < hl - 1e-9) continue;
    best = std::min(best, field.clearance(pose.transform(p)));
  }
  return best;
}

// ---------------------------------------------------------------------------------------------
// Sampling

int DdpSystemPlanner::sample_budget(const ModeSetup& mode) const {
  int S = std::min(mode.params.samples, batch_.capacity());
  if (config_.compute_budget_ms > 0.0 && sample_time_ms_ > 0.0) {
    const int affordable = static_cast<int>(0.9 * config_.compute_budget_ms / sample_time_ms_);
    S = std::clamp(affordable, std::min(S, kMinBudgetSamples), S);
  }
  return S;
}

double DdpSystemPlanner::top_speed(const ModeSetup& mode, const Start& start) const {
  return std::max(std::min({mode.v_max, speed_cap(mode, start.body_clearance), speed_limit()}), mode.v_min);
}

void DdpSystemPlanner::fill_controls(const ModeSetup& mode, const Start& start, int S) {
  // The dynamic window around the measured velocity, inside the mode's limits and the clearance
  // speed cap.
  SamplingRequest r;
  r.schedule = &engine_.schedule();
  r.v_min = mode.v_min;
  r.v_max = top_speed(mode, start);
  r.w_max = mode.w_max;
  r.v = start.v;
  r.w = start.w;
  r.previous = last_command_;
  r.max_lateral_acceleration = mode.params.max_lateral_acceleration;
  sampling_.sample(r, rng_, batch_, S);
}

void DdpSystemPlanner::measure_paths(const int* samples, const int* ends, int count, const CheckpointReach& reach) {
  // Up to four samples side by side, one per vector lane (project_on_points4 gives each lane the
  // bits of project_on_path); a sample stops at its first checkpoint at or past its end, as
  // before. Every sample still running has measured the same checkpoints, so they share `reach`.
  std::array<bool, 4> running{};
  for (int k = 0; k < count; ++k) {
    DdpPathMeasure& m = path_measure_[static_cast<std::size_t>(samples[k])];
    m.count = 0;
    m.end_arc = 0.0;
    running[static_cast<std::size_t>(k)] = true;
  }
  std::array<Vec2, 4> p{};
  std::array<PathProjection, 4> r{};
  for (std::size_t c = 0; c < checkpoints_.size(); ++c) {
    const int t = checkpoints_[c];
    std::array<int, 4> tt{};
    bool any = false;
    for (int k = 0; k < 4; ++k) {
      const int lane = running[static_cast<std::size_t>(k)] ? k : 0;  // idle lanes repeat lane 0
      tt[static_cast<std::size_t>(k)] = std::min(t, ends[lane] - 1);
      p[static_cast<std::size_t>(k)] = {batch_.x(samples[lane], tt[static_cast<std::size_t>(k)]),
                                        batch_.y(samples[lane], tt[static_cast<std::size_t>(k)])};
      any = any || running[static_cast<std::size_t>(k)];
    }
    if (!any) return;
    project_on_points4(path_.data(), path_points_within(reach[c]), kPathSpacing, p.data(), r.data());
    for (int k = 0; k < count; ++k) {
      if (!running[static_cast<std::size_t>(k)]) continue;
      DdpPathMeasure& m = path_measure_[static_cast<std::size_t>(samples[k])];
      m.distance[static_cast<std::size_t>(m.count++)] = r[static_cast<std::size_t>(k)].distance;
      if (tt[static_cast<std::size_t>(k)] == ends[k] - 1) {
        m.end_arc = r[static_cast<std::size_t>(k)].arc;
        running[static_cast<std::size_t>(k)] = false;
      }
    }
  }
}

void DdpSystemPlanner::score_samples(const ModeSetup& mode, const Start& start, Vec2 goal, int S) {
  const int K = engine_.steps();
  // Path points beyond what a checkpoint can reach (its travel bound plus a margin for the path's
  // offset and curvature) cannot be its nearest: the projection searches only that far.
  const double v_top = top_speed(mode, start);
  CheckpointReach reach{};
  for (std::size_t i = 0; i < checkpoints_.size(); ++i) {
    const StepFidelity& st = engine_.schedule().step(checkpoints_[i]);
    reach[i] = std::max(std::abs(v_top), std::abs(mode.v_min)) * (st.start_time + st.interval) + kPathSearchSlack;
  }
  DdpCriticContext c;
  c.batch = &batch_;
  c.intervals = dt_.data();
  c.horizon = engine_.schedule().horizon();
  c.goal = goal;
  c.previous_command = last_command_;
  c.linear_scale = std::max(mode.v_max, 0.1);
  c.angular_scale = std::max(mode.w_max, 0.1);
  c.nominal_v = sampling_.nominal_v().data();
  c.nominal_w = sampling_.nominal_w().data();
  c.heading_begin = last_quarter_begin_;
  c.path_valid = path_valid_;
  c.path = path_measure_.data();
  c.costs = config_.costs;
  valid_index_.clear();
  valid_end_.clear();
  for (int s = 0; s < S; ++s) {
    // A collision found at or after the hard horizon truncates the sample instead of rejecting it:
    // there the schedule checks few points and takes long steps, a coarse bound that should guide
    // (the steps lost cost as much as touching), not veto; the robot replans long before.
    const int first_invalid = batch_.first_invalid[s];
    if (first_invalid >= 0 && first_invalid < mode.hard_steps) continue;
    const int end = first_invalid < 0 ? K : first_invalid;
    if (travelled_length(batch_, dt_.data(), s, end) < mode.params.min_length) continue;
    valid_index_.push_back(s);
    valid_end_.push_back(end);
  }
  // Path distances four samples at a time, each group before its samples are scored (in order).
  const int valid = static_cast<int>(valid_index_.size());
  for (int k = 0; k < valid; k += 4) {
    const int count = std::min(4, valid - k);
    if (path_valid_) measure_paths(valid_index_.data() + k, valid_end_.data() + k, count, reach);
    if (count == 4) {
      costs_.score4(c, valid_index_.data() + k, valid_end_.data() + k);
      continue;
    }
    for (int i = k; i < k + count; ++i)
      costs_.score(c, valid_index_[static_cast<std::size_t>(i)], valid_end_[static_cast<std::size_t>(i)]);
  }
  // Min-max normalisation over the valid samples (with a floor on the range per term), weighted sum.
  costs_.normalise(valid_index_, mode.params.weights, config_.costs.normalization_floor);
}

void DdpSystemPlanner::fill_rollouts(const Start& start, int S, std::vector<TrajectorySample>& r) {
  const int K = engine_.steps();
  rollouts_filled_ = true;
  r.resize(static_cast<std::size_t>(S));
  for (int s = 0; s < S; ++s) {
    auto& sample = r[static_cast<std::size_t>(s)];
    sample.poses.resize(static_cast<std::size_t>(K) + 1);
    sample.poses[0] = {start.x, start.y, start.yaw};
    for (int t = 0; t < K; ++t) sample.poses[static_cast<std::size_t>(t) + 1] = {batch_.x(s, t), batch_.y(s, t), batch_.yaw(s, t)};
    sample.valid = false;
    sample.cost = 0.0;
  }
  for (int s : valid_index_) {
    r[static_cast<std::size_t>(s)].valid = true;
    r[static_cast<std::size_t>(s)].cost = costs_.total(s);
  }
}

int DdpSystemPlanner::first_safe_row(const ModeSetup& mode, const Start& start) const {
  const int K = engine_.steps();
  for (int row = 0; row < kValidationRows; ++row) {
    const int first_invalid = check_batch_.first_invalid[row];
    if (first_invalid >= 0 && first_invalid < mode.hard_steps) continue;
    if (memory_.empty()) return row;
    // The field knows only the current scan; remembered points cover the laser's blind rear.
    // Checked over the hard horizon only, as the field: a later contact truncates a rollout
    // instead of vetoing it, and in a tight gap nearly every 2 s rollout touches something
    // late (checking all K steps here braked the robot at every narrow gap).
    const double required = std::min(mode.params.margin, start.memory_clearance - config_.escape_tolerance);
    const int end = first_invalid < 0 ? K : first_invalid;
    const int checked = std::min(end, std::max(1, mode.hard_steps));
    bool clear = true;
    for (int t = 0; t < checked && clear; ++t)
      clear = memory_clearance({check_batch_.x(row, t), check_batch_.y(row, t), check_batch_.yaw(row, t)}) >= required;
    if (clear) return row;
  }
  return -1;
}

void DdpSystemPlanner::select_command(const ModeSetup& mode, const Start& start, const DistanceField& field,
                                      SampleOutcome& out, PlanDiagnostics& diagnostics) {
  const int K = engine_.steps();
  // The N best, weighted by exp(-(J - Jmin) / lambda), optionally times the paper's rank factor.
  const int N = select_best_n(costs_.totals().data(), valid_index_.data(), static_cast<int>(valid_index_.size()),
                              config_.selection.best_count, config_.selection.temperature,
                              config_.selection.rank_factor, selection_weight_.data());
  const int best = valid_index_[0];
  const double j_min = costs_.total(best);
  const std::vector<double>& mean_v = sampling_.command_v();
  const std::vector<double>& mean_w = sampling_.command_w();
  double wsum = 0.0, v_avg = 0.0, w_avg = 0.0;
  for (int k = 0; k < N; ++k) {
    const auto s = static_cast<std::size_t>(valid_index_[static_cast<std::size_t>(k)]);
    const double wk = selection_weight_[static_cast<std::size_t>(k)];
    wsum += wk;
    v_avg += wk * mean_v[s];
    w_avg += wk * mean_w[s];
  }
  v_avg /= wsum;
  w_avg /= wsum;
  const double best_v = mean_v[static_cast<std::size_t>(best)];
  const double best_w = mean_w[static_cast<std::size_t>(best)];

  // An average of safe rollouts need not be safe (two ways round an obstacle): re-verify the
  // averaged command, then the best sample's own command, then the best sample itself.
  check_batch_.set_samples(kValidationRows);
  for (int t = 0; t < K; ++t) {
    check_batch_.v_cmd(0, t) = static_cast<float>(v_avg);
    check_batch_.w_cmd(0, t) = static_cast<float>(w_avg);
    check_batch_.v_cmd(1, t) = static_cast<float>(best_v);
    check_batch_.w_cmd(1, t) = static_cast<float>(best_w);
    check_batch_.v_cmd(2, t) = batch_.v_cmd(best, t);
    check_batch_.w_cmd(2, t) = batch_.w_cmd(best, t);
  }
  const RolloutStart rs{start.x, start.y, start.yaw, start.v, start.w, 0.0};
  engine_.propagate(rs, check_batch_);
  engine_.check_collisions(*mode.checker, field, rs, check_batch_);
  const int chosen = first_safe_row(mode, start);
  if (chosen < 0) {
    out.valid = 0;
    return;
  }
  out.found = true;
  if (chosen == 0) out.command = {v_avg, w_avg};
  else if (chosen == 1) out.command = {best_v, best_w};
  else out.command = {batch_.v_cmd(best, 0), batch_.w_cmd(best, 0)};
  out.best_cost = j_min;
  for (int i = 0; i < kDdpCostTerms; ++i) out.best_terms[static_cast<std::size_t>(i)] = costs_.term(best, i);
  diagnostics.chosen.resize(static_cast<std::size_t>(K) + 1);
  diagnostics.chosen[0] = {start.x, start.y, start.yaw};
  for (int t = 0; t < K; ++t)
    diagnostics.chosen[static_cast<std::size_t>(t) + 1] = {check_batch_.x(chosen, t), check_batch_.y(chosen, t),
                                                           check_batch_.yaw(chosen, t)};
}

DdpSystemPlanner::SampleOutcome DdpSystemPlanner::sample_and_select(const ModeSetup& mode, const Start& start, Vec2 goal,
                                                                    const DistanceField& field,
                                                                    PlanDiagnostics& diagnostics) {
  SampleOutcome out;
  const int S = sample_budget(mode);
  const auto t0 = std::chrono::steady_clock::now();
  fill_controls(mode, start, S);
  batch_.set_samples(S);
  const RolloutStart rs{start.x, start.y, start.yaw, start.v, start.w, 0.0};
  engine_.propagate(rs, batch_);
  engine_.check_collisions(*mode.checker, field, rs, batch_);
  out.evaluated = S;
  // Raw cost terms of the collision-free samples that travel far enough, normalised and summed.
  score_samples(mode, start, goal, S);
  out.valid = static_cast<int>(valid_index_.size());
  if (diagnostics.rollouts != nullptr) fill_rollouts(start, S, *diagnostics.rollouts);
  if (!valid_index_.empty()) select_command(mode, start, field, out, diagnostics);
  const double elapsed = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (S > 0) sample_time_ms_ = elapsed / S;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Recovery

void DdpSystemPlanner::begin_recovery(const Pose2& pose, PlanDiagnostics& diagnostics) {
  recovery_state_ = {};
  turn_state_ = {};
  diagnostics.blocked_ahead = note_recovery_start(pose.position());
  // The place the robot failed to pass: just ahead of its front, where it was heading.
  const double ahead = options_.robot.footprint.half_length() + kBlockedAhead;
  diagnostics.blocked_point = pose.position() + Vec2{std::cos(pose.yaw), std::sin(pose.yaw)} * ahead;
}

bool DdpSystemPlanner::note_recovery_start(Vec2 position) {
  const double r = config_.recovery.repeat_radius;
  int near = 0;
  for (int i = 0; i < recovery_spot_count_ && r > 0.0; ++i)
    if (distance(recovery_spots_[static_cast<std::size_t>(i)], position) <= r) ++near;
  const bool repeated = r > 0.0 && near >= config_.recovery.repeat_visits;
  recovery_spots_[static_cast<std::size_t>(recovery_spot_next_)] = position;
  recovery_spot_next_ = (recovery_spot_next_ + 1) % kRecoverySpots;
  recovery_spot_count_ = std::min(recovery_spot_count_ + 1, kRecoverySpots);
  return repeated;
}

bool DdpSystemPlanner::start_reverse(const DistanceField& field, const Start& start, bool allow_short) {
  // The full back-up, or (allow_short, with short_reverse_distance > 0) the longest clear one if at
  // least that long: a robot whose turn keeps flipping with the full back-up blocked otherwise only
  // wiggles (barn:242 under ideal).
  const auto& rp = config_.recovery;
  double length = rp.reverse_distance;
  if (!allow_short || rp.short_reverse_distance <= 0.0) {
    if (!reverse_clear(field, start, length)) return false;
  } else {
    length = clear_reverse_length(field, start);
    if (length <= 0.0 || length < rp.short_reverse_distance - 1e-9) return false;
  }
  RecoveryState& rs = recovery_state_;
  rs.reverse_length = length;
  rs.reversing = true;
  rs.reverse_time = 0.0;
  rs.reverse_start = {start.x, start.y};
  return true;
}

bool DdpSystemPlanner::rotate_toward(double heading_error, const DistanceField& field, const Start& start, double dt) {
  RecoveryState& rs = recovery_state_;
  if (rs.direction == 0) {
    rs.direction = heading_error >= 0.0 ? 1 : -1;
    rs.best_error = std::abs(heading_error);
    rs.rotate_time = 0.0;
  }
  // Turning that stops closing the heading error (blocked, or the path moved) tries the other
  // way; progress restarts the clock, so a half turn is never cut short.
  if (std::abs(heading_error) < rs.best_error - kRotationProgress) {
    rs.best_error = std::abs(heading_error);
    rs.rotate_time = 0.0;
    rs.flips = 0;
  }
  rs.rotate_time += dt;
  if (rs.rotate_time >= config_.recovery.rotate_flip_time) {
    rs.direction = -rs.direction;
    rs.rotate_time = 0.0;
    rs.best_error = std::abs(heading_error);
    ++rs.flips;
  }
  if (!rotation_clear(field, start, rs.direction)) {
    if (!rotation_clear(field, start, -rs.direction)) return false;
    rs.direction = -rs.direction;
    rs.rotate_time = 0.0;
    rs.best_error = std::abs(heading_error);
    ++rs.flips;
  }
  return true;
}

bool DdpSystemPlanner::turn_in_place(const Start& start, Vec2 goal, const DistanceField& field, double dt,
                                     VelocityCommand& command) {
  const DdpTurnParameters& tp = config_.turn;
  const auto& rp = config_.recovery;
  TurnState& ts = turn_state_;
  if (tp.heading_error <= 0.0) return false;
  const Vec2 target = path_point_at(rp.path_lookahead, goal);
  const double error = wrap_angle(std::atan2(target.y - start.y, target.x - start.x) - start.yaw);
  const double abs_error = std::abs(error);
  if (abs_error < rp.aligned_heading) ts.armed = true;
  if (!ts.active) {
    if (!ts.armed || abs_error <= tp.heading_error || std::abs(start.v) > tp.max_speed) return false;
    ts = {true, true, error >= 0.0 ? 1 : -1, 0.0};
  } else if (abs_error < rp.aligned_heading || ts.elapsed >= tp.max_time) {
    ts.active = false;
    ts.armed = abs_error < rp.aligned_heading;  // a turn that timed out waits for the robot to align
    return false;
  }
  // The sense follows the error's sign, except near pi, where that sign flips back and forth and the
  // sense chosen holds; when it is blocked the other one is tried, and with both blocked the sampled
  // modes (and recovery's back-up) take over.
  if (abs_error < std::numbers::pi - kTurnSenseHold) ts.direction = error >= 0.0 ? 1 : -1;
  if (!rotation_clear(field, start, ts.direction)) {
    ts.direction = -ts.direction;
    if (!rotation_clear(field, start, ts.direction)) {
      ts.active = ts.armed = false;
      return false;
    }
  }
  ts.elapsed += dt;
  command = {0.0, ts.direction * rp.rotate_speed};
  return true;
}

VelocityCommand DdpSystemPlanner::run_recovery(const Start& start, Vec2 goal, const DistanceField& field, double dt,
                                               PlanDiagnostics& diagnostics) {
  RecoveryState& rs = recovery_state_;
  const auto& rp = config_.recovery;
  rs.elapsed += dt;

  if (rs.reversing) {
    rs.reverse_time += dt;
    const double travelled = distance(rs.reverse_start, {start.x, start.y});
    // A full back-up checks the full length ahead each cycle (as always); a short one the rest of its length.
    const double check = rs.reverse_length >= rp.reverse_distance ? rp.reverse_distance
                                                                  : std::max(rs.reverse_length - travelled, kReverseStep);
    const bool done = rs.reverse_time >= rp.reverse_time || travelled >= rs.reverse_length ||
                      !reverse_clear(field, start, check);
    if (!done) return {-rp.reverse_speed, 0.0};
    rs.reversing = false;
    rs.rotate_time = 0.0;
  }

  const Vec2 target = path_point_at(rp.path_lookahead, goal);
  const double heading_error = wrap_angle(std::atan2(target.y - start.y, target.x - start.x) - start.yaw);
  const bool blocked = front_clearance(field, start) < rp.front_blocked_distance;
  if (blocked && start_reverse(field, start)) return {-rp.reverse_speed, 0.0};

  if (std::abs(heading_error) > rp.aligned_heading) {
    // Turning both ways without closing the error (each way blocked after a few degrees, so the
    // sense keeps flipping): room to turn must be made by backing up first.
    if (rs.flips >= kMaxRotationFlips && start_reverse(field, start, true)) {
      rs.flips = 0;
      rs.direction = 0;
      return {-rp.reverse_speed, 0.0};
    }
    if (rotate_toward(heading_error, field, start, dt)) return {0.0, rs.direction * rp.rotate_speed};
    if (start_reverse(field, start)) return {-rp.reverse_speed, 0.0};
  } else {
    rs.direction = 0;
    rs.rotate_time = 0.0;
  }

  const SampleOutcome o = sample_and_select(recovery_, start, goal, field, diagnostics);
  record(o, diagnostics);
  if (o.found) {
    if (++rs.successes >= rp.success_cycles) modes_.force(DdpMode::low_speed);
    return o.command;
  }
  rs.successes = 0;
  if (start_reverse(field, start)) return {-rp.reverse_speed, 0.0};
  if (rs.flips >= kMaxRotationFlips && start_reverse(field, start, true)) {
    rs.flips = 0;
    rs.direction = 0;
    return {-rp.reverse_speed, 0.0};
  }
  if (rotate_toward(heading_error, field, start, dt)) return {0.0, rs.direction * rp.rotate_speed};
  diagnostics.fallback = true;
  return escape_command(field, start);
}

// ---------------------------------------------------------------------------------------------

void DdpSystemPlanner::record(const SampleOutcome& o, PlanDiagnostics& diagnostics) const {
  diagnostics.samples_evaluated += o.evaluated;
  diagnostics.samples_valid = o.valid;
  if (!o.found) return;
  diagnostics.best_cost = o.best_cost;
  diagnostics.best_cost_terms.clear();
  for (int i = 0; i < kDdpCostTerms; ++i)
    diagnostics.best_cost_terms.emplace_back(ddp_cost_term_name(static_cast<DdpCostTerm>(i)), o.best_terms[i]);
}

void DdpSystemPlanner::fill_chosen_constant(const Start& start, VelocityCommand command,
                                            PlanDiagnostics& diagnostics) const {
  // Predicted motion of a fixed command over the horizon (brake, rotate, back up).
  MotionState s;
  s.x = start.x;
  s.y = start.y;
  s.yaw = start.yaw;
  s.v = start.v;
  s.w = start.w;
  const int K = engine_.steps();
  diagnostics.chosen.resize(static_cast<std::size_t>(K) + 1);
  diagnostics.chosen[0] = s.pose();
  for (int t = 0; t < K; ++t) {
    model_.step(s, {command.linear, command.angular}, dt_[static_cast<std::size_t>(t)], true);
    diagnostics.chosen[static_cast<std::size_t>(t) + 1] = s.pose();
  }
}

VelocityCommand DdpSystemPlanner::finish(VelocityCommand c, PlanDiagnostics& diagnostics, bool fallback) {
  const VelocityLimits& lim = options_.robot.limits;
  if (!finite(c.linear) || !finite(c.angular)) {
    c = {0.0, 0.0};
    fallback = true;
  }
  const double v_cap = std::min(v_max_, speed_limit());  // the runtime speed limit binds both ways
  c.linear = std::clamp(c.linear, std::max(lim.min_linear_velocity, -v_cap), v_cap);
  c.angular = std::clamp(c.angular, -lim.max_angular_velocity, lim.max_angular_velocity);
  diagnostics.fallback = diagnostics.fallback || fallback;
  diagnostics.mode = plan_mode(modes_.mode());
  if (diagnostics.rollouts != nullptr && !rollouts_filled_) diagnostics.rollouts->clear();
  last_command_ = c;
  last_mode_ = modes_.mode();
  return c;
}

VelocityCommand DdpSystemPlanner::plan(const PlanningRequest& request, PlanDiagnostics& diagnostics) {
  diagnostics.samples_evaluated = 0;
  diagnostics.samples_valid = 0;
  diagnostics.best_cost = 0.0;
  diagnostics.best_cost_terms.clear();
  diagnostics.fallback = false;
  diagnostics.blocked_ahead = false;
  diagnostics.missing_input = nullptr;
  diagnostics.chosen.clear();
  // The rollouts are resized (not cleared) when a sampling pass fills them, so their pose buffers
  // are reused; finish() empties them after a cycle that sampled nothing.
  rollouts_filled_ = false;

  if (request.odometry == nullptr || request.distance_field == nullptr) {
    const VelocityCommand stop = finish({0.0, 0.0}, diagnostics, true);
    diagnostics.mode = PlanMode::missing_input;
    diagnostics.missing_input = request.odometry == nullptr ? "odometry" : "distance field";
    return stop;
  }
  const Odometry& odom = *request.odometry;
  if (!finite(odom.pose.x) || !finite(odom.pose.y) || !finite(odom.pose.yaw) || !finite(odom.linear_velocity) ||
      !finite(odom.angular_velocity)) {
    const VelocityCommand stop = finish({0.0, 0.0}, diagnostics, true);
    diagnostics.mode = PlanMode::bad_odometry;
    return stop;
  }

  double dt = finite(request.time_step) && request.time_step > 0.0 ? request.time_step : 0.05;
  if (have_stamp_ && finite(odom.stamp) && odom.stamp > last_stamp_) dt = std::min(odom.stamp - last_stamp_, 1.0);
  if (finite(odom.stamp)) {
    last_stamp_ = odom.stamp;
    have_stamp_ = true;
  }

  const DistanceField& field = *request.distance_field;
  Start start = predict_start(odom, field);
  update_memory(request, odom.pose);
  start.memory_clearance = memory_clearance({start.x, start.y, start.yaw});
  update_local_path(request, {start.x, start.y});

  Vec2 local_goal = request.local_goal;
  if (!finite(local_goal.x) || !finite(local_goal.y)) local_goal = request.global_goal;
  if (!finite(local_goal.x) || !finite(local_goal.y)) return finish({0.0, 0.0}, diagnostics, true);

  const DdpMode mode = modes_.update(start.v, dt, last_command_.linear);
  if (mode == DdpMode::recovery && last_mode_ != DdpMode::recovery) begin_recovery(odom.pose, diagnostics);
  return plan_in_mode(mode, start, local_goal, field, dt, diagnostics);
}

VelocityCommand DdpSystemPlanner::plan_in_mode(DdpMode mode, const Start& start, Vec2 local_goal,
                                               const DistanceField& field, double dt, PlanDiagnostics& diagnostics) {
  auto goal_for = [&](const ModeSetup& m) {
    return m.params.lookahead > 0.0 ? path_point_at(m.params.lookahead, local_goal) : local_goal;
  };

  if (mode == DdpMode::high_speed || mode == DdpMode::low_speed) {
    VelocityCommand turn;
    if (turn_in_place(start, local_goal, field, dt, turn)) {
      modes_.force(mode);  // the mode's speed timers restart: a robot turning in place is not stuck
      fill_chosen_constant(start, turn, diagnostics);
      return finish(turn, diagnostics, false);
    }
  }

  switch (mode) {
    case DdpMode::high_speed: {
      const SampleOutcome o = sample_and_select(high_, start, goal_for(high_), field, diagnostics);
      record(o, diagnostics);
      if (o.found) return finish(o.command, diagnostics, false);
      modes_.force(DdpMode::low_speed);
      [[fallthrough]];
    }
    case DdpMode::low_speed: {
      const SampleOutcome o = sample_and_select(low_, start, goal_for(low_), field, diagnostics);
      record(o, diagnostics);
      if (o.found) return finish(o.command, diagnostics, false);
      modes_.force(DdpMode::brake);
      fill_chosen_constant(start, {0.0, 0.0}, diagnostics);
      return finish({0.0, 0.0}, diagnostics, true);
    }
    case DdpMode::brake:
      fill_chosen_constant(start, {0.0, 0.0}, diagnostics);
      return finish({0.0, 0.0}, diagnostics, false);
    case DdpMode::recovery: {
      const VelocityCommand c = run_recovery(start, goal_for(recovery_), field, dt, diagnostics);
      if (diagnostics.chosen.empty()) fill_chosen_constant(start, c, diagnostics);
      return finish(c, diagnostics, false);
    }
  }
  return finish({0.0, 0.0}, diagnostics, true);
}

std::unique_ptr<Planner> make_ddp_system_planner(const ConfigStore& config, const PlannerOptions& options) {
  const ConfigNode yaml = config.get("ddp");
  auto planner = std::make_unique<DdpSystemPlanner>(DdpSystemConfig::from_config(yaml), options);
  // Read after construction: the schedule section is consumed by FidelitySchedule::from_config.
  yaml.reject_unused_keys();
  return planner;
}


}  // namespace ddpnav
