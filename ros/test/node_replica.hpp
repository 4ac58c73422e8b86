// The two ROS nodes of world_match.test without a master or transport: the simulator node's
// conversions (odometry shifted to the start, yaw through a quaternion, stamps on ROS time from
// time_origin, the scan's geometry in float32, the laser mount through TF) feeding the controller
// node's ControllerCore, in one process. An episode run through it sees what ddpnav_node sees, bit
// for bit, so the graph test can demand exact equality; `ddpnav run` sees the same world in the
// world frame with double-precision inputs, and a planner may carry those last-bit differences
// on to a visibly different (equally valid) episode.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/episode_job.hpp"
#include "controller_core.hpp"
#include "parameters.hpp"

namespace ddpnav::ros1 {

/// The world_match episode (job: world, seed, trial) through ControllerCore with the nodes'
/// conversions. `node` holds the controller node's parameters as it read them (planner, max_speed,
/// seed, overrides); `simulation_overrides` are the simulator node's FILE.KEY=VALUE overrides (its
/// ~plant as plant.profile=NAME); `time_origin` is its ~time_origin. Returns status, cycles, time,
/// distance and final pose (x, y, yaw), as ddpnav_sim_node's ~result.
nlohmann::json run_through_nodes(const EpisodeJob& job, const NodeParameters& node,
                                 const std::vector<std::string>& simulation_overrides, const std::string& barn_dir,
                                 double time_origin = 1.0);

}  // namespace ddpnav::ros1
