#include "perception/distance_field.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>

namespace ddpnav {
namespace {

// The field these tests were written against (DistanceFieldConfig has no defaults): 0.05 m cells,
// +-6 m, clearances capped at 3 m.
DistanceFieldConfig test_config() { return {0.05, 6.0, 3.0, 4096}; }

double brute_force(const std::vector<Vec2>& pts, Vec2 q, double cap) {
  double best = cap;
  for (const Vec2& p : pts) best = std::min(best, distance(p, q));
  return best;
}

TEST(DistanceField, SinglePointIsExactEverywhere) {
  DistanceField field(test_config());  // 0.05 m, +-6 m, cap 3 m
  const Vec2 obstacle{0.337, -1.211};
  field.build({obstacle}, {0.1, 0.2});
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-5.5, 5.5);
  for (int i = 0; i < 2000; ++i) {
    const Vec2 q{0.1 + u(rng), 0.2 + u(rng)};
    EXPECT_NEAR(field.clearance(q), std::min(distance(q, obstacle), 3.0), 1e-12);
  }
  Vec2 n;
  ASSERT_TRUE(field.nearest_obstacle({0.5, -1.0}, n));
  EXPECT_EQ(n, obstacle);
  EXPECT_FALSE(field.nearest_obstacle({5.0, 5.0}, n));  // farther than the 3 m cap
}

TEST(DistanceField, MatchesBruteForceOverRandomPoints) {
  DistanceField field(test_config());
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  const Vec2 center{3.0, -2.0};
  std::vector<Vec2> pts;
  for (int i = 0; i < 300; ++i) pts.push_back({center.x + u(rng), center.y + u(rng)});
  field.build(pts, center);
  const double diag = 0.05 * std::sqrt(2.0);
  EXPECT_DOUBLE_EQ(field.max_overestimate(), diag);
  std::vector<double> errors;
  for (int i = 0; i < 20000; ++i) {
    const Vec2 q{center.x + u(rng), center.y + u(rng)};
    const double truth = brute_force(pts, q, 3.0);
    const double got = field.clearance(q);
    // A real point's distance: never below the truth, and at most a cell diagonal above it.
    EXPECT_GE(got, truth - 1e-12);
    EXPECT_LE(got, truth + diag);
    errors.push_back(got - truth);
  }
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2];
  const double p99 = errors[errors.size() * 99 / 100];
  std::printf("random points: error median %.5f p99 %.5f max %.5f m (cell diagonal %.4f)\n", median, p99,
              errors.back(), diag);
  EXPECT_LT(median, 1e-9) << "most queries get their true nearest point";
  EXPECT_LT(p99, 0.5 * diag);
}

TEST(DistanceField, WallOfScanPointsAndCap) {
  DistanceField field(test_config());
  std::vector<Vec2> wall;
  for (int i = -100; i <= 100; ++i) wall.push_back({1.0, 0.01 * i});
  field.build(wall, {0.0, 0.0});
  // The cell's feature is the point nearest its centre (0.025, 0.025): (1.0, 0.02) or (1.0, 0.03).
  EXPECT_NEAR(field.clearance({0.0, 0.0}), 1.0, 5e-4);
  EXPECT_NEAR(field.clearance({0.5, 0.333}), 0.5, 0.01);
  EXPECT_NEAR(field.clearance({-3.0, 0.0}), 3.0, 1e-12);   // 4 m away: capped
  EXPECT_NEAR(field.clearance({40.0, 0.0}), 3.0, 1e-12);   // outside the field: capped
}

TEST(DistanceField, PointsJustOutsideTheFieldStillCount) {
  DistanceField field(test_config());
  const Vec2 outside{7.0, 0.0};  // 1 m beyond the +6 m edge
  field.build({outside}, {0.0, 0.0});
  EXPECT_NEAR(field.clearance({5.5, 0.0}), 1.5, 1e-12);
  field.build({{20.0, 0.0}}, {0.0, 0.0});  // beyond the cap: ignored
  EXPECT_TRUE(field.empty());
  EXPECT_NEAR(field.clearance({5.5, 0.0}), 3.0, 1e-12);
}

