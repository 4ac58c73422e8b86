#include "perception/costmap.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ddpnav {
namespace {

TEST(RollingCostmap, LethalInscribedAndExponentialInflation) {
  CostmapConfig c;  // 0.05 m, +-5 m, inscribed 0.22, inflation 0.5, scaling 10
  RollingCostmap map(c);
  const Vec2 obstacle{1.012, 0.013};
  map.update({obstacle}, {0.0, 0.0});
  EXPECT_EQ(map.cost(obstacle), RollingCostmap::kLethal);
  EXPECT_TRUE(map.in_collision(obstacle));
  // A cell centre at 0.15 m from the point is inscribed.
  const Vec2 origin = map.origin();
  auto centre_near = [&](Vec2 p) {
    const double h = c.resolution;
    return Vec2{origin.x + (std::floor((p.x - origin.x) / h) + 0.5) * h, origin.y + (std::floor((p.y - origin.y) / h) + 0.5) * h};
  };
  const Vec2 q1 = centre_near({1.012 - 0.15, 0.013});
  EXPECT_EQ(map.cost(q1), RollingCostmap::kInscribed);
  // Beyond the inscribed radius: 252 exp(-10 (d - 0.22)), truncated to an integer, as costmap_2d.
  const Vec2 q2 = centre_near({1.012 - 0.33, 0.013});
  const double d2 = distance(q2, obstacle);
  ASSERT_GT(d2, 0.22);
  ASSERT_LT(d2, 0.5);
  EXPECT_EQ(map.cost(q2), static_cast<std::uint8_t>(252.0 * std::exp(-10.0 * (d2 - 0.22))));
  EXPECT_FALSE(map.in_collision(q2));
  EXPECT_EQ(map.cost({1.012 - 0.6, 0.013}), RollingCostmap::kFree);  // beyond 0.5 m
  EXPECT_EQ(map.cost({40.0, 0.0}), RollingCostmap::kFree);           // outside the window
  EXPECT_EQ(map.cost({std::nan(""), 0.0}), RollingCostmap::kFree);
}

TEST(RollingCostmap, CostFallsWithDistanceFromAWall) {
  RollingCostmap map;
  std::vector<Vec2> wall;
  for (int i = -60; i <= 60; ++i) wall.push_back({2.0, 0.02 * i});
  map.update(wall, {0.0, 0.0});
  int previous = 255;
  for (double x = 2.0; x > 1.3; x -= 0.05) {
    const int cost = map.cost({x, 0.11});
    EXPECT_LE(cost, previous) << "x = " << x;
    previous = cost;
  }
  EXPECT_EQ(map.cost({1.0, 0.0}), RollingCostmap::kFree);
}

TEST(RollingCostmap, WindowMovesWithTheRobot) {
  RollingCostmap map;
  map.update({{0.0, 0.0}}, {0.0, 0.0});
  EXPECT_TRUE(map.in_collision({0.0, 0.0}));
  map.update({{20.0, 20.0}}, {18.0, 18.0});
  EXPECT_FALSE(map.in_collision({0.0, 0.0}));
  EXPECT_TRUE(map.in_collision({20.0, 20.0}));
}

TEST(RollingCostmap, BadConfig) {
  CostmapConfig c;
  c.inflation_radius = 0.1;  // below inscribed
  EXPECT_THROW(RollingCostmap{c}, std::invalid_argument);
  EXPECT_THROW(CostmapConfig::from_config(ConfigNode::load_string(
                   "resolution: 0.05\nhalf_extent: 5\ninscribed_radius: 0.3\ninflation_radius: 0.2\ncost_scaling: 10\n",
                   "navigation.yaml")),
               ConfigError);
}

}  // namespace
}  // namespace ddpnav
