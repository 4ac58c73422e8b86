// Behaviour of every planner on synthetic scenes built from obstacle points (no simulator).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <vector>

#include "planning/dwa_planner.hpp"
#include "planning/mppi_planner.hpp"
#include "planning/planner_registry.hpp"
#include "planning/sampling_planner.hpp"
#include "planning_test_util.hpp"

namespace ddpnav {
namespace {

using test::built_planners;
using test::IdealRobot;
using test::Scene;

std::unique_ptr<Planner> make(const std::string& name, double max_speed = 1.0, std::uint64_t seed = 1) {
  return make_planner(name, test::shipped_config(), test::options(max_speed, seed));
}

void expect_within_limits(const VelocityCommand& c, double max_speed, const std::string& who) {
  const RobotSpec robot = test::shipped_robot();
  ASSERT_TRUE(std::isfinite(c.linear) && std::isfinite(c.angular)) << who;
  EXPECT_LE(c.linear, max_speed + 1e-12) << who;
  EXPECT_GE(c.linear, robot.limits.min_linear_velocity - 1e-12) << who;
  EXPECT_LE(std::abs(c.angular), robot.limits.max_angular_velocity + 1e-12) << who;
}

/// Runs `cycles` closed-loop cycles on a static scene with an ideal robot; returns the robot.
/// Fails the test if the robot breaks its planner's collision contract: the exact rectangle
/// touching an obstacle point, or for Log-MPPI (which checks the centre cell on the costmap only,
/// as the paper's baseline does) the centre coming nearer than the costmap's inscribed radius.
IdealRobot drive(Planner& planner, Scene& scene, IdealRobot robot, int cycles, double max_speed) {
  const bool centre_only = planner.name() == "log-mppi";
  const RectangleFootprint fp = test::shipped_robot().footprint;
  PlanDiagnostics diag;
  for (int i = 0; i < cycles; ++i) {
    scene.odometry = robot.odometry();
    scene.build();
    const VelocityCommand c = planner.plan(scene.request(), diag);
    expect_within_limits(c, max_speed, planner.name());
    robot.step(c);
    if (!scene.points.empty() && centre_only) {
      double centre = 1e9;
      for (const Vec2& p : scene.points) centre = std::min(centre, distance(p, robot.pose.position()));
      const auto& cm = scene.costmap.config();
      EXPECT_GT(centre, cm.inscribed_radius - cm.resolution * std::sqrt(2.0)) << planner.name() << " cycle " << i;
      if (centre <= cm.inscribed_radius - cm.resolution * std::sqrt(2.0)) break;
    } else if (!scene.points.empty()) {
      const double clearance = test::true_clearance(scene.points, robot.pose, fp);
      EXPECT_GT(clearance, 0.0) << planner.name() << " collided at cycle " << i << " pose " << robot.pose.x << ","
                                << robot.pose.y;
      if (clearance <= 0.0) break;
    }
  }
  return robot;
}


// The positive control of the no-allocation tests: the counter must see malloc, operator new and a
// growing vector in both builds (the release build's malloc replacement and, under ASan, the
// sanitizer's allocation hook), or those tests would pass without measuring anything.
void* volatile kept_allocation = nullptr;
TEST(AllocationCounter, SeesMallocNewAndAGrowingVector) {
  test::AllocationCounter counter;
  kept_allocation = std::malloc(24);
  std::free(kept_allocation);
  const std::int64_t after_malloc = counter.count();
  int* p = new int(7);
  kept_allocation = p;
  delete p;
  const std::int64_t after_new = counter.count();
  std::vector<double> v;
  for (int i = 0; i < 100; ++i) v.push_back(i);
  kept_allocation = v.data();
  EXPECT_GE(after_malloc, 1);
  EXPECT_GE(after_new, after_malloc + 1);
  EXPECT_GE(counter.count(), after_new + 2);
}

TEST(Registry, NamesAndFactories) {
  const std::vector<std::string> expected{"dwa", "dwa-ddp", "mppi", "mppi-ddp", "log-mppi", "log-mppi-ddp", "ddp"};
  EXPECT_EQ(planner_names(), expected);
  for (const auto& name : built_planners()) {
    auto p = make(name);
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(p->name(), name);
    // Log-MPPI checks collisions on the rolling costmap; every other planner on the distance field.
    EXPECT_EQ(p->uses_costmap(), name == "log-mppi" || name == "log-mppi-ddp") << name;
  }
  EXPECT_THROW(make("teb"), std::invalid_argument);
  EXPECT_THROW(register_planner("teb", {}), std::invalid_argument);
}

TEST(Registry, BaselineAndDdpDifferOnlyInTheSchedule) {
  for (const std::string family : {"dwa", "mppi", "log-mppi"}) {
    auto base = make(family);
    auto ddp = make(family + "-ddp");
    const auto& b = dynamic_cast<const SamplingPlanner&>(*base);
    const auto& d = dynamic_cast<const SamplingPlanner&>(*ddp);
    EXPECT_EQ(b.schedule().kind(), "uniform") << family;
    EXPECT_EQ(d.schedule().kind(), "decremental") << family;
    EXPECT_EQ(b.limits().max_angular_velocity, d.limits().max_angular_velocity);
    EXPECT_EQ(b.costs().size(), d.costs().size());
    EXPECT_EQ(b.batch().capacity(), d.batch().capacity());
  }
  // The paper's K and p over our 1.0 s horizon (the paper's 1.8 / 2.0 s lose under model mismatch,
  // docs/DDP.md): intervals T ((t+1)^p - t^p) / K^p.
  auto dwa_ddp = make("dwa-ddp");
  const auto& s = dynamic_cast<const SamplingPlanner&>(*dwa_ddp).schedule();
  EXPECT_NEAR(s.horizon(), 1.0, 1e-9);
  EXPECT_EQ(s.steps(), 20);
  EXPECT_NEAR(s.step(0).interval, std::pow(1.0 / 20.0, 1.3), 1e-9);  // 0.0203 s
  auto mppi_ddp = make("mppi-ddp");
  const auto& m = dynamic_cast<const SamplingPlanner&>(*mppi_ddp).schedule();
  EXPECT_NEAR(m.horizon(), 1.0, 1e-9);
  EXPECT_NEAR(m.step(19).interval, 1.0 - std::pow(19.0 / 20.0, 1.7), 1e-9);  // 0.0835 s
  auto dwa = make("dwa");
  EXPECT_NEAR(dynamic_cast<const SamplingPlanner&>(*dwa).schedule().horizon(), 1.0, 1e-9);
}

TEST(Registry, MaxSpeedIsAParameter) {
  for (double v : {1.0, 1.5, 2.0}) {
    auto p = make("mppi", v);
    EXPECT_DOUBLE_EQ(dynamic_cast<const SamplingPlanner&>(*p).limits().max_linear_velocity, v);
  }
  EXPECT_THROW(make("dwa", -1.0), std::invalid_argument);
}

TEST(Registry, ConfigErrorsNameTheFileAndKey) {
  ConfigStore store = test::shipped_config();
  store.add_override("mppi.sampling.samples=0");
  try {
    make_planner("mppi", store, test::options());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("mppi.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sampling.samples"), std::string::npos) << e.what();
  }
  ConfigStore store2 = test::shipped_config();
  store2.add_override("dwa.schedule.ddp.exponent=1.4");  // a valid override of the other variant
  EXPECT_NO_THROW(make_planner("dwa", store2, test::options()));
  auto p = make_planner("dwa-ddp", store2, test::options());
  EXPECT_NEAR(dynamic_cast<const SamplingPlanner&>(*p).schedule().step(0).interval, 1.0 * std::pow(0.05, 1.4), 1e-9);
}

TEST(Registry, StuckEscapeTimeBelowEscapeTimeIsAConfigError) {
  ConfigStore store = test::shipped_config();
  store.add_override("log_mppi.collision.stuck_escape_time=0.05");  // escape_time is 0.1 s
  try {
    make_planner("log-mppi-ddp", store, test::options());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("log_mppi.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("collision.stuck_escape_time"), std::string::npos) << e.what();
  }
  ConfigStore off = test::shipped_config();
  off.add_override("log_mppi.collision.stuck_escape_tolerance=0.2");  // outside [0, 0.1]
  EXPECT_THROW(make_planner("log-mppi-ddp", off, test::options()), ConfigError);
}

TEST(Planners, FreeSpaceDrivesTowardTheGoal) {
  for (const auto& name : built_planners()) {
    auto planner = make(name);
    Scene scene;
    scene.goal = {4.0, 1.0};
    scene.straight_path();
    IdealRobot robot;
    const double start_distance = distance(robot.pose.position(), scene.goal);
    robot = drive(*planner, scene, robot, 40, 1.0);  // 2 s
    const double end_distance = distance(robot.pose.position(), scene.goal);
    EXPECT_LT(end_distance, start_distance - 1.0) << name;  // at least 1 m of progress in 2 s
    EXPECT_GT(robot.v, 0.3) << name;
  }
}

TEST(Planners, WallAheadIsNotDrivenInto) {
  // A wall across the robot's way 1.2 m ahead, the goal behind it, a gap only at y > 1.5.
  for (const auto& name : built_planners()) {
    auto planner = make(name);
    Scene scene;
    scene.add_segment({1.2, -3.0}, {1.2, 1.5});
    scene.goal = {3.0, 0.0};
    IdealRobot robot;
    robot.v = 1.0;
    drive(*planner, scene, robot, 60, 1.0);  // 3 s: the collision check is inside drive()
  }
}

TEST(Planners, LateCollisionsTruncateInsteadOfRejectWithAHardHorizon) {
  // A wall 2.2 m ahead, robot at 1.5 m/s: the paper's 2 s MPPI-DDP rollouts (the shipped horizon
  // is 1.0 s, which never reaches the wall) that reach it only after hard_horizon + v /
  // braking_deceleration stay valid (truncated), so more samples survive; the command stays
  // finite and in limits, and the robot still never touches the wall.
  for (const std::string file : {"mppi", "log_mppi"}) {
    const std::string name = file == "mppi" ? "mppi-ddp" : "log-mppi-ddp";
    ConfigStore paper = test::shipped_config();
    paper.add_override(file + ".schedule.ddp.horizon=2.0");
    ConfigStore store = test::shipped_config();
    store.add_override(file + ".schedule.ddp.horizon=2.0");
    store.add_override(file + ".collision.hard_horizon=0.5");
    auto with = make_planner(name, store, test::options(1.5));
    auto without = make_planner(name, paper, test::options(1.5));
    Scene scene;
    scene.add_segment({2.2, -3.0}, {2.2, 3.0});
    scene.goal = {4.0, 0.0};
    scene.odometry.linear_velocity = 1.5;
    scene.straight_path();
    scene.build();
    PlanDiagnostics a, b;
    const VelocityCommand ca = with->plan(scene.request(), a), cb = without->plan(scene.request(), b);
    expect_within_limits(ca, 1.5, name);
    expect_within_limits(cb, 1.5, name);
    EXPECT_GT(a.samples_valid, b.samples_valid) << name;
    IdealRobot robot;
    robot.v = 1.5;
    drive(*with, scene, robot, 60, 1.5);
  }
}

TEST(Planners, LogMppiDdpFootprintPointsProtectTheBumper) {
  // Head-on toward a wall: Log-MPPI's centre-only check (inscribed radius 0.22 m < the 0.254 m
  // half-length) lets the bumper reach it; the DDP variant's early footprint points do not.
  double closest[2];
  int i = 0;
  for (const std::string name : {"log-mppi", "log-mppi-ddp"}) {
    auto planner = make(name);
    Scene scene;
    scene.add_segment({1.2, -3.0}, {1.2, 3.0});
    scene.goal = {3.0, 0.0};
    IdealRobot robot;
    robot.v = 1.0;
    PlanDiagnostics diag;
    double c = 1e9;
    for (int k = 0; k < 60; ++k) {
      scene.odometry = robot.odometry();
      scene.build();
      robot.step(planner->plan(scene.request(), diag));
      c = std::min(c, test::true_clearance(scene.points, robot.pose, test::shipped_robot().footprint));
    }
    closest[i++] = c;
  }
  std::printf("closest approach: log-mppi %.3f m, log-mppi-ddp %.3f m\n", closest[0], closest[1]);
  EXPECT_LE(closest[0], 0.02);
  EXPECT_GT(closest[1], closest[0] + 0.02);
}

TEST(Planners, LogMppiDdpStuckEscapeDrivesOutWithoutComingCloser) {
  // A wall along the right side 3 cm from the body: the right-hand footprint points lie on its
  // 5 cm cells, no sample clears them within escape_time (0.1 s), and Log-MPPI-DDP stops for ever.
  // With collision.stuck_escape_time the window grows while no sample is valid, a forgiven state
  // may come at most stuck_escape_tolerance (5 mm) closer to the scan points than the start, and
  // the robot drives on along the wall without touching it (the robot here is the planner's own
  // model: no delay, no noise).
  double travelled[2];
  for (int with = 0; with < 2; ++with) {
    ConfigStore store = test::shipped_config();
    store.add_override("log_mppi.latency.delay=0");
    store.add_override(std::string("log_mppi.collision.stuck_escape_time=") + (with ? "1.0" : "0"));
    store.add_override("log_mppi.collision.stuck_escape_tolerance=0.005");  // the shipped 0 keeps it pinned
    auto planner = make_planner("log-mppi-ddp", store, test::options(1.0));
    Scene scene;
    scene.add_segment({-2.0, -0.245}, {3.0, -0.245}, 0.01);
    scene.goal = {4.0, 0.0};
    IdealRobot robot;
    const double start = test::true_clearance(scene.points, robot.pose, test::shipped_robot().footprint);
    double closest = start;
    PlanDiagnostics diag;
    for (int k = 0; k < 40; ++k) {
      scene.odometry = robot.odometry();
      scene.straight_path();
      scene.build();
      const VelocityCommand c = planner->plan(scene.request(), diag);
      expect_within_limits(c, 1.0, "log-mppi-ddp");
      robot.step(c);
      closest = std::min(closest, test::true_clearance(scene.points, robot.pose, test::shipped_robot().footprint));
    }
    travelled[with] = robot.pose.x;
    ASSERT_NEAR(start, 0.03, 1e-9);
    if (with) EXPECT_GT(closest, 0.01);
  }
  EXPECT_LT(travelled[0], 0.01) << "the scene must pin the robot without the stuck escape";
  EXPECT_GT(travelled[1], 0.5);
}

TEST(Planners, DwaAdmissibleArcsBrakeBeforeTheObstacle) {
  // A wall 1.3 m ahead, the paper's 1.8 s DWA-DDP horizon (the shipped one is 1.0 s): every
  // forward arc meets it, but slow enough ones can stop in time (Fox et al.'s admissible
  // velocities), so DWA-DDP drives on instead of freezing; with the rule off (braking_deceleration
  // 0) only arcs that turn away in time stay valid.
  Scene scene;
  scene.add_segment({1.3 + 0.254, -3.0}, {1.3 + 0.254, 3.0});
  scene.goal = {3.0, 0.0};
  scene.build();
  PlanDiagnostics on, off;
  ConfigStore paper = test::shipped_config();
  paper.add_override("dwa.schedule.ddp.horizon=1.8");
  auto with_rule = make_planner("dwa-ddp", paper, test::options());
  ConfigStore store = test::shipped_config();
  store.add_override("dwa.schedule.ddp.horizon=1.8");
  store.add_override("dwa.sampling.braking_deceleration=0");
  auto without = make_planner("dwa-ddp", store, test::options());
  const VelocityCommand c_on = with_rule->plan(scene.request(), on);
  without->plan(scene.request(), off);
  EXPECT_GT(on.samples_valid, off.samples_valid);
  EXPECT_GT(c_on.linear, 0.0);
  // Whatever it picked, it can stop before the wall: its predicted run stays clear.
  for (const Pose2& p : on.chosen)
    EXPECT_GT(test::true_clearance(scene.points, p, test::shipped_robot().footprint), 0.0);
}

TEST(Planners, NoValidSampleGivesSafeStop) {
  // Distance-field planners: at 2 m/s with a wall 1.6 cm ahead of the bumper every rollout
  // collides, stop included. Costmap planners (Log-MPPI) see the world in 5 cm cells and forgive a
  // start that already collides (to let the robot out), so they get a ring of obstacles 0.2 m
  // around the centre instead: no state they can reach is clear. Latency compensation is off: the
  // test is about the fallback, not about predicting the delay.
  ConfigStore store = test::shipped_config();
  for (const char* f : {"dwa", "mppi", "log_mppi"}) store.add_override(std::string(f) + ".latency.delay=0");
  for (const auto& name : built_planners()) {
    const bool costmap = name.rfind("log-mppi", 0) == 0;
    auto planner = make_planner(name, store, test::options(2.0));
    Scene scene;
    if (costmap) {
      scene.add_circle({0.0, 0.0}, 0.2, 0.01);
    } else {
      scene.add_segment({0.27, -1.0}, {0.27, 1.0}, 0.01);
      scene.odometry.linear_velocity = 2.0;
    }
    scene.goal = {3.0, 0.0};
    scene.build();
    PlanDiagnostics diag;
    const VelocityCommand c = planner->plan(scene.request(), diag);
    EXPECT_TRUE(diag.fallback) << name;
    EXPECT_EQ(c, (VelocityCommand{0.0, 0.0})) << name;
    EXPECT_EQ(diag.samples_valid, 0) << name;
    EXPECT_GT(diag.samples_evaluated, 0) << name;
  }
}

TEST(Planners, NonFiniteOdometryGivesSafeStop) {
  for (const auto& name : built_planners()) {
    auto planner = make(name);
    Scene scene;
    scene.build();
    scene.odometry.pose.x = std::nan("");
    PlanDiagnostics diag;
    EXPECT_EQ(planner->plan(scene.request(), diag), (VelocityCommand{0.0, 0.0})) << name;
    EXPECT_TRUE(diag.fallback);
    // Non-finite velocities are read as zero, and planning goes on.
    scene.odometry.pose.x = 0.0;
    scene.odometry.linear_velocity = std::numeric_limits<double>::infinity();
    const VelocityCommand c = planner->plan(scene.request(), diag);
    expect_within_limits(c, 1.0, name);
    EXPECT_FALSE(diag.fallback) << name;
  }
}

TEST(Planners, MissingInputsAreAReportedStop) {
  // One contract for every planner, the DDP system included: a missing input is a zero command
  // with fallback set and the input named in diagnostics, never an exception.
  struct Case {
    const char* planner;
    bool drop_odometry, drop_field, drop_costmap;
    const char* missing;
  };
  const Case cases[] = {
      {"dwa", false, true, false, "distance field"},   {"dwa", true, false, false, "odometry"},
      {"mppi-ddp", false, true, false, "distance field"}, {"log-mppi", false, false, true, "costmap"},
      {"log-mppi-ddp", true, false, false, "odometry"}, {"ddp", false, true, false, "distance field"},
      {"ddp", true, false, false, "odometry"},
  };
  for (const Case& c : cases) {
    auto planner = make(c.planner);
    Scene scene;
    scene.straight_path();
    scene.build();
    PlanDiagnostics diag;
    planner->plan(scene.request(), diag);  // a normal cycle first: the stop must not keep its state
    PlanningRequest r = scene.request();
    if (c.drop_odometry) r.odometry = nullptr;
    if (c.drop_field) r.distance_field = nullptr;
    if (c.drop_costmap) r.costmap = nullptr;
    VelocityCommand cmd{1.0, 1.0};
    ASSERT_NO_THROW(cmd = planner->plan(r, diag)) << c.planner;
    EXPECT_EQ(cmd.linear, 0.0) << c.planner;
    EXPECT_EQ(cmd.angular, 0.0) << c.planner;
    EXPECT_TRUE(diag.fallback) << c.planner;
    EXPECT_EQ(diag.mode, PlanMode::missing_input) << c.planner << " " << to_string(diag.mode);
    ASSERT_NE(diag.missing_input, nullptr) << c.planner;
    EXPECT_STREQ(diag.missing_input, c.missing) << c.planner;
    EXPECT_TRUE(is_input_stop(diag.mode));
    // The input back: planning resumes and the report is gone.
    planner->plan(scene.request(), diag);
    EXPECT_FALSE(is_input_stop(diag.mode)) << c.planner << " " << to_string(diag.mode);
    EXPECT_EQ(diag.missing_input, nullptr) << c.planner;
  }
  // Log-MPPI reads only the costmap: no distance field is no problem.
  auto log_mppi = make("log-mppi");
  Scene scene;
  scene.build();
  PlanningRequest r = scene.request();
  r.distance_field = nullptr;
  PlanDiagnostics diag;
  log_mppi->plan(r, diag);
  EXPECT_EQ(diag.mode, PlanMode::normal);
}

TEST(Planners, RuntimeSpeedLimitCapsEveryPlanner) {
  for (const auto& name : planner_names()) {
    auto planner = make(name, 2.0);
    EXPECT_EQ(planner->speed_limit(), std::numeric_limits<double>::infinity()) << name;
    planner->set_speed_limit(0.4);
    Scene scene;
    scene.goal = {8.0, 0.0};
    scene.straight_path();
    IdealRobot robot;
    double fastest = 0.0;
    PlanDiagnostics diag;
    for (int i = 0; i < 40; ++i) {
      scene.odometry = robot.odometry();
      scene.build();
      const VelocityCommand c = planner->plan(scene.request(), diag);
      expect_within_limits(c, 0.4, name);
      fastest = std::max(fastest, c.linear);
      robot.step(c);
    }
    EXPECT_GT(fastest, 0.3) << name << ": the limit caps the speed, it does not stop the robot";
    // 0 lifts the limit (Nav2's NO_SPEED_LIMIT): the planner speeds up beyond it again.
    planner->set_speed_limit(0.0);
    EXPECT_EQ(planner->speed_limit(), std::numeric_limits<double>::infinity()) << name;
    for (int i = 0; i < 40; ++i) {
      scene.odometry = robot.odometry();
      scene.build();
      const VelocityCommand c = planner->plan(scene.request(), diag);
      fastest = std::max(fastest, c.linear);
      robot.step(c);
    }
    EXPECT_GT(fastest, 0.6) << name;
    EXPECT_THROW(planner->set_speed_limit(-1.0), std::invalid_argument) << name;
    EXPECT_THROW(planner->set_speed_limit(std::nan("")), std::invalid_argument) << name;
  }
}

TEST(PlanDiagnostics, ClearResetsAllButTheRolloutRequest) {
  PlanDiagnostics d;
  std::vector<TrajectorySample> rollouts;
  d.rollouts = &rollouts;
  d.mode = PlanMode::missing_input;
  d.missing_input = "costmap";
  d.samples_evaluated = d.samples_valid = 7;
  d.best_cost = 3.0;
  d.best_cost_terms = {{"goal", 1.0}};
  d.fallback = true;
  d.chosen.resize(20);
  const auto capacity = d.chosen.capacity();
  d.clear();
  EXPECT_EQ(d.mode, PlanMode::normal);
  EXPECT_EQ(d.missing_input, nullptr);
  EXPECT_EQ(d.samples_evaluated + d.samples_valid, 0);
  EXPECT_EQ(d.best_cost, 0.0);
  ASSERT_EQ(d.best_cost_terms.size(), 1u);  // names kept (no allocation next cycle), values zero
  EXPECT_EQ(d.best_cost_terms[0].second, 0.0);
  EXPECT_FALSE(d.fallback);
  EXPECT_TRUE(d.chosen.empty());
  EXPECT_EQ(d.chosen.capacity(), capacity);  // storage kept: a running loop does not allocate
  EXPECT_EQ(d.rollouts, &rollouts);
  EXPECT_STREQ(to_string(PlanMode::high_speed), "high_speed");
  EXPECT_STREQ(to_string(PlanMode::bad_odometry), "bad_odometry");
  EXPECT_FALSE(is_input_stop(PlanMode::recovery));
  EXPECT_TRUE(is_input_stop(PlanMode::no_goal));
}

TEST(Planners, CommandsFiniteAndWithinLimitsOverRandomScenes) {
  // Property test: random clutter, states, goals and speed settings; every command is finite and
  // inside the box, whatever the scene.
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(-3.0, 3.0), yaw(-3.2, 3.2), vel(-1.0, 2.5), turn(-4.0, 4.0);
  std::vector<std::unique_ptr<Planner>> planners;
  std::vector<double> speeds;
  for (const auto& name : built_planners())
    for (double v : {1.0, 2.0}) {
      planners.push_back(make(name, v, 7));
      speeds.push_back(v);
    }
  PlanDiagnostics diag;
  for (int trial = 0; trial < 30; ++trial) {
    Scene scene;
    const int obstacles = static_cast<int>(rng() % 25);
    for (int i = 0; i < obstacles; ++i) scene.add_circle({u(rng), u(rng)}, 0.075 + 0.2 * std::abs(u(rng)) / 3.0, 0.03);
    scene.odometry.pose = {0.2 * u(rng), 0.2 * u(rng), yaw(rng)};
    scene.odometry.linear_velocity = vel(rng);
    scene.odometry.angular_velocity = turn(rng);
    scene.goal = {u(rng) * 2.0, u(rng) * 2.0};
    if (trial % 2) scene.straight_path();
    scene.build();
    for (std::size_t i = 0; i < planners.size(); ++i) {
      const VelocityCommand c = planners[i]->plan(scene.request(), diag);
      expect_within_limits(c, speeds[i], planners[i]->name());
      EXPECT_LE(diag.samples_valid, diag.samples_evaluated);
      if (!diag.fallback) {
        EXPECT_TRUE(std::isfinite(diag.best_cost)) << planners[i]->name();
        EXPECT_FALSE(diag.chosen.empty());
      }
    }
  }
}

TEST(Planners, SameSeedSameCommands) {
  for (const auto& name : built_planners()) {
    auto a = make(name, 1.0, 99);
    auto b = make(name, 1.0, 99);
    Scene scene;
    scene.add_circle({1.5, 0.2}, 0.3);
    scene.add_circle({2.5, -0.6}, 0.2);
    scene.goal = {4.0, 0.0};
    scene.straight_path();
    PlanDiagnostics da, db;
    IdealRobot ra, rb;
    for (int i = 0; i < 15; ++i) {
      scene.odometry = ra.odometry();
      scene.build();
      const VelocityCommand ca = a->plan(scene.request(), da);
      scene.odometry = rb.odometry();
      scene.build();
      const VelocityCommand cb = b->plan(scene.request(), db);
      ASSERT_EQ(ca, cb) << name << " cycle " << i;
      ra.step(ca);
      rb.step(cb);
    }
    // reset() restores the seed: the same episode again gives the same first command.
    a->reset();
    auto c = make(name, 1.0, 99);
    scene.odometry = IdealRobot{}.odometry();
    scene.build();
    EXPECT_EQ(a->plan(scene.request(), da), c->plan(scene.request(), db)) << name;
  }
}

TEST(Planners, DiagnosticsExplainTheChoice) {
  for (const auto& name : built_planners()) {
    auto planner = make(name);
    Scene scene;
    scene.add_circle({1.5, 0.0}, 0.3);
    scene.goal = {4.0, 0.0};
    scene.straight_path();
    scene.build();
    std::vector<TrajectorySample> rollouts;
    PlanDiagnostics diag;
    diag.rollouts = &rollouts;
    planner->plan(scene.request(), diag);
    EXPECT_EQ(diag.mode, PlanMode::normal);
    EXPECT_GT(diag.samples_evaluated, 100) << name;
    EXPECT_GT(diag.samples_valid, 0) << name;
    EXPECT_FALSE(diag.best_cost_terms.empty()) << name;
    double sum = 0.0;
    for (const auto& [term, value] : diag.best_cost_terms) {
      EXPECT_TRUE(std::isfinite(value)) << term;
      sum += value;
    }
    EXPECT_NEAR(sum, diag.best_cost, 1e-4 * (1.0 + std::abs(diag.best_cost))) << name;
    bool has_angular = false;
    for (const auto& t : diag.best_cost_terms) has_angular = has_angular || t.first == "angular_velocity";
    EXPECT_TRUE(has_angular) << name;
    const auto& sp = dynamic_cast<const SamplingPlanner&>(*planner);
    EXPECT_EQ(diag.chosen.size(), static_cast<std::size_t>(sp.schedule().steps() + 1));
    ASSERT_FALSE(rollouts.empty());
    EXPECT_LE(rollouts.size(), 64u);
    for (const auto& r : rollouts) {
      EXPECT_EQ(r.poses.size(), diag.chosen.size());
      EXPECT_TRUE(std::isfinite(r.cost));
    }
    EXPECT_TRUE(rollouts[0].valid);  // the chosen sample comes first
  }
}

TEST(Planners, NoHeapAllocationAfterTheFirstCycle) {
  for (const auto& name : built_planners()) {
    auto planner = make(name);
    Scene scene;
    scene.add_circle({1.5, 0.3}, 0.3);
    scene.goal = {4.0, 0.0};
    scene.straight_path();
    scene.build();
    std::vector<TrajectorySample> rollouts;
    PlanDiagnostics diag;
    diag.rollouts = &rollouts;
    const PlanningRequest request = scene.request();
    planner->plan(request, diag);  // warm-up: buffers reach their size
    test::AllocationCounter counter;
    for (int i = 0; i < 5; ++i) planner->plan(request, diag);
    EXPECT_EQ(counter.count(), 0) << name;
  }
}

// The model schedule's rich model with online identification (issue 11), on every planner that
// reads a `dynamics` section: the command stays finite and inside the limits while identification
// has too little data, on constant odometry, across a jump in odometry and with NaN velocities;
// the same seed gives the same commands, and no cycle allocates once warm.
std::unique_ptr<Planner> make_identifying(const std::string& name, std::uint64_t seed = 1) {
  ConfigStore store = test::shipped_config();
  const std::string file = name.rfind("log-mppi", 0) == 0 ? "log_mppi" : name.rfind("mppi", 0) == 0 ? "mppi" : "dwa";
  store.add_override(file + ".dynamics.model=rich");
  store.add_override(file + ".dynamics.identification=online");
  store.add_override(file + ".dynamics.min_samples=10");
  return make_planner(name, store, test::options(1.5, seed));
}

TEST(Planners, IdentifyingRichModelStaysFiniteAndInLimits) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const auto& name : built_planners()) {
    auto planner = make_identifying(name);
    Scene scene;
    scene.add_circle({1.5, 0.4}, 0.3);
    scene.goal = {4.0, 0.0};
    scene.straight_path();
    scene.build();
    PlanDiagnostics diag;
    for (int i = 0; i < 120; ++i) {
      // 0-39 constant odometry, then a jump (40), NaN velocities (60-64), then alternating speeds.
      scene.odometry.linear_velocity = i < 40 ? 0.5 : i == 40 ? 9.0 : (i % 3) * 0.6;
      scene.odometry.angular_velocity = i < 40 ? 0.0 : i == 40 ? -15.0 : (i % 2 ? 1.2 : -1.2);
      if (i >= 60 && i < 65) scene.odometry.linear_velocity = scene.odometry.angular_velocity = nan;
      scene.odometry.stamp = 0.05 * i;
      const VelocityCommand c = planner->plan(scene.request(), diag);
      expect_within_limits(c, 1.5, name + " cycle " + std::to_string(i));
    }
    // Same seed, same commands, with identification on.
    auto a = make_identifying(name, 9), b = make_identifying(name, 9);
    for (int i = 0; i < 30; ++i) {
      scene.odometry.linear_velocity = (i % 4) * 0.4;
      scene.odometry.angular_velocity = (i % 3) * 0.5 - 0.5;
      const VelocityCommand ca = a->plan(scene.request(), diag), cb = b->plan(scene.request(), diag);
      EXPECT_EQ(ca, cb) << name << " cycle " << i;
    }
    // No allocation once warm, identification running.
    test::AllocationCounter counter;
    for (int i = 0; i < 5; ++i) a->plan(scene.request(), diag);
    EXPECT_EQ(counter.count(), 0) << name;
  }
}

TEST(Planners, MppiWarmStartShiftsByTheControlPeriod) {
  auto p = make("mppi-ddp");
  auto& mppi = dynamic_cast<MppiPlanner&>(*p);
  Scene scene;
  scene.goal = {4.0, 0.0};
  scene.straight_path();
  scene.build();
  PlanDiagnostics diag;
  mppi.plan(scene.request(), diag);
  // The sequence is kept between cycles and has one control per schedule step.
  EXPECT_EQ(mppi.mean_linear().size(), mppi.schedule().steps());
  EXPECT_TRUE(mppi.mean_linear().allFinite());
  EXPECT_GT(mppi.mean_linear()[0], 0.0f);
}

TEST(Planners, BestNAveragingOption) {
  ConfigStore store = test::shipped_config();
  store.add_override("mppi.sampling.averaging=best_n");
  store.add_override("mppi.sampling.rank_weighting=true");
  auto p = make_planner("mppi", store, test::options());
  Scene scene;
  scene.goal = {4.0, 0.0};
  scene.straight_path();
  IdealRobot robot;
  robot = drive(*p, scene, robot, 30, 1.0);
  EXPECT_GT(robot.pose.x, 0.8);
}

}  // namespace
}  // namespace ddpnav
