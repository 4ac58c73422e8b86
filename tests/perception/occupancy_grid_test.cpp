#include "perception/occupancy_grid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "perception/scan_processing.hpp"

namespace ddpnav {
namespace {

// A 720-beam, 270 degree scan of one cylinder (centre c, radius r) seen from `laser`, computed by
// ray-circle intersection.
LaserScan scan_of_cylinder(const Pose2& base, Vec2 c, double r) {
  LaserScan s;
  s.angle_min = -2.35619449;
  s.angle_increment = 2.0 * 2.35619449 / 719.0;
  s.range_min = 0.1;
  s.range_max = 30.0;
  s.mount = {0.055, 0.0, 0.0};
  const Pose2 laser = base.compose(s.mount);
  s.ranges.assign(720, std::numeric_limits<float>::infinity());
  for (std::size_t i = 0; i < 720; ++i) {
    const double a = laser.yaw + s.angle(i);
    const Vec2 d{std::cos(a), std::sin(a)};
    const Vec2 m = laser.position() - c;
    const double b = m.dot(d), q = m.squared_norm() - r * r, disc = b * b - q;
    if (disc >= 0.0) {
      const double t = -b - std::sqrt(disc);
      if (t > 0.0) s.ranges[i] = static_cast<float>(t);
    }
  }
  return s;
}

OccupancyGridConfig small_grid() {
  OccupancyGridConfig c;
  c.resolution = 0.1;
  c.width = 10.0;
  c.height = 10.0;
  c.origin = {-5.0, -5.0};
  return c;
}

TEST(OccupancyGrid, HitsMarkAndRaysClear) {
  OccupancyGrid grid(small_grid());
  const Pose2 base{0.0, 0.0, 0.0};
  const Vec2 cyl{2.0, 0.0};
  const LaserScan scan = scan_of_cylinder(base, cyl, 0.075);
  grid.integrate_scan(scan, base);
  int ix, iy;
  ASSERT_TRUE(grid.to_cell({2.0 - 0.075, 0.0}, ix, iy));
  EXPECT_TRUE(grid.occupied(ix, iy));
  EXPECT_NEAR(grid.log_odds(ix, iy), 0.85f, 1e-6);  // one hit per scan, however many beams end there
  ASSERT_TRUE(grid.to_cell({1.0, 0.0}, ix, iy));
  EXPECT_FALSE(grid.occupied(ix, iy));
  EXPECT_NEAR(grid.log_odds(ix, iy), -0.4f, 1e-6);  // one miss per scan
  // Behind the cylinder nothing was seen: unknown (0).
  ASSERT_TRUE(grid.to_cell({3.0, 0.0}, ix, iy));
  EXPECT_EQ(grid.log_odds(ix, iy), 0.0f);
  // The no-return beams cleared out to max_ray_range (8 m, beyond this grid): a cell 4 m to the side.
  ASSERT_TRUE(grid.to_cell({0.0, 4.0}, ix, iy));
  EXPECT_NEAR(grid.log_odds(ix, iy), -0.4f, 1e-6);
  // Nothing at all behind the laser (outside the 270 degree field of view).
  ASSERT_TRUE(grid.to_cell({-2.0, 0.0}, ix, iy));
  EXPECT_EQ(grid.log_odds(ix, iy), 0.0f);
}

TEST(OccupancyGrid, RepeatedScansSaturateAndAMovedObstacleIsForgotten) {
  OccupancyGrid grid(small_grid());
  const Pose2 base{0.0, 0.0, 0.0};
  const LaserScan seen = scan_of_cylinder(base, {2.0, 0.0}, 0.075);
  for (int i = 0; i < 20; ++i) grid.integrate_scan(seen, base);
  int ix, iy;
  ASSERT_TRUE(grid.to_cell({1.925, 0.0}, ix, iy));
  EXPECT_FLOAT_EQ(grid.log_odds(ix, iy), 3.5f);  // clamped at max_log_odds
  // The obstacle is gone: rays through its cell clear it again within a few scans.
  const LaserScan empty = scan_of_cylinder(base, {50.0, 50.0}, 0.075);
  int scans = 0;
  while (grid.occupied(ix, iy) && scans < 100) {
    grid.integrate_scan(empty, base);
    ++scans;
  }
  EXPECT_EQ(scans, 9);  // 3.5 - 0.4 k <= 0 first at k = 9
}

TEST(OccupancyGrid, InvalidBeamsAreIgnoredAndBadGeometryThrows) {
  OccupancyGrid grid(small_grid());
  LaserScan s = scan_of_cylinder({}, {2.0, 0.0}, 0.075);
  for (auto& r : s.ranges) r = std::numeric_limits<float>::quiet_NaN();
  grid.integrate_scan(s, {});
  for (int y = 0; y < grid.height_cells(); ++y)
    for (int x = 0; x < grid.width_cells(); ++x) ASSERT_EQ(grid.log_odds(x, y), 0.0f);
  const auto revision = grid.revision();
  grid.integrate_scan(scan_of_cylinder({}, {2.0, 0.0}, 0.075), {std::nan(""), 0.0, 0.0});
  EXPECT_EQ(grid.revision(), revision);  // a pose that cannot be placed changes nothing
  s.angle_increment = -1.0;
  EXPECT_THROW(grid.integrate_scan(s, {}), ScanError);
}

TEST(OccupancyGrid, RecenterMovesAndClears) {
  OccupancyGrid grid(small_grid());
  grid.integrate_scan(scan_of_cylinder({}, {2.0, 0.0}, 0.075), {});
  grid.recenter({-2.25, 8.0});
  EXPECT_NEAR(grid.origin().x, -7.25, 1e-12);
  EXPECT_NEAR(grid.origin().y, 3.0, 1e-12);
  int ix, iy;
  EXPECT_FALSE(grid.to_cell({0.0, 0.0}, ix, iy));
  ASSERT_TRUE(grid.to_cell({-2.25, 8.0}, ix, iy));
  EXPECT_EQ(ix, 50);
  EXPECT_EQ(iy, 50);
  EXPECT_FALSE(grid.occupied(ix, iy));
  EXPECT_FALSE(grid.to_cell({std::nan(""), 8.0}, ix, iy));
}

TEST(OccupancyGrid, LaserOutsideTheGridStillMapsWhatItSees) {
  OccupancyGrid grid(small_grid());
  const Pose2 base{-7.0, 0.0, 0.0};  // 2 m left of the grid, looking in
  grid.integrate_scan(scan_of_cylinder(base, {-3.0, 0.0}, 0.075), base);
  int ix, iy;
  ASSERT_TRUE(grid.to_cell({-3.075, 0.0}, ix, iy));
  EXPECT_TRUE(grid.occupied(ix, iy));
  ASSERT_TRUE(grid.to_cell({-4.5, 0.0}, ix, iy));
  EXPECT_LT(grid.log_odds(ix, iy), 0.0f);
}

}  // namespace
}  // namespace ddpnav
