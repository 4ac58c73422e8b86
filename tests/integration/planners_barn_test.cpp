// End-to-end: every planner drives the simulated Jackal through real BARN worlds, and every command
// it ever sends is finite and within the robot's limits. One test per planner so ctest runs them in
// parallel.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "bench/episode_job.hpp"
#include "model/robot_spec.hpp"
#include "navigation/navigator.hpp"
#include "planning/planner_registry.hpp"
#include "sim/episode.hpp"
#include "sim/simulation_config.hpp"
#include "sim/world.hpp"
#include "../barn_data.hpp"

namespace ddpnav {
namespace {

struct CheckedEpisode {
  EpisodeResult result;
  int out_of_limit_commands = 0;
  int non_finite_commands = 0;
};

/// Runs one episode with the shipped configuration, checking the command of every cycle.
CheckedEpisode run_checked(const std::string& planner, const std::string& world_spec, double max_speed) {
  const ConfigStore config(std::string(DDPNAV_SOURCE_DIR) + "/config");
  const World world = load_world(world_spec, test::barn_data_dir());
  const RobotSpec robot = RobotSpec::from_config(config.get("robot"));
  EpisodeJob job{world_spec, planner, max_speed, 1, 0};
  PlannerOptions options;
  options.max_speed = max_speed;
  options.seed = episode_seed(job);
  options.robot = robot;
  const ConfigNode navigation_yaml = config.get("navigation");
  Navigator navigator(make_planner(planner, config, options), robot, NavigatorConfig::from_config(navigation_yaml),
                      navigation_yaml, max_speed);
  CheckedEpisode checked;
  const double tolerance = 1e-9;
  const auto observer = [&](int, double, const Odometry&, const VelocityCommand& command) {
    if (!std::isfinite(command.linear) || !std::isfinite(command.angular)) {
      ++checked.non_finite_commands;
      return;
    }
    if (command.linear > max_speed + tolerance || command.linear < robot.limits.min_linear_velocity - tolerance ||
        std::abs(command.angular) > robot.limits.max_angular_velocity + tolerance)
      ++checked.out_of_limit_commands;
  };
  checked.result = run_episode(world, navigator, SimulationConfig::from_config(config), options.seed, observer);
  return checked;
}

class PlannerInBarn : public ::testing::TestWithParam<std::string> {};

TEST_P(PlannerInBarn, ReachesTheGoalOfWorldZeroAtOneMetrePerSecond) {
  DDPNAV_REQUIRE_BARN();
  const CheckedEpisode e = run_checked(GetParam(), "barn:0", 1.0);
  EXPECT_EQ(e.result.status, EpisodeStatus::success) << GetParam() << " ended with " << to_string(e.result.status);
  EXPECT_GT(e.result.score, 0.125);
  EXPECT_EQ(e.non_finite_commands, 0);
  EXPECT_EQ(e.out_of_limit_commands, 0);
}

TEST_P(PlannerInBarn, SucceedsInMostOfTenWorldsWithValidCommandsEveryCycle) {
  DDPNAV_REQUIRE_BARN();
  // Ten worlds spread over the dataset's index range (which loosely orders difficulty).
  const std::vector<int> worlds = {0, 24, 50, 77, 101, 125, 150, 176, 200, 226};
  int successes = 0;
  std::string outcomes;
  for (int index : worlds) {
    const CheckedEpisode e = run_checked(GetParam(), "barn:" + std::to_string(index), 1.0);
    successes += e.result.status == EpisodeStatus::success;
    outcomes += " " + std::to_string(index) + ":" + to_string(e.result.status);
    EXPECT_EQ(e.non_finite_commands, 0) << "world " << index;
    EXPECT_EQ(e.out_of_limit_commands, 0) << "world " << index;
    EXPECT_EQ(e.result.invalid_commands, 0) << "world " << index;
  }
  EXPECT_GE(successes, 6) << GetParam() << ":" << outcomes;
  RecordProperty("successes", successes);
  std::printf("%s: %d/10 successes:%s\n", GetParam().c_str(), successes, outcomes.c_str());
}

INSTANTIATE_TEST_SUITE_P(AllPlanners, PlannerInBarn,
                         ::testing::Values("dwa", "dwa-ddp", "mppi", "mppi-ddp", "log-mppi", "log-mppi-ddp", "ddp"),
                         [](const auto& info) {
                           std::string name = info.param;
                           for (char& c : name)
                             if (c == '-') c = '_';
                           return name;
                         });

}  // namespace
}  // namespace ddpnav
