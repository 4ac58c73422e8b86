#include "navigation/navigator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "planning/planner_registry.hpp"
#include "synthetic_world.hpp"
#include "../barn_data.hpp"
#include "../shipped_planner_config.hpp"

namespace ddpnav {
namespace {

const std::string kNavigationYaml = std::string(DDPNAV_SOURCE_DIR) + "/config/navigation.yaml";

/// Steers at the local goal: the simplest planner that exercises the whole request.
class SeekPlanner final : public Planner {
 public:
  explicit SeekPlanner(double speed) : speed_(speed) {}
  const std::string& name() const override { return name_; }
  void reset() override { ++resets; }
  VelocityCommand plan(const PlanningRequest& r, PlanDiagnostics& d) override {
    const Pose2& p = r.odometry->pose;
    const Vec2 to = r.local_goal - p.position();
    const double err = wrap_angle(std::atan2(to.y, to.x) - p.yaw);
    d.mode = PlanMode::normal;
    d.samples_evaluated = 1;
    last_clearance = r.distance_field->clearance(p.position());
    last_request_path = r.global_path;
    return {speed_ * std::max(0.0, std::cos(err)), 2.0 * err};
  }
  int resets = 0;
  double last_clearance = 0.0;
  const std::vector<Vec2>* last_request_path = nullptr;

 private:
  std::string name_ = "seek";
  double speed_;
};

/// Returns whatever it is told to.
class FixedPlanner final : public Planner {
 public:
  const std::string& name() const override { return name_; }
  void reset() override {}
  VelocityCommand plan(const PlanningRequest&, PlanDiagnostics&) override { return command; }
  VelocityCommand command;

