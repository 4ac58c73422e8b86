#include "perception/feature_transform.hpp"

#include <algorithm>
#include <cmath>

namespace ddpnav::detail {

bool seed_feature(const GridFrame& g, int ix, int iy, Vec2 p, std::int32_t index, std::vector<std::int32_t>& nearest,
                  std::vector<float>& dist2) {
  ix = std::clamp(ix, 0, g.nx - 1);
  iy = std::clamp(iy, 0, g.ny - 1);
  const std::size_t c = g.index(ix, iy);
  const float d2 = static_cast<float>((g.cell_center(ix, iy) - p).squared_norm());
  if (d2 >= dist2[c]) return false;
  dist2[c] = d2;
  nearest[c] = index;
  return true;
}

void seed_feature_block(const GridFrame& g, int ix, int iy, Vec2 p, std::int32_t index, int radius,
                        std::vector<std::int32_t>& nearest, std::vector<float>& dist2) {
  ix = std::clamp(ix, 0, g.nx - 1);
  iy = std::clamp(iy, 0, g.ny - 1);
  const int x0 = std::max(ix - radius, 0), x1 = std::min(ix + radius, g.nx - 1);
  const int y0 = std::max(iy - radius, 0), y1 = std::min(iy + radius, g.ny - 1);
  for (int y = y0; y <= y1; ++y) {
    const double dy = g.origin.y + (y + 0.5) * g.resolution - p.y;
    for (int x = x0; x <= x1; ++x) {
      const double dx = g.origin.x + (x + 0.5) * g.resolution - p.x;
      const std::size_t c = g.index(x, y);
      const float d2 = static_cast<float>(dx * dx + dy * dy);
      if (d2 < dist2[c]) {
        dist2[c] = d2;
        nearest[c] = index;
      }
    }
  }
}

namespace {

// Offers the feature of neighbour cell n to cell c, whose centre is (cx, cy).
inline void relax(std::size_t c, std::size_t n, float cx, float cy, const LocalFeature* features, std::int32_t* nearest,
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

}  // namespace

void propagate_features(const GridFrame& g, const LocalFeature* features, std::vector<std::int32_t>& nearest_v,
                        std::vector<float>& dist2_v) {
  const int nx = g.nx, ny = g.ny;
  const std::size_t row = static_cast<std::size_t>(nx);
  std::int32_t* nearest = nearest_v.data();
  float* dist2 = dist2_v.data();
  const float h = static_cast<float>(g.resolution);
  // Forward: rows bottom to top; each cell looks at its left, lower-left, lower and lower-right
  // neighbours, then the row is swept back looking right.
  for (int iy = 0; iy < ny; ++iy) {
    const float cy = (static_cast<float>(iy) + 0.5f) * h;
    const std::size_t base = static_cast<std::size_t>(iy) * row;
    for (int ix = 0; ix < nx; ++ix) {
      const std::size_t c = base + static_cast<std::size_t>(ix);
      const float cx = (static_cast<float>(ix) + 0.5f) * h;
      if (ix > 0) relax(c, c - 1, cx, cy, features, nearest, dist2);
      if (iy > 0) {
        if (ix > 0) relax(c, c - row - 1, cx, cy, features, nearest, dist2);
        relax(c, c - row, cx, cy, features, nearest, dist2);
        if (ix + 1 < nx) relax(c, c - row + 1, cx, cy, features, nearest, dist2);
      }
    }
    for (int ix = nx - 2; ix >= 0; --ix) {
      const std::size_t c = base + static_cast<std::size_t>(ix);
      relax(c, c + 1, (static_cast<float>(ix) + 0.5f) * h, cy, features, nearest, dist2);
    }
  }
  // Backward: rows top to bottom, mirrored.
  for (int iy = ny - 1; iy >= 0; --iy) {
    const float cy = (static_cast<float>(iy) + 0.5f) * h;
    const std::size_t base = static_cast<std::size_t>(iy) * row;
    for (int ix = nx - 1; ix >= 0; --ix) {
      const std::size_t c = base + static_cast<std::size_t>(ix);
      const float cx = (static_cast<float>(ix) + 0.5f) * h;
      if (ix + 1 < nx) relax(c, c + 1, cx, cy, features, nearest, dist2);
      if (iy + 1 < ny) {
        if (ix + 1 < nx) relax(c, c + row + 1, cx, cy, features, nearest, dist2);
        relax(c, c + row, cx, cy, features, nearest, dist2);
        if (ix > 0) relax(c, c + row - 1, cx, cy, features, nearest, dist2);
      }
    }
    for (int ix = 1; ix < nx; ++ix) {
      const std::size_t c = base + static_cast<std::size_t>(ix);
      relax(c, c - 1, (static_cast<float>(ix) + 0.5f) * h, cy, features, nearest, dist2);
    }
  }
}

}  // namespace ddpnav::detail