TEST(DistanceField, EmptyAndNonFiniteInput) {
  DistanceField field(test_config());
  field.build({}, {0.0, 0.0});
  EXPECT_TRUE(field.empty());
  EXPECT_DOUBLE_EQ(field.clearance({0.0, 0.0}), 3.0);
  field.build({{std::nan(""), 0.0}, {1.0, 1.0}}, {0.0, 0.0});
  EXPECT_NEAR(field.clearance({0.0, 1.0}), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(field.clearance({std::nan(""), 1.0}), 3.0);
  EXPECT_DOUBLE_EQ(field.clearance({1e300, -1e300}), 3.0);
  EXPECT_DOUBLE_EQ(field.clearance_refined({std::nan(""), 1.0}), 3.0);
  Vec2 n;
  EXPECT_FALSE(field.nearest_obstacle({std::nan(""), 0.0}, n));
}

TEST(DistanceField, RebuildFollowsTheRobot) {
  DistanceField field(test_config());
  field.build({{0.0, 0.0}}, {0.0, 0.0});
  field.build({{10.0, 10.0}}, {10.0, 9.0});
  EXPECT_NEAR(field.clearance({10.0, 9.0}), 1.0, 1e-12);
  EXPECT_NEAR(field.clearance({0.0, 0.0}), 3.0, 1e-12);  // the old point is gone
}

TEST(DistanceField, FromConfigAndBadConfig) {
  const auto c = DistanceFieldConfig::from_config(
      ConfigNode::load_string("resolution: 0.1\nhalf_extent: 4\nmax_distance: 2\n", "navigation.yaml"));
  EXPECT_EQ(c.point_capacity, 4096);  // optional: the declared fallback
  DistanceField f(c);
  EXPECT_EQ(f.cells_per_side(), 80);
  EXPECT_THROW(DistanceFieldConfig::from_config(
                   ConfigNode::load_string("resolution: 0\nhalf_extent: 4\nmax_distance: 2\n", "navigation.yaml")),
               ConfigError);
  DistanceFieldConfig bad;
  bad.resolution = -1.0;
  EXPECT_THROW(DistanceField{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace ddpnav

namespace ddpnav {
namespace {

// Scan-like input: points on the surfaces of 0.075 m cylinders, the BARN obstacle, seen from the
// origin. Near obstacles (clearance < 1 m, where collision checks decide) the error must be tiny.
TEST(DistanceField, CylinderSurfacesNearObstaclesAreAccurate) {
  std::vector<Vec2> pts;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  for (int c = 0; c < 40; ++c) {
    const Vec2 centre{u(rng), u(rng)};
    if (centre.norm() < 0.8) continue;
    const double bearing = std::atan2(centre.y, centre.x);
    for (int k = -8; k <= 8; ++k) {  // the visible half, every ~11 degrees
      const double a = bearing + std::numbers::pi + k * (std::numbers::pi / 16.0) * 0.99;
      pts.push_back({centre.x + 0.075 * std::cos(a), centre.y + 0.075 * std::sin(a)});
    }
  }
  DistanceField field(test_config());
  field.build(pts, {0.0, 0.0});
  std::vector<double> near_errors, refined_errors;
  for (int i = 0; i < 20000; ++i) {
    const Vec2 q{u(rng), u(rng)};
    const double truth = brute_force(pts, q, 3.0);
    const double got = field.clearance(q);
    const double refined = field.clearance_refined(q);
    EXPECT_GE(got, truth - 1e-12);
    EXPECT_GE(refined, truth - 1e-12);
    EXPECT_LE(refined, got + 1e-12);
    if (truth < 1.0) {
      near_errors.push_back(got - truth);
      refined_errors.push_back(refined - truth);
    }
  }
  std::sort(near_errors.begin(), near_errors.end());
  std::sort(refined_errors.begin(), refined_errors.end());
  const double p99 = near_errors[near_errors.size() * 99 / 100];
  const double p99r = refined_errors[refined_errors.size() * 99 / 100];
  std::printf("cylinder points, clearance < 1 m: error p99 %.5f max %.5f m; refined p99 %.5f max %.5f m\n", p99,
              near_errors.back(), p99r, refined_errors.back());
  EXPECT_LT(p99, 0.02);
  EXPECT_LT(near_errors.back(), 0.05 * std::sqrt(2.0));
  EXPECT_LT(p99r, 0.005);
}

}  // namespace
}  // namespace ddpnav

namespace ddpnav {
namespace {

// The propagation skips tiles farther than max_distance from every point; within the cap that
// must change nothing: the same clearance as a field whose cap reaches everywhere.
TEST(DistanceField, SkippingFarTilesLosesNothingWithinTheCap) {
  std::vector<Vec2> pts;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int c = 0; c < 25; ++c) {  // a cluster of cylinders on one side of the window, a wall far off
    const Vec2 centre{2.0 + u(rng), u(rng)};
    for (int k = 0; k < 12; ++k) {
      const double a = k * std::numbers::pi / 6.0;
      pts.push_back({centre.x + 0.075 * std::cos(a), centre.y + 0.075 * std::sin(a)});
    }
  }
  for (int i = 0; i < 80; ++i) pts.push_back({-4.0, -2.0 + 0.05 * i});
  for (const double cap : {0.3, 1.0, 2.0}) {
    DistanceFieldConfig near_config = test_config();
    near_config.half_extent = 4.7;
    near_config.max_distance = cap;
    DistanceFieldConfig everywhere = near_config;
    everywhere.max_distance = 30.0;
    DistanceField capped(near_config), full(everywhere);
    capped.build(pts, {0.0, 0.0});
    full.build(pts, {0.0, 0.0});
    const Vec2 o = capped.origin();
    int within = 0;
    for (int iy = 0; iy < capped.cells_per_side(); ++iy) {
      for (int ix = 0; ix < capped.cells_per_side(); ++ix) {
        for (const Vec2 offset : {Vec2{0.5, 0.5}, Vec2{0.1, 0.9}}) {
          const Vec2 q{o.x + (ix + offset.x) * 0.05, o.y + (iy + offset.y) * 0.05};
          const double want = std::min(full.clearance(q), cap);
          ASSERT_EQ(capped.clearance(q), want) << "cap " << cap << " at " << q.x << " " << q.y;
          ASSERT_EQ(capped.clearance_refined(q), std::min(full.clearance_refined(q), cap));
          within += want < cap;
        }
      }
    }
    EXPECT_GT(within, 1000) << "cap " << cap;
  }
}

}  // namespace
}  // namespace ddpnav

namespace ddpnav {
namespace {

// build() resets only the tiles the previous build could have written; a field rebuilt over a
// sequence of moving, changing scenes (empty ones, points far outside, a cap that leaves most
// tiles idle) must answer exactly as a field built once from nothing.
TEST(DistanceField, ReusedFieldAnswersExactlyAsAFreshOne) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const double cap : {0.4, 3.0}) {
    DistanceFieldConfig config = test_config();
    config.half_extent = 3.1;
    config.max_distance = cap;
    DistanceField reused(config);
    Vec2 centre{0.0, 0.0};
    int compared = 0, within = 0;
    for (int cycle = 0; cycle < 40; ++cycle) {
      centre = centre + Vec2{unit(rng) - 0.5, unit(rng) - 0.5} * (cycle % 7 == 0 ? 8.0 : 0.3);
      std::vector<Vec2> pts;
      const int clusters = cycle % 5 == 4 ? 0 : static_cast<int>(unit(rng) * 12.0);
      for (int c = 0; c < clusters; ++c) {
        const Vec2 o = centre + Vec2{unit(rng) - 0.5, unit(rng) - 0.5} * 9.0;  // some beyond the field
        for (int k = 0; k < 10; ++k) pts.push_back(o + Vec2{std::cos(0.3 * k), std::sin(0.3 * k)} * 0.12);
      }
      reused.build(pts, centre);
      DistanceField fresh(config);
      fresh.build(pts, centre);
      ASSERT_EQ(reused.origin().x, fresh.origin().x);
      ASSERT_EQ(reused.origin().y, fresh.origin().y);
      const Vec2 o = fresh.origin();
      const int n = fresh.cells_per_side();
      for (int iy = 0; iy < n; ++iy) {
        for (int ix = 0; ix < n; ++ix) {
          const Vec2 q{o.x + (ix + 0.3) * 0.05, o.y + (iy + 0.6) * 0.05};
          ASSERT_EQ(reused.clearance(q), fresh.clearance(q)) << "cycle " << cycle << " cell " << ix << " " << iy;
          ASSERT_EQ(reused.clearance(static_cast<float>(q.x), static_cast<float>(q.y)), fresh.clearance(static_cast<float>(q.x), static_cast<float>(q.y)));
          ASSERT_EQ(reused.clearance_refined(q), fresh.clearance_refined(q));
          Vec2 a{0.0, 0.0}, b{0.0, 0.0};
          ASSERT_EQ(reused.nearest_obstacle(q, a), fresh.nearest_obstacle(q, b));
          ASSERT_EQ(a.x, b.x);
          ASSERT_EQ(a.y, b.y);
          ++compared;
          within += fresh.clearance(q) < cap;
        }
      }
    }
    EXPECT_GT(compared, 40 * 100 * 100);
    EXPECT_GT(within, 10000) << "cap " << cap;  // the scenes are not empty
  }
}

}  // namespace
}  // namespace ddpnav

namespace ddpnav {
namespace {

// Obstacle points as the navigator sees them in BARN: cylinder faces (a dozen returns each) and a
// few strays, around `centre`.
std::vector<Vec2> scanned_cylinders(std::mt19937& rng, Vec2 centre, double spread) {
  std::uniform_real_distribution<double> u(-spread, spread), face(-1.2, 1.2);
  std::vector<Vec2> pts;
  for (int c = 0; c < 30; ++c) {
    const Vec2 m{centre.x + u(rng), centre.y + u(rng)};
    const double bearing = std::atan2(centre.y - m.y, centre.x - m.x);
    for (int k = 0; k < 12; ++k) {
      const double a = bearing + face(rng);
      pts.push_back({m.x + 0.075 * std::cos(a), m.y + 0.075 * std::sin(a)});
    }
  }
  for (int k = 0; k < 20; ++k) pts.push_back({centre.x + u(rng), centre.y + u(rng)});
  return pts;
}

// A two-layer field (near 0.05 m cells, far 0.1 m) must answer every lookup exactly as the
// one-layer field of the layer that holds the query point: the near one where its grid holds it,
// the far one elsewhere (both built from the same points, around the same centre).
TEST(DistanceField, TwoLayersAnswerExactlyAsTheirOneLayerFields) {
  DistanceFieldConfig two{0.05, 4.7, 3.0, 4096, 2.0, 0.1};
  DistanceField field(two);
  DistanceField near({0.05, 2.0, 3.0, 4096}), far({0.1, 4.7, 3.0, 4096});
  ASSERT_NE(field.far_layer(), nullptr);
  EXPECT_EQ(field.cells_per_side(), 80);
  EXPECT_EQ(field.far_layer()->cells_per_side(), 94);
  EXPECT_DOUBLE_EQ(field.covered_half_extent(), 4.7);
  EXPECT_DOUBLE_EQ(field.max_overestimate(), 0.1 * std::sqrt(2.0));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-5.5, 5.5), c(-50.0, 50.0);
  std::vector<float> xs(203), ys(203), lanes(203), one(203);  // 25 blocks of 8 and a tail of 3
  int near_hits = 0, far_hits = 0;
  for (int scene = 0; scene < 12; ++scene) {
    const Vec2 centre{c(rng), c(rng)};
    const std::vector<Vec2> pts = scene == 3 ? std::vector<Vec2>{} : scanned_cylinders(rng, centre, scene % 2 ? 2.5 : 5.0);
    field.build(pts, centre);
    near.build(pts, centre);
    far.build(pts, centre);
    EXPECT_EQ(field.empty(), pts.empty());
    EXPECT_EQ(field.points().size(), far.points().size());
    for (int i = 0; i < 4000; ++i) {
      const Vec2 q{centre.x + u(rng), centre.y + u(rng)};
      const DistanceField& ref = near.holds(q) ? near : far;
      (near.holds(q) ? near_hits : far_hits) += 1;
      ASSERT_EQ(field.clearance(q), ref.clearance(q)) << scene << " " << i;
      ASSERT_EQ(field.clearance_refined(q), ref.clearance_refined(q)) << scene << " " << i;
      Vec2 a, b;
      const bool found = field.nearest_obstacle(q, a);
      ASSERT_EQ(found, ref.nearest_obstacle(q, b));
      if (found) ASSERT_EQ(a, b);
      // The float lookup decides between the layers in float (TwoLayersFloatLookups... below
      // checks which); here: it answers as one of them.
      const float fx = static_cast<float>(q.x), fy = static_cast<float>(q.y), got = field.clearance(fx, fy);
      ASSERT_TRUE(got == near.clearance(fx, fy) || got == far.clearance(fx, fy)) << scene << " " << i;
      if (near.holds(q) && far.clearance(fx, fy) != near.clearance(fx, fy)) ASSERT_EQ(got, near.clearance(fx, fy));
    }
    // The 8-lane lookups against the scalar ones, blocks straddling the near grid's border.
    for (std::size_t i = 0; i < xs.size(); ++i) {
      xs[i] = static_cast<float>(centre.x + u(rng) * (i % 3 == 0 ? 0.3 : 1.0));
      ys[i] = static_cast<float>(centre.y + u(rng));
    }
    field.clearances(xs.data(), ys.data(), static_cast<int>(xs.size()), lanes.data());
    field.clearances_scalar(xs.data(), ys.data(), static_cast<int>(xs.size()), one.data());
    for (std::size_t i = 0; i < xs.size(); ++i) ASSERT_NEAR(lanes[i], one[i], 1e-6f * (1.0f + one[i])) << scene << " " << i;
  }
  EXPECT_GT(near_hits, 5000);
  EXPECT_GT(far_hits, 20000);
}

// The float lookup's choice of layer, checked on its own: inside the near grid (in float) the near
// layer answers, elsewhere the far one.
TEST(DistanceField, TwoLayersFloatLookupsTakeTheLayerThatHoldsThePoint) {
  DistanceField field({0.05, 3.0, 3.0, 4096, 1.5, 0.1});
  DistanceField near({0.05, 1.5, 3.0, 4096}), far({0.1, 3.0, 3.0, 4096});
  std::mt19937 rng(8);
  const Vec2 centre{12.34, -7.89};
  const std::vector<Vec2> pts = scanned_cylinders(rng, centre, 3.5);
  field.build(pts, centre);
  near.build(pts, centre);
  far.build(pts, centre);
  std::uniform_real_distribution<float> u(-3.5f, 3.5f);
  const float ox = static_cast<float>(near.origin().x), oy = static_cast<float>(near.origin().y);
  const float side = static_cast<float>(near.cells_per_side()), inv = static_cast<float>(1.0 / 0.05);
  for (int i = 0; i < 20000; ++i) {
    const float x = static_cast<float>(centre.x) + u(rng), y = static_cast<float>(centre.y) + u(rng);
    const float fx = (x - ox) * inv, fy = (y - oy) * inv;
    const bool in_near = fx >= 0.0f && fy >= 0.0f && fx < side && fy < side;
    ASSERT_EQ(field.clearance(x, y), in_near ? near.clearance(x, y) : far.clearance(x, y)) << i;
  }
}

// Accuracy of the two layers near scanned cylinders (the test above, CylinderSurfaces..., for
// one layer): near the robot as a 0.05 m field, farther as a field of the far layer's cells (0.1 m,
// and the shipped 0.15 m: the overestimate grows with the cell, about linearly).
TEST(DistanceField, TwoLayersStayConservativeAndAccurateNearObstacles) {
  for (const auto& [far_resolution, far_bound] : {std::pair{0.1, 0.05}, std::pair{0.15, 0.08}}) {
    DistanceField field({0.05, 4.7, 3.0, 4096, 2.0, far_resolution});
    std::mt19937 rng(9);
    const std::vector<Vec2> pts = scanned_cylinders(rng, {0.0, 0.0}, 4.5);
    field.build(pts, {0.0, 0.0});
    std::uniform_real_distribution<double> u(-4.5, 4.5);
    std::vector<double> near_errors, far_errors;
    for (int i = 0; i < 40000; ++i) {
      const Vec2 q{u(rng), u(rng)};
      const double truth = brute_force(pts, q, 3.0), got = field.clearance(q);
      ASSERT_GE(got, truth - 1e-12);  // the distance to a real point
      ASSERT_LE(got, truth + field.max_overestimate() + 1e-12);
      if (truth < 1.0) (field.holds(q) ? near_errors : far_errors).push_back(got - truth);
    }
    std::sort(near_errors.begin(), near_errors.end());
    std::sort(far_errors.begin(), far_errors.end());
    const double p99_near = near_errors[near_errors.size() * 99 / 100], p99_far = far_errors[far_errors.size() * 99 / 100];
    std::printf("two layers (far %.2f m), clearance < 1 m: near p99 %.5f m (%zu), far p99 %.5f m (%zu)\n", far_resolution, p99_near,
                near_errors.size(), p99_far, far_errors.size());
    EXPECT_LT(p99_near, 0.02);
    EXPECT_LT(p99_far, far_bound);
  }
}

}  // namespace
}  // namespace ddpnav

