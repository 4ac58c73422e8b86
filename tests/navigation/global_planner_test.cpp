#include "navigation/global_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace ddpnav {
namespace {

// navigation.yaml's sensor model and planner costs (the structs have no defaults), on a small map.
OccupancyGridConfig grid_config() {
  OccupancyGridConfig c = OccupancyGridConfig::from_config(ConfigStore().get("navigation").child("occupancy_grid"));
  c.resolution = 0.1;
  c.width = 12.0;
  c.height = 12.0;
  c.origin = {-6.0, -6.0};
  return c;
}

// navigation.yaml's A* costs (the struct has no defaults).
GlobalPlannerConfig planner_config() {
  return GlobalPlannerConfig::from_config(ConfigStore().get("navigation").child("global_planner"));
}

void mark(OccupancyGrid& g, Vec2 p) {
  int ix, iy;
  ASSERT_TRUE(g.to_cell(p, ix, iy));
  g.set_log_odds(ix, iy, 3.5f);
}

double clearance_to_occupied(const OccupancyGrid& g, Vec2 p) {
  double best = 1e9;
  for (int y = 0; y < g.height_cells(); ++y)
    for (int x = 0; x < g.width_cells(); ++x)
      if (g.occupied(x, y)) best = std::min(best, distance(p, g.cell_center(x, y)));
  return best;
}

TEST(GlobalPlanner, StraightInFreeSpace) {
  OccupancyGrid grid(grid_config());
  GlobalPlanner planner(planner_config());
  std::vector<Vec2> path;
  const Vec2 start{-3.02, -2.01}, goal{2.03, 1.04};
  const auto r = planner.plan(grid, start, goal, path);
  EXPECT_TRUE(r.reached_goal);
  EXPECT_FALSE(r.partial);
  ASSERT_GE(path.size(), 2u);
  EXPECT_EQ(path.front(), start);
  EXPECT_EQ(path.back(), goal);
  const double straight = distance(start, goal);
  EXPECT_GE(r.length, straight - 1e-9);
  EXPECT_LE(r.length, straight * 1.09);  // an 8-connected path is at most 8 % longer, plus cell rounding
  EXPECT_NEAR(r.length, path_length(path), 1e-9);
  // A* with an admissible heuristic in free space expands little more than the path itself.
  EXPECT_LT(r.expansions, 200);
}

TEST(GlobalPlanner, GoesThroughTheGapAndKeepsClear) {
  OccupancyGrid grid(grid_config());
  for (int j = 0; j < 120; ++j) {
    const double y = -5.95 + 0.1 * j;
    if (y < 1.0 || y > 2.0) mark(grid, {0.05, y});  // a wall at x = 0 with a 1 m gap at y in (1, 2)
  }
  GlobalPlanner planner(planner_config());
  std::vector<Vec2> path;
  const auto r = planner.plan(grid, {-3.0, -3.0}, {3.0, -3.0}, path);
  ASSERT_TRUE(r.reached_goal);
  bool through_gap = false;
  for (const Vec2& p : path) {
    EXPECT_GE(clearance_to_occupied(grid, p), 0.22 - 1e-9) << p.x << " " << p.y;
    if (std::abs(p.x - 0.05) < 0.06) {
      through_gap = true;
      // The obstacle cost keeps the path near the middle of the gap (cell centres 1.05 .. 1.95).
      EXPECT_NEAR(p.y, 1.5, 0.11);
    }
  }
  EXPECT_TRUE(through_gap);
  EXPECT_GT(r.length, 2.0 * std::hypot(3.0, 4.5) - 0.2);
}

TEST(GlobalPlanner, KeepOutZoneClosesAGapAndCanBeLeftButNotEntered) {
  OccupancyGrid grid(grid_config());
  for (int j = 0; j < 120; ++j) {
    const double y = -5.95 + 0.1 * j;
    if ((y < 1.0 || y > 2.0) && (y < -3.0 || y > -2.0)) mark(grid, {0.05, y});  // gaps at y = 1.5 and -2.5
  }
  GlobalPlanner planner(planner_config());
  std::vector<Vec2> path;
  auto crossing = [&] {
    for (std::size_t i = 1; i < path.size(); ++i)
      if (path[i - 1].x < 0.05 && path[i].x >= 0.05) return path[i].y;
    return 1e9;
  };
  ASSERT_TRUE(planner.plan(grid, {-3.0, 1.5}, {3.0, 1.5}, path).reached_goal);
  EXPECT_NEAR(crossing(), 1.5, 0.11);
  planner.add_keep_out(grid, {0.05, 1.5}, 0.3);
  EXPECT_EQ(planner.keep_out_count(), 1);
  ASSERT_TRUE(planner.plan(grid, {-3.0, 1.5}, {3.0, 1.5}, path).reached_goal);
  EXPECT_NEAR(crossing(), -2.5, 0.11);  // the other gap
  for (const Vec2& p : path) EXPECT_GT(distance(p, {0.05, 1.5}), 0.3 - 1e-9) << p.x << " " << p.y;
  // A start inside the zone climbs out of it (away from its centre) and still finds the way.
  const auto from_inside = planner.plan(grid, {-0.15, 1.5}, {3.0, 1.5}, path);
  EXPECT_TRUE(from_inside.reached_goal);
  // A goal deep inside the zone cannot be reached from outside.
  EXPECT_FALSE(planner.plan(grid, {-3.0, 1.5}, {0.05, 1.55}, path).reached_goal);
  planner.clear_keep_outs();
  EXPECT_EQ(planner.keep_out_count(), 0);
  ASSERT_TRUE(planner.plan(grid, {-3.0, 1.5}, {3.0, 1.5}, path).reached_goal);
  EXPECT_NEAR(crossing(), 1.5, 0.11);
}

TEST(GlobalPlanner, UnreachableGoalGivesBestPartialPath) {
  OccupancyGrid grid(grid_config());
  // A closed ring of radius 1 m around the goal.
  const Vec2 goal{2.0, 2.0};
  for (int k = 0; k < 400; ++k) {
    const double a = 2.0 * std::numbers::pi * k / 400.0;
    mark(grid, {goal.x + std::cos(a), goal.y + std::sin(a)});
  }
  GlobalPlanner planner(planner_config());
  std::vector<Vec2> path;
  const auto r = planner.plan(grid, {-3.0, -3.0}, goal, path);
  EXPECT_FALSE(r.reached_goal);
  EXPECT_TRUE(r.partial);
  ASSERT_GE(path.size(), 2u);
  // The path ends at the reachable cell nearest the goal: just outside the inflated ring.
  const double end_to_goal = distance(path.back(), goal);
  EXPECT_GT(end_to_goal, 1.0 + 0.22 - 0.1);
  EXPECT_LT(end_to_goal, 1.0 + 0.22 + 0.15);
  // Everything reachable was explored, and no more.
  EXPECT_LT(r.expansions, grid.width_cells() * grid.height_cells());
}

TEST(GlobalPlanner, GoalOutsideTheGridIsApproachedThroughTheEdge) {
  OccupancyGrid grid(grid_config());
  GlobalPlanner planner(planner_config());
  std::vector<Vec2> path;
  const auto r = planner.plan(grid, {0.0, 0.0}, {0.0, 20.0}, path);
  EXPECT_FALSE(r.reached_goal);
  EXPECT_TRUE(r.partial);
  ASSERT_FALSE(path.empty());
  EXPECT_NEAR(path.back().y, 5.95, 1e-9);  // the top row of the grid
  EXPECT_NEAR(path.back().x, 0.05, 1e-9);
  // A start outside the grid gives an empty path, never a crash.
  EXPECT_TRUE(planner.plan(grid, {50.0, 0.0}, {0.0, 0.0}, path).partial);
  EXPECT_TRUE(path.empty());
  // Non-finite goal: no plan toward nowhere, a one-point path.
  planner.plan(grid, {0.0, 0.0}, {std::nan(""), 1.0}, path);
  EXPECT_EQ(path.size(), 1u);
  // A goal far beyond int's range of cells is still aimed at through the nearest edge (the cell
  // index used to be converted to int before the clamp: undefined, in practice the bottom row).
  planner.plan(grid, {0.0, 0.0}, {0.0, 1e300}, path);
  ASSERT_FALSE(path.empty());
  EXPECT_NEAR(path.back().y, 5.95, 1e-9);
  planner.plan(grid, {0.0, 0.0}, {-1e300, 0.0}, path);
  ASSERT_FALSE(path.empty());
  EXPECT_NEAR(path.back().x, -5.95, 1e-9);
}

TEST(GlobalPlanner, StartInsideTheInflationClimbsOut) {
  OccupancyGrid grid(grid_config());
  for (int j = 0; j < 40; ++j) mark(grid, {0.05, -1.95 + 0.1 * j});
  GlobalPlanner planner(planner_config());
  std::vector<Vec2> path;
  const auto r = planner.plan(grid, {-0.1, 0.0}, {-3.0, 0.0}, path);  // 0.15 m from the wall
  EXPECT_TRUE(r.reached_goal);
  EXPECT_EQ(path.back(), (Vec2{-3.0, 0.0}));
}

TEST(GlobalPlanner, ExpansionBoundStopsTheSearch) {
  OccupancyGrid grid(grid_config());
  GlobalPlannerConfig c = GlobalPlannerConfig::from_config(ConfigStore().get("navigation").child("global_planner"));
  c.max_expansions = 10;
  GlobalPlanner planner(c);
  std::vector<Vec2> path;
  const auto r = planner.plan(grid, {-5.0, -5.0}, {5.0, 5.0}, path);
  EXPECT_EQ(r.expansions, 10);
  EXPECT_TRUE(r.partial);
  EXPECT_GE(path.size(), 2u);  // heads toward the goal
  EXPECT_LT(distance(path.back(), {5.0, 5.0}), distance({-5.0, -5.0}, {5.0, 5.0}));
}

TEST(GlobalPlanner, CachedCostsFollowEveryMapChange) {
  OccupancyGrid grid(grid_config());
  GlobalPlanner planner(planner_config());
  std::vector<Vec2> path;
  const Vec2 start{-3.0, 0.05}, goal{3.0, 0.05};
  planner.plan(grid, start, goal, path);
  EXPECT_NEAR(path_length(path), 6.0, 0.05);  // straight
  // A wall across the way, drawn cell by cell between two plans: the next plan must see it.
  for (int j = 0; j < 40; ++j) mark(grid, {0.05, -1.95 + 0.1 * j});
  planner.plan(grid, start, goal, path);
  for (const Vec2& p : path) EXPECT_GE(clearance_to_occupied(grid, p), 0.22 - 1e-9);
  EXPECT_GT(path_length(path), 7.0);
  // Cleared again: straight again (the obstacle window shrinks back).
  grid.clear();
  planner.plan(grid, start, goal, path);
  EXPECT_NEAR(path_length(path), 6.0, 0.05);
  EXPECT_EQ(planner.obstacle_distance_squared()[0], 1e20f);
}

TEST(GlobalPlanner, ReusedPlannerAgreesWithAFreshOneAndDistancesAreExactWithinReach) {
  OccupancyGrid grid(grid_config());
  GlobalPlanner reused(planner_config());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-5.5, 5.5);
  std::vector<Vec2> a, b;
  for (int round = 0; round < 6; ++round) {
    for (int k = 0; k < 12; ++k) mark(grid, {u(rng) * 0.6, u(rng)});  // obstacles pile up in the middle
    const Vec2 start{-5.0, u(rng)}, goal{5.0, u(rng)};
    GlobalPlanner fresh(planner_config());
    const auto ra = reused.plan(grid, start, goal, a);
    const auto rb = fresh.plan(grid, start, goal, b);
    EXPECT_EQ(a, b) << "round " << round;
    EXPECT_EQ(ra.expansions, rb.expansions);
    reused.plan(grid, start, goal, a);  // unchanged map: the cached costs give the same path
    EXPECT_EQ(a, b);
  }
  // Squared distances in cells, exact up to inflation + cost range (1.22 m = 12.2 cells).
  const auto& d2 = reused.obstacle_distance_squared();
  const double h = grid.resolution();
  for (int y = 0; y < grid.height_cells(); y += 3) {
    for (int x = 0; x < grid.width_cells(); x += 3) {
      const double truth = clearance_to_occupied(grid, grid.cell_center(x, y)) / h;
      const float got = d2[static_cast<std::size_t>(y * grid.width_cells() + x)];
      if (truth <= 12.3) EXPECT_NEAR(got, truth * truth, 1e-3) << x << " " << y;
      else EXPECT_GE(got, 12.2f * 12.2f);
    }
  }
}

