#include "sim/episode.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include <time.h>

#include "sim/cylinder_index.hpp"
#include "sim/lidar.hpp"
#include "sim/plant.hpp"
#include "sim/simulation_config.hpp"
#include "sim/random.hpp"

namespace ddpnav {

std::string to_string(EpisodeStatus status) {
  switch (status) {
    case EpisodeStatus::success: return "success";
    case EpisodeStatus::collision: return "collision";
    case EpisodeStatus::timeout: return "timeout";
  }
  return "unknown";
}

double harness_score(bool success, double time, double optimal_time) {
  if (!success || !(optimal_time > 0.0) || !std::isfinite(time)) return 0.0;
  return optimal_time / std::clamp(time, 2.0 * optimal_time, 8.0 * optimal_time);
}

namespace {

/// This thread's CPU time (ms): the controller's own compute, whatever else shares the cores.
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

/// Median (the mean of the two middle values for an even count); reorders v.
double median_of(std::vector<double>& v) {
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  double median = v[mid];
  if (v.size() % 2 == 0) median = 0.5 * (median + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid)));
  return median;
}

/// Step index of the k-th event of a periodic process at `rate` on the physics clock: the first
/// physics step at or after k / rate. Integer steps keep the schedule free of accumulated error.
std::int64_t event_step(std::int64_t k, double rate, double physics_rate) {
  return static_cast<std::int64_t>(std::ceil(static_cast<double>(k) * physics_rate / rate - 1e-9));
}

/// A world whose start already touches a cylinder would end in a collision before the controller
/// ever ran: it is the world's fault, so it is reported as such (WorldError), with the cylinder.
void check_start_clear(const World& world, const CylinderIndex& index, const CollisionBody& body) {
  int hit = -1;
  if (!body.intersects(index, world.start, &hit)) return;
  std::ostringstream s;
  const Circle& c = world.cylinders[static_cast<std::size_t>(hit)];
  s << world.name << ": the robot body at the start (" << world.start.x << ", " << world.start.y << ", yaw "
    << world.start.yaw << ") touches cylinder " << hit << " at (" << c.center.x << ", " << c.center.y << ")";
  throw WorldError(s.str());
}

/// What the controller is told at time t: the robot's own estimate (it may drift from the true
/// pose), plus white sensor noise. The draws come in a fixed order, so a seed fixes the noise.
Odometry noisy_odometry(const PlantModel& plant, const PlantConfig& pc, double t, RandomStream& noise) {
  Odometry odom = plant.odometry();
  odom.stamp = t;
  if (pc.odom_position_noise > 0.0) {
    odom.pose.x += pc.odom_position_noise * noise.gaussian();
    odom.pose.y += pc.odom_position_noise * noise.gaussian();
  }
  if (pc.odom_yaw_noise > 0.0) odom.pose.yaw = wrap_angle(odom.pose.yaw + pc.odom_yaw_noise * noise.gaussian());
  if (pc.odom_linear_velocity_noise > 0.0) odom.linear_velocity += pc.odom_linear_velocity_noise * noise.gaussian();
  if (pc.odom_angular_velocity_noise > 0.0) odom.angular_velocity += pc.odom_angular_velocity_noise * noise.gaussian();
  return odom;
}

/// One episode on the physics clock: every physics step may bring a lidar scan and a control
/// cycle (each at its own rate), then the plant steps and the episode is judged (collision,
/// success, timeout). The state lives here so that each of those steps is a function of its own.
class EpisodeRun {
 public:
  EpisodeRun(const World& world, Controller& controller, const SimulationConfig& config, std::uint64_t seed,
             const CylinderIndex& index, const CollisionBody& body, const CycleObserver& observer,
             const TruthObserver& truth_observer)
      : world_(world), controller_(controller), config_(config), index_(index), body_(body), observer_(observer),
        truth_observer_(truth_observer), dt_(1.0 / config.physics_rate), plant_(make_plant(config, world, seed)),
        lidar_(config.lidar), laser_noise_(seed, 2), odom_noise_(seed, 3),
        timeout_steps_(static_cast<std::int64_t>(std::ceil(config.timeout * config.physics_rate - 1e-9))),
        poll_steps_(config.poll_period * config.physics_rate) {
    plant_->reset(world.start);
    lidar_.prepare(scan_);
    const std::size_t max_cycles = static_cast<std::size_t>(2.0 * config.timeout * config.control_rate) + 4;
    result_.optimal_time = world.optimal_time;
    result_.trajectory.reserve(max_cycles);
    result_.commands.reserve(max_cycles);
    plan_ms_.reserve(max_cycles);
    plan_cpu_ms_.reserve(max_cycles);
    pipeline_.resize(static_cast<std::size_t>(config.plant.command_latency_cycles) + 1);
    controller.reset(world.goal);
  }

  EpisodeResult run() {
    std::int64_t scan_k = 0, control_k = 0;
    std::int64_t next_scan = 0, next_control = 0;
    for (std::int64_t n = 0;; ++n) {
      const double t = static_cast<double>(n) * dt_;
      if (n == next_scan) {
        const bool noisy = config_.lidar.range_noise_stddev > 0.0;
        lidar_.scan(index_, plant_->state().pose, t, noisy ? &laser_noise_ : nullptr, scan_);
        ++result_.scans;
        next_scan = event_step(++scan_k, config_.lidar.rate, config_.physics_rate);
      }
      if (n == next_control) {
        control_cycle(t);
        next_control = event_step(++control_k, config_.control_rate, config_.physics_rate);
      }
      if (step_and_judge(n)) break;
    }
    summarize();
    return std::move(result_);
  }

