#include "planning/sampling_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ddpnav {
namespace {

// The stuck escape (collision.stuck_escape_time): our choices. The window grows from at least one
// control period. The depth rule reads at most this many scan points (a 720-beam scan within reach
// of a 1 s window has a few hundred).
constexpr double kMinStuckEscapeStep = 0.05;  // s
constexpr std::size_t kEscapePointCapacity = 2048;

double finite_or_zero(double v) { return std::isfinite(v) ? v : 0.0; }

int schedule_points(const ConfigNode& section, const RobotSpec& robot) {
  return section.get_int_or("footprint_points", robot.footprint_points, 0, 256);
}

FidelitySchedule schedule_from(const ConfigNode& yaml, const std::string& variant, const RobotSpec& robot) {
  const ConfigNode section = yaml.child("schedule").child(variant);
  return FidelitySchedule::from_config(section, schedule_points(section, robot));
}

int checker_points(const ConfigNode& yaml, const std::string& variant, const RobotSpec& robot) {
  return std::max(4, schedule_points(yaml.child("schedule").child(variant), robot));
}

}  // namespace

const ParamTable<PlannerLimits>& planner_limit_params() {
  using L = PlannerLimits;
  static const ParamTable<L> table = {
      {"min_linear_velocity", &L::min_linear_velocity, -10.0, 0.0},
      {"max_angular_velocity", &L::max_angular_velocity, 0.01, 20.0},
  };
  return table;
}

PlannerLimits PlannerLimits::make(const RobotSpec& robot, double max_speed, const ConfigNode& section) {
  const VelocityLimits& r = robot.limits;
  if (!std::isfinite(max_speed) || max_speed <= 0.0)
    throw std::invalid_argument("planner max_speed must be finite and > 0, got " + std::to_string(max_speed));
  PlannerLimits l = read_params(section, planner_limit_params());
  l.max_linear_velocity = std::min(max_speed, r.max_linear_velocity);
  l.min_linear_velocity = std::max(l.min_linear_velocity, r.min_linear_velocity);
  l.max_angular_velocity = std::min(l.max_angular_velocity, r.max_angular_velocity);
  l.max_linear_acceleration = r.max_linear_acceleration;
  l.max_angular_acceleration = r.max_angular_acceleration;
  return l;
}

VelocityLimits PlannerLimits::velocity_limits() const {
  VelocityLimits v;
  v.max_linear_velocity = max_linear_velocity;
  v.min_linear_velocity = min_linear_velocity;
  v.max_angular_velocity = max_angular_velocity;
  v.max_linear_acceleration = max_linear_acceleration;
  v.max_angular_acceleration = max_angular_acceleration;
  return v;
}

VelocityCommand PlannerLimits::clamp(VelocityCommand u) const {
  return {std::clamp(finite_or_zero(u.linear), min_linear_velocity, max_linear_velocity),
          std::clamp(finite_or_zero(u.angular), -max_angular_velocity, max_angular_velocity)};
}

bool rollout_start_from(const Odometry& odometry, RolloutStart& start) {
  const Pose2& p = odometry.pose;
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.yaw)) return false;
  start.x = p.x;
  start.y = p.y;
  start.yaw = p.yaw;
  start.v = finite_or_zero(odometry.linear_velocity);
  start.w = finite_or_zero(odometry.angular_velocity);
  start.steering = 0.0;
  return true;
}

