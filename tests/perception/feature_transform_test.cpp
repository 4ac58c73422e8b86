#include "perception/feature_transform.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace ddpnav::detail {
namespace {

// The raster as it was written before its borders were peeled off the loops and the cell centres
// read from a table (kept here as the reference): every cell tests its neighbours' bounds, and
// the centres are computed per cell. The centre is passed through a volatile so that no compiler
// fuses it into the subtraction, as the library's build of this loop did not.
float reference_centre(int i, float h) {
  volatile float c = (static_cast<float>(i) + 0.5f) * h;
  return c;
}

void reference_relax(std::size_t c, std::size_t n, float cx, float cy, const LocalFeature* features, std::int32_t* nearest,
                     float* dist2) {
  const std::int32_t f = nearest[n];
  if (f < 0 || f == nearest[c]) return;
  const float dx = cx - features[f].x, dy = cy - features[f].y;
  const float d2 = dx * dx + dy * dy;
  if (d2 < dist2[c]) {
    dist2[c] = d2;
    nearest[c] = f;
  }
}

void reference_forward_row(const GridFrame& g, int iy, int first, int end, const LocalFeature* features, std::int32_t* nearest,
                           float* dist2) {
  const std::size_t row = static_cast<std::size_t>(g.nx), base = static_cast<std::size_t>(iy) * row;
  const float h = static_cast<float>(g.resolution), cy = reference_centre(iy, h);
  for (int ix = first; ix < end; ++ix) {
    const std::size_t c = base + static_cast<std::size_t>(ix);
    const float cx = reference_centre(ix, h);
    if (ix > first) reference_relax(c, c - 1, cx, cy, features, nearest, dist2);
    if (iy > 0) {
      if (ix > 0) reference_relax(c, c - row - 1, cx, cy, features, nearest, dist2);
      reference_relax(c, c - row, cx, cy, features, nearest, dist2);
      if (ix + 1 < g.nx) reference_relax(c, c - row + 1, cx, cy, features, nearest, dist2);
    }
  }
  for (int ix = end - 2; ix >= first; --ix) {
    const std::size_t c = base + static_cast<std::size_t>(ix);
    reference_relax(c, c + 1, reference_centre(ix, h), cy, features, nearest, dist2);
  }
}

void reference_backward_row(const GridFrame& g, int iy, int first, int end, const LocalFeature* features, std::int32_t* nearest,
                            float* dist2) {
  const std::size_t row = static_cast<std::size_t>(g.nx), base = static_cast<std::size_t>(iy) * row;
  const float h = static_cast<float>(g.resolution), cy = reference_centre(iy, h);
  for (int ix = end - 1; ix >= first; --ix) {
    const std::size_t c = base + static_cast<std::size_t>(ix);
    const float cx = reference_centre(ix, h);
    if (ix + 1 < end) reference_relax(c, c + 1, cx, cy, features, nearest, dist2);
    if (iy + 1 < g.ny) {
      if (ix + 1 < g.nx) reference_relax(c, c + row + 1, cx, cy, features, nearest, dist2);
      reference_relax(c, c + row, cx, cy, features, nearest, dist2);
      if (ix > 0) reference_relax(c, c + row - 1, cx, cy, features, nearest, dist2);
    }
  }
  for (int ix = first + 1; ix < end; ++ix) {
    const std::size_t c = base + static_cast<std::size_t>(ix);
    reference_relax(c, c - 1, reference_centre(ix, h), cy, features, nearest, dist2);
  }
}

void reference_propagate(const GridFrame& g, const LocalFeature* features, std::vector<std::int32_t>& nearest,
                         std::vector<float>& dist2, const ActiveTiles* tiles) {
  auto spans = [&](int iy, auto&& f) {
    if (tiles == nullptr) f(0, g.nx);
    else tiles->for_each_span(g.nx, iy, f);
  };
  for (int iy = 0; iy < g.ny; ++iy)
    spans(iy, [&](int first, int end) { reference_forward_row(g, iy, first, end, features, nearest.data(), dist2.data()); });
  for (int iy = g.ny - 1; iy >= 0; --iy)
    spans(iy, [&](int first, int end) { reference_backward_row(g, iy, first, end, features, nearest.data(), dist2.data()); });
}

// Random grids (1 to 120 cells a side, square or not, 1 to 300 features, some outside the grid,
// clustered, spread or on a lattice that makes exact ties), seeded as the distance field seeds them, with every tile active or only
// those within a random reach: the raster gives the reference's nearest feature and the bits of
// its squared distance in every cell.
TEST(FeatureTransform, RasterEqualsTheUnpeeledReferenceBitForBit) {
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  long cells_compared = 0, cells_with_feature = 0, cells_not_seeded = 0;
  for (int trial = 0; trial < 400; ++trial) {
    GridFrame g;
    g.nx = 1 + static_cast<int>(unit(rng) * 120.0);
    g.ny = trial % 3 == 0 ? g.nx : 1 + static_cast<int>(unit(rng) * 120.0);
    // Lattice trials: features on cell corners and edge midpoints of a binary-exact grid, so that
    // many cells see exact ties between features and the order of the offers decides.
    const bool lattice = trial % 5 == 2;
    g.resolution = lattice ? 0.0625 : trial % 2 == 0 ? 0.05 : 0.013 + 0.2 * unit(rng);
    g.origin = lattice ? Vec2{0.0, 0.0} : Vec2{-3.7 + unit(rng), 2.1 * unit(rng)};
    const double wx = g.nx * g.resolution, wy = g.ny * g.resolution;
    const int n = 1 + static_cast<int>(unit(rng) * 300.0);
    std::vector<LocalFeature> local;
    std::vector<std::int32_t> nearest;
    std::vector<float> dist2;
    clear_features(g, nearest, dist2);
    const bool clustered = trial % 4 == 1;
    for (int i = 0; i < n; ++i) {
      Vec2 p{g.origin.x + (1.2 * unit(rng) - 0.1) * wx, g.origin.y + (1.2 * unit(rng) - 0.1) * wy};
      if (clustered) p = {g.origin.x + 0.3 * wx + 0.05 * unit(rng) * wx, g.origin.y + 0.6 * wy + 0.05 * unit(rng) * wy};
      if (lattice) p = {std::floor(unit(rng) * 2.0 * g.nx) * 0.5 * g.resolution, std::floor(unit(rng) * 2.0 * g.ny) * 0.5 * g.resolution};
      int ix, iy;
      g.cell_of(p, ix, iy);
      local.push_back({static_cast<float>(p.x - g.origin.x), static_cast<float>(p.y - g.origin.y)});
      seed_feature_block(g, ix, iy, p, static_cast<std::int32_t>(i), trial % 5 == 0 ? 0 : 2, nearest, dist2);
    }
    for (const std::int32_t f : nearest) cells_not_seeded += f < 0;
    ActiveTiles tiles;
    tiles.resize(g);
    const bool use_tiles = trial % 2 == 1;
    if (use_tiles) tiles.mark(g, local.data(), local.size(), (0.1 + 2.0 * unit(rng)) * std::max(wx, wy) * 0.3);
    std::vector<std::int32_t> want_nearest = nearest;
    std::vector<float> want_dist2 = dist2;
    reference_propagate(g, local.data(), want_nearest, want_dist2, use_tiles ? &tiles : nullptr);
    propagate_features(g, local.data(), nearest, dist2, use_tiles ? &tiles : nullptr);
    for (std::size_t c = 0; c < nearest.size(); ++c) {
      ASSERT_EQ(nearest[c], want_nearest[c]) << "trial " << trial << " cell " << c;
      ASSERT_EQ(std::bit_cast<std::uint32_t>(dist2[c]), std::bit_cast<std::uint32_t>(want_dist2[c])) << "trial " << trial << " cell " << c;
      cells_with_feature += nearest[c] >= 0;
    }
    cells_compared += static_cast<long>(nearest.size());
  }
  EXPECT_GT(cells_compared, 1000000);
  // The raster did the work: most cells got their feature from a neighbour, not from seeding.
  EXPECT_GT(cells_not_seeded, cells_compared / 2);
  EXPECT_GT(cells_with_feature, cells_compared / 2);
}

}  // namespace
}  // namespace ddpnav::detail
