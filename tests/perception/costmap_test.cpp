#include "perception/costmap.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace ddpnav {
namespace {

TEST(RollingCostmap, LethalInscribedAndExponentialInflation) {
  const CostmapConfig c{0.05, 5.0, 0.22, 0.5, 10.0, 4096};  // 0.05 m, +-5 m, inscribed 0.22, inflation 0.5, scaling 10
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
  RollingCostmap map(CostmapConfig{0.05, 5.0, 0.22, 0.5, 10.0, 4096});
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
  RollingCostmap map(CostmapConfig{0.05, 5.0, 0.22, 0.5, 10.0, 4096});
  map.update({{0.0, 0.0}}, {0.0, 0.0});
  EXPECT_TRUE(map.in_collision({0.0, 0.0}));
  map.update({{20.0, 20.0}}, {18.0, 18.0});
  EXPECT_FALSE(map.in_collision({0.0, 0.0}));
  EXPECT_TRUE(map.in_collision({20.0, 20.0}));
}

TEST(RollingCostmap, BadConfig) {
  CostmapConfig c{0.05, 5.0, 0.22, 0.5, 10.0, 4096};
  c.inflation_radius = 0.1;  // below inscribed
  EXPECT_THROW(RollingCostmap{c}, std::invalid_argument);
  EXPECT_THROW(CostmapConfig::from_config(ConfigNode::load_string(
                   "resolution: 0.05\nhalf_extent: 5\ninscribed_radius: 0.3\ninflation_radius: 0.2\ncost_scaling: 10\n",
                   "navigation.yaml")),
               ConfigError);
}

}  // namespace
}  // namespace ddpnav

namespace ddpnav {
namespace {

// Every cell against costmap_2d's rule applied to the brute-force nearest point. The propagation
// (which skips tiles beyond the inflation radius) finds each cell's nearest point or one a few mm
// farther: the collision classes (lethal, inscribed) agree except within a hair of the inscribed
// radius, and inflation costs by a few units.
TEST(RollingCostmap, EveryCellFollowsTheInflationRule) {
  CostmapConfig c{0.05, 3.0, 0.22, 0.55, 10.0, 4096};
  RollingCostmap map(c);
  std::vector<Vec2> pts;
  for (int k = 0; k < 24; ++k) {
    const double a = k * 3.14159265358979 / 12.0;
    pts.push_back({1.0 + 0.075 * std::cos(a), 0.3 + 0.075 * std::sin(a)});
    pts.push_back({-1.7 + 0.075 * std::cos(a), -1.1 + 0.075 * std::sin(a)});
  }
  map.update(pts, {0.0, 0.0});
  int mismatches = 0, inflated = 0, worst = 0;
  for (int iy = 0; iy < map.cells_per_side(); ++iy) {
    for (int ix = 0; ix < map.cells_per_side(); ++ix) {
      const Vec2 q{map.origin().x + (ix + 0.5) * c.resolution, map.origin().y + (iy + 0.5) * c.resolution};
      double d = 1e9;
      bool holds_point = false;
      for (const Vec2& p : pts) {
        d = std::min(d, distance(p, q));
        holds_point |= std::floor((p.x - map.origin().x) / c.resolution) == ix && std::floor((p.y - map.origin().y) / c.resolution) == iy;
      }
      const std::uint8_t want = holds_point ? RollingCostmap::kLethal
                                : d <= c.inscribed_radius ? RollingCostmap::kInscribed
                                : d < c.inflation_radius ? static_cast<std::uint8_t>(252.0 * std::exp(-10.0 * (d - 0.22)))
                                                         : RollingCostmap::kFree;
      const std::uint8_t got = map.cell(ix, iy);
      inflated += want != RollingCostmap::kFree;
      if (std::abs(d - c.inscribed_radius) > 0.005) {
        EXPECT_EQ(got >= RollingCostmap::kInscribed, want >= RollingCostmap::kInscribed) << ix << " " << iy;
      }
      if (got != want) {
        ++mismatches;
        worst = std::max(worst, std::abs(got - want));
      }
    }
  }
  std::printf("costmap vs brute force: %d of %d inflated cells differ, by at most %d\n", mismatches, inflated, worst);
  EXPECT_GT(inflated, 500);
  EXPECT_LT(mismatches, inflated / 5);
  EXPECT_LE(worst, 5);
}

}  // namespace
}  // namespace ddpnav
