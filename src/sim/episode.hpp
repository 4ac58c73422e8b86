// One navigation episode under the BARN harness's rules: the plant and laser run at their own
// rates, the controller is called at 20 Hz, and the outcome is scored exactly as run.py does.
// Simulated time never depends on how long the controller takes.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "msgs/messages.hpp"
#include "sim/world.hpp"

namespace ddpnav {

enum class EpisodeStatus { success, collision, timeout };
std::string to_string(EpisodeStatus status);

struct EpisodeResult {
  EpisodeStatus status = EpisodeStatus::timeout;
  double time = 0.0;          // AT: from 0.1 m of motion to the end (s); the whole run if it never moved
  double sim_time = 0.0;      // total simulated time (s)
  double optimal_time = 0.0;  // OT (s)
  double score = 0.0;         // success * OT / clip(AT, 2 OT, 8 OT)
  int cycles = 0;             // controller calls
  double plan_ms_median = 0.0;  // wall-clock per controller call (informational only)
  double plan_ms_max = 0.0;
  // The same from the calling thread's CPU clock: what the controller itself used, much less
  // inflated than wall time when other processes share the cores (informational only).
  double plan_cpu_ms_median = 0.0;
  double distance_travelled = 0.0;  // m
  Pose2 final_pose;
  std::vector<Pose2> trajectory;           // base pose at every control cycle
  std::vector<VelocityCommand> commands;   // command issued at every control cycle (after the
                                           // non-finite rule below)
  double clock_start = -1.0;   // sim time at which the robot had moved motion_threshold (s); -1 never
  int collision_cylinder = -1; // index into World::cylinders of the cylinder hit
  int invalid_commands = 0;    // controller outputs with a NaN or inf, replaced by a stop
  int scans = 0;               // laser scans taken
  /// Smallest gap between the collision body and any cylinder at the control cycles (m; 0 after a
  /// collision; +inf if nothing came within 1 m). Informational, like the harness's clearance.
  double min_clearance = std::numeric_limits<double>::infinity();
};

/// Harness score of one episode.
double harness_score(bool success, double time, double optimal_time);

}  // namespace ddpnav

#include <functional>

#include "config/config.hpp"
#include "sim/simulation_config.hpp"

namespace ddpnav {

/// Simulation rates, harness rules, plant and laser parameters (plant.yaml, lidar.yaml); the sim
/// module defines PlantConfig and LidarConfig in its own headers and owns their defaults.
struct SimulationConfig;

/// Called after every control cycle (for traces); may be empty.
using CycleObserver = std::function<void(int cycle, double sim_time, const Odometry& odom, const VelocityCommand& command)>;
/// Called at every control cycle just before the controller, with the plant's true pose: for a
/// harness that must judge the truth while the controller sees only odometry (ros/ddpnav_sim_node
/// publishes it as ground truth). May be empty.
using TruthObserver = std::function<void(double sim_time, const Pose2& true_pose)>;

/// Runs one episode. Same world, controller behaviour, config and seed: the same result, bit for bit.
///
/// The loop, per physics step (1 / physics_rate): a laser scan when one is due (lidar.rate), a
/// controller call when one is due (control_rate) with the latest scan and odometry (the plant's
/// own estimate, odom frame = world frame at the start, plus the plant config's white noise), then
/// one step of the plant the config's profile names (make_plant) and its collision test (the
/// fast plant: the body rectangle; the ODE plant: any robot-obstacle contact). A command acts after plant.command_latency_cycles
/// control periods. A command with a NaN or inf component is replaced by a stop (counted in
/// invalid_commands); the episode goes on. Calls controller.reset(world.goal) first.
/// Ends: collision at once; success or timeout when run.py would see them: at polls every
/// poll_period from the clock start (success: centre within goal_tolerance; timeout: clock >=
/// timeout, which wins over success at the same poll as in run.py). A robot that never moves
/// times out after `timeout` of simulated time (run.py would wait forever).
/// Throws WorldError if the body collides at the start, std::invalid_argument for a bad config.
EpisodeResult run_episode(const World& world, Controller& controller, const SimulationConfig& config,
                          std::uint64_t seed, const CycleObserver& observer = {},
                          const TruthObserver& truth_observer = {});

}  // namespace ddpnav