SamplingPlanner::SamplingPlanner(std::string name, const ConfigNode& yaml, const std::string& variant,
                                 const PlannerOptions& options, CollisionSource source,
                                 const std::vector<std::string>& allowed_critics, int capacity,
                                 std::unique_ptr<SamplingDistribution> distribution)
    : name_(std::move(name)),
      options_(options),
      limits_(PlannerLimits::make(options.robot, options.max_speed, yaml.child("limits"))),
      model_(limits_.velocity_limits()),
      engine_(model_, schedule_from(yaml, variant, options.robot)),
      checker_(options.robot.footprint, checker_points(yaml, variant, options.robot),
               CollisionCheckConfig::from_config(yaml.child("collision"))),
      source_(source),
      costs_(make_critics(yaml.child("critics"), allowed_critics)),
      distribution_(std::move(distribution)),
      rng_(options.seed),
      path_(yaml.child("path").get_int("max_points", 8, 100000), yaml.child("path").get_double("spacing", 0.01, 1.0)),
      latency_(ActuationLatency::from_config(yaml.child("latency"))),
      model_schedule_(ModelScheduleConfig::from_config(yaml)),
      identifier_(model_schedule_) {
  if (yaml.child("collision").has("hard_horizon")) {
    hard_horizon_ = yaml.child("collision").get_double("hard_horizon", 0.0, 60.0);
    braking_deceleration_ = yaml.child("collision").get_double("braking_deceleration", 0.1, 100.0);
  }
  if (source_ == CollisionSource::costmap) {
    costmap_point_threshold_ = static_cast<std::uint8_t>(yaml.child("collision").get_int("point_cost_threshold", 1, 254));
    costmap_escape_time_ = yaml.child("collision").get_double("escape_time", 0.0, 10.0);
    if (yaml.child("collision").has("stuck_escape_time")) {
      stuck_escape_time_ = yaml.child("collision").get_double("stuck_escape_time", 0.0, 10.0);
      if (stuck_escape_time_ > 0.0 && stuck_escape_time_ < costmap_escape_time_)
        throw ConfigError(yaml.file() + ": key '" + yaml.child("collision").qualified("stuck_escape_time") +
                          "' must be 0 (off) or at least escape_time (" + std::to_string(costmap_escape_time_) + " s)");
      escape_depth_.tolerance = yaml.child("collision").get_double("stuck_escape_tolerance", 0.0, 0.1);
      escape_depth_.footprint = options_.robot.footprint;
      escape_points_.reserve(kEscapePointCapacity);
    }
  }
  escape_time_now_ = costmap_escape_time_;
  built_limits_ = limits_;
  max_diagnostic_rollouts_ = yaml.child("diagnostics").get_int("max_rollouts", 0, 100000);
  dynamics_ = identifier_.estimate();
  if (distribution_ == nullptr) throw std::invalid_argument(name_ + ": a sampling planner needs a sampling distribution");
  batch_.allocate(capacity, engine_.steps());
  distribution_->allocate(capacity, engine_.steps());
  costs_.allocate(capacity);
  context_.batch = &batch_;
  context_.schedule = &engine_.schedule();
  context_.path = &path_;
  context_.max_linear_velocity = limits_.max_linear_velocity;
  context_.max_angular_velocity = limits_.max_angular_velocity;
}

void SamplingPlanner::reset() {
  previous_command_ = {};
  escape_time_now_ = costmap_escape_time_;
  use_escape_depth_ = false;
  identifier_.reset();
  rng_.seed(options_.seed);
}

SamplingRequest SamplingPlanner::sampling_request() const {
  SamplingRequest r;
  r.schedule = &schedule();
  r.v_min = limits_.min_linear_velocity;
  r.v_max = limits_.max_linear_velocity;
  r.w_max = limits_.max_angular_velocity;
  r.v = start_.v;
  r.w = start_.w;
  r.previous = previous_command_;
  return r;
}

int SamplingPlanner::draw_controls(const SamplingRequest& request, int capacity) {
  return distribution_->sample(request, rng_, batch_, capacity);
}

void SamplingPlanner::predict_over_delay(double period) {
  const ActuatorDynamics* rich = model_schedule_.rich ? &dynamics_ : nullptr;
  if (!(period > 0.0) || !std::isfinite(period) || latency_.delay <= period + 1e-9) {
    latency_.predict(start_, {previous_command_.linear, previous_command_.angular}, model_.limits(), rich);
    return;
  }
  // A delay of m periods: over the next periods the base still executes the commands sent m, ...,
  // 1 cycles ago (oldest first), not only the last one.
  const int older = std::min(static_cast<int>(std::ceil(latency_.delay / period - 1e-9)) - 1, ActuatorIdentifier::kHistory - 1);
  ActuationLatency chunk = latency_;
  chunk.delay = latency_.delay - older * period;
  for (int age = older; age >= 0; --age) {
    chunk.predict(start_, {identifier_.command_linear(age), identifier_.command_angular(age)}, model_.limits(), rich);
    chunk.delay = period;
  }
}

void SamplingPlanner::update_dynamics(const Odometry& odometry, double period) {
  identifier_.observe(odometry.linear_velocity, odometry.angular_velocity, previous_command_.linear,
                      previous_command_.angular, period);
  dynamics_ = identifier_.estimate();
  latency_.delay = dynamics_.delay;
  latency_.velocity_time_constant = dynamics_.velocity_time_constant;
  model_.set_rich_dynamics(dynamics_, model_schedule_.rich ? model_schedule_.rich_horizon : 0.0);
}