namespace ddpnav {
namespace {

std::uint32_t float_bits(float v) {
  std::uint32_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

// The float lookups read each cell's feature from a per-cell table (infinities where a cell has
// none); they must give the bits the lookup through the cell's feature index gave, in one layer
// and two, scalar and in 8 lanes, inside and outside the grids and for values no cell holds. The
// field is rebuilt over moving scenes (some empty) so that cells lose their features too.
TEST(DistanceField, CellFeatureTableLookupsEqualTheIndexLookupsBitForBit) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> c(-40.0, 40.0), unit(0.0, 1.0);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const std::vector<float> odd{nan, inf, -inf, 1e30f, -1e30f, 0.0f, -0.0f};
  int compared = 0, capped = 0, near_obstacle = 0;
  for (const DistanceFieldConfig& config : {DistanceFieldConfig{0.05, 4.7, 3.0, 4096, 2.0, 0.1}, DistanceFieldConfig{0.05, 2.7, 3.0, 4096},
                                            DistanceFieldConfig{0.05, 3.1, 0.4, 4096}}) {
    DistanceField field(config);
    for (int scene = 0; scene < 16; ++scene) {
      const Vec2 centre{c(rng), c(rng)};
      const std::vector<Vec2> pts = scene % 5 == 2 ? std::vector<Vec2>{} : scanned_cylinders(rng, centre, scene % 2 ? 2.5 : 5.0);
      field.build(pts, centre);
      const int n = 1003;  // 125 blocks of 8 and a tail of 3
      std::vector<float> xs(n), ys(n), lanes(n), one(n);
      for (int i = 0; i < n; ++i) {
        const double spread = i % 4 == 0 ? 7.0 : 3.0;
        xs[static_cast<std::size_t>(i)] = static_cast<float>(centre.x + spread * (2.0 * unit(rng) - 1.0));
        ys[static_cast<std::size_t>(i)] = static_cast<float>(centre.y + spread * (2.0 * unit(rng) - 1.0));
      }
      for (std::size_t k = 0; k < odd.size(); ++k) {
        xs[37 * k + 5] = odd[k];
        ys[41 * k + 11] = odd[k];
      }
      field.clearances(xs.data(), ys.data(), n, lanes.data());
      field.clearances_scalar(xs.data(), ys.data(), n, one.data());
      for (std::size_t i = 0; i < xs.size(); ++i) {
        const float ref = field.clearance_by_index(xs[i], ys[i]);
        ASSERT_EQ(float_bits(one[i]), float_bits(ref)) << scene << " " << i << " (" << xs[i] << ", " << ys[i] << ")";
        ASSERT_EQ(float_bits(lanes[i]), float_bits(ref)) << scene << " " << i << " (" << xs[i] << ", " << ys[i] << ")";
        ++compared;
        capped += ref == static_cast<float>(config.max_distance);
        near_obstacle += ref < 0.5f;
      }
    }
  }
  EXPECT_GT(compared, 48000);
  EXPECT_GT(capped, 1000);         // empty cells, outside points and the empty scenes
  EXPECT_GT(near_obstacle, 5000);  // and the features' distances themselves
}

}  // namespace
}  // namespace ddpnav