TEST(DistanceToPath, NearestPointOfThePolyline) {
  const std::vector<Vec2> path{{0.0, 0.0}, {2.0, 0.0}, {2.0, 3.0}};
  EXPECT_NEAR(distance_to_path(path, {1.0, 0.5}), 0.5, 1e-12);
  EXPECT_NEAR(distance_to_path(path, {2.4, 1.0}), 0.4, 1e-12);
  EXPECT_NEAR(distance_to_path(path, {-3.0, 4.0}), 5.0, 1e-12);
  EXPECT_NEAR(distance_to_path({{1.0, 1.0}}, {4.0, 5.0}), 5.0, 1e-12);
  EXPECT_TRUE(std::isinf(distance_to_path({}, {0.0, 0.0})));
}

TEST(PointAheadOnPath, ArcLengthFromTheNearestPoint) {
  const std::vector<Vec2> path{{0.0, 0.0}, {2.0, 0.0}, {2.0, 3.0}};
  int seg = -1;
  const Vec2 p = point_ahead_on_path(path, {0.5, 0.3}, 2.0, &seg);
  EXPECT_EQ(seg, 0);
  EXPECT_NEAR(p.x, 2.0, 1e-12);
  EXPECT_NEAR(p.y, 0.5, 1e-12);
  const Vec2 q = point_ahead_on_path(path, {2.4, 1.0}, 1.0, &seg);  // projects onto the second segment
  EXPECT_EQ(seg, 1);
  EXPECT_NEAR(q.y, 2.0, 1e-12);
  EXPECT_EQ(point_ahead_on_path(path, {0.0, 0.0}, 10.0), (Vec2{2.0, 3.0}));  // shorter path: its end
  EXPECT_EQ(point_ahead_on_path({}, {1.0, 1.0}, 4.0), (Vec2{1.0, 1.0}));
  EXPECT_NEAR(path_length(path), 5.0, 1e-12);
}

}  // namespace
}  // namespace ddpnav
