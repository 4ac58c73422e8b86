#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "sim/episode.hpp"
#include "sim/simulation_config.hpp"
#include "sim/world.hpp"
#include "test_util.hpp"
#include "../barn_data.hpp"
#include "../shipped_config.hpp"

namespace ddpnav {
namespace {

/// Drives a fixed command; records what it was given.
class ScriptedController : public Controller {
 public:
  explicit ScriptedController(VelocityCommand command) : command_(command) {}
  void reset(Vec2 goal) override {
    goal_ = goal;
    ++resets;
  }
  VelocityCommand compute_command(const LaserScan& scan, const Odometry& odom) override {
    ++calls;
    last_scan_stamp = scan.stamp;
    last_odom_stamp = odom.stamp;
    max_scan_age = std::max(max_scan_age, odom.stamp - scan.stamp);
    beams = scan.ranges.size();
    mount_x = scan.mount.x;
    if (sleep_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(sleep_ms));
    if (nan_every > 0 && calls % nan_every == 0) return {NAN, 0.0};
    return command_;
  }
  VelocityCommand command_;
  Vec2 goal_;
  int resets = 0, calls = 0, nan_every = 0, sleep_ms = 0;
  double last_scan_stamp = -1, last_odom_stamp = -1, max_scan_age = 0, mount_x = 0;
  std::size_t beams = 0;
};

SimulationConfig exact_polling(double poll) {
  SimulationConfig c = test::shipped_simulation("ideal");
  c.poll_period = poll;
  return c;
}

TEST(Episode, StraightOutOfAnEmptyWorldSucceedsOnTime) {
  const World world = make_containment_only_world();
  EXPECT_DOUBLE_EQ(world.optimal_time, 5.0);
  // 1.5 m/s, ideal plant: 0.075 s ramp covering 0.05625 m, then cruise. The clock starts at the
  // first physics step past 0.1 m (t = 0.104.. -> 0.105); the goal circle (9 m out) is entered at
  // t = 0.075 + (9 - 0.05625) / 1.5 = 6.0375.
  ScriptedController drive({1.5, 0.0});
  const EpisodeResult every_step = run_episode(world, drive, exact_polling(0.0), 1);
  EXPECT_EQ(every_step.status, EpisodeStatus::success);
  EXPECT_NEAR(every_step.clock_start, 0.105, 1e-9);
  EXPECT_NEAR(every_step.sim_time, 6.04, 1e-9);
  EXPECT_NEAR(every_step.time, 6.04 - 0.105, 1e-9);
  EXPECT_NEAR(every_step.score, 5.0 / 10.0, 1e-12);  // AT < 2 OT: the clip gives 0.5
  EXPECT_NEAR(every_step.final_pose.y, 3.0 + std::sin(1.57) * (0.05625 + 1.5 * (6.04 - 0.075)), 1e-9);
  EXPECT_EQ(drive.resets, 1);
  EXPECT_EQ(drive.goal_, world.goal);
  // run.py's 0.1 s polling from the clock start: polls at 0.105 + 0.1 k, first inside at 6.105.
  ScriptedController drive2({1.5, 0.0});
  const EpisodeResult polled = run_episode(world, drive2, exact_polling(0.1), 1);
  EXPECT_EQ(polled.status, EpisodeStatus::success);
  EXPECT_NEAR(polled.time, 6.0, 1e-9);
  EXPECT_NEAR(polled.sim_time, 6.105, 1e-9);
  EXPECT_NEAR(polled.distance_travelled, 0.05625 + 1.5 * (6.105 - 0.075), 1e-6);
  // Cycles: calls at t = 0, 0.05, ..., 6.10 (the last before 6.105).
  EXPECT_EQ(polled.cycles, 123);
  EXPECT_EQ(polled.trajectory.size(), 123u);
  EXPECT_EQ(polled.commands.size(), 123u);
  EXPECT_EQ(polled.commands[0], (VelocityCommand{1.5, 0.0}));
  EXPECT_DOUBLE_EQ(polled.trajectory[0].y, 3.0);
  // Nearest approach: the side walls, 2.25 - 0.075 - 0.208 - 0.075 ... only within 1 m: none.
  EXPECT_EQ(polled.min_clearance, std::numeric_limits<double>::infinity());
  EXPECT_EQ(drive2.beams, 720u);
  EXPECT_DOUBLE_EQ(drive2.mount_x, 0.055);
  EXPECT_LE(drive2.max_scan_age, 0.02 + 1e-9);  // latest 50 Hz scan
  EXPECT_GE(drive2.max_scan_age, 0.0);
}

TEST(Episode, SlowDrivingScoresByTheClip) {
  // 0.25 m/s: AT ~ 9 / 0.25 = 36 s, between 2 OT = 10 and 8 OT = 40: score = OT / AT.
  const World world = make_containment_only_world();
  ScriptedController drive({0.25, 0.0});
  const EpisodeResult r = run_episode(world, drive, exact_polling(0.0), 1);
  ASSERT_EQ(r.status, EpisodeStatus::success);
  EXPECT_NEAR(r.time, 9.0 / 0.25 - 0.1 / 0.25, 0.01);
  EXPECT_NEAR(r.score, 5.0 / r.time, 1e-12);
}

TEST(Episode, IntoAWallIsACollision) {
  std::vector<Circle> wall;
  for (int i = 0; i < 40; ++i) wall.push_back({{-4.5 + 0.15 * i, 6.0}, 0.075});
  const World world = make_world_from_cylinders(wall, "wall");
  ScriptedController drive({2.0, 0.0});
  const EpisodeResult r = run_episode(world, drive, exact_polling(0.1), 1);
  EXPECT_EQ(r.status, EpisodeStatus::collision);
  EXPECT_EQ(r.score, 0.0);
  EXPECT_EQ(r.min_clearance, 0.0);
  ASSERT_GE(r.collision_cylinder, 0);
  EXPECT_NEAR(world.cylinders[static_cast<std::size_t>(r.collision_cylinder)].center.y, 6.0, 1e-12);
  // The front face (0.229 ahead) reached the wall surface (6 - 0.075) within one physics step.
  const double front = r.final_pose.y + 0.229;
  EXPECT_GE(front, 6.0 - 0.075 - 1e-6);
  EXPECT_LE(front, 6.0 - 0.075 + 2.0 * 0.005 + 1e-6);
}

TEST(Episode, MinClearanceIsTheNearestGap) {
  // A cylinder 0.5 m to the side of the straight line: gap = 0.5 - 0.208 - 0.1.
  const World world = make_world_from_cylinders({{{-2.25 + 0.5, 6.0}, 0.1}}, "post");
  ScriptedController drive({1.0, 0.0});
  const EpisodeResult r = run_episode(world, drive, exact_polling(0.0), 1);
  EXPECT_EQ(r.status, EpisodeStatus::success);
  // Heading 1.57 (not pi/2) drifts the robot 3 cos(1.57) = 2.4 mm toward the post over 3 m.
  EXPECT_NEAR(r.min_clearance, 0.5 - 0.208 - 0.1 - 3.0 * std::cos(1.57), 5e-4);
}

TEST(Episode, StandingStillTimesOutAt100s) {
  const World world = make_containment_only_world();
  ScriptedController stay({0.0, 0.0});
  const EpisodeResult r = run_episode(world, stay, test::shipped_simulation("ideal"), 1);
  EXPECT_EQ(r.status, EpisodeStatus::timeout);
  EXPECT_NEAR(r.sim_time, 100.0, 1e-9);
  EXPECT_NEAR(r.time, 100.0, 1e-9);
  EXPECT_EQ(r.clock_start, -1.0);
  EXPECT_EQ(r.cycles, 2000);
  EXPECT_EQ(r.score, 0.0);
  EXPECT_EQ(r.scans, 5000);
}

TEST(Episode, TimeoutCountsFromTheStartOfMotion) {
  // Turning in place never moves the centre; a slow creep does, then runs out the clock.
  const World world = make_containment_only_world();
  ScriptedController creep({0.01, 0.0});
  SimulationConfig c = test::shipped_simulation("ideal");
  c.timeout = 20.0;
  const EpisodeResult r = run_episode(world, creep, c, 1);
  EXPECT_EQ(r.status, EpisodeStatus::timeout);
  EXPECT_GT(r.clock_start, 9.9);  // 0.1 m at 0.01 m/s
  EXPECT_NEAR(r.time, 20.0, 1e-9);
  EXPECT_NEAR(r.sim_time, r.clock_start + 20.0, 1e-9);
}

TEST(Episode, SameSeedSameEpisodeBitForBit) {
  DDPNAV_REQUIRE_BARN();
  const World world = load_world("barn:0", test::barn_dir());
  const SimulationConfig noisy = test::shipped_simulation("field");  // latency, skid slip, noise
  ScriptedController a({0.8, 0.3}), b({0.8, 0.3}), c({0.8, 0.3});
  const EpisodeResult ra = run_episode(world, a, noisy, 5);
  const EpisodeResult rb = run_episode(world, b, noisy, 5);
  const EpisodeResult rc = run_episode(world, c, noisy, 6);
  EXPECT_EQ(ra.status, rb.status);
  EXPECT_EQ(ra.sim_time, rb.sim_time);
  ASSERT_EQ(ra.trajectory.size(), rb.trajectory.size());
  for (std::size_t i = 0; i < ra.trajectory.size(); ++i) {
    EXPECT_EQ(ra.trajectory[i].x, rb.trajectory[i].x);
    EXPECT_EQ(ra.trajectory[i].y, rb.trajectory[i].y);
    EXPECT_EQ(ra.trajectory[i].yaw, rb.trajectory[i].yaw);
  }
  EXPECT_EQ(a.last_scan_stamp, b.last_scan_stamp);
  EXPECT_NE(ra.final_pose.x, rc.final_pose.x);
}

TEST(Episode, ControllerComputeTimeDoesNotChangeSimulatedTime) {
  const World world = make_containment_only_world();
  ScriptedController fast({2.0, 0.0}), slow({2.0, 0.0});
  slow.sleep_ms = 2;
  const EpisodeResult a = run_episode(world, fast, test::shipped_simulation("gazebo"), 3);
  const EpisodeResult b = run_episode(world, slow, test::shipped_simulation("gazebo"), 3);
  EXPECT_EQ(a.sim_time, b.sim_time);
  EXPECT_EQ(a.final_pose.x, b.final_pose.x);
  EXPECT_GE(b.plan_ms_median, 1.0);  // measured, informational
  EXPECT_GE(b.plan_ms_max, b.plan_ms_median);
}

TEST(Episode, NonFiniteCommandsAreReplacedByAStop) {
  const World world = make_containment_only_world();
  ScriptedController nan_always({NAN, 0.0});
  nan_always.nan_every = 1;
  SimulationConfig c = test::shipped_simulation("ideal");
  c.timeout = 5.0;
  const EpisodeResult r = run_episode(world, nan_always, c, 1);
  EXPECT_EQ(r.status, EpisodeStatus::timeout);
  EXPECT_EQ(r.invalid_commands, r.cycles);
  EXPECT_EQ(r.final_pose.y, 3.0);
  for (const VelocityCommand& cmd : r.commands) EXPECT_EQ(cmd, (VelocityCommand{0.0, 0.0}));
  // Every third command NaN: the robot still gets there, the bad cycles are counted.
  ScriptedController sometimes({2.0, 0.0});
  sometimes.nan_every = 3;
  const EpisodeResult s = run_episode(world, sometimes, exact_polling(0.1), 1);
  EXPECT_EQ(s.status, EpisodeStatus::success);
  EXPECT_EQ(s.invalid_commands, s.cycles / 3);
}

TEST(Episode, CommandLatencyDelaysMotionByOneControlPeriod) {
  const World world = make_containment_only_world();
  SimulationConfig c0 = exact_polling(0.0), c1 = exact_polling(0.0);
  c1.plant.command_latency_cycles = 1;
  ScriptedController a({1.5, 0.0}), b({1.5, 0.0});
  const EpisodeResult r0 = run_episode(world, a, c0, 1);
  const EpisodeResult r1 = run_episode(world, b, c1, 1);
  EXPECT_NEAR(r1.clock_start - r0.clock_start, 0.05, 1e-9);
  EXPECT_NEAR(r1.sim_time - r0.sim_time, 0.05, 1e-9);
}

TEST(Episode, DefaultPlantStillDrivesOutStraight) {
  const World world = make_containment_only_world();
  ScriptedController drive({1.5, 0.0});
  const EpisodeResult r = run_episode(world, drive, test::shipped_simulation("gazebo"), 9);
  EXPECT_EQ(r.status, EpisodeStatus::success);
  EXPECT_GT(r.time, 5.9);
  EXPECT_LT(r.time, 6.5);
}

TEST(Episode, ObserverSeesEveryCycle) {
  const World world = make_containment_only_world();
  ScriptedController drive({2.0, 0.0});
  int seen = 0;
  double last_time = -1;
  const EpisodeResult r = run_episode(world, drive, test::shipped_simulation("ideal"), 1,
                                      [&](int cycle, double t, const Odometry& odom, const VelocityCommand& cmd) {
                                        EXPECT_EQ(cycle, seen);
                                        EXPECT_NEAR(t, 0.05 * cycle, 1e-9);
                                        EXPECT_EQ(odom.stamp, t);
                                        EXPECT_EQ(cmd, (VelocityCommand{2.0, 0.0}));
                                        last_time = t;
                                        ++seen;
                                      });
  EXPECT_EQ(seen, r.cycles);
  EXPECT_GT(last_time, 4.0);
}

TEST(Episode, TruthObserverSeesTheTruePoseWhileTheControllerSeesOdometry) {
  // With an odometry yaw drift the estimate leaves the true pose; the truth observer must report
  // the true pose (the trajectory), not the estimate, at every cycle, before the controller call.
  const World world = make_containment_only_world();
  SimulationConfig c = test::shipped_simulation("ideal");
  c.plant.odom_yaw_drift_rate = 0.05;
  ScriptedController drive({1.0, 0.0});
  std::vector<Pose2> truth, estimate;
  double truth_time = -1.0;
  const EpisodeResult r = run_episode(
      world, drive, c, 1,
      [&](int, double t, const Odometry& odom, const VelocityCommand&) {
        EXPECT_EQ(t, truth_time) << "the truth of this cycle came first";
        estimate.push_back(odom.pose);
      },
      [&](double t, const Pose2& pose) {
        truth_time = t;
        truth.push_back(pose);
      });
  ASSERT_EQ(truth.size(), static_cast<std::size_t>(r.cycles));
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_EQ(truth[i].x, r.trajectory[i].x) << "cycle " << i;
    EXPECT_EQ(truth[i].y, r.trajectory[i].y) << "cycle " << i;
    EXPECT_EQ(truth[i].yaw, r.trajectory[i].yaw) << "cycle " << i;
  }
  EXPECT_GT(distance(truth.back().position(), estimate.back().position()), 0.05) << "the estimate should have drifted";
}

TEST(Episode, OdometryNoiseIsApplied) {
  const World world = make_containment_only_world();
  SimulationConfig c = test::shipped_simulation("ideal");
  c.plant.odom_position_noise = 0.02;
  c.plant.odom_linear_velocity_noise = 0.05;
  double err2 = 0, verr2 = 0;
  int n = 0;
  ScriptedController drive({1.0, 0.0});
  run_episode(world, drive, c, 4, [&](int, double t, const Odometry& odom, const VelocityCommand&) {
    if (t < 0.2) return;  // skip the ramp
    err2 += std::pow(odom.pose.x - (-2.25), 2);
    verr2 += std::pow(odom.linear_velocity - 1.0, 2);
    ++n;
  });
  ASSERT_GT(n, 100);
  EXPECT_NEAR(std::sqrt(err2 / n), 0.02, 0.006);
  EXPECT_NEAR(std::sqrt(verr2 / n), 0.05, 0.015);
}

TEST(Episode, StartInCollisionIsAWorldError) {
  // The cylinder does not contain the start point, but the body at the start touches it.
  const World world = make_world_from_cylinders({{{-2.25 + 0.3, 3.0}, 0.1}}, "tight");
  ScriptedController stay({0.0, 0.0});
  try {
    run_episode(world, stay, test::shipped_simulation("ideal"), 1);
    FAIL() << "expected WorldError";
  } catch (const WorldError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("touches cylinder 0"));
  }
  EXPECT_EQ(stay.calls, 0);
}

TEST(Episode, BadConfigIsRejected) {
  const World world = make_containment_only_world();
  ScriptedController stay({0.0, 0.0});
  SimulationConfig c = test::shipped_simulation("ideal");
  c.physics_rate = 50.0;
  EXPECT_THROW(run_episode(world, stay, c, 1), std::invalid_argument);
  c = test::shipped_simulation("ideal");
  c.lidar.beams = 1;
  EXPECT_THROW(run_episode(world, stay, c, 1), std::invalid_argument);
}

TEST(HarnessScore, ClipAndFailure) {
  EXPECT_EQ(harness_score(false, 10.0, 5.0), 0.0);
  EXPECT_DOUBLE_EQ(harness_score(true, 3.0, 5.0), 0.5);
  EXPECT_DOUBLE_EQ(harness_score(true, 20.0, 5.0), 0.25);
  EXPECT_DOUBLE_EQ(harness_score(true, 100.0, 5.0), 0.125);
  EXPECT_EQ(harness_score(true, 10.0, 0.0), 0.0);
  EXPECT_EQ(to_string(EpisodeStatus::collision), "collision");
}

}  // namespace
}  // namespace ddpnav
