// The navigator's back-up recovery (navigation.yaml `recovery`, src/navigation/backup_recovery.*).
#include "navigation/backup_recovery.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "navigation/navigator.hpp"
#include "perception/scan_processing.hpp"
#include "synthetic_world.hpp"
#include "../shipped_planner_config.hpp"

namespace ddpnav {
namespace {

const std::string kNavigationYaml = std::string(DDPNAV_SOURCE_DIR) + "/config/navigation.yaml";

/// Like DWA, it never reverses: it turns in place toward the local goal only when the circle the
/// body sweeps in a turn is clear on the distance field, drives when it faces the goal, and
/// otherwise stops.
class NoReversePlanner final : public Planner {
 public:
  explicit NoReversePlanner(PlanMode mode = PlanMode::normal) : mode_(mode) {}
  const std::string& name() const override { return name_; }
  void reset() override {}
  VelocityCommand plan(const PlanningRequest& r, PlanDiagnostics& d) override {
    d.mode = mode_;
    const Pose2& p = r.odometry->pose;
    const Vec2 to = r.local_goal - p.position();
    const double err = wrap_angle(std::atan2(to.y, to.x) - p.yaw);
    if (std::abs(err) < 0.3) return {0.5, err};
    const double turn_radius = test::shipped_robot().footprint.circumscribed_radius() + 0.03;
    if (r.distance_field->clearance(p.position()) > turn_radius) return {0.0, std::copysign(1.0, err)};
    return {0.0, 0.0};
  }

