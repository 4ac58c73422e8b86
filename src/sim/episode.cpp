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

/// Step index of the k-th event of a periodic process at `rate` on the physics clock: the first
/// physics step at or after k / rate. Integer steps keep the schedule free of accumulated error.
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

std::int64_t event_step(std::int64_t k, double rate, double physics_rate) {
  return static_cast<std::int64_t>(std::ceil(static_cast<double>(k) * physics_rate / rate - 1e-9));
}

}  // namespace

EpisodeResult run_episode(const World& world, Controller& controller, const SimulationConfig& config,
                          std::uint64_t seed, const CycleObserver& observer,
                          const TruthObserver& truth_observer) {
  config.validate();
  check_world(world);
  const CylinderIndex index(world.cylinders);
  const CollisionBody collision_body = config.body_geometry.body();
  int hit = -1;
  if (collision_body.intersects(index, world.start, &hit)) {
    std::ostringstream s;
    const Circle& c = world.cylinders[static_cast<std::size_t>(hit)];
    s << world.name << ": the robot body at the start (" << world.start.x << ", " << world.start.y << ", yaw "
      << world.start.yaw << ") touches cylinder " << hit << " at (" << c.center.x << ", " << c.center.y << ")";
    throw WorldError(s.str());
  }

  const double dt = 1.0 / config.physics_rate;
  const PlantConfig& pc = config.plant;
  const std::unique_ptr<PlantModel> body = make_plant(config, world, seed);
  PlantModel& plant = *body;
  plant.reset(world.start);
  const Lidar lidar(config.lidar);
  LaserScan scan;
  lidar.prepare(scan);
  RandomStream laser_noise(seed, 2), odom_noise(seed, 3);

  const std::int64_t timeout_steps = static_cast<std::int64_t>(std::ceil(config.timeout * config.physics_rate - 1e-9));
  const std::size_t max_cycles = static_cast<std::size_t>(2.0 * config.timeout * config.control_rate) + 4;
  EpisodeResult result;
  result.optimal_time = world.optimal_time;
  result.trajectory.reserve(max_cycles);
  result.commands.reserve(max_cycles);
  std::vector<double> plan_ms, plan_cpu_ms;
  plan_ms.reserve(max_cycles);
  plan_cpu_ms.reserve(max_cycles);
  // Commands in flight: slot k holds what the controller said latency cycles ago.
  const int latency = pc.command_latency_cycles;
  std::vector<VelocityCommand> pipeline(static_cast<std::size_t>(latency) + 1);
  std::size_t pipeline_head = 0;

  controller.reset(world.goal);

  std::int64_t scan_k = 0, control_k = 0;
  std::int64_t next_scan = 0, next_control = 0;
  std::int64_t start_step = -1, poll_k = 0, next_poll = -1;
  const double poll_steps = config.poll_period * config.physics_rate;
  const Vec2 start = world.start.position();
  bool done = false;
  for (std::int64_t n = 0; !done; ++n) {
    const double t = static_cast<double>(n) * dt;
    if (n == next_scan) {
      const bool noisy = config.lidar.range_noise_stddev > 0.0;
      lidar.scan(index, plant.state().pose, t, noisy ? &laser_noise : nullptr, scan);
      ++result.scans;
      next_scan = event_step(++scan_k, config.lidar.rate, config.physics_rate);
    }
    if (n == next_control) {
      const PlantState& s = plant.state();
      // The robot's own estimate (it may drift from the true pose), plus white sensor noise.
      Odometry odom = plant.odometry();
      odom.stamp = t;
      if (pc.odom_position_noise > 0.0) {
        odom.pose.x += pc.odom_position_noise * odom_noise.gaussian();
        odom.pose.y += pc.odom_position_noise * odom_noise.gaussian();
      }
      if (pc.odom_yaw_noise > 0.0) odom.pose.yaw = wrap_angle(odom.pose.yaw + pc.odom_yaw_noise * odom_noise.gaussian());
      if (pc.odom_linear_velocity_noise > 0.0) odom.linear_velocity += pc.odom_linear_velocity_noise * odom_noise.gaussian();
      if (pc.odom_angular_velocity_noise > 0.0)
        odom.angular_velocity += pc.odom_angular_velocity_noise * odom_noise.gaussian();

      if (truth_observer) truth_observer(t, s.pose);
      const double cpu0 = thread_cpu_ms();
      const auto t0 = std::chrono::steady_clock::now();
      VelocityCommand command = controller.compute_command(scan, odom);
      const auto t1 = std::chrono::steady_clock::now();
      plan_cpu_ms.push_back(thread_cpu_ms() - cpu0);
      plan_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      if (!std::isfinite(command.linear) || !std::isfinite(command.angular)) {
        command = {};
        ++result.invalid_commands;
      }
      result.min_clearance = std::min(result.min_clearance, collision_body.clearance(index, s.pose, 1.0));
      result.trajectory.push_back(s.pose);
      result.commands.push_back(command);
      pipeline[pipeline_head] = command;
      pipeline_head = (pipeline_head + 1) % pipeline.size();
      plant.set_target(pipeline[pipeline_head]);  // the oldest entry: `latency` cycles old
      if (observer) observer(result.cycles, t, odom, command);
      ++result.cycles;
      next_control = event_step(++control_k, config.control_rate, config.physics_rate);
    }

    const Vec2 before = plant.state().pose.position();
    plant.step(dt);
    const std::int64_t now = n + 1;
    const Pose2& pose = plant.state().pose;
    result.distance_travelled += distance(before, pose.position());

    if (plant.collided(index, collision_body, &hit)) {
      result.status = EpisodeStatus::collision;
      result.collision_cylinder = hit;
      result.min_clearance = 0.0;
      result.sim_time = static_cast<double>(now) * dt;
      done = true;
      break;
    }
    if (start_step < 0 && distance(pose.position(), start) > config.motion_threshold) {
      start_step = now;
      next_poll = now;
    }
    if (start_step < 0) {
      if (now >= timeout_steps) {
        result.status = EpisodeStatus::timeout;
        result.sim_time = static_cast<double>(now) * dt;
        done = true;
      }
      continue;
    }
    if (now >= next_poll) {
      const double elapsed = static_cast<double>(now - start_step) * dt;
      if (elapsed >= config.timeout - 1e-9) {
        result.status = EpisodeStatus::timeout;
        done = true;
      } else if (distance(pose.position(), world.goal) <= config.goal_tolerance) {
        result.status = EpisodeStatus::success;
        done = true;
      }
      if (done) result.sim_time = static_cast<double>(now) * dt;
      ++poll_k;
      next_poll = poll_steps > 0.0 ? start_step + static_cast<std::int64_t>(std::ceil(poll_k * poll_steps - 1e-9)) : now + 1;
    }
  }

  result.final_pose = plant.state().pose;
  result.clock_start = start_step >= 0 ? static_cast<double>(start_step) * dt : -1.0;
  result.time = start_step >= 0 ? result.sim_time - result.clock_start : result.sim_time;
  result.score = harness_score(result.status == EpisodeStatus::success, result.time, result.optimal_time);
  if (!plan_ms.empty()) {
    result.plan_ms_max = *std::max_element(plan_ms.begin(), plan_ms.end());
    result.plan_ms_median = median_of(plan_ms);
    result.plan_cpu_ms_median = median_of(plan_cpu_ms);
  }
  return result;
}

}  // namespace ddpnav
