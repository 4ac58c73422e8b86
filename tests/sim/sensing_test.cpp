// Laser ray casts and body collisions against analytic answers, and the grid index against brute force.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "sim/cylinder_index.hpp"
#include "sim/fast_math.hpp"
#include "sim/lidar.hpp"
#include "sim/world.hpp"
#include "test_util.hpp"
#include "../barn_data.hpp"
#include "../shipped_config.hpp"

namespace ddpnav {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const RectangleFootprint kBody{0.458, 0.416};

/// Brute-force reference: the nearest root over every cylinder.
double brute_raycast(const std::vector<Circle>& cyl, Vec2 o, Vec2 d, double max_range) {
  double best = kInf;
  for (const Circle& c : cyl) {
    const Vec2 f = o - c.center;
    const double b = f.dot(d), cc = f.squared_norm() - c.radius * c.radius;
    if (cc <= 0.0) return 0.0;
    const double disc = c.radius * c.radius - (f - d * b).squared_norm();
    if (disc < 0.0 || b >= 0.0) continue;
    best = std::min(best, -b - std::sqrt(disc));
  }
  return best <= max_range ? best : kInf;
}

TEST(Raycast, SingleCylinderAnalytic) {
  const CylinderIndex index({{{5.0, 0.0}, 0.5}});
  EXPECT_NEAR(index.raycast({0, 0}, {1, 0}, 30), 4.5, 1e-12);
  EXPECT_EQ(index.raycast({0, 0}, {-1, 0}, 30), kInf);        // pointing away
  EXPECT_EQ(index.raycast({0, 0}, {0, 1}, 30), kInf);         // sideways
  EXPECT_EQ(index.raycast({0, 0}, {1, 0}, 4.0), kInf);        // beyond max range
  EXPECT_EQ(index.raycast({5.1, 0.1}, {1, 0}, 30), 0.0);      // origin inside
  // Off-axis: ray at angle a hits where |o + t u - c| = r.
  const double a = 0.08;
  const Vec2 u{std::cos(a), std::sin(a)};
  const double b = 5.0 * u.x, perp = 5.0 * u.y;
  EXPECT_NEAR(index.raycast({0, 0}, u, 30), b - std::sqrt(0.25 - perp * perp), 1e-12);
}

TEST(Raycast, TangentAndNearTangent) {
  const double r = 0.075;
  const CylinderIndex touching({{{5.0, r}, r}});
  EXPECT_NEAR(touching.raycast({0, 0}, {1, 0}, 30), 5.0, 1e-9);  // tangent counts as a hit
  const CylinderIndex missing({{{5.0, r * (1 + 1e-6)}, r}});
  EXPECT_EQ(missing.raycast({0, 0}, {1, 0}, 30), kInf);
  const CylinderIndex grazing({{{5.0, r * (1 - 1e-6)}, r}});
  EXPECT_NEAR(grazing.raycast({0, 0}, {1, 0}, 30), 5.0 - r * std::sqrt(1 - (1 - 1e-6) * (1 - 1e-6)), 1e-9);
}

TEST(Raycast, NearestOfSeveralAndRaysFromOutsideTheGrid) {
  const CylinderIndex index({{{3.0, 0.0}, 0.1}, {{2.0, 0.0}, 0.1}, {{2.5, 0.05}, 0.2}});
  EXPECT_NEAR(index.raycast({0, 0}, {1, 0}, 30), 1.9, 1e-12);
  EXPECT_NEAR(index.raycast({-100, 0}, {1, 0}, 300), 101.9, 1e-9);
  EXPECT_EQ(index.raycast({-100, 5}, {1, 0}, 300), kInf);
  const CylinderIndex empty({});
  EXPECT_EQ(empty.raycast({0, 0}, {1, 0}, 30), kInf);
}

TEST(Raycast, GridMatchesBruteForceInBarnWorlds) {
  DDPNAV_REQUIRE_BARN();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> ux(-4.6, 0.1), uy(-0.5, 14.0), ua(-3.2, 3.2);
  for (const char* name : {"barn:0", "barn:150", "barn:299", "gen:5"}) {
    const World w = load_world(name, test::barn_dir());
    const CylinderIndex index(w.cylinders);
    // A lattice cylinder fills its own cell and touches its four edge neighbours.
    EXPECT_LE(index.entries(), 5 * w.cylinders.size());
    for (int k = 0; k < 20000; ++k) {
      const Vec2 o{ux(rng), uy(rng)};
      const double a = ua(rng);
      const Vec2 d{std::cos(a), std::sin(a)};
      const double expected = brute_raycast(w.cylinders, o, d, 30.0);
      const double got = index.raycast(o, d, 30.0);
      if (std::isinf(expected)) EXPECT_EQ(got, kInf) << name << " o=(" << o.x << "," << o.y << ") a=" << a;
      else EXPECT_NEAR(got, expected, 1e-9) << name << " o=(" << o.x << "," << o.y << ") a=" << a;
    }
  }
}

TEST(Raycast, FanSweepEqualsTheMarchBitForBit) {
  DDPNAV_REQUIRE_BARN();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> ux(-4.6, 0.1), uy(-1.0, 14.0), ua(-3.2, 3.2);
  for (const char* name : {"barn:0", "barn:150", "barn:299", "gen:11"}) {
    const World w = load_world(name, test::barn_dir());
    const CylinderIndex index(w.cylinders);
    for (int beams : {720, 9, 361}) {
      // 720 x 270 degrees (the UST-10), a sparse fan, and a full circle whose ends coincide.
      const double span = beams == 361 ? 2 * std::numbers::pi : 4.71238;
      const double inc = span / (beams - 1);
      std::vector<double> dx(beams), dy(beams), out(beams);
      for (int k = 0; k < 300; ++k) {
        const Vec2 o{ux(rng), uy(rng)};
        const double first = ua(rng);
        for (int i = 0; i < beams; ++i) {
          dx[static_cast<std::size_t>(i)] = std::cos(first + inc * i);
          dy[static_cast<std::size_t>(i)] = std::sin(first + inc * i);
        }
        const double range = k % 3 == 0 ? 2.0 : 30.0;  // short range leaves most beams empty
        index.raycast_fan(o, first, inc, dx, dy, range, out);
        for (int i = 0; i < beams; ++i) {
          const std::size_t u = static_cast<std::size_t>(i);
          ASSERT_EQ(out[u], index.raycast(o, {dx[u], dy[u]}, range))
              << name << " o=(" << o.x << "," << o.y << ") beam " << i << " of " << beams;
        }
      }
    }
  }
  // A far origin (the grid is only partly in reach) takes the cell path.
  const World w = load_world("barn:0", test::barn_dir());
  const CylinderIndex index(w.cylinders);
  std::vector<double> dx(180), dy(180), out(180);
  for (int i = 0; i < 180; ++i) dx[static_cast<std::size_t>(i)] = std::cos(-1.6 + 0.01 * i), dy[static_cast<std::size_t>(i)] = std::sin(-1.6 + 0.01 * i);
  index.raycast_fan({-2.0, 14.0}, -1.6, 0.01, dx, dy, 6.0, out);
  int hits = 0;
  for (std::size_t i = 0; i < 180; ++i) {
    EXPECT_EQ(out[i], index.raycast({-2.0, 14.0}, {dx[i], dy[i]}, 6.0)) << i;
    hits += std::isfinite(out[i]);
  }
  EXPECT_GT(hits, 10);
  EXPECT_THROW(index.raycast_fan({0, 0}, 0.0, 0.0, dx, dy, 6.0, out), std::invalid_argument);
}

TEST(FastMath, Atan2ErrorBound) {
  double worst = 0.0;
  for (int i = 0; i <= 200000; ++i) {
    const double a = -std::numbers::pi + 2 * std::numbers::pi * i / 200000.0;
    for (double scale : {1e-3, 1.0, 50.0}) {
      const double y = scale * std::sin(a), x = scale * std::cos(a);
      double e = std::abs(fast_atan2(y, x) - std::atan2(y, x));
      worst = std::max(worst, std::min(e, 2 * std::numbers::pi - e));
    }
  }
  EXPECT_LT(worst, 2e-6);
  EXPECT_EQ(fast_atan2(0.0, 0.0), 0.0);
}

TEST(Raycast, AxisAlignedRaysAlongLatticeEdges) {
  DDPNAV_REQUIRE_BARN();
  // Rays running exactly along cell edges and cylinder tangents of the BARN lattice.
  const World w = load_world("barn:1", test::barn_dir());
  const CylinderIndex index(w.cylinders);
  for (double x = -4.5; x <= 0.0; x += 0.075)
    for (const Vec2 d : {Vec2{0, 1}, Vec2{0, -1}}) {
      const Vec2 o{x, 2.0};
      const double expected = brute_raycast(w.cylinders, o, d, 30.0);
      const double got = index.raycast(o, d, 30.0);
      if (std::isinf(expected)) EXPECT_EQ(got, kInf) << x;
      else EXPECT_NEAR(got, expected, 1e-9) << x;
    }
}

LidarConfig three_beam_config() {
  LidarConfig c = test::shipped_lidar();
  c.beams = 3;
  c.angle_min = -1.0;
  c.angle_max = 1.0;
  c.range_noise_stddev = 0.0;
  return c;
}

TEST(Lidar, StraightAheadIsDMinusRMinusMount) {
  const double d = 4.0, r = 0.3;
  const CylinderIndex index({{{d, 0.0}, r}});
  const Lidar lidar(three_beam_config());
  LaserScan scan;
  lidar.prepare(scan);
  lidar.scan(index, {0, 0, 0}, 1.25, nullptr, scan);
  ASSERT_EQ(scan.ranges.size(), 3u);
  EXPECT_NEAR(scan.ranges[1], d - r - 0.055, 1e-6);
  EXPECT_EQ(scan.ranges[0], std::numeric_limits<float>::infinity());
  EXPECT_EQ(scan.stamp, 1.25);
  EXPECT_DOUBLE_EQ(scan.mount.x, 0.055);
  EXPECT_DOUBLE_EQ(scan.angle_increment, 1.0);
  // Rotated robot: the cylinder at (0, d) seen by a robot facing +y.
  const CylinderIndex above({{{0.0, d}, r}});
  lidar.scan(above, {0, 0, std::numbers::pi / 2}, 0, nullptr, scan);
  EXPECT_NEAR(scan.ranges[1], d - r - 0.055, 1e-6);
}

TEST(Lidar, ShippedGeometryEveryBeamMatchesTheClosedForm) {
  LidarConfig c = test::shipped_lidar();
  c.range_noise_stddev = 0.0;
  const Lidar lidar(c);
  EXPECT_NEAR(lidar.angle_increment(), 4.71238 / 719, 1e-9);
  const Circle cyl{{1.0, 2.0}, 0.5};
  const CylinderIndex index({cyl});
  LaserScan scan;
  lidar.prepare(scan);
  const Pose2 base{0.3, -0.2, 0.7};
  lidar.scan(index, base, 0, nullptr, scan);
  ASSERT_EQ(scan.ranges.size(), 720u);
  const Vec2 L = base.transform({0.055, 0});
  int hits = 0;
  for (std::size_t i = 0; i < 720; ++i) {
    const double a = base.yaw + scan.angle(i);
    const Vec2 u{std::cos(a), std::sin(a)};
    const Vec2 rel = cyl.center - L;
    const double along = rel.dot(u), perp2 = rel.squared_norm() - along * along;
    if (along > 0 && perp2 <= cyl.radius * cyl.radius) {
      ++hits;
      EXPECT_NEAR(scan.ranges[i], along - std::sqrt(cyl.radius * cyl.radius - perp2), 1e-5) << i;
    } else {
      EXPECT_EQ(scan.ranges[i], std::numeric_limits<float>::infinity()) << i;
    }
  }
  EXPECT_GT(hits, 20);
}

TEST(Lidar, TooCloseReadsMinusInfinity) {
  const CylinderIndex index({{{0.055 + 0.05 + 0.2, 0.0}, 0.2}});  // surface 0.05 m from the laser
  const Lidar lidar(three_beam_config());
  LaserScan scan;
  lidar.scan(index, {0, 0, 0}, 0, nullptr, scan);
  EXPECT_EQ(scan.ranges[1], -std::numeric_limits<float>::infinity());
}

TEST(Lidar, NoiseStatisticsWithASeed) {
  LidarConfig c = test::shipped_lidar();
  c.range_noise_stddev = 0.01;
  const Lidar lidar(c);
  LidarConfig exact_c = c;
  exact_c.range_noise_stddev = 0.0;
  const Lidar exact(exact_c);
  const CylinderIndex index({{{8.0, 0.0}, 3.0}});
  LaserScan noisy, truth;
  RandomStream rng(42, 2);
  double sum = 0, sum2 = 0;
  int n = 0;
  exact.scan(index, {0, 0, 0}, 0, nullptr, truth);
  for (int k = 0; k < 100; ++k) {
    lidar.scan(index, {0, 0, 0}, 0, &rng, noisy);
    for (std::size_t i = 0; i < 720; ++i) {
      if (!std::isfinite(truth.ranges[i])) {
        EXPECT_EQ(noisy.ranges[i], truth.ranges[i]);
        continue;
      }
      const double e = double(noisy.ranges[i]) - double(truth.ranges[i]);
      sum += e;
      sum2 += e * e;
      ++n;
    }
  }
  ASSERT_GT(n, 10000);
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_LT(std::abs(mean), 4 * 0.01 / std::sqrt(double(n)));
  EXPECT_NEAR(sd, 0.01, 0.0005);
  // The same seed gives the same scan.
  RandomStream a(9, 2), b(9, 2);
  LaserScan sa, sb;
  lidar.scan(index, {0, 0, 0}, 0, &a, sa);
  lidar.scan(index, {0, 0, 0}, 0, &b, sb);
  EXPECT_EQ(sa.ranges, sb.ranges);
}

// ---- collisions ----

TEST(Collision, TouchingFaces) {
  const double r = 0.075;
  const auto hit = [&](Vec2 c, double yaw = 0.0) { return CylinderIndex({{c, r}}).intersects_rectangle({0, 0, yaw}, kBody); };
  EXPECT_TRUE(hit({0.229 + r, 0.0}));             // front face, touching
  EXPECT_FALSE(hit({0.229 + r + 1e-9, 0.0}));
  EXPECT_TRUE(hit({-0.229 - r + 1e-9, 0.0}));     // back face
  EXPECT_TRUE(hit({0.1, 0.208 + r - 1e-9}));      // side face, grazing
  EXPECT_FALSE(hit({0.1, 0.208 + r + 1e-9}));
  EXPECT_TRUE(hit({0.0, 0.0}));                   // centre inside the body
}

TEST(Collision, CornerContactsAreRound) {
  const double r = 0.075;
  const Vec2 corner{0.229, 0.208};
  const auto hit = [&](Vec2 c) { return CylinderIndex({{c, r}}).intersects_rectangle({0, 0, 0}, kBody); };
  const double s = r / std::sqrt(2.0);
  EXPECT_TRUE(hit(corner + Vec2{s, s} * (1 - 1e-9)));
  EXPECT_FALSE(hit(corner + Vec2{s, s} * (1 + 1e-9)));
  // Inside the axis-aligned bounds on both axes, yet clear of the corner: no contact.
  EXPECT_FALSE(hit(corner + Vec2{0.06, 0.06}));
}

TEST(Collision, Rotation) {
  const double r = 0.075;
  const auto hit = [&](Vec2 c, double yaw) { return CylinderIndex({{c, r}}).intersects_rectangle({1.0, 2.0, yaw}, kBody); };
  const double q = std::numbers::pi / 2;
  EXPECT_TRUE(hit({1.0, 2.0 + 0.229 + r - 1e-9}, q));   // the long side now points along +y
  EXPECT_FALSE(hit({1.0, 2.0 + 0.229 + r + 1e-9}, q));
  EXPECT_FALSE(hit({1.0 + 0.208 + r + 1e-9, 2.0}, q));
  EXPECT_TRUE(hit({1.0 + 0.208 + r - 1e-9, 2.0}, q));
  // 45 degrees: the front-left corner sits at distance |(0.229, 0.208)| in direction 45 deg + atan2.
  const double yaw = std::numbers::pi / 4, reach = std::hypot(0.229, 0.208), dir = yaw + std::atan2(0.208, 0.229);
  const Vec2 u{std::cos(dir), std::sin(dir)};
  EXPECT_TRUE(hit(Vec2{1.0, 2.0} + u * (reach + r - 1e-9), yaw));
  EXPECT_FALSE(hit(Vec2{1.0, 2.0} + u * (reach + r + 1e-9), yaw));
  // Straight ahead at 45 degrees, the face is nearer than the corner.
  const Vec2 ahead{std::cos(yaw), std::sin(yaw)};
  EXPECT_TRUE(hit(Vec2{1.0, 2.0} + ahead * (0.229 + r - 1e-9), yaw));
  EXPECT_FALSE(hit(Vec2{1.0, 2.0} + ahead * (0.229 + r + 1e-9), yaw));
}

TEST(Collision, GridMatchesBruteForceInBarnWorlds) {
  DDPNAV_REQUIRE_BARN();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ux(-4.6, 0.1), uy(-0.2, 10.0), ua(-3.2, 3.2);
  for (const char* name : {"barn:0", "barn:299"}) {
    const World w = load_world(name, test::barn_dir());
    const CylinderIndex index(w.cylinders);
    int hits = 0;
    for (int k = 0; k < 50000; ++k) {
      const Pose2 p{ux(rng), uy(rng), ua(rng)};
      bool expected = false;
      for (const Circle& c : w.cylinders) expected = expected || rectangle_intersects_circle(p, kBody, c);
      int which = -1;
      const bool got = index.intersects_rectangle(p, kBody, &which);
      ASSERT_EQ(got, expected) << name << " pose " << p.x << " " << p.y << " " << p.yaw;
      if (got) {
        ++hits;
        EXPECT_TRUE(rectangle_intersects_circle(p, kBody, w.cylinders[static_cast<std::size_t>(which)]));
      }
    }
    EXPECT_GT(hits, 1000);
  }
}

TEST(Collision, ClearanceIsSignedDistance) {
  const CylinderIndex index({{{1.0, 0.0}, 0.1}});
  EXPECT_NEAR(index.clearance({0, 0, 0}, kBody, 2.0), 1.0 - 0.1 - 0.229, 1e-12);
  EXPECT_EQ(index.clearance({0, 0, 0}, kBody, 0.5), kInf);
  EXPECT_NEAR(index.clearance({0.9, 0, 0}, kBody, 2.0), -0.229 - 0.1 + 0.1, 1e-12);
}

}  // namespace
}  // namespace ddpnav
