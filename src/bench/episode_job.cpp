#include "bench/episode_job.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "bench/config_hash.hpp"
#include "model/robot_spec.hpp"
#include "navigation/navigator.hpp"
#include "planning/planner_registry.hpp"
#include "render/renderer.hpp"
#include "sim/random.hpp"
#include "sim/simulation_config.hpp"

namespace ddpnav {
namespace {

// episode_seed's start value for fnv1a64: the standard basis with its last digit lost. Every
// recorded result depends on it, so it stays.
constexpr std::uint64_t kEpisodeSeedBasis = 1469598103934665603ull;

std::string speed_text(double v) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(2) << v;
  return s.str();
}

nlohmann::json pose_json(const Pose2& p) { return {p.x, p.y, p.yaw}; }

}  // namespace

std::string EpisodeJob::key() const {
  return world + "|" + planner + "|" + speed_text(max_speed) + "|" + std::to_string(trial) + "|" + std::to_string(seed);
}

std::uint64_t episode_seed(const EpisodeJob& job) {
  // The world and trial enter the seed so that trials differ and worlds do not share noise, while a
  // job's result depends on its key alone (never on --jobs, sharding or order).
  const std::uint64_t world_trial =
      fnv1a64(job.world, kEpisodeSeedBasis) + 0x632be59bd9b4e019ull * (static_cast<std::uint64_t>(job.trial) + 1);
  return splitmix64_mix(job.seed ^ splitmix64_mix(world_trial));
}

void check_max_speed(double max_speed, const ConfigStore& config) {
  const RobotSpec robot = RobotSpec::from_config(config.get("robot"));
  if (!std::isfinite(max_speed) || max_speed <= 0.0 || max_speed > robot.limits.max_linear_velocity) {
    std::ostringstream s;
    s << "max speed " << max_speed << " m/s outside the allowed range (0, " << robot.limits.max_linear_velocity
      << "] (robot.yaml limits.max_linear_velocity)";
    throw std::invalid_argument(s.str());
  }
}

void validate_configuration(const ConfigStore& config) {
  const ConfigNode robot_yaml = config.get("robot");
  const RobotSpec robot = RobotSpec::from_config(robot_yaml);
  PlannerOptions options;
  options.max_speed = robot.limits.max_linear_velocity;
  options.robot = robot;
  // Every planner's file, whichever will run: `--planners dwa --set ddp.x=nan` is an error too.
  // The factories reject their own unknown keys.
  for (const auto& name : planner_names()) make_planner(name, config, options);
  const ConfigNode navigation_yaml = config.get("navigation");
  // The navigator reads its perception sections from navigation.yaml, so build one.
  const Navigator navigator(make_planner(planner_names().front(), config, options), robot,
                            NavigatorConfig::from_config(navigation_yaml), navigation_yaml, options.max_speed);
  SimulationConfig::from_config(config);
  robot_yaml.reject_unused_keys();
  navigation_yaml.reject_unused_keys();
  config.get("plant").reject_unused_keys();
  config.get("lidar").reject_unused_keys();
}

