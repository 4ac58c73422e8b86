#include "perception/occupancy_grid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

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

// navigation.yaml's sensor model (the struct has no defaults) on a small map.
OccupancyGridConfig small_grid() {
  OccupancyGridConfig c = OccupancyGridConfig::from_config(ConfigStore().get("navigation").child("occupancy_grid"));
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

namespace ddpnav {
namespace {

// The grid's update rule written the plain way (every beam traced cell by cell with a bounds
// check, two stamp arrays): the optimised integrate_scan must agree with it bit for bit.
class ReferenceGrid {
 public:
  explicit ReferenceGrid(const OccupancyGridConfig& c)
      : c_(c), nx_(static_cast<int>(std::ceil(c.width / c.resolution - 1e-9))),
        ny_(static_cast<int>(std::ceil(c.height / c.resolution - 1e-9))),
        lo_(static_cast<std::size_t>(nx_ * ny_), 0.0f), hit_(lo_.size(), 0), miss_(lo_.size(), 0) {}
  float log_odds(int x, int y) const { return lo_[static_cast<std::size_t>(y * nx_ + x)]; }
  void integrate(const LaserScan& s, const Pose2& base) {
    ++id_;
    const Pose2 laser = base.compose(s.mount);
    auto cell = [&](double x, double y, int& ix, int& iy) {
      ix = static_cast<int>(std::floor((x - c_.origin.x) / c_.resolution));
      iy = static_cast<int>(std::floor((y - c_.origin.y) / c_.resolution));
    };
    int lx, ly;
    cell(laser.x, laser.y, lx, ly);
    struct End {
      int x, y;
      bool hit;
    };
    std::vector<End> ends;
    for (std::size_t i = 0; i < s.ranges.size(); ++i) {
      const double r = s.ranges[i];
      if (std::isnan(r) || r < 0.0 || (r < s.range_max && r < s.range_min)) continue;
      double len = r;
      bool hit = true;
      if (r >= s.range_max) len = std::min(s.range_max, c_.max_ray_range), hit = false;
      else if (r > c_.max_ray_range) len = c_.max_ray_range, hit = false;
      const double a = laser.yaw + s.angle(i);
      End e{0, 0, hit};
      cell(laser.x + len * std::cos(a), laser.y + len * std::sin(a), e.x, e.y);
      ends.push_back(e);
    }
    auto in = [&](int x, int y) { return x >= 0 && y >= 0 && x < nx_ && y < ny_; };
    auto at = [&](int x, int y) { return static_cast<std::size_t>(y * nx_ + x); };
    for (const End& e : ends)
      if (e.hit && in(e.x, e.y)) hit_[at(e.x, e.y)] = id_;
    for (const End& e : ends) {
      const int dx = std::abs(e.x - lx), dy = -std::abs(e.y - ly), sx = lx < e.x ? 1 : -1, sy = ly < e.y ? 1 : -1;
      int err = dx + dy, x = lx, y = ly;
      while (true) {
        const bool last = x == e.x && y == e.y;
        if (last && e.hit) break;
        if (in(x, y) && hit_[at(x, y)] != id_ && miss_[at(x, y)] != id_) {
          miss_[at(x, y)] = id_;
          lo_[at(x, y)] = std::max(static_cast<float>(c_.min_log_odds), lo_[at(x, y)] + static_cast<float>(c_.miss_log_odds));
        }
        if (last) break;
        const int e2 = 2 * err;
        if (e2 >= dy) err += dy, x += sx;
        if (e2 <= dx) err += dx, y += sy;
      }
    }
    for (const End& e : ends) {
      if (!e.hit || !in(e.x, e.y) || hit_[at(e.x, e.y)] != id_) continue;
      hit_[at(e.x, e.y)] = 0;
      lo_[at(e.x, e.y)] = std::min(static_cast<float>(c_.max_log_odds), lo_[at(e.x, e.y)] + static_cast<float>(c_.hit_log_odds));
    }
  }

 private:
  OccupancyGridConfig c_;
  int nx_, ny_;
  std::vector<float> lo_;
  std::vector<std::uint32_t> hit_, miss_;
  std::uint32_t id_ = 0;
};

LaserScan scan_of_cylinders(const Pose2& base, const std::vector<Circle>& cylinders) {
  LaserScan s = scan_of_cylinder(base, {1e6, 1e6}, 0.075);
  const Pose2 laser = base.compose(s.mount);
  for (std::size_t i = 0; i < s.ranges.size(); ++i) {
    const double a = laser.yaw + s.angle(i);
    const Vec2 d{std::cos(a), std::sin(a)};
    for (const Circle& c : cylinders) {
      const Vec2 m = laser.position() - c.center;
      const double b = m.dot(d), q = m.squared_norm() - c.radius * c.radius, disc = b * b - q;
      if (disc < 0.0) continue;
      const double t = -b - std::sqrt(disc);
      if (t > 0.0 && t < s.ranges[i]) s.ranges[i] = static_cast<float>(t);
    }
  }
  return s;
}

TEST(OccupancyGrid, MatchesAStraightforwardReferenceAndReportsEveryFlip) {
  OccupancyGridConfig c = small_grid();
  c.max_ray_range = 6.0;
  OccupancyGrid grid(c);
  ReferenceGrid reference(c);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-4.5, 4.5), yaw(-3.14, 3.14);
  std::vector<Circle> cylinders;
  for (int i = 0; i < 60; ++i) cylinders.push_back({{u(rng), u(rng)}, 0.075});
  std::vector<bool> before(static_cast<std::size_t>(grid.width_cells() * grid.height_cells()));
  int flips_seen = 0;
  for (int k = 0; k < 40; ++k) {
    // Mostly inside; every fifth pose outside the grid, looking in or not.
    const Pose2 base = k % 5 == 4 ? Pose2{-6.5, u(rng), yaw(rng)} : Pose2{u(rng), u(rng), yaw(rng)};
    if (k == 20) cylinders.resize(30);  // half the obstacles vanish: cells must flip back
    LaserScan s = scan_of_cylinders(base, cylinders);
    s.ranges[7] = std::numeric_limits<float>::quiet_NaN();
    s.ranges[8] = -1.0f;
    for (int y = 0; y < grid.height_cells(); ++y)
      for (int x = 0; x < grid.width_cells(); ++x) before[static_cast<std::size_t>(y * grid.width_cells() + x)] = grid.occupied(x, y);
    grid.integrate_scan(s, base);
    reference.integrate(s, base);
    std::vector<std::int32_t> flipped;
    for (int y = 0; y < grid.height_cells(); ++y) {
      for (int x = 0; x < grid.width_cells(); ++x) {
        ASSERT_EQ(grid.log_odds(x, y), reference.log_odds(x, y)) << "scan " << k << " cell " << x << " " << y;
        if (grid.occupied(x, y) != before[static_cast<std::size_t>(y * grid.width_cells() + x)])
          flipped.push_back(y * grid.width_cells() + x);
      }
    }
    std::vector<std::int32_t> reported = grid.changed_cells();
    std::sort(reported.begin(), reported.end());
    EXPECT_FALSE(grid.changed_cells_overflowed());
    EXPECT_EQ(reported, flipped) << "scan " << k;
    flips_seen += static_cast<int>(flipped.size());
  }
  EXPECT_GT(flips_seen, 100);
}

TEST(OccupancyGrid, OccupancyStampChangesExactlyWhenObstaclesDo) {
  OccupancyGrid grid(small_grid());
  OccupancyGrid other(small_grid());
  EXPECT_NE(grid.occupancy_stamp(), other.occupancy_stamp());  // stamps never repeat across grids
  int x0, y0, x1, y1;
  EXPECT_FALSE(grid.occupied_bounds(x0, y0, x1, y1));
  const LaserScan seen = scan_of_cylinder({}, {2.0, 0.0}, 0.075);
  const auto s0 = grid.occupancy_stamp();
  grid.integrate_scan(seen, {});
  const auto s1 = grid.occupancy_stamp();
  EXPECT_NE(s1, s0);
  EXPECT_FALSE(grid.changed_cells().empty());
  grid.integrate_scan(seen, {});  // the same scan again: log-odds rise, nothing flips
  EXPECT_EQ(grid.occupancy_stamp(), s1);
  EXPECT_TRUE(grid.changed_cells().empty());
  ASSERT_TRUE(grid.occupied_bounds(x0, y0, x1, y1));
  int cx, cy;
  ASSERT_TRUE(grid.to_cell({1.95, 0.0}, cx, cy));
  EXPECT_LE(x0, cx);
  EXPECT_GE(x1, cx);
  EXPECT_LE(y0, cy);
  EXPECT_GE(y1, cy);
  EXPECT_LE(x1 - x0, 2);  // one cylinder face: a couple of cells
  grid.set_log_odds(0, 0, 1.0f);
  EXPECT_NE(grid.occupancy_stamp(), s1);
  ASSERT_TRUE(grid.occupied_bounds(x0, y0, x1, y1));
  EXPECT_EQ(x0, 0);
  EXPECT_EQ(y0, 0);
  const auto s2 = grid.occupancy_stamp();
  grid.clear();
  EXPECT_NE(grid.occupancy_stamp(), s2);
  EXPECT_FALSE(grid.occupied_bounds(x0, y0, x1, y1));
}

}  // namespace
}  // namespace ddpnav