namespace ddpnav {
namespace {

// Every lookup of `a` and `b` at queries around `centre` (inside and beyond both layers), double
// and float, scalar and in lanes, compared bit for bit; returns how many queries lie within 1 m
// of an obstacle (so that a caller can tell the scene was not empty).
int expect_same_answers(const DistanceField& a, const DistanceField& b, Vec2 centre, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-5.5, 5.5);
  const int n = 803;  // 100 blocks of 8 and a tail of 3
  std::vector<float> xs(n), ys(n), la(n), lb(n);
  int near = 0;
  for (int i = 0; i < n; ++i) {
    const Vec2 q{centre.x + u(rng), centre.y + u(rng)};
    EXPECT_EQ(a.clearance(q), b.clearance(q)) << i;
    EXPECT_EQ(a.clearance_refined(q), b.clearance_refined(q)) << i;
    Vec2 pa{0.0, 0.0}, pb{0.0, 0.0};
    EXPECT_EQ(a.nearest_obstacle(q, pa), b.nearest_obstacle(q, pb)) << i;
    EXPECT_EQ(pa, pb) << i;
    xs[static_cast<std::size_t>(i)] = static_cast<float>(q.x);
    ys[static_cast<std::size_t>(i)] = static_cast<float>(q.y);
    near += b.clearance(q) < 1.0;
  }
  a.clearances(xs.data(), ys.data(), n, la.data());
  b.clearances(xs.data(), ys.data(), n, lb.data());
  for (std::size_t i = 0; i < xs.size(); ++i) {
    EXPECT_EQ(float_bits(la[i]), float_bits(lb[i])) << i;
    EXPECT_EQ(float_bits(a.clearance(xs[i], ys[i])), float_bits(b.clearance(xs[i], ys[i]))) << i;
  }
  return near;
}

// update() keeps the last build only while every layer keeps its cells and every point stays
// within reuse_tolerance (per axis) of the point at its index; a kept field answers as that build
// did, bit for bit, so its clearances are those of points at most tolerance * sqrt(2) from the
// current ones: each within that of the truth for the current points (plus the cell overestimate
// above). Whenever it rebuilds, it answers as a field built from nothing on the same input. One
// layer and two; random scenes of scanned cylinders, jittered, moved, shortened, and with NaN.
TEST(DistanceField, UpdateKeepsTheLastBuildOnlyWithinTheTolerance) {
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> c(-40.0, 40.0), unit(0.0, 1.0);
  int kept = 0, rebuilt = 0, near = 0;
  for (const DistanceFieldConfig& config :
       {DistanceFieldConfig{0.05, 4.7, 3.0, 4096, 2.0, 0.15, 0.01}, DistanceFieldConfig{0.05, 2.7, 3.0, 4096, 0.0, 0.1, 0.01}}) {
    const double tol = config.reuse_tolerance;
    DistanceField field(config);
    for (int scene = 0; scene < 12; ++scene) {
      Vec2 centre{c(rng), c(rng)};
      const std::vector<Vec2> built = scanned_cylinders(rng, centre, scene % 2 ? 2.5 : 4.5);
      ASSERT_TRUE(field.update(built, centre));  // a new scene (or the first)
      ++rebuilt;
      DistanceField reference(config);
      reference.build(built, centre);
      near += expect_same_answers(field, reference, centre, rng);
      // Each point moved by up to 0.9 tolerance per axis: kept, answering as the last build.
      std::vector<Vec2> jittered = built;
      for (Vec2& p : jittered) p = p + Vec2{(2.0 * unit(rng) - 1.0) * 0.9 * tol, (2.0 * unit(rng) - 1.0) * 0.9 * tol};
      ASSERT_FALSE(field.update(jittered, centre));
      ++kept;
      expect_same_answers(field, reference, centre, rng);
      for (int i = 0; i < 2000; ++i) {
        const double r = field.covered_half_extent() - 0.35;  // inside the (snapped) grid: outside it answers the cap
        const Vec2 q{centre.x + r * (2.0 * unit(rng) - 1.0), centre.y + r * (2.0 * unit(rng) - 1.0)};
        const double truth = brute_force(jittered, q, config.max_distance), got = field.clearance(q);
        ASSERT_GE(got, truth - tol * std::numbers::sqrt2 - 1e-12) << scene << " " << i;
        ASSERT_LE(got, truth + tol * std::numbers::sqrt2 + field.max_overestimate() + 1e-12) << scene << " " << i;
      }
      // The centre moved, but not out of any layer's cell: kept. Moved a near cell: rebuilt.
      DistanceField probe(config);
      const Vec2 nudged = centre + Vec2{1e-4, -1e-4};
      probe.build(built, nudged);
      const bool same_cells = probe.origin() == field.origin() && (probe.far_layer() == nullptr || probe.far_layer()->origin() == field.far_layer()->origin());
      ASSERT_EQ(field.update(jittered, nudged), !same_cells);
      (same_cells ? kept : rebuilt) += 1;
      if (!same_cells) {
        centre = nudged;
        reference.build(jittered, centre);
      }
      expect_same_answers(field, reference, centre, rng);
      centre = centre + Vec2{config.resolution, 0.0};
      std::vector<Vec2> moved = jittered;
      ASSERT_TRUE(field.update(moved, centre));
      ++rebuilt;
      reference.build(moved, centre);
      expect_same_answers(field, reference, centre, rng);
      // One point beyond the tolerance (in y), one point fewer, a NaN (twice): rebuilt each time.
      moved[static_cast<std::size_t>(scene) * 7].y += 1.1 * tol;
      std::vector<Vec2> fewer(moved.begin(), moved.end() - 1), with_nan = fewer;
      with_nan[3].x = std::numeric_limits<double>::quiet_NaN();
      for (const std::vector<Vec2>* input : {&moved, &fewer, &with_nan, &with_nan}) {
        ASSERT_TRUE(field.update(*input, centre)) << scene;
        ++rebuilt;
        reference.build(*input, centre);
        expect_same_answers(field, reference, centre, rng);
      }
      // After a plain build() the next update() rebuilds, whatever it is given.
      field.build(fewer, centre);
      ASSERT_TRUE(field.update(fewer, centre));
      ++rebuilt;
    }
  }
  EXPECT_GT(kept, 24);
  EXPECT_GT(near, 2000);
  // With reuse_after 3: the first three updates that could keep the build rebuild from their own
  // input (each answering as a fresh build of it), the fourth and later keep it; a point beyond
  // the tolerance rebuilds and starts the count again.
  {
    DistanceFieldConfig config{0.05, 4.7, 3.0, 4096, 2.0, 0.15, 0.01, 3};
    DistanceField field(config), reference(config);
    const Vec2 centre{3.21, -6.54};
    std::vector<Vec2> pts = scanned_cylinders(rng, centre, 4.0);
    ASSERT_TRUE(field.update(pts, centre));
    for (int round = 0; round < 2; ++round) {
      for (int k = 0; k < 6; ++k) {
        for (Vec2& p : pts) p.x += (k % 2 ? 0.002 : -0.002);  // within the tolerance of the last input
        const bool rebuilds = k < 3;
        ASSERT_EQ(field.update(pts, centre), rebuilds) << round << " " << k;
        if (rebuilds) reference.build(pts, centre);
        expect_same_answers(field, reference, centre, rng);
      }
      pts[5].y += 0.02;  // beyond it: rebuilt, and the count starts again
      ASSERT_TRUE(field.update(pts, centre));
      reference.build(pts, centre);
      expect_same_answers(field, reference, centre, rng);
    }
  }
  // Without a tolerance every update() rebuilds.
  DistanceFieldConfig none = test_config();
  DistanceField field(none);
  std::vector<Vec2> pts = scanned_cylinders(rng, {0.0, 0.0}, 3.0);
  ASSERT_TRUE(field.update(pts, {0.0, 0.0}));
  ASSERT_TRUE(field.update(pts, {0.0, 0.0}));
}

}  // namespace
}  // namespace ddpnav