 private:
  std::string name_ = "no-reverse";
  PlanMode mode_;
};

using testing::drive;

/// Cylinders of 0.1 m radius 4-5 cm from the front and both sides of the body at the origin
/// (facing +x): it can neither drive on nor turn in place (the turn needs 0.33 m all round).
std::vector<Circle> pocket() {
  std::vector<Circle> c;
  for (double y : {-0.2, 0.0, 0.2}) c.push_back({{0.40, y}, 0.1});
  for (double x : {-0.1, 0.15, 0.4}) {
    c.push_back({{x, 0.365}, 0.1});
    c.push_back({{x, -0.365}, 0.1});
  }
  return c;
}

double body_clearance(const std::vector<Circle>& world, const Pose2& pose) {
  double best = std::numeric_limits<double>::max();
  for (const Circle& c : world)
    best = std::min(best, distance_to_rectangle(c.center, pose, test::shipped_robot().footprint) - c.radius);
  return best;
}

struct PocketRun {
  bool reached = false;
  double min_clearance = std::numeric_limits<double>::max();
  int backups = 0;
  std::vector<VelocityCommand> commands;
};

/// The robot pinned in the pocket with its goal 3 m behind it; 20 s of cycles.
PocketRun run_pocket(double stall_time, PlanMode mode = PlanMode::normal) {
  const ConfigNode yaml = ConfigNode::load_file(kNavigationYaml);
  NavigatorConfig config = NavigatorConfig::from_config(yaml);
  config.recovery.stall_time = stall_time;
  const RobotSpec robot = test::shipped_robot();
  Navigator nav(std::make_unique<NoReversePlanner>(mode), robot, config, yaml, 1.0);
  const std::vector<Circle> world = pocket();
  LaserScan scan = testing::make_jackal_scan();
  Odometry odom;
  nav.reset({-3.0, 0.0});
  PocketRun run;
  for (int cycle = 0; cycle < 400 && !run.reached; ++cycle) {
    testing::render_scan(world, odom.pose, scan);
    const VelocityCommand c = nav.compute_command(scan, odom);
    EXPECT_TRUE(std::isfinite(c.linear) && std::isfinite(c.angular));
    EXPECT_GE(c.linear, robot.limits.min_linear_velocity);
    EXPECT_LE(std::abs(c.angular), robot.limits.max_angular_velocity);
    run.commands.push_back(c);
    drive(odom, c, 0.05);
    run.min_clearance = std::min(run.min_clearance, body_clearance(world, odom.pose));
    run.reached = distance(odom.pose.position(), {-3.0, 0.0}) < 0.5;
  }
  run.backups = nav.last_cycle().backups;
  return run;
}

TEST(BackupRecovery, RobotPinnedInAPocketBacksOutAndReachesTheGoalBehind) {
  const PocketRun off = run_pocket(0.0);
  EXPECT_FALSE(off.reached) << "without the recovery the robot that never reverses stays in the pocket";
  EXPECT_EQ(off.backups, 0);
  const PocketRun on = run_pocket(3.0);
  EXPECT_TRUE(on.reached);
  EXPECT_GE(on.backups, 1);
  EXPECT_GT(on.min_clearance, 0.02) << "the back-up keeps its margin to the cylinders";
}

TEST(BackupRecovery, SameInputsSameCommands) {
  const PocketRun a = run_pocket(3.0), b = run_pocket(3.0);
  ASSERT_EQ(a.commands.size(), b.commands.size());
  for (std::size_t i = 0; i < a.commands.size(); ++i) EXPECT_TRUE(a.commands[i] == b.commands[i]) << i;
}

TEST(BackupRecovery, StaysOutOfThePlannersOwnRecovery) {
  // A planner that reports PlanMode::recovery (the DDP system's own) is never interrupted.
  const PocketRun run = run_pocket(3.0, PlanMode::recovery);
  EXPECT_EQ(run.backups, 0);
  EXPECT_FALSE(run.reached);
}

/// navigation.yaml's values, switched on with a 3 s stall time whatever the file ships.
BackupRecoveryConfig shipped_recovery() {
  BackupRecoveryConfig c = NavigatorConfig::from_config(ConfigNode::load_file(kNavigationYaml)).recovery;
  c.stall_time = 3.0;
  return c;
}

TEST(BackupRecovery, FollowsItsOwnPathBack) {
  // The robot drove a left-hand arc (radius 2 m) into open space and stopped: the back-up retraces
  // the arc rather than reversing straight.
  const BackupRecoveryConfig config = shipped_recovery();
  const RobotSpec robot = test::shipped_robot();
  BackupRecovery recovery(config, robot.footprint, robot.limits.max_angular_velocity);
  LaserScan scan = testing::make_jackal_scan();  // nothing in range
  const std::vector<Vec2> points;
  Odometry odom;
  const VelocityCommand arc{0.5, 0.25};
  for (int i = 0; i < 40; ++i) {  // 1 m of arc
    recovery.observe(odom, scan, points);
    EXPECT_FALSE(recovery.watch(odom.pose, odom.stamp, arc, PlanMode::normal, points));
    drive(odom, arc, 0.05);
  }
  const Pose2 stop = odom.pose;
  int cycle = 0;
  for (; cycle < 200 && !recovery.active(); ++cycle) {
    recovery.observe(odom, scan, points);
    if (recovery.watch(odom.pose, odom.stamp, {}, PlanMode::normal, points)) break;
    drive(odom, {}, 0.05);
  }
  ASSERT_TRUE(recovery.active());
  EXPECT_NEAR(odom.stamp - 2.0, config.stall_time, 0.051);
  EXPECT_TRUE(recovery.following_trail());
  double worst_off_arc = 0.0;
  for (int i = 0; i < 200 && recovery.active(); ++i) {
    recovery.observe(odom, scan, points);
    const VelocityCommand c = recovery.command(odom.pose, odom.stamp, points);
    EXPECT_LE(c.linear, 0.0);
    EXPECT_GE(c.linear, -config.backup_speed);
    EXPECT_LE(std::abs(c.angular), robot.limits.max_angular_velocity);
    drive(odom, c, 0.05);
    worst_off_arc = std::max(worst_off_arc, std::abs(distance(odom.pose.position(), {0.0, 2.0}) - 2.0));
  }
  EXPECT_FALSE(recovery.active());
  EXPECT_NEAR(distance(odom.pose.position(), stop.position()), config.backup_distance, 0.03);
  EXPECT_LT(worst_off_arc, 0.02) << "the back-up stays on the arc it came along";
  EXPECT_EQ(recovery.backups_started(), 1);
}

TEST(BackupRecovery, RemembersWhatIsBehindTheLaserAndStopsShortOfIt) {
  // A cylinder the laser saw ahead is behind the robot after a half turn in place, where the
  // 270 degree scan cannot see it; the straight back-up must stop short of it.
  const BackupRecoveryConfig config = shipped_recovery();
  const RobotSpec robot = test::shipped_robot();
  BackupRecovery recovery(config, robot.footprint, robot.limits.max_angular_velocity);
  const std::vector<Circle> world = {{{0.55, 0.0}, 0.1}};  // 0.2 m from the front of the body
  LaserScan scan = testing::make_jackal_scan();
  std::vector<Vec2> points;
  Odometry odom;
  const auto see = [&] {
    testing::render_scan(world, odom.pose, scan);
    points.clear();
    scan_to_points(scan, odom.pose, 6.0, points);
    recovery.observe(odom, scan, points);
  };
  const VelocityCommand turn{0.0, 1.0};
  while (odom.stamp < M_PI - 1e-9) {
    see();
    EXPECT_FALSE(recovery.watch(odom.pose, odom.stamp, turn, PlanMode::normal, points));
    drive(odom, turn, 0.05);
  }
  see();
  ASSERT_LT(std::abs(std::abs(odom.pose.yaw) - M_PI), 0.06);
  EXPECT_TRUE(points.empty()) << "the cylinder is behind the laser now";
  bool started = false;
  for (int i = 0; i < 200 && !started; ++i) {
    see();
    started = recovery.watch(odom.pose, odom.stamp, {}, PlanMode::normal, points);
    if (!started) drive(odom, {}, 0.05);
  }
  ASSERT_TRUE(started) << "0.2 m of room behind is more than min_distance";
  EXPECT_FALSE(recovery.following_trail());
  for (int i = 0; i < 200 && recovery.active(); ++i) {
    see();
    drive(odom, recovery.command(odom.pose, odom.stamp, points), 0.05);
  }
  EXPECT_FALSE(recovery.active());
  const double clearance = distance_to_rectangle(world[0].center, odom.pose, robot.footprint) - world[0].radius;
  EXPECT_GE(clearance, config.margin - 0.005);
  EXPECT_LT(clearance, 0.2 - 0.05) << "it did back up";
}

TEST(BackupRecovery, AtMostMaxAttemptsInOnePlace) {
  BackupRecoveryConfig config = shipped_recovery();
  config.stall_time = 1.0;
  config.max_attempts = 2;
  config.attempt_radius = 1.0;
  const RobotSpec robot = test::shipped_robot();
  BackupRecovery recovery(config, robot.footprint, robot.limits.max_angular_velocity);
  const LaserScan scan = testing::make_jackal_scan();
  const std::vector<Vec2> points;
  Odometry odom;  // the wheels spin, the robot does not move: every back-up times out
  const auto run = [&](double seconds) {
    for (const double end = odom.stamp + seconds; odom.stamp < end; odom.stamp += 0.05) {
      recovery.observe(odom, scan, points);
      if (recovery.active()) recovery.command(odom.pose, odom.stamp, points);
      else recovery.watch(odom.pose, odom.stamp, {}, PlanMode::normal, points);
    }
  };
  run(30.0);
  EXPECT_EQ(recovery.backups_started(), 2);
  odom.pose.x = 1.5;  // somewhere else: a new series
  run(10.0);
  EXPECT_EQ(recovery.backups_started(), 4);
}

TEST(BackupRecovery, ConfigIsValidatedWithTheKeyNamed) {
  const BackupRecoveryConfig shipped = shipped_recovery();
  shipped.validate();
  const auto load_error = [](const std::string& key, const std::string& value) -> std::string {
    ConfigNode yaml = ConfigNode::load_file(kNavigationYaml);
    yaml.override_value("recovery.stall_time", "3");
    yaml.override_value("recovery." + key, value);
    try {
      NavigatorConfig::from_config(yaml);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(load_error("margin", "-0.1").find("recovery.margin"), std::string::npos);
  EXPECT_NE(load_error("stall_time", "nan").find("recovery.stall_time"), std::string::npos);
  EXPECT_NE(load_error("backup_speed", "0").find("recovery.stall_time"), std::string::npos);
  EXPECT_NE(load_error("min_distance", "1.0").find("recovery.min_distance"), std::string::npos);
  EXPECT_EQ(load_error("stall_time", "0"), "") << "off needs no other value";
  BackupRecoveryConfig bad = shipped;
  bad.lookahead = 0.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad.stall_time = 0.0;
  EXPECT_NO_THROW(bad.validate());
  EXPECT_NO_THROW(BackupRecoveryConfig{}.validate()) << "a hand-built config is off";
}

}  // namespace
}  // namespace ddpnav
