#include "model/footprint_points.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace ddpnav {
namespace {

const RectangleFootprint kJackal{0.508, 0.430};

bool on_boundary(Vec2 p, const RectangleFootprint& f) {
  const bool x_edge = std::abs(std::abs(p.x) - f.half_length()) < 1e-12 && std::abs(p.y) <= f.half_width() + 1e-12;
  const bool y_edge = std::abs(std::abs(p.y) - f.half_width()) < 1e-12 && std::abs(p.x) <= f.half_length() + 1e-12;
  return x_edge || y_edge;
}

TEST(FootprintPoints, CornersFirstThenLargestGaps) {
  const auto pts = ordered_footprint_points(kJackal, 16);
  ASSERT_EQ(pts.size(), 16u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(std::abs(pts[i].x), 0.254, 1e-12);
    EXPECT_NEAR(std::abs(pts[i].y), 0.215, 1e-12);
  }
  std::set<std::pair<double, double>> unique;
  for (const Vec2& p : pts) {
    EXPECT_TRUE(on_boundary(p, kJackal)) << p.x << " " << p.y;
    unique.insert({p.x, p.y});
  }
  EXPECT_EQ(unique.size(), 16u);
  // The side edges (0.508 m) are the largest gaps, so points 5 and 6 are their midpoints.
  EXPECT_NEAR(pts[4].x, 0.0, 1e-12);
  EXPECT_NEAR(std::abs(pts[4].y), 0.215, 1e-12);
  EXPECT_NEAR(pts[5].x, 0.0, 1e-12);
  EXPECT_NEAR(pts[4].y, -pts[5].y, 1e-12);
  // Then the front edge midpoint (ties go forward), then the rear one.
  EXPECT_NEAR(pts[6].x, 0.254, 1e-12);
  EXPECT_NEAR(pts[6].y, 0.0, 1e-12);
  EXPECT_NEAR(pts[7].x, -0.254, 1e-12);
  EXPECT_NEAR(pts[7].y, 0.0, 1e-12);
}

TEST(FootprintPoints, PrefixGapShrinksAsPointsAreAdded) {
  const auto pts = ordered_footprint_points(kJackal, 16);
  // Corners only: the side midpoints are 0.254 m from the nearest corner.
  EXPECT_NEAR(footprint_prefix_gap(kJackal, pts, 4), 0.254, 1e-12);
  // Sides halved: the front/rear midpoints (0.215 m from the corners) are the farthest.
  EXPECT_NEAR(footprint_prefix_gap(kJackal, pts, 6), 0.215, 1e-12);
  // All edges halved: side quarter points are 0.127 m from the nearest point.
  EXPECT_NEAR(footprint_prefix_gap(kJackal, pts, 8), 0.127, 1e-12);
  // Sides in quarters (0.127 spacing) and front/rear in quarters (0.1075): half the largest spacing.
  EXPECT_NEAR(footprint_prefix_gap(kJackal, pts, 16), 0.0635, 1e-12);
  double prev = 1e9;
  for (int k = 1; k <= 16; ++k) {
    const double g = footprint_prefix_gap(kJackal, pts, k);
    EXPECT_LE(g, prev + 1e-12) << "k = " << k;
    prev = g;
  }
}

TEST(FootprintPoints, PrefixGapMatchesDenseSampling) {
  const RectangleFootprint f{0.7, 0.3};
  const auto pts = ordered_footprint_points(f, 13);
  for (int k : {1, 3, 5, 9, 13}) {
    double dense = 0.0;
    const int m = 20000;
    for (int i = 0; i <= m; ++i) {
      const double u = static_cast<double>(i) / m;
      const Vec2 edge_pts[4] = {{f.half_length(), -f.half_width() + u * f.width},
                                {f.half_length() - u * f.length, f.half_width()},
                                {-f.half_length(), f.half_width() - u * f.width},
                                {-f.half_length() + u * f.length, -f.half_width()}};
      for (const Vec2& q : edge_pts) {
        double best = 1e9;
        for (int j = 0; j < k; ++j) best = std::min(best, distance(q, pts[j]));
        dense = std::max(dense, best);
      }
    }
    const double exact = footprint_prefix_gap(f, pts, k);
    EXPECT_GE(exact, dense - 1e-12) << "k = " << k;
    EXPECT_NEAR(exact, dense, 1e-4) << "k = " << k;
  }
}

TEST(FootprintPoints, RejectsBadArguments) {
  EXPECT_THROW(ordered_footprint_points(kJackal, 3), std::invalid_argument);
  EXPECT_THROW(ordered_footprint_points({0.0, 0.4}, 8), std::invalid_argument);
  const auto pts = ordered_footprint_points(kJackal, 8);
  EXPECT_THROW(footprint_prefix_gap(kJackal, pts, 0), std::invalid_argument);
  EXPECT_THROW(footprint_prefix_gap(kJackal, pts, 9), std::invalid_argument);
}

}  // namespace
}  // namespace ddpnav