namespace ddpnav {
namespace {

// Beam ends found by turning the beams' precomputed directions by the laser's yaw must be the
// cells the direct cos and sin give: random poses and cylinders, and beams that end exactly on
// cell edges (yaw 0 and pi/2, ranges whole multiples of the cell, the laser on a cell corner),
// where the guard hands the beam to the direct computation.
TEST(OccupancyGrid, TurnedBeamsGiveTheCellsOfTheDirectCosAndSin) {
  OccupancyGridConfig c = small_grid();
  c.max_ray_range = 6.0;
  OccupancyGrid turned(c), direct(c);
  direct.set_turned_beams(false);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-4.5, 4.5), yaw(-3.14, 3.14);
  std::vector<Circle> cylinders;
  for (int i = 0; i < 60; ++i) cylinders.push_back({{u(rng), u(rng)}, 0.075});
  for (int k = 0; k < 60; ++k) {
    const bool on_edges = k % 3 == 2;
    const Pose2 base = on_edges ? Pose2{0.0, 0.0, (k % 2) * std::numbers::pi / 2} : Pose2{u(rng), u(rng), yaw(rng) + (k % 4 == 1 ? 12.0 : 0.0)};
    LaserScan s = scan_of_cylinders(base, cylinders);
    if (on_edges) {
      s.mount = {};
      s.angle_min = -std::numbers::pi;
      s.angle_increment = std::numbers::pi / 2;
      s.ranges.assign(5, 0.0f);
      for (std::size_t i = 0; i < s.ranges.size(); ++i) s.ranges[i] = static_cast<float>(0.1 * static_cast<double>(i + k % 7 + 1));
    }
    turned.integrate_scan(s, base);
    direct.integrate_scan(s, base);
    for (int y = 0; y < turned.height_cells(); ++y)
      for (int x = 0; x < turned.width_cells(); ++x) ASSERT_EQ(turned.log_odds(x, y), direct.log_odds(x, y)) << "scan " << k << " cell " << x << " " << y;
    std::vector<std::int32_t> a = turned.changed_cells(), b = direct.changed_cells();
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    ASSERT_EQ(a, b) << "scan " << k;
  }
  int seen = 0;
  for (int y = 0; y < turned.height_cells(); ++y)
    for (int x = 0; x < turned.width_cells(); ++x) seen += turned.log_odds(x, y) != 0.0f;
  EXPECT_GT(seen, 500);
}

}  // namespace
}  // namespace ddpnav
