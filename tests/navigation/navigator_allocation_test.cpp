// Proves the control cycle allocates nothing after warm-up: this test binary replaces the global
// operator new with a counting one (harmless for the other tests linked into it).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "navigation/navigator.hpp"
#include "synthetic_world.hpp"
#include "../barn_data.hpp"
#include "../shipped_planner_config.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  ++g_allocations;
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  ++g_allocations;
  return std::malloc(n ? n : 1);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace ddpnav {
namespace {

class SeekPlanner final : public Planner {
 public:
  const std::string& name() const override { return name_; }
  void reset() override {}
  VelocityCommand plan(const PlanningRequest& r, PlanDiagnostics& d) override {
    const Pose2& p = r.odometry->pose;
    const Vec2 to = r.local_goal - p.position();
    const double err = wrap_angle(std::atan2(to.y, to.x) - p.yaw);
    d.mode = PlanMode::normal;
    // Touch every perception product the way a planner would.
    const double clear = r.distance_field->clearance(p.position());
    const bool blocked = r.costmap->in_collision(p.position());
    return {blocked ? 0.0 : std::min(1.0, clear) * std::max(0.0, std::cos(err)), 2.0 * err};
  }

 private:
  std::string name_ = "seek";
};

TEST(NavigatorAllocation, NoHeapAllocationAfterWarmUp) {
  DDPNAV_REQUIRE_BARN();
  const ConfigNode yaml = ConfigNode::load_file(std::string(DDPNAV_SOURCE_DIR) + "/config/navigation.yaml");
  NavigatorConfig config = NavigatorConfig::from_config(yaml);
  config.costmap = CostmapPolicy::always;  // the seek planner reads it, so every product is built
  Navigator nav(std::make_unique<SeekPlanner>(), test::shipped_robot(), config, yaml, 1.5);
  const auto cylinders = testing::load_barn_cylinders(0);
  ASSERT_FALSE(cylinders.empty());
  LaserScan scan = testing::make_jackal_scan();
  Odometry odom;
  odom.pose = {-2.25, 3.0, 1.57};
  nav.reset({-2.25, 13.0});
  auto cycle = [&] {
    testing::render_scan(cylinders, odom.pose, scan);
    const VelocityCommand c = nav.compute_command(scan, odom);
    // Unicycle step (collisions are not the point here).
    odom.pose.yaw += c.angular * 0.05;
    odom.pose.x += c.linear * std::cos(odom.pose.yaw) * 0.05;
    odom.pose.y += c.linear * std::sin(odom.pose.yaw) * 0.05;
    odom.stamp += 0.05;
  };
  for (int i = 0; i < 20; ++i) cycle();
  const long before = g_allocations.load();
  ASSERT_GT(before, 0) << "the counting operator new is not in use";
  for (int i = 0; i < 100; ++i) cycle();
  const long after = g_allocations.load();
  EXPECT_EQ(after - before, 0) << "heap allocations in 100 control cycles after warm-up";
  EXPECT_GT(odom.pose.y, 3.5) << "the robot moved, so the cycles did real work";
}

/// Drives ahead for a second, then stops for good: the navigator's back-up recovery takes over.
class StopPlanner final : public Planner {
 public:
  const std::string& name() const override { return name_; }
  void reset() override {}
  VelocityCommand plan(const PlanningRequest& r, PlanDiagnostics&) override {
    return r.odometry->stamp < 1.0 ? VelocityCommand{0.5, 0.0} : VelocityCommand{};
  }

 private:
  std::string name_ = "stop";
};

TEST(NavigatorAllocation, NoHeapAllocationWhileBackingUp) {
  DDPNAV_REQUIRE_BARN();
  const ConfigNode yaml = ConfigNode::load_file(std::string(DDPNAV_SOURCE_DIR) + "/config/navigation.yaml");
  NavigatorConfig config = NavigatorConfig::from_config(yaml);
  config.recovery.stall_time = 1.0;  // on (whatever navigation.yaml ships), and soon
  Navigator nav(std::make_unique<StopPlanner>(), test::shipped_robot(), config, yaml, 1.0);
  const auto cylinders = testing::load_barn_cylinders(0);
  LaserScan scan = testing::make_jackal_scan();
  Odometry odom;
  odom.pose = {-2.25, 3.0, 1.57};
  nav.reset({-2.25, 13.0});
  int backing_up = 0;
  auto cycle = [&] {
    testing::render_scan(cylinders, odom.pose, scan);
    const VelocityCommand c = nav.compute_command(scan, odom);
    backing_up += nav.last_cycle().backing_up ? 1 : 0;
    odom.pose.yaw += c.angular * 0.05;
    odom.pose.x += c.linear * std::cos(odom.pose.yaw) * 0.05;
    odom.pose.y += c.linear * std::sin(odom.pose.yaw) * 0.05;
    odom.stamp += 0.05;
  };
  for (int i = 0; i < 10; ++i) cycle();
  const long before = g_allocations.load();
  for (int i = 0; i < 120; ++i) cycle();
  EXPECT_EQ(g_allocations.load() - before, 0) << "heap allocations while stalling and backing up";
  EXPECT_GE(nav.last_cycle().backups, 1);
  EXPECT_GT(backing_up, 10) << "the back-up drove for several cycles";
}

}  // namespace
}  // namespace ddpnav
