// The node's logic without a master: watchdog, goals, the parameter mapping and no allocation in
// the callbacks once running.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "controller_core.hpp"
#include "conversions.hpp"
#include "planning/planner_registry.hpp"
#include "planning_test_util.hpp"

namespace ddpnav::ros1 {
namespace {

ConfigStore shipped() { return ConfigStore(std::string(DDPNAV_SOURCE_DIR) + "/config"); }

struct Inputs {
  sensor_msgs::LaserScan scan;
  nav_msgs::Odometry odom;
  Inputs() {
    scan.angle_min = -2.35619f;
    scan.angle_increment = 4.71238f / 719.0f;
    scan.range_min = 0.1f;
    scan.range_max = 30.0f;
    scan.ranges.assign(720, std::numeric_limits<float>::infinity());
    odom.pose.pose.orientation.w = 1.0;
  }
  void feed(ControllerCore& core, double t) {
    scan.header.stamp.fromSec(t);
    odom.header.stamp.fromSec(t);
    core.on_scan(scan, {0.055, 0.0, 0.0}, t);
    core.on_odometry(odom, t);
  }
};

NodeParameters params(const std::string& planner = "ddp") {
  NodeParameters p;
  p.planner = planner;
  return p;
}

TEST(ControllerCore, IdleThenDrivesTowardAGoal) {
  ControllerCore core(params(), shipped());
  Inputs in;
  in.feed(core, 1.0);
  EXPECT_EQ(core.cycle(1.0).command.linear, 0.0);  // no goal: stand still
  core.start_goal({10.0, 0.0}, 1.0);
  double fastest = 0.0;
  for (int i = 1; i <= 20; ++i) {
    in.feed(core, 1.0 + 0.05 * i);
    const CycleOutput& out = core.cycle(1.0 + 0.05 * i);
    EXPECT_EQ(out.input, InputProblem::ok);
    fastest = std::max(fastest, out.command.linear);
  }
  EXPECT_GT(fastest, 0.3);
  EXPECT_EQ(core.goal_state(), GoalState::active);
}

TEST(ControllerCore, WatchdogStopsOnStaleOrNonFiniteInputsAndRecovers) {
  NodeParameters p = params("dwa");
  ControllerCore core(p, shipped());
  Inputs in;
  in.feed(core, 1.0);
  core.start_goal({10.0, 0.0}, 1.0);
  EXPECT_EQ(core.cycle(1.0).input, InputProblem::ok);
  // 0.3 s later with nothing new: both are stale.
  const CycleOutput& stale = core.cycle(1.3);
  EXPECT_EQ(stale.input, InputProblem::stale_odometry);
  EXPECT_EQ(stale.command.linear, 0.0);
  EXPECT_EQ(stale.command.angular, 0.0);
  // Fresh odometry only: the scan is still stale.
  in.odom.header.stamp.fromSec(1.3);
  core.on_odometry(in.odom, 1.3);
  EXPECT_EQ(core.cycle(1.3).input, InputProblem::stale_scan);
  // A NaN in the pose.
  in.odom.pose.pose.position.x = std::nan("");
  in.feed(core, 1.35);
  EXPECT_EQ(core.cycle(1.35).input, InputProblem::bad_odometry);
  EXPECT_EQ(core.cycle(1.35).command.linear, 0.0);
  // Inf in the twist.
  in.odom.pose.pose.position.x = 0.0;
  in.odom.twist.twist.angular.z = std::numeric_limits<double>::infinity();
  in.feed(core, 1.4);
  EXPECT_EQ(core.cycle(1.4).input, InputProblem::bad_odometry);
  // A scan whose geometry is unusable.
  in.odom.twist.twist.angular.z = 0.0;
  in.scan.angle_increment = std::numeric_limits<float>::quiet_NaN();
  in.feed(core, 1.45);
  EXPECT_EQ(core.cycle(1.45).input, InputProblem::bad_scan);
  // Good data again: planning resumes.
  in.scan.angle_increment = 4.71238f / 719.0f;
  double fastest = 0.0;
  for (int i = 0; i < 10; ++i) {
    in.feed(core, 1.5 + 0.05 * i);
    const CycleOutput& out = core.cycle(1.5 + 0.05 * i);
    EXPECT_EQ(out.input, InputProblem::ok);
    fastest = std::max(fastest, out.command.linear);
  }
  EXPECT_GT(fastest, 0.1);
}

TEST(ControllerCore, GoalSucceedsWithinToleranceAndStopResets) {
  ControllerCore core(params(), shipped());
  Inputs in;
  in.feed(core, 1.0);
  core.start_goal({0.3, 0.0}, 1.0);  // within the 0.5 m default tolerance already
  const CycleOutput& out = core.cycle(1.0);
  EXPECT_TRUE(out.goal_ended);
  EXPECT_EQ(out.goal, GoalState::succeeded);
  EXPECT_EQ(out.command.linear, 0.0);
  core.start_goal({10.0, 0.0}, 1.0);
  core.stop_goal();
  EXPECT_EQ(core.cycle(1.0).command.linear, 0.0);
  EXPECT_EQ(core.goal_state(), GoalState::idle);
}

TEST(ControllerCore, GivesUpWithAReasonWithoutProgress) {
  NodeParameters p = params("dwa");
  p.give_up_time = 2.0;
  ControllerCore core(p, shipped());
  Inputs in;
  core.start_goal({10.0, 0.0}, 1.0);
  bool aborted = false;
  for (int i = 0; i <= 60 && !aborted; ++i) {  // the odometry never moves: no progress
    in.feed(core, 1.0 + 0.05 * i);
    const CycleOutput& out = core.cycle(1.0 + 0.05 * i);
    aborted = out.goal == GoalState::aborted;
    if (aborted) {
      EXPECT_GT(std::string(out.reason).size(), 10u);
    }
  }
  EXPECT_TRUE(aborted);
}

TEST(ControllerCore, SpeedLimitCapsTheCommand) {
  ControllerCore core(params(), shipped());
  core.set_speed_limit(0.3);
  Inputs in;
  core.start_goal({10.0, 0.0}, 1.0);
  for (int i = 0; i < 40; ++i) {
    in.odom.twist.twist.linear.x = 0.3;
    in.feed(core, 1.0 + 0.05 * i);
    EXPECT_LE(core.cycle(1.0 + 0.05 * i).command.linear, 0.3 + 1e-12);
  }
}

// Every planner of the registry, chosen by the ~planner name, drives and does not allocate.
TEST(ControllerCore, CallbacksAndCycleDoNotAllocateOnceRunning) {
  ASSERT_EQ(planner_names().size(), 7u);
  for (const std::string& planner : planner_names()) {
    ControllerCore core(params(planner), shipped());
    Inputs in;
    for (std::size_t i = 200; i < 260; ++i) in.scan.ranges[i] = 3.0f;  // a wall to the right
    core.start_goal({10.0, 2.0}, 1.0);
    double x = 0.0;
    for (int i = 0; i < 30; ++i) {  // warm-up: buffers reach their sizes
      in.odom.pose.pose.position.x = x += 0.02;
      in.feed(core, 1.0 + 0.05 * i);
      core.cycle(1.0 + 0.05 * i);
    }
    std::int64_t allocations = 0;
    geometry_msgs::Twist twist;
    for (int i = 30; i < 60; ++i) {
      in.odom.pose.pose.position.x = x += 0.02;
      test::AllocationCounter counter;
      in.feed(core, 1.0 + 0.05 * i);
      to_ros(core.cycle(1.0 + 0.05 * i).command, twist);
      allocations += counter.count();
    }
    EXPECT_EQ(allocations, 0) << planner;
    EXPECT_GT(core.navigator().last_cycle().command.linear, 0.1) << planner << " does not drive";
  }
}

TEST(Parameters, ConfigParametersBecomeYamlOverrides) {
  XmlRpc::XmlRpcValue d(1.4), i(7), b(true), s(std::string("gaussian"));
  EXPECT_EQ(override_from_parameter("config/ddp/schedule/exponent", d), "ddp.schedule.exponent=1.4");
  EXPECT_EQ(override_from_parameter("config/mppi/samples", i), "mppi.samples=7");
  EXPECT_EQ(override_from_parameter("config/navigation/flag", b), "navigation.flag=true");
  EXPECT_EQ(override_from_parameter("config/dwa/name", s), "dwa.name=gaussian");
  XmlRpc::XmlRpcValue list;
  list[0] = 1.0;
  list[1] = 2;
  EXPECT_EQ(yaml_text(list), "[1, 2]");
  EXPECT_THROW(override_from_parameter("config/ddp", d), ParameterError);
}

TEST(Parameters, BadPlannerParametersFailAsTheYamlDoes) {
  NodeParameters p = params();
  p.config_dir = std::string(DDPNAV_SOURCE_DIR) + "/config";
  p.overrides = {"ddp.no_such_key=1"};
  try {
    make_config(p);
    ADD_FAILURE() << "an unknown key was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("ddp.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no_such_key"), std::string::npos) << e.what();
  }
  // A value out of range: rejected when the planner reads it, naming file, key and range.
  NodeParameters q = params();
  q.planner = "dwa";
  ConfigStore store = shipped();
  store.add_override("dwa.limits.max_angular_velocity=99");
  try {
    ControllerCore core(q, store);
    ADD_FAILURE() << "an out-of-range value was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("dwa.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("max_angular_velocity"), std::string::npos) << e.what();
  }
  q.planner = "teb";
  EXPECT_THROW(ControllerCore(q, shipped()), std::invalid_argument);
  q.planner = "ddp";
  q.max_speed = 5.0;
  EXPECT_THROW(ControllerCore(q, shipped()), std::invalid_argument);
}

}  // namespace
}  // namespace ddpnav::ros1