bool SamplingPlanner::begin_cycle(const PlanningRequest& request, PlanDiagnostics& diagnostics) {
  diagnostics.mode = PlanMode::normal;
  diagnostics.missing_input = nullptr;
  diagnostics.fallback = false;
  diagnostics.samples_evaluated = 0;
  diagnostics.samples_valid = 0;
  diagnostics.best_cost = 0.0;
  diagnostics.chosen.clear();
  // A missing input is a stop reported in diagnostics, never an exception (as in the DDP system).
  const char* missing = request.odometry == nullptr ? "odometry"
                        : source_ == CollisionSource::distance_field && request.distance_field == nullptr ? "distance field"
                        : source_ == CollisionSource::costmap && request.costmap == nullptr ? "costmap"
                                                                                               : nullptr;
  if (missing != nullptr) {
    diagnostics.mode = PlanMode::missing_input;
    diagnostics.missing_input = missing;
    return false;
  }
  // The runtime speed limit narrows this cycle's box: samples and the command stay inside it.
  limits_.max_linear_velocity = std::min(built_limits_.max_linear_velocity, speed_limit());
  limits_.min_linear_velocity = std::max(built_limits_.min_linear_velocity, -speed_limit());
  if (!rollout_start_from(*request.odometry, start_)) {
    diagnostics.mode = PlanMode::bad_odometry;
    return false;
  }
  update_dynamics(*request.odometry, request.time_step);
  predict_over_delay(request.time_step);
  const bool goal_ok = std::isfinite(request.local_goal.x) && std::isfinite(request.local_goal.y);
  if (!goal_ok) {
    diagnostics.mode = PlanMode::bad_goal;
    return false;
  }
  context_.start = start_;
  context_.local_goal = request.local_goal;
  context_.global_goal = request.global_goal;
  context_.costmap = request.costmap;
  context_.previous_command = previous_command_;
  path_.update(request.global_path, {start_.x, start_.y}, limits_.max_linear_velocity * schedule().horizon() + 1.0);
  return true;
}

void SamplingPlanner::evaluate(const PlanningRequest& request, int samples) {
  batch_.set_samples(samples);
  engine_.propagate(start_, batch_);
  if (source_ == CollisionSource::costmap) prepare_escape_depth(request);
  if (source_ == CollisionSource::distance_field)
    collision_stats_ = engine_.check_collisions(checker_, *request.distance_field, start_, batch_);
  else
    collision_stats_ = check_costmap(request, batch_);
  // Late collisions first: a sample truncated after the hard horizon is one the robot can drive,
  // so it must keep the stuck-escape window from growing.
  admit_late_collisions();
  if (source_ == CollisionSource::costmap) adapt_escape_time();
  after_collision_check();
  costs_.evaluate(context_);
}

int SamplingPlanner::best_sample() const {
  const auto& total = costs_.total();
  int best = -1;
  float best_cost = std::numeric_limits<float>::infinity();
  for (int s = 0; s < batch_.samples(); ++s) {
    if (total[s] < best_cost) {
      best_cost = total[s];
      best = s;
    }
  }
  return best;
}

void SamplingPlanner::poses_of(const RolloutBatch& b, int s, const RolloutStart& start, std::vector<Pose2>& out) {
  out.resize(static_cast<std::size_t>(b.steps()) + 1);
  out[0] = {start.x, start.y, start.yaw};
  for (int t = 0; t < b.steps(); ++t) out[static_cast<std::size_t>(t) + 1] = {b.x(s, t), b.y(s, t), wrap_angle(b.yaw(s, t))};
}

void SamplingPlanner::fill_diagnostics(int best, PlanDiagnostics& d) const {
  d.samples_evaluated = batch_.samples();
  d.samples_valid = batch_.valid_count();
  if (best >= 0) {
    d.best_cost = costs_.total()[best];
    costs_.terms_of(best, d.best_cost_terms);
  } else {
    // No chosen sample: zero the terms rather than leave last cycle's (names keep their storage).
    d.best_cost = 0.0;
    for (auto& term : d.best_cost_terms) term.second = 0.0;
  }
  if (d.rollouts == nullptr) return;
  const int n = batch_.samples();
  const int count = std::min(n, max_diagnostic_rollouts_);
  d.rollouts->resize(static_cast<std::size_t>(count));
  if (count == 0) return;
  // An even spread over the batch; the chosen sample takes the first slot.
  const double stride = static_cast<double>(n) / count;
  for (int i = 0; i < count; ++i) {
    int s = static_cast<int>(i * stride);
    if (i == 0 && best >= 0) s = best;
    TrajectorySample& r = (*d.rollouts)[static_cast<std::size_t>(i)];
    poses_of(batch_, s, start_, r.poses);
    r.valid = batch_.valid(s);
    // Invalid samples carry the sum of their (finite) terms, so a trace stays finite.
    double sum = 0.0;
    for (int i = 0; i < costs_.size(); ++i) sum += costs_.term(i, s);
    r.cost = r.valid ? costs_.total()[s] : sum;
  }
}

