#include "planning/path_projection.hpp"

#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

namespace ddpnav {
namespace {

std::uint64_t bits(double v) { return std::bit_cast<std::uint64_t>(v); }

// Local paths as the DDP system resamples them (0.1 m apart along a wandering line) with the
// cases that stress the lanes: repeated points (zero-length segments), points equidistant from a
// query (ties between lanes and between even and odd points), NaN, infinities and huge values.
std::vector<Vec2> random_path(std::mt19937& rng, std::size_t n) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> kind(0, 29);
  std::vector<Vec2> path(n);
  Vec2 q{u(rng), u(rng)};
  double heading = 3.0 * u(rng);
  for (std::size_t i = 0; i < n; ++i) {
    const int k = kind(rng);
    heading += 0.3 * u(rng);
    q += Vec2{std::cos(heading), std::sin(heading)} * 0.1;
    path[i] = q;
    if (k == 0 && i > 0) path[i] = path[i - 1];
    else if (k == 1) path[i] = {std::round(4.0 * u(rng)) * 0.25, std::round(4.0 * u(rng)) * 0.25};
    else if (k == 2) path[i] = {std::numeric_limits<double>::quiet_NaN(), q.y};
    else if (k == 3) path[i] = {q.x, std::numeric_limits<double>::infinity()};
    else if (k == 4) path[i] = {1e200, -1e200};
  }
  return path;
}

Vec2 random_query(std::mt19937& rng, const std::vector<Vec2>& path) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> kind(0, 19);
  const int k = kind(rng);
  if (k == 0) return {0.0, 0.0};  // equidistant from the grid points above
  if (k == 1 && !path.empty()) return path[std::uniform_int_distribution<std::size_t>(0, path.size() - 1)(rng)];
  if (k == 2) return {std::numeric_limits<double>::quiet_NaN(), 0.0};
  const Vec2 near = path.empty() ? Vec2{} : path[std::uniform_int_distribution<std::size_t>(0, path.size() - 1)(rng)];
  return std::isfinite(near.x) && std::isfinite(near.y) ? near + Vec2{u(rng), u(rng)} * 0.3 : Vec2{u(rng), u(rng)};
}

TEST(PathProjection, FourLanesEqualOnePointAtATimeBitForBit) {
  std::mt19937 rng(13);
  std::uniform_int_distribution<std::size_t> length(0, 60);
  int refined = 0, checked = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const std::vector<Vec2> path = random_path(rng, length(rng));
    std::array<Vec2, 4> p;
    for (Vec2& q : p) q = random_query(rng, path);
    std::array<PathProjection, 4> lanes;
    project_on_points4(path.data(), path.size(), 0.1, p.data(), lanes.data());
    for (int k = 0; k < 4; ++k) {
      const PathProjection one = project_on_points(path.data(), path.size(), 0.1, p[static_cast<std::size_t>(k)]);
      ASSERT_EQ(bits(lanes[static_cast<std::size_t>(k)].distance), bits(one.distance))
          << "trial " << trial << " lane " << k << ", " << path.size() << " points";
      ASSERT_EQ(bits(lanes[static_cast<std::size_t>(k)].arc), bits(one.arc)) << "trial " << trial << " lane " << k;
      ++checked;
      // The arc off the 0.1 m grid: a neighbouring segment refined the projection.
      if (std::isfinite(one.arc) && std::abs(one.arc * 10.0 - std::round(one.arc * 10.0)) > 1e-6) ++refined;
    }
  }
  EXPECT_GT(refined, checked / 4);  // most comparisons go through the refinement, not just the search
  std::printf("path projection: %s, %d of %d refined\n", has_vector_path_projection() ? "AVX2 lanes" : "scalar (portable)",
              refined, checked);
}

TEST(PathProjection, NearestIsTheFirstOfEqualsThenRefinedOnItsNeighbours) {
  // Points 0.1 m apart on the x axis; (0.25, 0.3) is equally far from points 2 and 3: point 2 is
  // taken, and the segment 2-3 gives the projection at x = 0.25.
  std::vector<Vec2> path;
  for (int i = 0; i < 9; ++i) path.push_back({0.1 * i, 0.0});
  const PathProjection r = project_on_points(path.data(), path.size(), 0.1, {0.25, 0.3});
  EXPECT_NEAR(r.distance, 0.3, 1e-12);
  EXPECT_NEAR(r.arc, 0.25, 1e-12);
  // No points: the largest double's root and arc 0, as before the lanes.
  const PathProjection none = project_on_points(path.data(), 0, 0.1, {1.0, 1.0});
  EXPECT_EQ(none.distance, std::sqrt(std::numeric_limits<double>::max()));
  EXPECT_EQ(none.arc, 0.0);
  // Past the end: the last point's distance and arc.
  const PathProjection end = project_on_points(path.data(), path.size(), 0.1, {1.8, 0.0});
  EXPECT_NEAR(end.distance, 1.0, 1e-12);
  EXPECT_NEAR(end.arc, 0.8, 1e-12);
}

}  // namespace
}  // namespace ddpnav
