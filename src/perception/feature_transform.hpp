// Nearest-feature propagation over a regular grid, shared by the distance field and the costmap:
// every cell learns which obstacle point is nearest to its centre (a Euclidean feature transform).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "geometry/geometry.hpp"

namespace ddpnav::detail {

/// A square-celled grid of nx x ny cells whose cell (0, 0) has its lower-left corner at origin.
struct GridFrame {
  int nx = 0, ny = 0;
  double resolution = 0.05;
  Vec2 origin;

  std::size_t index(int ix, int iy) const { return static_cast<std::size_t>(iy) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(ix); }
  Vec2 cell_center(int ix, int iy) const { return {origin.x + (ix + 0.5) * resolution, origin.y + (iy + 0.5) * resolution}; }
  /// Cell of p (floor); the result may lie outside the grid.
  void cell_of(Vec2 p, int& ix, int& iy) const {
    ix = static_cast<int>(std::floor((p.x - origin.x) / resolution));
    iy = static_cast<int>(std::floor((p.y - origin.y) / resolution));
  }
  bool inside(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < nx && iy < ny; }
};

/// A feature in grid-local coordinates (metres from the grid origin), in float: the propagation
/// is bandwidth-bound, and local coordinates keep float precision whatever the odometry frame.
struct LocalFeature {
  float x = 0.0f, y = 0.0f;
};

/// Resets the feature arrays (no allocation once sized).
inline void clear_features(const GridFrame& g, std::vector<std::int32_t>& nearest, std::vector<float>& dist2) {
  nearest.assign(static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny), -1);
  dist2.assign(nearest.size(), std::numeric_limits<float>::infinity());
}

class ActiveTiles;

/// Resets the cells of the active tiles only: after a build whose features lie within these
/// tiles' reach, every cell outside them still holds the reset values (the seed blocks stay
/// within one tile of their point's tile, which is always active, and the propagation writes
/// active tiles only), so this gives the same arrays as clear_features at a fraction of the stores.
void clear_active_tiles(const GridFrame& g, const ActiveTiles& tiles, std::vector<std::int32_t>& nearest, std::vector<float>& dist2);

/// Offers feature `index` at `p` to cell (ix, iy) (clamped into the grid, so points just outside
/// still reach the border cells); the cell keeps the feature nearest to its centre.
/// Returns true when the cell took it.
bool seed_feature(const GridFrame& g, int ix, int iy, Vec2 p, std::int32_t index, std::vector<std::int32_t>& nearest,
                  std::vector<float>& dist2);

/// Offers the feature to every cell within `radius` cells of (ix, iy) (Chebyshev), clamped into the
/// grid. Several points often share a cell (a cylinder's face is a dozen returns within 3 cells);
/// seeding only their own cell would keep one of them and lose the others for good, so each point
/// competes for the cells around it and survives wherever it is the nearest to a cell centre.
void seed_feature_block(const GridFrame& g, int ix, int iy, Vec2 p, std::int32_t index, int radius,
                        std::vector<std::int32_t>& nearest, std::vector<float>& dist2);

/// The tiles (kTile x kTile cells) that lie within some reach of a feature: the propagation
/// leaves the others alone, since no cell there needs a feature (its distance is capped anyway).
/// In an obstacle field seen by a laser, most of a window several metres wide is far from every
/// return, behind walls or in open space.
class ActiveTiles {
 public:
  static constexpr int kTile = 8;
  /// Sizes the tile grid for g (allocates; call once per grid size).
  void resize(const GridFrame& g);
  /// Marks the tiles whose cells may lie within `reach` (m) of one of the n features (grid-local
  /// coordinates; features outside the grid count from the border cell nearest to them). A tile
  /// is kept when the distance from its rectangle to the feature's tile is at most `reach`.
  /// Allocation-free.
  void mark(const GridFrame& g, const LocalFeature* features, std::size_t n, double reach);
  /// Marks every tile (no skipping).
  void mark_all();
  bool active(int tx, int ty) const { return active_[static_cast<std::size_t>(ty) * static_cast<std::size_t>(tiles_x_) + static_cast<std::size_t>(tx)] != 0; }
  int tiles_x() const { return tiles_x_; }
  int tiles_y() const { return tiles_y_; }
  /// The cell spans [first, last) of row iy that lie in active tiles, in ascending order.
  template <class F>
  void for_each_span(int nx, int iy, F&& f) const {
    const int ty = iy / kTile;
    int tx = 0;
    while (tx < tiles_x_) {
      while (tx < tiles_x_ && !active(tx, ty)) ++tx;
      if (tx == tiles_x_) break;
      const int begin = tx;
      while (tx < tiles_x_ && active(tx, ty)) ++tx;
      f(begin * kTile, std::min(tx * kTile, nx));
    }
  }

 private:
  int tiles_x_ = 0, tiles_y_ = 0;
  std::vector<std::uint8_t> active_;
  std::vector<std::int32_t> seed_row_gap_;  // per tile: vertical gap (tiles) to the nearest seed tile in its column
};

/// Two raster passes (forward, then backward, each with a return sweep along the row: the 8SSEDT
/// mask) that hand each cell its neighbours' features when they are nearer to its centre, with the
/// real feature coordinates. Exact for isolated features; elsewhere the rare misses of 8SSEDT
/// cost well under a cell. O(cells), allocation-free. With `tiles`, only cells of active tiles
/// are visited (the others keep what they hold, normally nothing).
void propagate_features(const GridFrame& g, const LocalFeature* features, std::vector<std::int32_t>& nearest,
                        std::vector<float>& dist2, const ActiveTiles* tiles = nullptr);

}  // namespace ddpnav::detail