void SamplingPlanner::freeze_after(int s, int f) {
  // Scored as stopping at its last clear state, so a short free run earns little progress.
  RolloutBatch& b = batch_;
  float min_clear = std::numeric_limits<float>::max();
  for (int t = 0; t < f; ++t) min_clear = std::min(min_clear, b.clearance(s, t));
  for (int t = f; t < b.steps(); ++t) {
    b.x(s, t) = b.x(s, f - 1);
    b.y(s, t) = b.y(s, f - 1);
    b.yaw(s, t) = b.yaw(s, f - 1);
    b.cos_yaw(s, t) = b.cos_yaw(s, f - 1);
    b.sin_yaw(s, t) = b.sin_yaw(s, f - 1);
    b.v(s, t) = 0.0f;
    b.w(s, t) = 0.0f;
    b.clearance(s, t) = b.clearance(s, f - 1);
  }
  b.min_clearance[s] = min_clear;
  b.first_invalid[s] = -1;
  ++b.valid_count_;
}

void SamplingPlanner::admit_late_collisions() {
  if (hard_horizon_ <= 0.0) return;
  RolloutBatch& b = batch_;
  for (int s = 0; s < b.samples(); ++s) {
    const int f = b.first_invalid[s];
    if (f <= 0) continue;
    const double v = std::abs(b.v(s, f - 1));
    if (schedule().step(f - 1).end_time() >= hard_horizon_ + v / braking_deceleration_) freeze_after(s, f);
  }
}

CollisionStatistics SamplingPlanner::check_costmap(const PlanningRequest& request, RolloutBatch& batch) const {
  return engine_.check_costmap(*request.costmap, checker_, costmap_point_threshold_, start_, batch, escape_time_now_,
                               use_escape_depth_ ? &escape_depth_ : nullptr);
}

void SamplingPlanner::prepare_escape_depth(const PlanningRequest& request) {
  // Called before the pass while stuck: the points a state of the window can reach (the body's
  // circumscribed radius beyond the farthest the window can drive), in scan order up to the
  // reserved room (a scan's ~720 beams never give that many this close).
  use_escape_depth_ = stuck_escape_time_ > 0.0 && escape_time_now_ > costmap_escape_time_ &&
                      request.obstacle_points != nullptr;
  if (!use_escape_depth_) return;
  const double reach = escape_depth_.footprint.circumscribed_radius() +
                       std::max(limits_.max_linear_velocity, 0.0) * escape_time_now_ + 0.05;
  escape_points_.clear();
  for (const Vec2& p : *request.obstacle_points) {
    if (escape_points_.size() >= kEscapePointCapacity) break;
    const double dx = p.x - start_.x, dy = p.y - start_.y;
    if (dx * dx + dy * dy <= reach * reach) escape_points_.push_back(p);
  }
  escape_depth_.points = escape_points_.data();
  escape_depth_.count = static_cast<int>(escape_points_.size());
  escape_depth_.start_clearance = escape_depth_.clearance(start_.x, start_.y, std::cos(start_.yaw), std::sin(start_.yaw));
}

void SamplingPlanner::adapt_escape_time() {
  // A robot whose body already touches colliding cells (the plant lagged it closer than the model
  // said) and from where no sample clears them within escape_time stops there for ever: every
  // sample is rejected, so the planner only ever sends a stop. A longer window alone let averaged
  // commands swing a corner or creep into the obstacle (tried: 2 of 3 such stops became
  // collisions); with the depth rule a forgiven state may come at most stuck_escape_tolerance
  // closer than the start.
  if (stuck_escape_time_ <= 0.0) return;
  if (collision_stats_.start_clearance > 0.0)
    escape_time_now_ = costmap_escape_time_;
  else if (batch_.valid_count() == 0)
    escape_time_now_ = std::min(stuck_escape_time_, std::max(2.0 * escape_time_now_, kMinStuckEscapeStep));
}

VelocityCommand SamplingPlanner::stop(PlanDiagnostics& diagnostics) {
  diagnostics.fallback = true;
  diagnostics.chosen.clear();
  diagnostics.best_cost = 0.0;
  for (auto& term : diagnostics.best_cost_terms) term.second = 0.0;
  return finish(VelocityCommand{0.0, 0.0});
}

VelocityCommand SamplingPlanner::finish(VelocityCommand command) {
  previous_command_ = limits_.clamp(command);
  return previous_command_;
}

}  // namespace ddpnav
