// Unit tests of the standalone DDP system (planner "ddp") on synthetic scenes built from obstacle
// points, driven in a closed loop through an ideal diff-drive model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "model/motion_model.hpp"
#include "model/robot_spec.hpp"
#include "perception/distance_field.hpp"
#include "planning/ddp_system_config.hpp"
#include "planning/ddp_system_modes.hpp"
#include "planning/ddp_system_planner.hpp"
#include "planning/planner_registry.hpp"
#include "planning_test_util.hpp"

namespace ddpnav {
namespace {

ConfigNode ddp_yaml() { return ConfigNode::load_file(std::string(DDPNAV_SOURCE_DIR) + "/config/ddp.yaml"); }
DdpSystemConfig default_config() { return DdpSystemConfig::from_config(ddp_yaml()); }

PlannerOptions options(double max_speed, std::uint64_t seed = 1) {
  PlannerOptions o;
  o.max_speed = max_speed;
  o.seed = seed;
  o.robot = RobotSpec::from_config(ConfigNode::load_file(std::string(DDPNAV_SOURCE_DIR) + "/config/robot.yaml"));
  return o;
}

double body_clearance(const std::vector<Vec2>& points, const Pose2& pose, const RectangleFootprint& fp) {
  double best = 1e9;
  for (const Vec2& p : points) best = std::min(best, distance_to_rectangle(p, pose, fp));
  return best;
}

std::vector<Vec2> straight_path(Vec2 a, Vec2 b) {
  std::vector<Vec2> path;
  const double len = distance(a, b);
  const int n = std::max(1, static_cast<int>(len / 0.1));
  for (int i = 0; i <= n; ++i) path.push_back(a + (b - a) * (static_cast<double>(i) / n));
  return path;
}

/// A closed loop: the planner's command drives an ideal diff-drive plant for 0.05 s per cycle.
struct Loop {
  std::vector<Vec2> points;
  DistanceField field{test::test_field_config()};
  Odometry odom;
  Vec2 goal;
  std::vector<Vec2> path;
  PlanningRequest request;
  PlanDiagnostics diagnostics;
  MotionState state;
  RobotSpec robot;
  double max_speed;

  Loop(std::vector<Vec2> pts, Pose2 start, Vec2 g, const RobotSpec& spec, double v_max)
      : points(std::move(pts)), goal(g), robot(spec), max_speed(v_max) {
    state.x = start.x;
    state.y = start.y;
    state.yaw = start.yaw;
    path.reserve(1024);
  }

  /// Builds this cycle's request from the plant state.
  const PlanningRequest& sense() {
    odom.pose = state.pose();
    odom.linear_velocity = state.v;
    odom.angular_velocity = state.w;
    field.build(points, odom.pose.position());
    path = straight_path(odom.pose.position(), goal);
    const double ahead = 2.0 * max_speed + 1.0;
    const Vec2 to_goal = goal - odom.pose.position();
    const double d = to_goal.norm();
    request.odometry = &odom;
    request.distance_field = &field;
    request.obstacle_points = &points;
    request.local_goal = d > ahead ? odom.pose.position() + to_goal * (ahead / d) : goal;
    request.global_goal = goal;
    request.global_path = &path;
    request.time_step = 0.05;
    return request;
  }