 private:
  /// The controller's cycle at time t: its command (timed, a non-finite one replaced by a stop
  /// and counted) goes into the latency pipeline, and the plant gets the oldest one.
  void control_cycle(double t) {
    const PlantState& s = plant_->state();
    const Odometry odom = noisy_odometry(*plant_, config_.plant, t, odom_noise_);
    if (truth_observer_) truth_observer_(t, s.pose);
    const double cpu0 = thread_cpu_ms();
    const auto t0 = std::chrono::steady_clock::now();
    VelocityCommand command = controller_.compute_command(scan_, odom);
    const auto t1 = std::chrono::steady_clock::now();
    plan_cpu_ms_.push_back(thread_cpu_ms() - cpu0);
    plan_ms_.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    if (!std::isfinite(command.linear) || !std::isfinite(command.angular)) {
      command = {};
      ++result_.invalid_commands;
    }
    result_.min_clearance = std::min(result_.min_clearance, body_.clearance(index_, s.pose, 1.0));
    result_.trajectory.push_back(s.pose);
    result_.commands.push_back(command);
    pipeline_[pipeline_head_] = command;
    pipeline_head_ = (pipeline_head_ + 1) % pipeline_.size();
    plant_->set_target(pipeline_[pipeline_head_]);  // the oldest entry: `latency` cycles old
    if (observer_) observer_(result_.cycles, t, odom, command);
    ++result_.cycles;
  }

  /// Physics step n; true when the episode is over (a collision ends it at once).
  bool step_and_judge(std::int64_t n) {
    const Vec2 before = plant_->state().pose.position();
    plant_->step(dt_);
    const std::int64_t now = n + 1;
    const Pose2& pose = plant_->state().pose;
    result_.distance_travelled += distance(before, pose.position());
    int hit = -1;
    if (plant_->collided(index_, body_, &hit)) {
      result_.status = EpisodeStatus::collision;
      result_.collision_cylinder = hit;
      result_.min_clearance = 0.0;
      result_.sim_time = static_cast<double>(now) * dt_;
      return true;
    }
    return judge(now, pose);
  }

  /// The harness's clock starts when the robot first moves motion_threshold from the start (a
  /// robot that never moves times out on the sim clock); from then on success and timeout are
  /// judged every poll_period, as the BARN harness's run.py samples them, not every physics step.
  bool judge(std::int64_t now, const Pose2& pose) {
    if (start_step_ < 0 && distance(pose.position(), world_.start.position()) > config_.motion_threshold) {
      start_step_ = now;
      next_poll_ = now;
    }
    if (start_step_ < 0) {
      if (now < timeout_steps_) return false;
      result_.status = EpisodeStatus::timeout;
      result_.sim_time = static_cast<double>(now) * dt_;
      return true;
    }
    if (now < next_poll_) return false;
    bool done = false;
    const double elapsed = static_cast<double>(now - start_step_) * dt_;
    if (elapsed >= config_.timeout - 1e-9) {
      result_.status = EpisodeStatus::timeout;
      done = true;
    } else if (distance(pose.position(), world_.goal) <= config_.goal_tolerance) {
      result_.status = EpisodeStatus::success;
      done = true;
    }
    if (done) result_.sim_time = static_cast<double>(now) * dt_;
    ++poll_k_;
    next_poll_ = poll_steps_ > 0.0 ? start_step_ + static_cast<std::int64_t>(std::ceil(poll_k_ * poll_steps_ - 1e-9)) : now + 1;
    return done;
  }

  /// The result's totals: harness time (from the clock start), score and planning-time statistics.
  void summarize() {
    result_.final_pose = plant_->state().pose;
    result_.clock_start = start_step_ >= 0 ? static_cast<double>(start_step_) * dt_ : -1.0;
    result_.time = start_step_ >= 0 ? result_.sim_time - result_.clock_start : result_.sim_time;
    result_.score = harness_score(result_.status == EpisodeStatus::success, result_.time, result_.optimal_time);
    if (!plan_ms_.empty()) {
      result_.plan_ms_max = *std::max_element(plan_ms_.begin(), plan_ms_.end());
      result_.plan_ms_median = median_of(plan_ms_);
      result_.plan_cpu_ms_median = median_of(plan_cpu_ms_);
    }
  }

  const World& world_;
  Controller& controller_;
  const SimulationConfig& config_;
  const CylinderIndex& index_;
  const CollisionBody& body_;
  const CycleObserver& observer_;
  const TruthObserver& truth_observer_;
  const double dt_;
  const std::unique_ptr<PlantModel> plant_;
  const Lidar lidar_;
  LaserScan scan_;
  RandomStream laser_noise_, odom_noise_;
  EpisodeResult result_;
  std::vector<double> plan_ms_, plan_cpu_ms_;
  // Commands in flight: slot k holds what the controller said command_latency_cycles cycles ago.
  std::vector<VelocityCommand> pipeline_;
  std::size_t pipeline_head_ = 0;
  const std::int64_t timeout_steps_;  // physics steps until a robot that never moved times out
  const double poll_steps_;           // physics steps between the harness's polls
  std::int64_t start_step_ = -1;      // physics step the robot first moved (-1: not yet)
  std::int64_t poll_k_ = 0, next_poll_ = -1;
};

}  // namespace

EpisodeResult run_episode(const World& world, Controller& controller, const SimulationConfig& config,
                          std::uint64_t seed, const CycleObserver& observer,
                          const TruthObserver& truth_observer) {
  config.validate();
  check_world(world);
  const CylinderIndex index(world.cylinders);
  const CollisionBody collision_body = config.body_geometry.body();
  check_start_clear(world, index, collision_body);
  return EpisodeRun(world, controller, config, seed, index, collision_body, observer, truth_observer).run();
}

}  // namespace ddpnav
