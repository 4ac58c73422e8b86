// End-to-end tests of the standalone DDP system ("ddp") in the simulator: escaping a dead end
// through its recovery mode, and BARN world 0 at the paper's speed settings.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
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

struct DdpEpisode {
  EpisodeResult result;
  std::set<std::string> modes;  // planner modes seen over the episode
  int bad_commands = 0;         // non-finite or outside the robot's limits
  int max_keep_outs = 0;        // most keep-out zones the navigator's stuck handling set at once
};

DdpEpisode run_ddp(const World& world, double max_speed, std::uint64_t seed = 1) {
  const ConfigStore config(std::string(DDPNAV_SOURCE_DIR) + "/config");
  const RobotSpec robot = RobotSpec::from_config(config.get("robot"));
  PlannerOptions options;
  options.max_speed = max_speed;
  options.seed = seed;
  options.robot = robot;
  const ConfigNode navigation_yaml = config.get("navigation");
  Navigator navigator(make_planner("ddp", config, options), robot, NavigatorConfig::from_config(navigation_yaml),
                      navigation_yaml, max_speed);
  DdpEpisode e;
  const auto observer = [&](int, double, const Odometry&, const VelocityCommand& c) {
    e.modes.insert(to_string(navigator.last_cycle().diagnostics.mode));
    e.max_keep_outs = std::max(e.max_keep_outs, navigator.last_cycle().keep_outs);
    const bool finite = std::isfinite(c.linear) && std::isfinite(c.angular);
    if (!finite || c.linear > max_speed + 1e-9 || c.linear < robot.limits.min_linear_velocity - 1e-9 ||
        std::abs(c.angular) > robot.limits.max_angular_velocity + 1e-9)
      ++e.bad_commands;
  };
  e.result = run_episode(world, navigator, SimulationConfig::from_config(config), seed, observer);
  return e;
}

/// The robot starts inside a U-shaped pocket of cylinders that faces it: walls 0.16 m from its
/// sides and 0.2 m ahead, open behind. The goal lies beyond the closed end, so the only way is to
/// turn round in place (0.04 m to spare at the corners) or back out, then drive round the pocket.
World dead_end_world() {
  std::vector<Circle> cylinders = barn::containment_cylinders();
  const double r = barn::cylinder_radius, spacing = 0.15;
  const Pose2 start = barn::start_pose;           // (-2.25, 3.0), facing +y
  const double side = 0.45;                       // cylinder centres from the robot's centre line
  const double back = start.y + 0.254 + 0.2 + r;  // front of the footprint 0.2 m from the closed end
  const double open = start.y - 0.6;              // the side walls end 0.6 m behind the robot
  for (double y = open; y <= back + 1e-9; y += spacing) {
    cylinders.push_back({{start.x - side, y}, r});
    cylinders.push_back({{start.x + side, y}, r});
  }
  for (double x = start.x - side + spacing; x < start.x + side - 1e-9; x += spacing) cylinders.push_back({{x, back}, r});
  World w = make_world_from_cylinders(std::move(cylinders), "dead-end");
  check_world(w);
  return w;
}

TEST(DdpSystemEndToEnd, EscapesADeadEndAndReachesTheGoal) {
  const World world = dead_end_world();
  for (double v_max : {1.0, 2.0}) {
    const DdpEpisode e = run_ddp(world, v_max);
    EXPECT_EQ(e.result.status, EpisodeStatus::success) << "v_max " << v_max << ": " << to_string(e.result.status);
    EXPECT_EQ(e.bad_commands, 0);
    EXPECT_EQ(e.result.invalid_commands, 0);
    // It had to leave the pocket through recovery (turn in place or back up), not by a forward arc.
    EXPECT_TRUE(e.modes.count("recovery")) << "v_max " << v_max;
    EXPECT_GT(e.result.min_clearance, 0.0);
  }
}

TEST(DdpSystemEndToEnd, BarnWorldZeroAtOneAndOneAndAHalfMetresPerSecond) {
  DDPNAV_REQUIRE_BARN();
  const World world = load_world("barn:0", test::barn_data_dir());
  for (double v_max : {1.0, 1.5}) {
    const DdpEpisode e = run_ddp(world, v_max);
    EXPECT_EQ(e.result.status, EpisodeStatus::success) << "v_max " << v_max << ": " << to_string(e.result.status);
    EXPECT_EQ(e.bad_commands, 0);
    EXPECT_GT(e.result.score, 0.3) << "v_max " << v_max;  // 0.5 at best; 0.3 = within 1.7 x 2 OT
    EXPECT_TRUE(e.modes.count("high_speed"));
  }
}

// Regressions from the 240-world sweep (both timed out before the stuck handling): in world 282
// the global path leads into a gap A* finds open but the footprint with its margins does not fit,
// so the navigator had to close it and route round; in world 294 the robot stopped in a pocket where
// turning is blocked a few degrees either way and it had to back up to make room.
TEST(DdpSystemEndToEnd, PassesTheTooNarrowGapAndThePocketOfBarnWorlds) {
  DDPNAV_REQUIRE_BARN();
  const DdpEpisode narrow = run_ddp(load_world("barn:282", test::barn_data_dir()), 1.5);
  EXPECT_EQ(narrow.result.status, EpisodeStatus::success) << to_string(narrow.result.status);
  EXPECT_EQ(narrow.bad_commands, 0);
  // At 1.5 m/s the DDP system has passed this world without a keep-out zone since its distance
  // field has two layers. At 2.0 m/s, since the far layer's 0.15 m cells (52a09d7), whether it
  // needs one depends on the build's floating point: the release build closes the gap once, the
  // ASan/UBSan build drives through without (both succeed). Closing a gap is covered exactly by
  // Navigator.StuckRobotClosesTheGapAndTakesAnotherWay; here the episode must succeed.
  const DdpEpisode fast = run_ddp(load_world("barn:282", test::barn_data_dir()), 2.0);
  EXPECT_EQ(fast.result.status, EpisodeStatus::success) << to_string(fast.result.status);
  EXPECT_EQ(fast.bad_commands, 0);
  const DdpEpisode pocket = run_ddp(load_world("barn:294", test::barn_data_dir()), 1.5);
  EXPECT_EQ(pocket.result.status, EpisodeStatus::success) << to_string(pocket.result.status);
  // Under the former default plant the robot stopped in the pocket and had to back up (recovery);
  // under the gazebo profile (issue 10) it no longer gets there. Recovery itself stays covered by
  // EscapesADeadEndAndReachesTheGoal.
  EXPECT_EQ(pocket.bad_commands, 0);
}

}  // namespace
}  // namespace ddpnav