namespace {

// One line of `--trace`: what the controller saw and decided in a control cycle.
nlohmann::json cycle_trace_json(int cycle, double sim_time, const Odometry& odom, const VelocityCommand& command,
                                const CycleTrace& c) {
  nlohmann::json terms = nlohmann::json::object();
  for (const auto& [term, value] : c.diagnostics.best_cost_terms) terms[term] = value;
  return {
      {"cycle", cycle},
      {"time", sim_time},
      {"pose", pose_json(odom.pose)},
      {"velocity", {odom.linear_velocity, odom.angular_velocity}},
      {"mode", to_string(c.diagnostics.mode)},
      {"command", {command.linear, command.angular}},
      {"local_goal", {c.local_goal.x, c.local_goal.y}},
      {"global_path_found", c.global_path_found},
      {"replan", to_string(c.replan_reason)},
      {"keep_outs", c.keep_outs},
      {"backing_up", c.backing_up},
      {"samples", c.diagnostics.samples_evaluated},
      {"valid_samples", c.diagnostics.samples_valid},
      {"best_cost", c.diagnostics.best_cost},
      {"best_cost_terms", terms},
      {"fallback", c.diagnostics.fallback},
      {"scan_valid", c.scan.valid},
      {"scan_dropped", c.scan.dropped_nan + c.scan.dropped_negative + c.scan.dropped_below_min},
  };
}

RolloutSnapshot rollout_snapshot(int cycle, const Odometry& odom, const CycleTrace& c) {
  RolloutSnapshot snapshot;
  snapshot.cycle = cycle;
  snapshot.pose = odom.pose;
  if (c.diagnostics.rollouts) snapshot.samples = *c.diagnostics.rollouts;
  snapshot.chosen = c.diagnostics.chosen;
  snapshot.local_goal = c.local_goal;
  return snapshot;
}

// The observer that writes the trace and keeps the rollouts of the cycles to draw; empty when
// neither is asked for, so an episode without artifacts pays nothing per cycle.
CycleObserver artifact_observer(const Navigator& navigator, const EpisodeArtifacts* artifacts, std::ofstream& trace,
                                RenderOptions& render_options) {
  const bool want_rollouts = artifacts && !artifacts->render_path.empty() && !artifacts->render_rollout_cycles.empty();
  if (!trace.is_open() && !want_rollouts) return {};
  return [&navigator, artifacts, &trace, &render_options, want_rollouts](int cycle, double sim_time,
                                                                         const Odometry& odom,
                                                                         const VelocityCommand& command) {
    const CycleTrace& c = navigator.last_cycle();
    if (trace.is_open()) trace << cycle_trace_json(cycle, sim_time, odom, command, c).dump() << '\n';
    const auto& wanted = artifacts->render_rollout_cycles;
    if (want_rollouts && std::find(wanted.begin(), wanted.end(), cycle) != wanted.end())
      render_options.rollouts.push_back(rollout_snapshot(cycle, odom, c));
  };
}

nlohmann::json episode_json(const EpisodeJob& job, const SimulationConfig& simulation, const EpisodeResult& result) {
  return {
      {"world", job.world},
      {"planner", job.planner},
      {"plant", simulation.plant_profile},
      {"max_speed", job.max_speed},
      {"seed", job.seed},
      {"trial", job.trial},
      {"status", to_string(result.status)},
      {"time", result.time},
      {"optimal_time", result.optimal_time},
      {"score", result.score},
      {"cycles", result.cycles},
      {"plan_ms_median", result.plan_ms_median},
      {"plan_ms_max", result.plan_ms_max},
      {"plan_cpu_ms_median", result.plan_cpu_ms_median},
      {"distance", result.distance_travelled},
      {"min_clearance", result.min_clearance},
      {"invalid_commands", result.invalid_commands},
      {"final_pose", pose_json(result.final_pose)},
  };
}

}  // namespace

nlohmann::json run_episode_job(const EpisodeJob& job, const ConfigStore& config, const std::string& barn_dir,
                               EpisodeArtifacts* artifacts) {
  World world = load_world(job.world, barn_dir);
  const RobotSpec robot = RobotSpec::from_config(config.get("robot"));
  check_max_speed(job.max_speed, config);
  const std::uint64_t seed = episode_seed(job);

  PlannerOptions options;
  options.max_speed = job.max_speed;
  options.seed = seed;
  options.robot = robot;
  const ConfigNode navigation_yaml = config.get("navigation");
  Navigator navigator(make_planner(job.planner, config, options), robot, NavigatorConfig::from_config(navigation_yaml),
                      navigation_yaml, job.max_speed);
  const SimulationConfig simulation = SimulationConfig::from_config(config);

  std::ofstream trace;
  if (artifacts && !artifacts->trace_path.empty()) {
    trace.open(artifacts->trace_path);
    if (!trace) throw std::invalid_argument(artifacts->trace_path + ": cannot open trace file for writing");
  }
  RenderOptions render_options = harness_render_options(simulation);
  navigator.capture_rollouts(artifacts && !artifacts->render_path.empty() && !artifacts->render_rollout_cycles.empty());
  const CycleObserver observer = artifact_observer(navigator, artifacts, trace, render_options);

  EpisodeResult result = run_episode(world, navigator, simulation, seed, observer);
  nlohmann::json out = episode_json(job, simulation, result);
  out["backups"] = navigator.last_cycle().backups;  // the navigator's back-up recoveries (navigation.yaml `recovery`)

  if (artifacts) {
    if (!artifacts->render_path.empty() &&
        !(artifacts->render_failures_only && result.status == EpisodeStatus::success)) {
      std::ostringstream title;
      title << job.planner << " @ " << speed_text(job.max_speed) << " m/s, " << world.name << ", seed " << job.seed;
      render_options.title = title.str();
      render_options.global_path = navigator.global_path();
      render_episode(world, result, render_options, artifacts->render_path);
    }
    artifacts->result = std::move(result);
    artifacts->world = std::move(world);
  }
  return out;
}

}  // namespace ddpnav
