// One episode as a unit of work: world x planner x speed x seed (x trial), run through the full
// robot loop (simulated sensors -> navigator -> planner -> plant) and reported as one JSON object.
// `ddpnav run` runs one job; `ddpnav bench` runs many.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "sim/episode.hpp"
#include "sim/world.hpp"

namespace ddpnav {

struct EpisodeJob {
  std::string world;       // world spec: file path, barn:N, gen:SEED
  std::string planner;     // a name from planner_names()
  double max_speed = 1.0;  // m/s
  std::uint64_t seed = 1;
  int trial = 0;
  /// The key that identifies the job in a sweep (world|planner|speed|trial|seed).
  std::string key() const;
};

/// Optional outputs beyond the JSON summary.
struct EpisodeArtifacts {
  std::string render_path;        // when non-empty, draw the episode here (.png / .svg)
  bool render_failures_only = false;       // draw only when the episode did not succeed
  std::vector<int> render_rollout_cycles;  // cycles whose rollouts to draw
  std::string trace_path;         // when non-empty, one JSON line per control cycle
  EpisodeResult result;           // filled: the full result with trajectory
  World world;                    // filled: the world that was run
};

/// The per-episode seed actually used by the simulator and the planner for a job: derived from
/// (seed, trial) so that trials differ while a job's result depends only on its key.
std::uint64_t episode_seed(const EpisodeJob& job);

/// Reads every configuration file of the store the way an episode does (robot, navigation with its
/// perception sections, plant and lidar, and every planner's file, not only those that will run),
/// so a bad value or an unknown key fails before any work starts. Throws ConfigError.
void validate_configuration(const ConfigStore& config);

/// Throws std::invalid_argument unless 0 < max_speed <= robot.yaml's limits.max_linear_velocity.
void check_max_speed(double max_speed, const ConfigStore& config);

/// Runs a job. Throws WorldError/ConfigError/std::invalid_argument for bad input (the CLI maps these to
/// exit status 2). The JSON has: world, planner, max_speed, seed, trial, status, time, optimal_time,
/// score, cycles, plan_ms_median, plan_ms_max, distance.
nlohmann::json run_episode_job(const EpisodeJob& job, const ConfigStore& config, const std::string& barn_dir,
                               EpisodeArtifacts* artifacts = nullptr);

}  // namespace ddpnav