  void apply(const VelocityCommand& c) {
    const DiffDriveModel model(robot.limits);
    for (int i = 0; i < 5; ++i) model.step(state, {c.linear, c.angular}, 0.01, true);
    odom.stamp += 0.05;
  }
};

TEST(DdpSystemConfig, ShippedFileLoadsWithPaperDefaults) {
  const DdpSystemConfig c = default_config();
  EXPECT_EQ(c.selection.best_count, 10);
  EXPECT_DOUBLE_EQ(c.selection.temperature, 1.0);
  EXPECT_DOUBLE_EQ(c.sampling.linear_stddev, 0.05);
  EXPECT_DOUBLE_EQ(c.transitions.high_to_low_gain, 0.5);
  EXPECT_DOUBLE_EQ(c.transitions.low_to_brake_speed, 0.15);
  EXPECT_DOUBLE_EQ(c.compute_budget_ms, 0.0);
  DdpSystemPlanner planner(c, options(1.5));
  const FidelitySchedule& s = planner.schedule();
  ASSERT_EQ(s.steps(), 20);
  EXPECT_NEAR(s.horizon(), 2.0, 1e-12);
  EXPECT_NEAR(s.step(0).interval, 2.0 * std::pow(1.0 / 20.0, 1.7), 1e-12);  // 0.0123 s
  EXPECT_EQ(s.step(0).collision_points, 16);
  EXPECT_EQ(s.step(10).collision_points, static_cast<int>(std::ceil(16 * (1.0 - std::pow(0.5, 1.7)))));  // 12
  EXPECT_NEAR(planner.mode_max_speed(DdpMode::low_speed), 0.75, 1e-12);
}

/// Sets `section.key` of ddp.yaml to a different in-range value for each entry of `table` and checks
/// that exactly the declared member takes it: the table is the one place a key meets its member.
template <class S, class Part>
int expect_each_key_fills_its_member(const std::string& section, const ParamTable<S>& table, Part part) {
  int checked = 0;
  for (const Param<S>& p : table) {
    const DdpSystemConfig base = default_config();
    std::ostringstream text;
    text.precision(17);
    double expected = 0.0;
    if (const auto* d = std::get_if<double S::*>(&p.member)) {
      const double old = part(base).*(*d);
      expected = old < p.max ? old + 0.01 * (p.max - old) : old - 0.01 * (old - p.min);
      text << expected;
    } else if (const auto* i = std::get_if<int S::*>(&p.member)) {
      const int old = part(base).*(*i);
      expected = old < p.max ? old + 1 : old - 1;
      text << expected;
    } else {
      expected = part(base).*std::get<bool S::*>(p.member) ? 0.0 : 1.0;
      text << (expected != 0.0 ? "true" : "false");
    }
    ConfigStore store(std::string(DDPNAV_SOURCE_DIR) + "/config");
    store.add_override("ddp." + (section.empty() ? "" : section + ".") + p.key + "=" + text.str());
    const DdpSystemConfig changed = DdpSystemConfig::from_config(store.get("ddp"));
    double got = 0.0;
    if (const auto* d = std::get_if<double S::*>(&p.member)) got = part(changed).*(*d);
    else if (const auto* i = std::get_if<int S::*>(&p.member)) got = part(changed).*(*i);
    else got = part(changed).*std::get<bool S::*>(p.member) ? 1.0 : 0.0;
    EXPECT_DOUBLE_EQ(got, expected) << section << "." << p.key;
    ++checked;
  }
  return checked;
}

TEST(DdpSystemConfig, EachDeclaredKeyFillsItsMember) {
  const DdpParamTables& t = ddp_param_tables();
  int n = 0;
  n += expect_each_key_fills_its_member("sampling", t.sampling, [](const DdpSystemConfig& c) { return c.sampling; });
  n += expect_each_key_fills_its_member("selection", t.selection, [](const DdpSystemConfig& c) { return c.selection; });
  n += expect_each_key_fills_its_member("costs", t.costs, [](const DdpSystemConfig& c) { return c.costs; });
  n += expect_each_key_fills_its_member("modes.high_speed", t.mode, [](const DdpSystemConfig& c) { return c.high_speed; });
  n += expect_each_key_fills_its_member("modes.low_speed", t.mode, [](const DdpSystemConfig& c) { return c.low_speed; });
  n += expect_each_key_fills_its_member("modes.recovery", t.recovery_mode,
                                        [](const DdpSystemConfig& c) { return c.recovery_mode; });
  n += expect_each_key_fills_its_member("transitions", t.transitions, [](const DdpSystemConfig& c) { return c.transitions; });
  n += expect_each_key_fills_its_member("recovery", t.recovery, [](const DdpSystemConfig& c) { return c.recovery; });
  n += expect_each_key_fills_its_member("turn_in_place", t.turn, [](const DdpSystemConfig& c) { return c.turn; });
  n += expect_each_key_fills_its_member("slowdown", t.slowdown, [](const DdpSystemConfig& c) { return c.slowdown; });
  n += expect_each_key_fills_its_member("collision", t.collision, [](const DdpSystemConfig& c) { return c; });
  n += expect_each_key_fills_its_member("", t.top_level, [](const DdpSystemConfig& c) { return c; });
  EXPECT_EQ(n, 83);  // every number and flag of ddp.yaml outside schedule, latency and the per-term lists
}

TEST(DdpSystemConfig, TruncatedStepCostRampsToTheFullCostWithTheMaxSpeed) {
  // costs.truncated_step_cost applies up to truncated_full_cost_from and rises linearly to 1 (as
  // much as touching) at truncated_full_cost_at; from >= at is a step at `at`.
  DdpCostParameters c;
  c.truncated_step_cost = 0.2;
  c.truncated_full_cost_from = 1.5;
  c.truncated_full_cost_at = 2.0;
  EXPECT_DOUBLE_EQ(c.resolved_truncated_step_cost(1.0), 0.2);
  EXPECT_DOUBLE_EQ(c.resolved_truncated_step_cost(1.5), 0.2);
  EXPECT_DOUBLE_EQ(c.resolved_truncated_step_cost(1.75), 0.6);
  EXPECT_DOUBLE_EQ(c.resolved_truncated_step_cost(2.0), 1.0);
  EXPECT_DOUBLE_EQ(c.resolved_truncated_step_cost(3.0), 1.0);
  c.truncated_full_cost_from = 2.0;
  EXPECT_DOUBLE_EQ(c.resolved_truncated_step_cost(1.99), 0.2);
  EXPECT_DOUBLE_EQ(c.resolved_truncated_step_cost(2.0), 1.0);
  c.truncated_step_cost = 1.0;  // the paper-like rule at every speed
  EXPECT_DOUBLE_EQ(c.resolved_truncated_step_cost(1.0), 1.0);
}

TEST(DdpSystemConfig, BadValueNamesFileKeyAndRange) {
  ConfigStore store(std::string(DDPNAV_SOURCE_DIR) + "/config");
  store.add_override("ddp.sampling.linear_stddev=-1");
  try {
    make_ddp_system_planner(store, options(1.0));
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("ddp.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("sampling.linear_stddev"), std::string::npos) << what;
    EXPECT_NE(what.find("[0, 2]"), std::string::npos) << what;
  }
}

TEST(DdpSystemConfig, RegisteredAsDdpInTheRegistry) {
  ConfigStore store(std::string(DDPNAV_SOURCE_DIR) + "/config");
  auto planner = make_planner("ddp", store, options(1.5));
  ASSERT_NE(planner, nullptr);
  EXPECT_EQ(planner->name(), "ddp");
}

TEST(DdpModeMachine, SwitchesOnTheTimedSpeedThresholdsOfThePaper) {
  const DdpTransitionParameters p = default_config().transitions;
  // v_max = 1.5, v_low = 0.75: high -> low below 0.85 m/s, low -> high at 0.7 m/s, brake below 0.15.
  const DdpModeThresholds th = DdpModeThresholds::resolve(p, 1.5, 0.75);
  EXPECT_NEAR(th.high_to_low, 0.85, 1e-12);
  EXPECT_NEAR(th.low_to_high, 0.70, 1e-12);
  DdpModeMachine m(p, th, 6.0);
  // 0.45 s under the threshold is not enough; a fast cycle resets the timer.
  for (int i = 0; i < 9; ++i) EXPECT_EQ(m.update(0.8, 0.05, 0.0), DdpMode::high_speed);
  EXPECT_EQ(m.update(1.2, 0.05, 0.0), DdpMode::high_speed);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(m.update(0.8, 0.05, 0.0), DdpMode::high_speed);
  EXPECT_EQ(m.update(0.8, 0.05, 0.0), DdpMode::low_speed);  // the 10th cycle: 0.5 s
  // Low -> high after 0.5 s at >= 0.7 m/s.
  for (int i = 0; i < 9; ++i) EXPECT_EQ(m.update(0.72, 0.05, 0.0), DdpMode::low_speed);
  EXPECT_EQ(m.update(0.72, 0.05, 0.0), DdpMode::high_speed);
  // Back to low, then stuck under 0.15 m/s for 0.5 s -> brake; stopped -> recovery.
  for (int i = 0; i < 10; ++i) m.update(0.3, 0.05, 0.0);
  ASSERT_EQ(m.mode(), DdpMode::low_speed);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(m.update(0.1, 0.05, 0.0), DdpMode::low_speed);
  EXPECT_EQ(m.update(0.1, 0.05, 0.0), DdpMode::brake);
  EXPECT_EQ(m.update(0.08, 0.05, 0.0), DdpMode::brake);
  EXPECT_EQ(m.update(0.01, 0.05, 0.0), DdpMode::recovery);
  // Recovery always ends: after max_time (6 s) the machine hands back to low speed.
  int cycles = 0;
  while (m.update(0.0, 0.05, 0.0) == DdpMode::recovery) ++cycles;
  EXPECT_EQ(cycles, 119);
  EXPECT_EQ(m.mode(), DdpMode::low_speed);
}

TEST(DdpModeMachine, BrakeEndsAfterItsMaximumTimeEvenIfTheRobotKeepsMoving) {
  const DdpTransitionParameters p = default_config().transitions;
  DdpModeMachine m(p, DdpModeThresholds::resolve(p, 1.0, 0.5), 6.0);
  m.force(DdpMode::brake);
  int cycles = 0;
  while (m.update(0.5, 0.05, 0.0) == DdpMode::brake) ++cycles;
  EXPECT_EQ(cycles, 19);  // 1.0 s
  EXPECT_EQ(m.mode(), DdpMode::recovery);
}

TEST(DdpModeMachine, LowSpeedLeavesWhenTheRobotDrivesItsOwnNearCapCommand) {
  DdpTransitionParameters p = default_config().transitions;
  p.low_to_high_command_gain = 0.95;
  p.low_to_high_saturation = 0.85;
  // v_max = 1.0, v_low = 0.5: the fixed way up is 0.475 m/s, above the 0.46 m/s low speed commands.
  const DdpModeThresholds th = DdpModeThresholds::resolve(p, 1.0, 0.5);
  EXPECT_NEAR(th.low_saturated, 0.425, 1e-12);
  DdpModeMachine m(p, th, 6.0);
  m.force(DdpMode::low_speed);
  // Low speed slowed by clutter (command 0.30 m/s, driven exactly): stays low.
  for (int i = 0; i < 40; ++i) EXPECT_EQ(m.update(0.30, 0.05, 0.30), DdpMode::low_speed);
  // A near-cap command the robot has not reached yet (0.40 < 0.95 x 0.46): stays low.
  for (int i = 0; i < 40; ++i) EXPECT_EQ(m.update(0.40, 0.05, 0.46), DdpMode::low_speed);
  // Driving it for 0.5 s: high speed, under the fixed threshold.
  for (int i = 0; i < 9; ++i) EXPECT_EQ(m.update(0.45, 0.05, 0.46), DdpMode::low_speed);
  EXPECT_EQ(m.update(0.45, 0.05, 0.46), DdpMode::high_speed);
  // A non-finite command never counts.
  m.force(DdpMode::low_speed);
  for (int i = 0; i < 40; ++i) EXPECT_EQ(m.update(0.45, 0.05, std::nan("")), DdpMode::low_speed);
  // Gain 0 switches the rule off: the paper's fixed threshold alone.
  p.low_to_high_command_gain = 0.0;
  DdpModeMachine off(p, th, 6.0);
  off.force(DdpMode::low_speed);
  for (int i = 0; i < 40; ++i) EXPECT_EQ(off.update(0.46, 0.05, 0.46), DdpMode::low_speed);
}

TEST(DdpModeMachine, LowToHighStaysReachableAtOneMetrePerSecond) {
  const DdpTransitionParameters p = default_config().transitions;
  // 0.8 * 0.5 + 0.1 = 0.5 = v_low: a plant settling a hair under its command would never go up.
  const DdpModeThresholds th = DdpModeThresholds::resolve(p, 1.0, 0.5);
  EXPECT_NEAR(th.low_to_high, 0.475, 1e-12);
}

TEST(DdpSystemPlanner, FreeSpaceDrivesToTheGoal) {
  const PlannerOptions o = options(1.5);
  DdpSystemPlanner planner(default_config(), o);
  // A few far points so that the field is not empty.
  Loop loop({{-5.0, 5.0}, {-5.0, -5.0}}, {0.0, 0.0, 0.0}, {8.0, 0.0}, o.robot, 1.5);
  const VelocityCommand first = planner.plan(loop.sense(), loop.diagnostics);
  EXPECT_GT(first.linear, 0.5);
  EXPECT_LT(std::abs(first.angular), 0.3);
  EXPECT_EQ(loop.diagnostics.mode, PlanMode::high_speed);
  loop.apply(first);
  int cycles = 1;
  for (; cycles < 400 && distance(loop.state.pose().position(), loop.goal) > 0.3; ++cycles)
    loop.apply(planner.plan(loop.sense(), loop.diagnostics));
  EXPECT_LT(distance(loop.state.pose().position(), loop.goal), 0.3);
  // 8 m at up to 1.5 m/s: the robot keeps speed in open space (well under 2x the straight-line time).
  EXPECT_LT(cycles * 0.05, 2.0 * 8.0 / 1.5);
}

TEST(DdpSystemPlanner, ClearanceSlowdownNeverCapsBelowItsMinimumSpeed) {
  // A wall 0.33 m to the left along a straight corridor: body clearance ~0.12 m, inside the
  // slowdown ramp (0.05 .. 0.3 m), so the fraction rule caps the speed near 0.7 v_max.
  const PlannerOptions o = options(1.0);
  std::vector<Vec2> pts;
  for (double x = -2.0; x <= 8.0; x += 0.05) pts.push_back({x, 0.33});
  auto fastest_over = [&](double min_speed) {
    DdpSystemConfig c = default_config();
    c.slowdown.min_speed = min_speed;
    DdpSystemPlanner planner(c, o);
    Loop loop(pts, {0.0, 0.0, 0.0}, {8.0, 0.0}, o.robot, 1.0);
    double fastest = 0.0;
    for (int i = 0; i < 20; ++i) {
      const VelocityCommand cmd = planner.plan(loop.sense(), loop.diagnostics);
      loop.apply(cmd);
      fastest = std::max(fastest, cmd.linear);
      EXPECT_LE(cmd.linear, 1.0 + 1e-9) << "cycle " << i;
      EXPECT_GT(body_clearance(pts, loop.state.pose(), o.robot.footprint), 0.0) << "cycle " << i;
    }
    return fastest;
  };
  const double capped = fastest_over(0.0);
  const double floored = fastest_over(1.0);
  std::printf("fastest command in the first second: %.3f m/s capped, %.3f m/s floored\n", capped, floored);
  EXPECT_LT(capped, 0.85);
  EXPECT_GT(floored, capped + 0.08);
}

TEST(DdpSystemPlanner, TurnsTowardASidewaysGoal) {
  const PlannerOptions o = options(1.0);
  DdpSystemPlanner planner(default_config(), o);
  Loop loop({{-5.0, -5.0}}, {0.0, 0.0, 0.0}, {0.0, 6.0}, o.robot, 1.0);
  const VelocityCommand c = planner.plan(loop.sense(), loop.diagnostics);
  EXPECT_GT(c.angular, 0.5);  // left, toward +y
}

std::vector<Vec2> wall(double x, double y0, double y1) {
  std::vector<Vec2> pts;
  for (double y = y0; y <= y1 + 1e-9; y += 0.05) pts.push_back({x, y});
  return pts;
}

TEST(DdpSystemPlanner, NeverDrivesIntoAWallBetweenItAndTheGoal) {
  for (double v_max : {1.0, 2.0}) {
    const PlannerOptions o = options(v_max);
    DdpSystemPlanner planner(default_config(), o);
    // A 6 m wall 1.5 m ahead, the goal straight behind it.
    Loop loop(wall(1.5, -3.0, 3.0), {0.0, 0.0, 0.0}, {4.0, 0.0}, o.robot, v_max);
    double min_clear = 1e9;
    for (int i = 0; i < 300; ++i) {
      const VelocityCommand c = planner.plan(loop.sense(), loop.diagnostics);
      ASSERT_TRUE(std::isfinite(c.linear) && std::isfinite(c.angular));
      loop.apply(c);
      min_clear = std::min(min_clear, body_clearance(loop.points, loop.state.pose(), o.robot.footprint));
    }
    EXPECT_GT(min_clear, 0.0) << "v_max " << v_max;
  }
}

TEST(DdpSystemPlanner, NoValidSampleGivesASafeStopThenOnlySafeMoves) {
  const PlannerOptions o = options(1.5);
  DdpSystemPlanner planner(default_config(), o);
  // A closed ring of radius 0.40 m: the robot can turn in place (circumscribed radius 0.333) but
  // any 0.1 m of forward travel puts a front corner (0.414 m from the centre) into it.
  std::vector<Vec2> ring;
  for (int i = 0; i < 120; ++i) {
    const double a = 2.0 * std::numbers::pi * i / 120.0;
    ring.push_back({0.40 * std::cos(a), 0.40 * std::sin(a)});
  }
  Loop loop(ring, {0.0, 0.0, 0.0}, {5.0, 0.0}, o.robot, 1.5);
  const VelocityCommand first = planner.plan(loop.sense(), loop.diagnostics);
  EXPECT_EQ(first.linear, 0.0);
  EXPECT_EQ(first.angular, 0.0);
  EXPECT_TRUE(loop.diagnostics.fallback);
  EXPECT_EQ(loop.diagnostics.samples_valid, 0);
  EXPECT_EQ(loop.diagnostics.mode, PlanMode::brake);
  bool saw_recovery = false;
  for (int i = 0; i < 200; ++i) {
    const VelocityCommand c = planner.plan(loop.sense(), loop.diagnostics);
    saw_recovery = saw_recovery || loop.diagnostics.mode == PlanMode::recovery;
    loop.apply(c);
    ASSERT_GT(body_clearance(ring, loop.state.pose(), o.robot.footprint), 0.0) << "cycle " << i;
    EXPECT_LT(distance(loop.state.pose().position(), {0.0, 0.0}), 0.06) << "cycle " << i;
  }
  EXPECT_TRUE(saw_recovery);
}

// The points of a box 4.5 cm wider than the body on each side, its front wall 9 cm ahead of the
// body and its back wall 20 cm behind: a turn in place swings a corner into a side wall.
std::vector<Vec2> pinning_box(const RectangleFootprint& body) {
  const double hl = body.half_length(), side = body.half_width() + 0.045;
  std::vector<Vec2> pts;
  for (double x = -hl - 0.2; x <= hl + 0.09 + 1e-9; x += 0.02) {
    pts.push_back({x, side});
    pts.push_back({x, -side});
  }
  for (double y = -side; y <= side + 1e-9; y += 0.02) {
    pts.push_back({hl + 0.09, y});
    pts.push_back({-hl - 0.2, y});
  }
  return pts;
}

TEST(DdpSystemPlanner, RecoveryCreepsOutWhenPinnedOnEverySide) {
  const PlannerOptions o = options(1.0);
  DdpSystemPlanner planner(default_config(), o);
  // A box 4.5 cm wider than the body on each side: turning in place swings a corner into a side
  // wall, a wall 9 cm ahead leaves no sample its minimum length, one 20 cm behind blocks the
  // 0.3 m back-up. Only a short creep back is clear; the goal is ahead, past the front wall.
  const std::vector<Vec2> pts = pinning_box(o.robot.footprint);
  Loop loop(pts, {0.0, 0.0, 0.0}, {5.0, 0.0}, o.robot, 1.0);
  double moved = 0.0;
  for (int i = 0; i < 300; ++i) {
    loop.apply(planner.plan(loop.sense(), loop.diagnostics));
    ASSERT_GT(body_clearance(pts, loop.state.pose(), o.robot.footprint), 0.0) << "cycle " << i;
    moved = std::max(moved, distance(loop.state.pose().position(), {0.0, 0.0}));
  }
  EXPECT_GT(moved, 0.03);  // it used to stand still until the episode timed out
}

/// Pinned in a box 4.5 cm wider than the body on each side, with a wall 9 cm ahead, one `behind` m
/// behind, the goal behind it and the start `yaw` rad off the box's axis: recovery turns, the turn
/// swings a corner into a side wall after a few degrees each way, and the 0.3 m back-up is
/// blocked. Returns the farthest the robot gets back along -x in `cycles` cycles.
double backed_up_in_a_box(double short_reverse, double behind, double yaw, int cycles, double& min_clear,
                          int& reverse_cycles, double side_extra = 0.045, double front = 0.09) {
  const PlannerOptions o = options(1.0);
  DdpSystemConfig cfg = default_config();
  cfg.recovery.short_reverse_distance = short_reverse;
  DdpSystemPlanner planner(cfg, o);
  const double hl = o.robot.footprint.half_length(), side = o.robot.footprint.half_width() + side_extra;
  std::vector<Vec2> pts;
  for (double x = -hl - behind; x <= hl + front + 1e-9; x += 0.02) {
    pts.push_back({x, side});
    pts.push_back({x, -side});
  }
  for (double y = -side; y <= side + 1e-9; y += 0.02) {
    pts.push_back({hl + front, y});
    pts.push_back({-hl - behind, y});
  }
  Loop loop(pts, {0.0, 0.0, yaw}, {-5.0, 0.3}, o.robot, 1.0);
  double backed = 0.0;
  min_clear = 1e9;
  reverse_cycles = 0;
  for (int i = 0; i < cycles; ++i) {
    const VelocityCommand c = planner.plan(loop.sense(), loop.diagnostics);
    if (loop.diagnostics.mode == PlanMode::recovery && c.linear < -0.1) ++reverse_cycles;
    loop.apply(c);
    min_clear = std::min(min_clear, body_clearance(pts, loop.state.pose(), o.robot.footprint));
    backed = std::max(backed, -loop.state.x);
  }
  return backed;
}

TEST(DdpSystemPlanner, ShortBackUpFreesARobotWhoseTurnOnlyWiggles) {
  // Side walls that let the body turn about 0.6 rad, a wall 0.25 m behind (the 0.3 m back-up is
  // blocked) and the goal behind: the turn is clear only a few degrees at a time, alternately each
  // way. Without the short back-up the robot wiggles and creeps ~7 cm; with it, it backs up as far
  // as the check allows (the barn:242 trap under ideal).
  const PlannerOptions o = options(1.0);
  const double hl = o.robot.footprint.half_length(), hw = o.robot.footprint.half_width();
  const double side_extra = hl * std::sin(0.6) + hw * std::cos(0.6) - hw;
  double off_clear = 0.0, on_clear = 0.0;
  int off_reverse = 0, on_reverse = 0;
  const double off = backed_up_in_a_box(0.0, 0.25, 0.0, 300, off_clear, off_reverse, side_extra, 0.09);
  const double on = backed_up_in_a_box(0.05, 0.25, 0.0, 300, on_clear, on_reverse, side_extra, 0.09);
  EXPECT_LT(off, 0.1);
  EXPECT_GT(on, 0.13);
  EXPECT_GT(off_clear, 0.0);
  EXPECT_GT(on_clear, 0.0);
}

TEST(DdpSystemPlanner, RecoveryTurnsTowardAPathBehindTheRobot) {
  const PlannerOptions o = options(1.0);
  DdpSystemPlanner planner(default_config(), o);
  // A dead end: walls left, right and ahead, open behind; the goal is behind the robot.
  std::vector<Vec2> pts = wall(0.55, -0.6, 0.6);
  for (double x = -1.5; x <= 0.55; x += 0.05) {
    pts.push_back({x, 0.6});
    pts.push_back({x, -0.6});
  }
  Loop loop(pts, {0.0, 0.0, 0.0}, {-4.0, 0.0}, o.robot, 1.0);
  double min_clear = 1e9;
  for (int i = 0; i < 400 && distance(loop.state.pose().position(), loop.goal) > 0.5; ++i) {
    loop.apply(planner.plan(loop.sense(), loop.diagnostics));
    min_clear = std::min(min_clear, body_clearance(pts, loop.state.pose(), o.robot.footprint));
  }
  EXPECT_LT(distance(loop.state.pose().position(), loop.goal), 0.5);
  EXPECT_GT(min_clear, 0.0);
}

/// Cycles until the robot, stopped in a corridor 0.9 m wide facing +x with the goal 4 m behind it,
/// is 1 m on its way back (or `cycles`), with turn_in_place.heading_error = `turn` (0 = off).
int cycles_to_turn_back_in_a_corridor(double turn, int cycles, double& min_clear, bool& first_turned_in_place) {
  const PlannerOptions o = options(1.0);
  DdpSystemConfig cfg = default_config();
  cfg.turn.heading_error = turn;
  DdpSystemPlanner planner(cfg, o);
  // The body's corners sweep a 0.333 m circle: it can turn in place with 0.12 m to spare, but no
  // arc of the sampled modes fits a U-turn between the walls.
  std::vector<Vec2> pts;
  for (double x = -6.0; x <= 3.0; x += 0.05) {
    pts.push_back({x, 0.45});
    pts.push_back({x, -0.45});
  }
  Loop loop(pts, {0.0, 0.0, 0.0}, {-4.0, 0.0}, o.robot, 1.0);
  min_clear = 1e9;
  int i = 0;
  for (; i < cycles && loop.state.x > -1.0; ++i) {
    const VelocityCommand c = planner.plan(loop.sense(), loop.diagnostics);
    if (i == 0) first_turned_in_place = c.linear == 0.0 && std::abs(c.angular) > 1.0 &&
                                        loop.diagnostics.mode == PlanMode::high_speed;
    loop.apply(c);
    min_clear = std::min(min_clear, body_clearance(pts, loop.state.pose(), o.robot.footprint));
  }
  return i;
}

TEST(DdpSystemPlanner, TurnsInPlaceWhenThePathLiesBehindASlowRobot) {
  // Without the turn the sampled modes cannot turn round (a sample must travel min_length): low
  // speed, brake, then recovery turns (the tail of slow episodes at 1.0 m/s, barn:242).
  double off_clear = 0.0, on_clear = 0.0;
  bool off_turned = true, on_turned = false;
  const int off = cycles_to_turn_back_in_a_corridor(0.0, 400, off_clear, off_turned);
  const int on = cycles_to_turn_back_in_a_corridor(1.5, 400, on_clear, on_turned);
  std::printf("1 m back down the corridor after %d cycles without the turn in place, %d with it\n", off, on);
  EXPECT_FALSE(off_turned);
  EXPECT_TRUE(on_turned);
  EXPECT_LT(on, 400);
  EXPECT_LT(on + 10, off);  // half a second sooner at least (82 against 62 cycles when written)
  EXPECT_GT(off_clear, 0.0);
  EXPECT_GT(on_clear, 0.0);
}

TEST(DdpSystemPlanner, TurnInPlaceNeverSwingsACornerIntoAWall) {
  // The box of RecoveryCreepsOutWhenPinnedOnEverySide, the goal behind the robot: a turn in place
  // would swing a corner into a side wall, so it is never begun.
  const PlannerOptions o = options(1.0);
  DdpSystemConfig cfg = default_config();
  cfg.turn.heading_error = 1.5;
  DdpSystemPlanner planner(cfg, o);
  const std::vector<Vec2> pts = pinning_box(o.robot.footprint);
  Loop loop(pts, {0.0, 0.0, 0.0}, {-5.0, 0.0}, o.robot, 1.0);
  for (int i = 0; i < 300; ++i) {
    const VelocityCommand c = planner.plan(loop.sense(), loop.diagnostics);
    const bool sampled_mode = loop.diagnostics.mode == PlanMode::high_speed || loop.diagnostics.mode == PlanMode::low_speed;
    EXPECT_FALSE(sampled_mode && c.linear == 0.0 && c.angular != 0.0) << "cycle " << i;
    loop.apply(c);
    ASSERT_GT(body_clearance(pts, loop.state.pose(), o.robot.footprint), 0.0) << "cycle " << i;
  }
}

/// Points on the outline of a cylinder (radius r, every ~1 cm): a scan's view of a BARN obstacle.
void add_cylinder(std::vector<Vec2>& pts, Vec2 c, double r) {
  for (int i = 0; i < 48; ++i) {
    const double a = 2.0 * std::numbers::pi * i / 48.0;
    pts.push_back({c.x + r * std::cos(a), c.y + r * std::sin(a)});
  }
}

/// The farthest the robot backs up (along -x from its start) within `cycles` cycles, beside a row
/// of BARN cylinders 6 cm from its right side, with one 5 cm ahead of its right front corner.
double backed_up_beside_a_row_of_cylinders(bool dense, int cycles, double& min_clear) {
  const PlannerOptions o = options(2.0);
  DdpSystemConfig cfg = default_config();
  cfg.recovery.dense_move_check = dense;
  DdpSystemPlanner planner(cfg, o);
  const double hl = o.robot.footprint.half_length(), hw = o.robot.footprint.half_width();
  constexpr double r = 0.075;
  std::vector<Vec2> pts;
  for (double x = -2.0; x <= 1.0; x += 0.15) add_cylinder(pts, {x, -(hw + 0.06 + r)}, r);
  add_cylinder(pts, {hl + 0.05 + r, -hw + 0.03}, r);
  // The goal is ahead and to the left, past the cylinder: the robot cannot turn in place (a corner
  // swings into the row after ~0.2 rad), and 10 cm of forward travel hit the cylinder ahead.
  Loop loop(pts, {0.0, 0.0, 0.0}, {4.0, 1.0}, o.robot, 2.0);
  double backed = 0.0;
  min_clear = 1e9;
  for (int i = 0; i < cycles; ++i) {
    loop.apply(planner.plan(loop.sense(), loop.diagnostics));
    min_clear = std::min(min_clear, body_clearance(pts, loop.state.pose(), o.robot.footprint));
    backed = std::max(backed, -loop.state.x);
  }
  return backed;
}

TEST(DdpSystemPlanner, DenseMoveCheckLetsTheBackUpRunBesideARowOfCylinders) {
  // The 16 footprint points bound the body's clearance 0-4 cm below its true 6 cm beside the row,
  // so the back-up check (margin 2 cm) failed after a step or two (barn:209 under field); 64
  // outline points bound it within millimetres and the back-up runs its length.
  double coarse_clear = 0.0, dense_clear = 0.0;
  const double coarse = backed_up_beside_a_row_of_cylinders(false, 120, coarse_clear);
  const double dense = backed_up_beside_a_row_of_cylinders(true, 120, dense_clear);
  EXPECT_GT(dense, 0.15);
  EXPECT_GT(dense, coarse + 0.1);
  EXPECT_GT(coarse_clear, 0.0);
  EXPECT_GT(dense_clear, 0.0);
}

TEST(DdpSystemPlanner, RecoveryBegunAgainAtOneSpotReportsTheWayBlocked) {
  // The ring of NoValidSampleGivesASafeStopThenOnlySafeMoves: no way out, so recovery hands back
  // to low speed after max_time and begins again at the same spot, again and again.
  std::vector<Vec2> ring;
  for (int i = 0; i < 120; ++i) {
    const double a = 2.0 * std::numbers::pi * i / 120.0;
    ring.push_back({0.40 * std::cos(a), 0.40 * std::sin(a)});
  }
  for (const double radius : {0.0, 0.1, 0.3}) {
    const PlannerOptions o = options(1.5);
    DdpSystemConfig cfg = default_config();
    cfg.recovery.repeat_radius = radius;
    cfg.recovery.repeat_visits = 2;
    DdpSystemPlanner planner(cfg, o);
    Loop loop(ring, {0.0, 0.0, 0.0}, {5.0, 0.0}, o.robot, 1.5);
    int starts = 0, reports = 0, first_report = -1;
    PlanMode last = PlanMode::high_speed;
    for (int i = 0; i < 600; ++i) {
      loop.apply(planner.plan(loop.sense(), loop.diagnostics));
      const PlanMode mode = loop.diagnostics.mode;
      if (mode == PlanMode::recovery && last != PlanMode::recovery) ++starts;
      last = mode;
      if (!loop.diagnostics.blocked_ahead) continue;
      ++reports;
      if (first_report < 0) first_report = starts;
      // Where it failed: 0.2 m ahead of its front, along its heading.
      const Pose2 p = loop.odom.pose;
      const Vec2 expect = p.position() + Vec2{std::cos(p.yaw), std::sin(p.yaw)} * (o.robot.footprint.half_length() + 0.2);
      EXPECT_NEAR(distance(loop.diagnostics.blocked_point, expect), 0.0, 1e-9);
    }
    ASSERT_GE(starts, 3) << "radius " << radius;
    if (radius == 0.0) {
      EXPECT_EQ(reports, 0);
    } else {
      EXPECT_EQ(first_report, 3);          // the third beginning, two earlier ones within 0.3 m
      EXPECT_EQ(reports, starts - 2);      // once per beginning, from the third on
    }
  }
}

TEST(DdpSystemPlanner, CommandsAreFiniteAndWithinLimitsOverRandomScenes) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double v_max : {1.0, 1.5, 2.0}) {
    const PlannerOptions o = options(v_max, 3);
    DdpSystemPlanner planner(default_config(), o);
    for (int scene = 0; scene < 15; ++scene) {
      planner.reset();
      std::vector<Vec2> pts;
      const int n = 5 + static_cast<int>(40 * (u(rng) + 1.0));
      for (int i = 0; i < n; ++i) pts.push_back({3.0 * u(rng), 3.0 * u(rng)});
      Loop loop(pts, {0.0, 0.0, std::numbers::pi * u(rng)}, {6.0 * u(rng), 6.0 * u(rng)}, o.robot, v_max);
      loop.state.v = v_max * 0.5 * (u(rng) + 1.0);
      loop.state.w = 2.0 * u(rng);
      for (int i = 0; i < 30; ++i) {
        const VelocityCommand c = planner.plan(loop.sense(), loop.diagnostics);
        ASSERT_TRUE(std::isfinite(c.linear) && std::isfinite(c.angular));
        ASSERT_LE(c.linear, v_max + 1e-12);
        ASSERT_GE(c.linear, o.robot.limits.min_linear_velocity - 1e-12);
        ASSERT_LE(std::abs(c.angular), o.robot.limits.max_angular_velocity + 1e-12);
        loop.apply(c);
      }
    }
  }
}

TEST(DdpSystemPlanner, BadInputGivesAFiniteStop) {
  const PlannerOptions o = options(1.5);
  DdpSystemPlanner planner(default_config(), o);
  PlanDiagnostics d;
  PlanningRequest empty;
  EXPECT_EQ(planner.plan(empty, d), (VelocityCommand{0.0, 0.0}));
  EXPECT_TRUE(d.fallback);
  Loop loop({{2.0, 2.0}}, {0.0, 0.0, 0.0}, {5.0, 0.0}, o.robot, 1.5);
  loop.sense();
  loop.odom.linear_velocity = std::nan("");
  EXPECT_EQ(planner.plan(loop.request, d), (VelocityCommand{0.0, 0.0}));
  loop.sense();
  loop.request.local_goal = {std::nan(""), 0.0};
  loop.request.global_goal = {std::nan(""), 0.0};
  EXPECT_EQ(planner.plan(loop.request, d), (VelocityCommand{0.0, 0.0}));
  EXPECT_THROW(DdpSystemPlanner(default_config(), options(0.0)), std::invalid_argument);
}

std::vector<VelocityCommand> run_commands(std::uint64_t seed) {
  const PlannerOptions o = options(1.5, seed);
  DdpSystemPlanner planner(default_config(), o);
  std::vector<Vec2> pts = wall(1.2, -0.5, 0.3);
  for (double y = -2.0; y <= 2.0; y += 0.1) pts.push_back({2.5, y});
  Loop loop(pts, {0.0, 0.0, 0.2}, {5.0, 1.0}, o.robot, 1.5);
  std::vector<VelocityCommand> out;
  for (int i = 0; i < 40; ++i) {
    out.push_back(planner.plan(loop.sense(), loop.diagnostics));
    loop.apply(out.back());
  }
  return out;
}

TEST(DdpSystemPlanner, SameSeedSameCommands) {
  const auto a = run_commands(11), b = run_commands(11), c = run_commands(12);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << "cycle " << i;
  bool differ = false;
  for (std::size_t i = 0; i < a.size(); ++i) differ = differ || !(a[i] == c[i]);
  EXPECT_TRUE(differ);
}

TEST(DdpSystemPlanner, ResetReplaysTheEpisode) {
  const PlannerOptions o = options(1.5, 5);
  DdpSystemPlanner planner(default_config(), o);
  auto episode = [&] {
    Loop loop(wall(2.0, -0.4, 0.4), {0.0, 0.0, 0.0}, {5.0, 0.0}, o.robot, 1.5);
    std::vector<VelocityCommand> out;
    for (int i = 0; i < 20; ++i) {
      out.push_back(planner.plan(loop.sense(), loop.diagnostics));
      loop.apply(out.back());
    }
    return out;
  };
  const auto first = episode();
  planner.reset();
  EXPECT_EQ(first, episode());
}

TEST(DdpSystemPlanner, DiagnosticsExplainTheDecision) {
  const PlannerOptions o = options(1.5);
  const DdpSystemConfig cfg = default_config();
  DdpSystemPlanner planner(cfg, o);
  Loop loop(wall(1.5, -0.5, 0.5), {0.0, 0.0, 0.0}, {5.0, 0.0}, o.robot, 1.5);
  std::vector<TrajectorySample> rollouts;
  loop.diagnostics.rollouts = &rollouts;
  planner.plan(loop.sense(), loop.diagnostics);
  const PlanDiagnostics& d = loop.diagnostics;
  EXPECT_EQ(d.mode, PlanMode::high_speed);
  EXPECT_EQ(d.samples_evaluated, cfg.high_speed.samples);
  EXPECT_GT(d.samples_valid, 0);
  EXPECT_LT(d.samples_valid, d.samples_evaluated);  // the wall rules some out
  ASSERT_EQ(d.best_cost_terms.size(), static_cast<std::size_t>(kDdpCostTerms));
  double sum = 0.0;
  for (const auto& [name, value] : d.best_cost_terms) {
    EXPECT_GE(value, 0.0) << name;
    sum += value;
  }
  EXPECT_NEAR(sum, d.best_cost, 1e-9);
  EXPECT_EQ(d.best_cost_terms[1].first, "obstacle");
  EXPECT_EQ(d.chosen.size(), 21u);
  EXPECT_EQ(rollouts.size(), static_cast<std::size_t>(cfg.high_speed.samples));
  int valid = 0;
  for (const auto& r : rollouts) {
    EXPECT_EQ(r.poses.size(), 21u);
    valid += r.valid ? 1 : 0;
  }
  EXPECT_EQ(valid, d.samples_valid);
  EXPECT_FALSE(d.fallback);
}

TEST(DdpSystemPlanner, SteadyStateCycleMakesNoHeapAllocation) {
  const PlannerOptions o = options(1.5);
  std::vector<Vec2> pts = wall(1.5, -0.5, 0.5);
  for (double x = -1.0; x < 4.0; x += 0.1) pts.push_back({x, 1.2});
  // Without rollout capture: none at all after the first call, across mode switches. With capture:
  // none either from one sampling cycle to the next with the same sample count (the caller's pose
  // buffers are reused; a cycle that samples nothing, such as braking, empties them).
  // Thresholds that drop to low speed after 0.5 s whatever the speed, to cover a mode switch.
  DdpSystemConfig cfg = default_config();
  cfg.transitions.high_to_low_gain = 1.0;
  cfg.transitions.high_to_low_offset = 0.5;
  for (bool capture : {false, true}) {
    if (capture) cfg.low_speed.samples = cfg.recovery_mode.samples = cfg.high_speed.samples;
    DdpSystemPlanner planner(cfg, o);
    Loop loop(pts, {0.0, 0.0, 0.0}, {5.0, 0.0}, o.robot, 1.5);
    std::vector<TrajectorySample> rollouts;
    if (capture) loop.diagnostics.rollouts = &rollouts;
    loop.apply(planner.plan(loop.sense(), loop.diagnostics));
    std::vector<PlanMode> seen_modes{loop.diagnostics.mode};
    long allocations = 0;
    bool sampled_before = true;
    for (int i = 0; i < 40; ++i) {
      const PlanningRequest& r = loop.sense();  // the test's own field/path rebuild is outside the count
      VelocityCommand c;
      long n;
      {
        test::AllocationCounter counter;
        c = planner.plan(r, loop.diagnostics);
        n = counter.count();
      }
      if (std::find(seen_modes.begin(), seen_modes.end(), loop.diagnostics.mode) == seen_modes.end())
        seen_modes.push_back(loop.diagnostics.mode);
      if (!capture || sampled_before) allocations += n;
      sampled_before = loop.diagnostics.samples_evaluated > 0;
      loop.apply(c);
    }
    EXPECT_EQ(allocations, 0) << "capture " << capture;
    EXPECT_GE(seen_modes.size(), 2u);
  }
}

TEST(DdpSystemPlanner, ComputeBudgetCutsTheSampleCount) {
  DdpSystemConfig cfg = default_config();
  cfg.compute_budget_ms = 0.05;  // far less than 600 samples take
  const PlannerOptions o = options(1.5);
  DdpSystemPlanner planner(cfg, o);
  Loop loop(wall(1.5, -0.5, 0.5), {0.0, 0.0, 0.0}, {5.0, 0.0}, o.robot, 1.5);
  planner.plan(loop.sense(), loop.diagnostics);  // the first cycle measures the per-sample cost
  EXPECT_EQ(loop.diagnostics.samples_evaluated, cfg.high_speed.samples);
  planner.plan(loop.sense(), loop.diagnostics);
  EXPECT_LT(loop.diagnostics.samples_evaluated, cfg.high_speed.samples);
  EXPECT_GE(loop.diagnostics.samples_evaluated, 32);
}

}  // namespace
}  // namespace ddpnav