 private:
  std::string name_ = "fixed";
};

Navigator make_navigator(std::unique_ptr<Planner> planner, double max_speed, int replan = 1) {
  const ConfigNode yaml = ConfigNode::load_file(kNavigationYaml);
  NavigatorConfig config = NavigatorConfig::from_config(yaml);
  config.replan_every_cycles = replan;
  return Navigator(std::move(planner), test::shipped_robot(), config, yaml, max_speed);
}

using testing::drive;

TEST(NavigatorConfig, ShippedFileIsReadCompletely) {
  const ConfigNode yaml = ConfigNode::load_file(kNavigationYaml);
  const NavigatorConfig c = NavigatorConfig::from_config(yaml);
  EXPECT_DOUBLE_EQ(c.local_goal_base, 1.0);
  EXPECT_DOUBLE_EQ(c.local_goal_speed_gain, 2.0);
  EXPECT_DOUBLE_EQ(c.global_inflation_radius, 0.22);
  Navigator nav(std::make_unique<SeekPlanner>(1.0), test::shipped_robot(), c, yaml, 1.5);
  EXPECT_TRUE(yaml.unused_keys().empty()) << yaml.unused_keys().front();
  EXPECT_EQ(nav.occupancy_grid().width_cells(), 240);
  // The field covers the rollout reach, 2.1 s x 1.5 m/s + 0.5 m = 3.65 m (not its configured 6 m
  // upper bound): in two layers, 80 cells of 0.05 m a side within 2 m, 49 of 0.15 m over the rest
  // (3.675 m: whole far cells; 146 of 0.05 m in one layer would hold 2.4 times their cells).
  EXPECT_EQ(c.replan_every_cycles, 10);
  EXPECT_DOUBLE_EQ(c.local_reach_time, 2.1);
  EXPECT_DOUBLE_EQ(c.local_reach_margin, 0.5);
  EXPECT_EQ(nav.distance_field().cells_per_side(), 80);
  ASSERT_NE(nav.distance_field().far_layer(), nullptr);
  EXPECT_EQ(nav.distance_field().far_layer()->cells_per_side(), 49);
  EXPECT_NEAR(nav.distance_field().covered_half_extent(), 3.675, 1e-9);
  EXPECT_FALSE(nav.builds_costmap());  // a seek planner: no costmap
}

TEST(NavigatorConfig, BadValueNamesTheKey) {
  ConfigNode yaml = ConfigNode::load_file(kNavigationYaml);
  yaml.override_value("navigator.replan_every_cycles", "0");
  try {
    NavigatorConfig::from_config(yaml);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("navigator.replan_every_cycles"), std::string::npos) << e.what();
  }
}

TEST(Navigator, LocalGoalIsTwoVmaxPlusOneAheadAndTheRobotArrives) {
  auto planner = std::make_unique<SeekPlanner>(1.5);
  SeekPlanner* seek = planner.get();
  Navigator nav = make_navigator(std::move(planner), 1.5);
  const std::vector<Circle> none;
  LaserScan scan = testing::make_jackal_scan();
  Odometry odom;
  const Vec2 goal{10.0, 0.0};
  nav.reset(goal);
  EXPECT_EQ(seek->resets, 1);
  testing::render_scan(none, odom.pose, scan);
  nav.compute_command(scan, odom);
  const CycleTrace& t = nav.last_cycle();
  EXPECT_TRUE(t.global_path_found);
  EXPECT_TRUE(t.replanned);
  EXPECT_EQ(t.scan.no_return, 720);
  EXPECT_NEAR(t.local_goal.x, 4.0, 0.1);  // 2 * 1.5 + 1 m along a straight path
  EXPECT_NEAR(t.local_goal.y, 0.0, 0.06);
  EXPECT_EQ(seek->last_request_path, &nav.global_path());
  EXPECT_DOUBLE_EQ(seek->last_clearance, 3.0);  // nothing in sight: the cap
  int cycles = 1;
  while (distance(odom.pose.position(), goal) > 0.5 && cycles < 400) {
    drive(odom, nav.last_cycle().command, 0.05);
    testing::render_scan(none, odom.pose, scan);
    nav.compute_command(scan, odom);
    ++cycles;
  }
  EXPECT_LT(distance(odom.pose.position(), goal), 0.5);
  EXPECT_LT(cycles, 200);  // 10 m at 1.5 m/s is 134 cycles
}

TEST(Navigator, ReplansEveryNCycles) {
  Navigator nav = make_navigator(std::make_unique<SeekPlanner>(1.0), 1.0, 5);
  LaserScan scan = testing::make_jackal_scan();
  Odometry odom;
  nav.reset({5.0, 0.0});
  for (int i = 0; i < 12; ++i) {
    nav.compute_command(scan, odom);
    EXPECT_EQ(nav.last_cycle().replanned, i % 5 == 0) << "cycle " << i;
  }
}

TEST(Navigator, NeverForwardsGarbage) {
  auto planner = std::make_unique<FixedPlanner>();
  FixedPlanner* fixed = planner.get();
  Navigator nav = make_navigator(std::move(planner), 1.5);
  LaserScan scan = testing::make_jackal_scan();
  Odometry odom;
  nav.reset({5.0, 0.0});
  fixed->command = {std::numeric_limits<double>::quiet_NaN(), 0.5};
  EXPECT_EQ(nav.compute_command(scan, odom), VelocityCommand{});
  EXPECT_TRUE(nav.last_cycle().command_sanitized);
  fixed->command = {0.3, std::numeric_limits<double>::infinity()};
  EXPECT_EQ(nav.compute_command(scan, odom), VelocityCommand{});
  fixed->command = {9.0, -9.0};  // beyond the 1.5 m/s setting and the 3 rad/s limit
  EXPECT_EQ(nav.compute_command(scan, odom), (VelocityCommand{1.5, -3.0}));
  fixed->command = {-9.0, 1.0};
  EXPECT_EQ(nav.compute_command(scan, odom), (VelocityCommand{-0.5, 1.0}));
  fixed->command = {0.7, 0.2};
  EXPECT_EQ(nav.compute_command(scan, odom), (VelocityCommand{0.7, 0.2}));
  EXPECT_FALSE(nav.last_cycle().command_sanitized);
}

TEST(Navigator, BadSensorValuesAreSurvivedBadGeometryIsReported) {
  auto planner = std::make_unique<FixedPlanner>();
  planner->command = {0.5, 0.0};
  Navigator nav = make_navigator(std::move(planner), 1.0);
  LaserScan scan = testing::make_jackal_scan();
  Odometry odom;
  EXPECT_EQ(nav.compute_command(scan, odom), VelocityCommand{});  // no goal yet: stand still
  EXPECT_EQ(nav.last_cycle().diagnostics.mode, PlanMode::no_goal);
  nav.reset({5.0, 0.0});
  for (std::size_t i = 0; i < scan.ranges.size(); ++i)
    scan.ranges[i] = i % 3 == 0 ? std::numeric_limits<float>::quiet_NaN() : (i % 3 == 1 ? -1.0f : 0.01f);
  EXPECT_EQ(nav.compute_command(scan, odom), (VelocityCommand{0.5, 0.0}));
  EXPECT_EQ(nav.last_cycle().scan.dropped_nan, 240);
  EXPECT_EQ(nav.last_cycle().scan.dropped_negative, 240);
  EXPECT_EQ(nav.last_cycle().scan.dropped_below_min, 240);
  odom.pose.x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(nav.compute_command(scan, odom), VelocityCommand{});
  EXPECT_EQ(nav.last_cycle().diagnostics.mode, PlanMode::bad_odometry);
  odom.pose.x = 0.0;
  scan.angle_increment = 0.0;
  EXPECT_THROW(nav.compute_command(scan, odom), ScanError);
  EXPECT_THROW(make_navigator(nullptr, 1.0), std::invalid_argument);
  EXPECT_THROW(make_navigator(std::make_unique<FixedPlanner>(), 0.0), std::invalid_argument);
}

TEST(NavigatorConfig, HandBuiltValuesAreHeldToTheFileRanges) {
  // The structs carry no defaults; a hand-built config or robot is checked against the same
  // declarations navigation.yaml and robot.yaml are read with (a zero config fails at once).
  const ConfigNode yaml = ConfigNode::load_file(kNavigationYaml);
  const auto error = [&](const NavigatorConfig& config, const RobotSpec& robot) -> std::string {
    try {
      Navigator nav(std::make_unique<FixedPlanner>(), robot, config, yaml, 1.0);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  const NavigatorConfig shipped = NavigatorConfig::from_config(yaml);
  EXPECT_EQ(error(shipped, test::shipped_robot()), "");
  NavigatorConfig c = shipped;
  c.replan_every_cycles = 0;
  EXPECT_EQ(error(c, test::shipped_robot()), "NavigatorConfig: replan_every_cycles = 0 outside [1, 1000]");
  c = shipped;
  c.local_reach_time = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(error(c, test::shipped_robot()).find("local_reach_time"), std::string::npos);
  EXPECT_NE(error(NavigatorConfig{}, test::shipped_robot()).find("NavigatorConfig: "), std::string::npos);
  RobotSpec robot = test::shipped_robot();
  robot.footprint.width = 0.0;
  EXPECT_EQ(error(shipped, robot), "RobotSpec: footprint.width = 0 outside [0.05, 5]");
}

TEST(Navigator, BarnMapPathKeepsClearOfTheCylinders) {
  DDPNAV_REQUIRE_BARN();
  // Drive (teleport) along the dataset's reference path of world 0, scanning as we go; then the
  // global path from the start must keep the A* inflation from every cylinder it has seen, less
  // the map's cell rounding (a hit lies within a cell diagonal, 0.071 m, of its cell centre).
  const auto cylinders = testing::load_barn_cylinders(0);
  const auto reference = testing::load_barn_path(0);
  ASSERT_GT(cylinders.size(), 100u);
  ASSERT_GT(reference.size(), 10u);
  Navigator nav = make_navigator(std::make_unique<SeekPlanner>(1.0), 1.0);
  const Pose2 start{-2.25, 3.0, 1.57};
  const Vec2 goal{-2.25, 13.0};
  nav.reset(goal);
  LaserScan scan = testing::make_jackal_scan();
  Odometry odom;
  odom.pose = start;
  testing::render_scan(cylinders, odom.pose, scan);
  nav.compute_command(scan, odom);
  for (std::size_t i = 1; i < reference.size(); i += 2) {
    const Vec2 d = reference[i] - reference[i - 1];
    odom.pose = {reference[i].x, reference[i].y, std::atan2(d.y, d.x)};
    testing::render_scan(cylinders, odom.pose, scan);
    nav.compute_command(scan, odom);
  }
  odom.pose = start;
  testing::render_scan(cylinders, odom.pose, scan);
  nav.compute_command(scan, odom);
  ASSERT_TRUE(nav.last_cycle().global_path_found);
  const auto& path = nav.global_path();
  double min_clear = 1e9;
  for (std::size_t i = 1; i < path.size(); ++i)
    for (const Circle& c : cylinders) min_clear = std::min(min_clear, distance(path[i], c.center) - c.radius);
  EXPECT_GE(min_clear, 0.22 - 0.0708);
  EXPECT_LT(path_length(path), 14.0);  // start -> goal is 10 m; the field forces modest detours
}

TEST(Navigator, ReplansWhenANewObstacleBlocksThePathAndNotForOnesBeside) {
  Navigator nav = make_navigator(std::make_unique<SeekPlanner>(0.5), 1.0, 10);
  LaserScan scan = testing::make_jackal_scan();
  Odometry odom;
  nav.reset({8.0, 0.0});
  std::vector<Circle> world;
  testing::render_scan(world, odom.pose, scan);
  nav.compute_command(scan, odom);
  EXPECT_EQ(nav.last_cycle().replan_reason, ReplanReason::no_path);
  EXPECT_STREQ(to_string(nav.last_cycle().replan_reason), "no_path");
  nav.compute_command(scan, odom);
  EXPECT_FALSE(nav.last_cycle().replanned);
  // A cylinder 1.5 m to the side of the straight path: the map changes, the path does not need to.
  // (Cells the rays cleared before take two hits to turn occupied: give it a few cycles.)
  world.push_back({{4.0, 1.5}, 0.075});
  testing::render_scan(world, odom.pose, scan);
  for (int i = 0; i < 3; ++i) {
    nav.compute_command(scan, odom);
    EXPECT_FALSE(nav.last_cycle().replanned) << i;
  }
  // One on the path: replanned as soon as it shows on the map, around it.
  world.push_back({{4.0, 0.0}, 0.075});
  testing::render_scan(world, odom.pose, scan);
  int cycles = 0;
  do {
    nav.compute_command(scan, odom);
  } while (!nav.last_cycle().replanned && ++cycles < 3);
  EXPECT_EQ(nav.last_cycle().replan_reason, ReplanReason::blocked);
  double clear = 1e9;
  for (const Vec2& p : nav.global_path()) clear = std::min(clear, distance(p, {4.0, 0.0}) - 0.075);
  EXPECT_GT(clear, 0.22 - 0.0708);
  // Nothing new: the period runs out 10 cycles after the last plan.
  for (int i = 0; i < 9; ++i) {
    nav.compute_command(scan, odom);
    EXPECT_FALSE(nav.last_cycle().replanned) << i;
  }
  nav.compute_command(scan, odom);
  EXPECT_EQ(nav.last_cycle().replan_reason, ReplanReason::periodic);
}

TEST(Navigator, ReplansWhenTheRobotLeavesThePath) {
  Navigator nav = make_navigator(std::make_unique<SeekPlanner>(0.5), 1.0, 50);
  LaserScan scan = testing::make_jackal_scan();
  Odometry odom;
  nav.reset({8.0, 0.0});
  nav.compute_command(scan, odom);
  odom.pose.y = 0.4;  // within replan_deviation (0.5 m): keep the path
  nav.compute_command(scan, odom);
  EXPECT_FALSE(nav.last_cycle().replanned);
  odom.pose.y = 0.7;
  nav.compute_command(scan, odom);
  EXPECT_EQ(nav.last_cycle().replan_reason, ReplanReason::deviated);
  EXPECT_NEAR(nav.global_path().front().y, 0.7, 1e-12);  // planned from where the robot is
}

TEST(Navigator, ReplansEveryCycleWhileTheGoalIsUnreachableAndTheMapChanges) {
  Navigator nav = make_navigator(std::make_unique<SeekPlanner>(0.0), 1.0, 50);
  LaserScan scan = testing::make_jackal_scan();
  Odometry odom;
  // 30 m away: beyond the 24 m map, which is laid to keep the robot a metre inside, so no path
  // reaches the goal.
  nav.reset({30.0, 0.0});
  std::vector<Circle> posts;
  for (int k = 0; k < 12; ++k) posts.push_back({{2.0 * std::cos(k * 0.5), 2.0 * std::sin(k * 0.5)}, 0.075});
  testing::render_scan(posts, odom.pose, scan);
  nav.compute_command(scan, odom);
  EXPECT_NEAR(nav.occupancy_grid().origin().x, -1.0, 1e-9);
  EXPECT_TRUE(nav.last_cycle().global_path_partial);
  EXPECT_GT(nav.global_path().size(), 100u);  // toward the goal, to the map's edge
  nav.compute_command(scan, odom);  // the same scan: the map has not changed
  EXPECT_FALSE(nav.last_cycle().replanned);
  int changes = 0;
  for (int i = 0; i < 6; ++i) {
    posts.push_back({{1.0 + 0.4 * i, -1.0}, 0.075});  // a new post each cycle (mapped after two hits)
    testing::render_scan(posts, odom.pose, scan);
    const auto stamp = nav.occupancy_grid().occupancy_stamp();
    nav.compute_command(scan, odom);
    const bool changed = nav.occupancy_grid().occupancy_stamp() != stamp;
    changes += changed;
    EXPECT_EQ(nav.last_cycle().replan_reason, changed ? ReplanReason::partial : ReplanReason::none) << i;
  }
  EXPECT_GE(changes, 4);
}

/// Reports the name it is given, and whether the request carried a costmap.
class NamedPlanner final : public Planner {
 public:
  NamedPlanner(std::string name, bool reads_costmap) : name_(std::move(name)), reads_costmap_(reads_costmap) {}
  const std::string& name() const override { return name_; }
  bool uses_costmap() const override { return reads_costmap_; }
  void reset() override {}
  VelocityCommand plan(const PlanningRequest& r, PlanDiagnostics&) override {
    had_costmap = r.costmap != nullptr;
    return {};
  }
  bool had_costmap = false;

 private:
  std::string name_;
  bool reads_costmap_;
};

TEST(Navigator, BuildsTheDistanceFieldOnlyForPlannersThatReadItAndSizesItToTheirReach) {
  // Log-MPPI checks the costmap only; every other shipped planner reads the distance field. The
  // window follows the planner's rollout reach: a 1 s baseline at 1.5 m/s gets (1.0 + 0.05 delay
  // + 0.05 slack) x 1.5 + 0.5 = 2.15 m, 86 cells a side, and so do the -DDP variants, whose
  // shipped horizon is the baseline's 1 s (docs/DDP.md); the DDP system, which reports no reach,
  // gets local_reach_time's 3.65 m, in two layers (80 cells of 0.05 m within 2 m, 49 of 0.15 m
  // covering 3.675 m).
  const ConfigStore store(std::string(DDPNAV_SOURCE_DIR) + "/config");
  const ConfigNode yaml = store.get("navigation");
  const RobotSpec robot = RobotSpec::from_config(store.get("robot"));
  LaserScan scan = testing::make_jackal_scan();
  Odometry odom;
  testing::render_scan(std::vector<Circle>{{{1.5, 0.0}, 0.075}}, odom.pose, scan);
  struct Case {
    const char* name;
    bool field;
    int cells;  // of the product the planner reads (the distance field's near layer)
    double half;  // m: the half side it covers
  };
  for (const Case& c : {Case{"dwa", true, 86, 2.15}, Case{"mppi-ddp", true, 86, 2.15}, Case{"ddp", true, 80, 3.675},
                        Case{"log-mppi", false, 86, 2.15}, Case{"log-mppi-ddp", false, 86, 2.15}}) {
    PlannerOptions options;
    options.max_speed = 1.5;
    options.robot = robot;
    Navigator nav(make_planner(c.name, store, options), robot, NavigatorConfig::from_config(yaml), yaml, 1.5);
    nav.reset({5.0, 0.0});
    const VelocityCommand cmd = nav.compute_command(scan, odom);
    EXPECT_TRUE(std::isfinite(cmd.linear) && std::isfinite(cmd.angular)) << c.name;
    EXPECT_EQ(nav.builds_distance_field(), c.field) << c.name;
    EXPECT_EQ(nav.builds_costmap(), !c.field) << c.name;
    if (c.field) {
      EXPECT_EQ(nav.distance_field().cells_per_side(), c.cells) << c.name;
      EXPECT_NEAR(nav.distance_field().covered_half_extent(), c.half, 1e-9) << c.name;
      EXPECT_FALSE(nav.distance_field().empty()) << c.name;
    } else {
      EXPECT_EQ(nav.costmap().cells_per_side(), c.cells) << c.name;
      EXPECT_TRUE(nav.distance_field().empty()) << c.name << ": built although unread";
    }
  }
}

TEST(Navigator, BuildsTheCostmapOnlyForPlannersThatReadIt) {
  const ConfigNode yaml = ConfigNode::load_file(kNavigationYaml);
  const std::vector<Circle> post{{{1.5, 0.0}, 0.075}};
  LaserScan scan = testing::make_jackal_scan();
  Odometry odom;
  testing::render_scan(post, odom.pose, scan);
  struct Case {
    const char* name;
    bool reads_costmap;  // what the planner answers to uses_costmap()
    CostmapPolicy policy;
    bool built;
  };
  for (const Case& c : {Case{"log-mppi", true, CostmapPolicy::automatic, true}, Case{"mppi-ddp", false, CostmapPolicy::automatic, false},
                        Case{"dwa", false, CostmapPolicy::always, true}, Case{"log-mppi", true, CostmapPolicy::never, false}}) {
    NavigatorConfig config = NavigatorConfig::from_config(yaml);
    config.costmap = c.policy;
    auto planner = std::make_unique<NamedPlanner>(c.name, c.reads_costmap);
    NamedPlanner* named = planner.get();
    Navigator nav(std::move(planner), test::shipped_robot(), config, yaml, 1.0);
    nav.reset({5.0, 0.0});
    nav.compute_command(scan, odom);
    EXPECT_EQ(nav.builds_costmap(), c.built) << c.name;
    EXPECT_EQ(named->had_costmap, c.built) << c.name;
    if (c.built) {
      EXPECT_TRUE(nav.costmap().in_collision({1.43, 0.0})) << c.name;
      // Sized like the distance field: 2.1 s x 1 m/s + 0.5 m = 2.6 m, 104 cells a side.
      EXPECT_EQ(nav.costmap().cells_per_side(), 104);
    }
  }
  ConfigNode bad = ConfigNode::load_file(kNavigationYaml);
  bad.override_value("navigator.costmap", "sometimes");
  try {
    NavigatorConfig::from_config(bad);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("navigator.costmap"), std::string::npos) << e.what();
  }
}

// The distance field (and costmap) cover local_reach_time * v_max + margin around the robot and
// answer "free" beyond: every shipped planner's rollouts, footprint included, must stay inside.
TEST(Navigator, EveryPlannersRolloutsStayInsideTheLocalProducts) {
  DDPNAV_REQUIRE_BARN();
  const ConfigStore store(std::string(DDPNAV_SOURCE_DIR) + "/config");
  const ConfigNode yaml = store.get("navigation");
  const RobotSpec robot = RobotSpec::from_config(store.get("robot"));
  const double reach = std::hypot(robot.footprint.half_length(), robot.footprint.half_width());
  const auto cylinders = testing::load_barn_cylinders(0);
  for (const double speed : {1.0, 2.0}) {
    for (const std::string& name : planner_names()) {
      PlannerOptions options;
      options.max_speed = speed;
      options.robot = robot;
      Navigator nav(make_planner(name, store, options), robot, NavigatorConfig::from_config(yaml), yaml, speed);
      nav.capture_rollouts(true);
      nav.reset({-2.25, 13.0});
      LaserScan scan = testing::make_jackal_scan();
      Odometry odom;
      odom.pose = {-2.25, 3.0, 1.57};
      double worst_margin = 1e9;  // the least room left between a rollout's footprint and the edge
      std::size_t poses = 0;
      for (int cycle = 0; cycle < 40; ++cycle) {
        testing::render_scan(cylinders, odom.pose, scan);
        const VelocityCommand c = nav.compute_command(scan, odom);
        // The product the planner reads: the distance field, or the costmap for Log-MPPI.
        const bool field_built = nav.builds_distance_field();
        ASSERT_TRUE(field_built || nav.builds_costmap()) << name;
        // The field's outer layer: its far one when it has two.
        const DistanceField& field = nav.distance_field().far_layer() ? *nav.distance_field().far_layer() : nav.distance_field();
        const Vec2 origin = field_built ? field.origin() : nav.costmap().origin();
        const double x0 = origin.x, y0 = origin.y;
        const double side = field_built ? field.cells_per_side() * field.config().resolution
                                        : nav.costmap().cells_per_side() * nav.costmap().config().resolution;
        const auto* rollouts = nav.last_cycle().diagnostics.rollouts;
        ASSERT_NE(rollouts, nullptr) << name;
        auto check = [&](const Pose2& p) {
          const double m = std::min({p.x - x0, x0 + side - p.x, p.y - y0, y0 + side - p.y}) - reach;
          worst_margin = std::min(worst_margin, m);
          ++poses;
        };
        for (const TrajectorySample& t : *rollouts)
          for (const Pose2& p : t.poses) check(p);
        for (const Pose2& p : nav.last_cycle().diagnostics.chosen) check(p);
        drive(odom, c, 0.05);
        odom.linear_velocity = speed;  // as if at full speed already: the farthest rollouts
      }
      std::printf("%-13s %.1f m/s: least room between a rollout footprint and the field edge %.2f m\n", name.c_str(), speed,
                  worst_margin);
      EXPECT_GT(poses, 1000u) << name;
      EXPECT_GE(worst_margin, 0.0) << name << " at " << speed << " m/s: a rollout left the distance field";
    }
  }
}


/// A wall of cylinders across x = 4 from y = -4 to 4 with a 0.6 m gap at y = 0 and, optionally,
/// a 1.2 m gap at y = 2.5.
std::vector<Circle> wall_with_gaps(bool second_gap) {
  std::vector<Circle> w;
  for (double y = -4.0; y <= 4.0 + 1e-9; y += 0.15) {
    if (std::abs(y) < 0.375) continue;
    if (second_gap && std::abs(y - 2.5) < 0.675) continue;
    w.push_back({{4.0, y}, 0.075});
  }
  return w;
}

/// The y where the path crosses the wall's line x = 4.
double crossing_y(const std::vector<Vec2>& path) {
  for (std::size_t i = 1; i < path.size(); ++i)
    if (path[i - 1].x < 4.0 && path[i].x >= 4.0) return path[i].y;
  return std::numeric_limits<double>::quiet_NaN();
}

TEST(Navigator, StuckRobotClosesTheGapAndTakesAnotherWay) {
  auto planner = std::make_unique<FixedPlanner>();  // commands (0, 0): the robot never gets through
  Navigator nav = make_navigator(std::move(planner), 1.0, 10);
  const std::vector<Circle> world = wall_with_gaps(true);
  LaserScan scan = testing::make_jackal_scan();
  Odometry odom;
  odom.pose = {3.0, 0.0, 0.0};  // 1 m before the narrow gap
  testing::render_scan(world, odom.pose, scan);
  nav.reset({8.0, 0.0});
  nav.compute_command(scan, odom);
  ASSERT_TRUE(nav.last_cycle().global_path_found);
  EXPECT_NEAR(crossing_y(nav.global_path()), 0.0, 0.11);  // the short way, through the narrow gap
  int stuck_cycle = -1;
  for (int cycle = 1; cycle <= 200 && stuck_cycle < 0; ++cycle) {
    odom.stamp += 0.05;
    odom.pose.x += 0.001;  // creeping: still within stuck_distance (0.5 m) of where it was
    nav.compute_command(scan, odom);
    EXPECT_EQ(nav.last_cycle().keep_outs, nav.last_cycle().replan_reason == ReplanReason::stuck ? 1 : 0);
    if (nav.last_cycle().replan_reason == ReplanReason::stuck) stuck_cycle = cycle;
  }
  // stuck_time = 6 s of odometry time = 120 cycles (compute time plays no part).
  EXPECT_NEAR(stuck_cycle, 120, 1);
  EXPECT_STREQ(to_string(ReplanReason::stuck), "stuck");
  EXPECT_TRUE(nav.last_cycle().global_path_found);
  EXPECT_NEAR(crossing_y(nav.global_path()), 2.5, 0.21);  // the zone closed the narrow gap
  // The zone stays: later replans keep to the other gap.
  for (int cycle = 0; cycle < 30; ++cycle) {
    odom.stamp += 0.05;
    nav.compute_command(scan, odom);
  }
  EXPECT_EQ(nav.last_cycle().keep_outs, 1);
  EXPECT_NEAR(crossing_y(nav.global_path()), 2.5, 0.21);
  // A new goal starts with no zones.
  nav.reset({8.0, 0.0});
  nav.compute_command(scan, odom);
  EXPECT_EQ(nav.last_cycle().keep_outs, 0);
  EXPECT_NEAR(crossing_y(nav.global_path()), 0.0, 0.11);
}

/// Stands still and, on one cycle, says the way is blocked at a point (as the DDP system's recovery does).
class BlockedPlanner final : public Planner {
 public:
  const std::string& name() const override { return name_; }
  void reset() override {}
  VelocityCommand plan(const PlanningRequest&, PlanDiagnostics& d) override {
    d.blocked_ahead = ++cycles == report_cycle;
    d.blocked_point = point;
    return {};
  }
  int cycles = 0, report_cycle = 5;
  Vec2 point;

 private:
  std::string name_ = "blocked";
};

TEST(Navigator, PlannerThatReportsTheWayBlockedGetsTheGapClosedAtOnce) {
  for (const Vec2 point : {Vec2{4.0, 0.0}, Vec2{4.0, -1.5}}) {  // in the narrow gap; on no path
    auto planner = std::make_unique<BlockedPlanner>();
    planner->point = point;
    Navigator nav = make_navigator(std::move(planner), 1.0, 10);
    const std::vector<Circle> world = wall_with_gaps(true);
    LaserScan scan = testing::make_jackal_scan();
    Odometry odom;
    odom.pose = {3.0, 0.0, 0.0};
    testing::render_scan(world, odom.pose, scan);
    nav.reset({8.0, 0.0});
    int stuck_cycle = -1;
    for (int cycle = 1; cycle <= 20; ++cycle) {
      odom.stamp += 0.05;
      nav.compute_command(scan, odom);
      if (nav.last_cycle().replan_reason == ReplanReason::stuck && stuck_cycle < 0) stuck_cycle = cycle;
    }
    ASSERT_TRUE(nav.last_cycle().global_path_found);
    if (point.y == 0.0) {
      // Reported in the planner's 5th cycle, acted on in the 6th, long before stuck_time (120 cycles).
      EXPECT_EQ(stuck_cycle, 6);
      EXPECT_EQ(nav.last_cycle().keep_outs, 1);
      EXPECT_NEAR(crossing_y(nav.global_path()), 2.5, 0.21);
    } else {
      // The path does not lead there: nothing to close.
      EXPECT_EQ(stuck_cycle, -1);
      EXPECT_EQ(nav.last_cycle().keep_outs, 0);
      EXPECT_NEAR(crossing_y(nav.global_path()), 0.0, 0.11);
    }
  }
}

TEST(Navigator, KeepOutZonesThatCutOffTheGoalAreDropped) {
  const ConfigNode yaml = ConfigNode::load_file(kNavigationYaml);
  NavigatorConfig config = NavigatorConfig::from_config(yaml);
  // The zone lands on the gap at (4, 0) (the narrowest point within 10 m) and swallows the goal
  // 1 m behind it, while the robot 4 m before it stays outside: no way is left.
  config.keep_out_radius = 3.0;
  config.keep_out_search = 10.0;
  Navigator nav(std::make_unique<FixedPlanner>(), test::shipped_robot(), config, yaml, 1.0);
  const std::vector<Circle> world = wall_with_gaps(false);
  LaserScan scan = testing::make_jackal_scan();
  Odometry odom;
  testing::render_scan(world, odom.pose, scan);
  nav.reset({5.0, 0.0});
  bool saw_stuck = false;
  for (int cycle = 0; cycle <= 130; ++cycle) {
    nav.compute_command(scan, odom);
    saw_stuck = saw_stuck || nav.last_cycle().replan_reason == ReplanReason::stuck;
    EXPECT_TRUE(nav.last_cycle().global_path_found) << cycle;
    EXPECT_EQ(nav.last_cycle().keep_outs, 0) << cycle;
    odom.stamp += 0.05;
  }
  EXPECT_TRUE(saw_stuck);
  EXPECT_NEAR(crossing_y(nav.global_path()), 0.0, 0.11);
}

TEST(NavigatorConfig, StuckHandlingIsOffAtZeroTime) {
  const ConfigNode yaml = ConfigNode::load_file(kNavigationYaml);
  NavigatorConfig config = NavigatorConfig::from_config(yaml);
  EXPECT_DOUBLE_EQ(config.stuck_time, 6.0);
  config.stuck_time = 0.0;
  Navigator nav(std::make_unique<FixedPlanner>(), test::shipped_robot(), config, yaml, 1.0);
  LaserScan scan = testing::make_jackal_scan();
  testing::render_scan(wall_with_gaps(true), Pose2{}, scan);
  Odometry odom;
  nav.reset({8.0, 0.0});
  for (int cycle = 0; cycle < 300; ++cycle) {
    nav.compute_command(scan, odom);
    ASSERT_NE(nav.last_cycle().replan_reason, ReplanReason::stuck) << cycle;
    odom.stamp += 0.05;
  }
}

}  // namespace
}  // namespace ddpnav
