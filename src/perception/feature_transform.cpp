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
  // In float grid-local coordinates, as the propagation compares them.
  const float h = static_cast<float>(g.resolution);
  const float px = static_cast<float>(p.x - g.origin.x), py = static_cast<float>(p.y - g.origin.y);
  for (int y = y0; y <= y1; ++y) {
    const float dy = (static_cast<float>(y) + 0.5f) * h - py;
    float* d2_row = dist2.data() + g.index(0, y);
    std::int32_t* f_row = nearest.data() + g.index(0, y);
    for (int x = x0; x <= x1; ++x) {
      const float dx = (static_cast<float>(x) + 0.5f) * h - px;
      const float d2 = dx * dx + dy * dy;
      if (d2 < d2_row[x]) {
        d2_row[x] = d2;
        f_row[x] = index;
      }
    }
  }
}

namespace {

// Cells a side whose centres fit the raster's table on the stack (both grids that use the raster
// refuse more than 8192 cells a side); a wider grid takes its table from the heap.
constexpr int kStackColumns = 8192;

// The raster's cell-to-cell offers. A cell's centre x is read from a table, (ix + 0.5) h per
// column, only when an offer gets past the two skip tests (a neighbour without a feature, or with
// the cell's own): nearly every offer stops there, and converting ix per cell was about a tenth
// of the raster's instructions. Read from a table, the centre also cannot be fused into the
// subtraction (cx - x as one FMA), which would round differently from the rest of the grid code.
struct Raster {
  const LocalFeature* features;
  std::int32_t* nearest;
  float* dist2;
  const float* centre;  // centre[i] = (i + 0.5) h, in float

  // Offers the feature of neighbour cell n to cell c (column ix, centre height cy).
  void relax(std::size_t c, std::size_t n, int ix, float cy) const {
    const std::int32_t f = nearest[n];
    if (f < 0 || f == nearest[c]) return;
    const float dx = centre[ix] - features[f].x, dy = cy - features[f].y;
    const float d2 = dx * dx + dy * dy;
    if (d2 < dist2[c]) {
      dist2[c] = d2;
      nearest[c] = f;
    }
  }
};

// The forward pass over the span [first, end) of row iy (base: the row's first cell): each cell
// is offered its left (within the span), lower-left, lower and lower-right neighbours' features in
// that order, then the row is swept back offering the right neighbour's. The grid's borders are
// peeled off the loop (the first cell, column nx - 1, row 0) so the inner loop tests no bounds;
// the offers and their order are those of the plain loop.
void forward_span(const Raster r, std::size_t base, std::size_t row, int iy, int nx, int first, int end, float cy) {
  if (iy == 0) {
    for (int ix = first + 1; ix < end; ++ix) r.relax(base + ix, base + ix - 1, ix, cy);
  } else {
    std::size_t c = base + static_cast<std::size_t>(first);
    if (first > 0) r.relax(c, c - row - 1, first, cy);
    r.relax(c, c - row, first, cy);
    if (first + 1 < nx) r.relax(c, c - row + 1, first, cy);
    const int inner_end = std::min(end, nx - 1);
    for (int ix = first + 1; ix < inner_end; ++ix) {
      c = base + static_cast<std::size_t>(ix);
      r.relax(c, c - 1, ix, cy);
      r.relax(c, c - row - 1, ix, cy);
      r.relax(c, c - row, ix, cy);
      r.relax(c, c - row + 1, ix, cy);
    }
    if (end == nx && nx - 1 > first) {
      c = base + static_cast<std::size_t>(nx - 1);
      r.relax(c, c - 1, nx - 1, cy);
      r.relax(c, c - row - 1, nx - 1, cy);
      r.relax(c, c - row, nx - 1, cy);
    }
  }
  for (int ix = end - 2; ix >= first; --ix) r.relax(base + ix, base + ix + 1, ix, cy);
}

// The backward pass over the span, mirrored: right (within the span), upper-right, upper and
// upper-left, cells right to left, then the sweep back offering the left neighbour's.
void backward_span(const Raster r, std::size_t base, std::size_t row, int iy, int ny, int nx, int first, int end, float cy) {
  if (iy + 1 == ny) {
    for (int ix = end - 2; ix >= first; --ix) r.relax(base + ix, base + ix + 1, ix, cy);
  } else {
    const int last = end - 1;
    std::size_t c = base + static_cast<std::size_t>(last);
    if (last + 1 < nx) r.relax(c, c + row + 1, last, cy);
    r.relax(c, c + row, last, cy);
    if (last > 0) r.relax(c, c + row - 1, last, cy);
    const int inner_first = std::max(first, 1);
    for (int ix = last - 1; ix >= inner_first; --ix) {
      c = base + static_cast<std::size_t>(ix);
      r.relax(c, c + 1, ix, cy);
      r.relax(c, c + row + 1, ix, cy);
      r.relax(c, c + row, ix, cy);
      r.relax(c, c + row - 1, ix, cy);
    }
    if (first == 0 && last > 0) {
      c = base;
      r.relax(c, c + 1, 0, cy);
      r.relax(c, c + row + 1, 0, cy);
      r.relax(c, c + row, 0, cy);
    }
  }
  for (int ix = first + 1; ix < end; ++ix) r.relax(base + ix, base + ix - 1, ix, cy);
}

}  // namespace

void clear_active_tiles(const GridFrame& g, const ActiveTiles& tiles, std::vector<std::int32_t>& nearest, std::vector<float>& dist2) {
  for (int iy = 0; iy < g.ny; ++iy) {
    const std::size_t base = g.index(0, iy);
    tiles.for_each_span(g.nx, iy, [&](int first, int end) {
      std::fill(nearest.begin() + static_cast<std::ptrdiff_t>(base + first), nearest.begin() + static_cast<std::ptrdiff_t>(base + end), -1);
      std::fill(dist2.begin() + static_cast<std::ptrdiff_t>(base + first), dist2.begin() + static_cast<std::ptrdiff_t>(base + end),
                std::numeric_limits<float>::infinity());
    });
  }
}

void ActiveTiles::resize(const GridFrame& g) {
  tiles_x_ = (g.nx + kTile - 1) / kTile;
  tiles_y_ = (g.ny + kTile - 1) / kTile;
  const std::size_t tiles = static_cast<std::size_t>(tiles_x_) * static_cast<std::size_t>(tiles_y_);
  active_.assign(tiles, 1);
  seed_row_gap_.assign(tiles, 0);
}

void ActiveTiles::mark_all() { std::fill(active_.begin(), active_.end(), std::uint8_t{1}); }

void ActiveTiles::mark(const GridFrame& g, const LocalFeature* features, std::size_t n, double reach) {
  constexpr std::int32_t kNone = std::numeric_limits<std::int32_t>::max() / 4;
  const std::size_t tx_n = static_cast<std::size_t>(tiles_x_);
  // Seed tiles (marked 0 in the gap array).
  std::fill(seed_row_gap_.begin(), seed_row_gap_.end(), kNone);
  const float inv = static_cast<float>(1.0 / g.resolution);
  for (std::size_t i = 0; i < n; ++i) {
    // Clamped into the grid as the seeding clamps: the border cell nearest to an outside point is
    // no farther from any cell than the point itself.
    const int ix = std::clamp(static_cast<int>(std::floor(features[i].x * inv)), 0, g.nx - 1);
    const int iy = std::clamp(static_cast<int>(std::floor(features[i].y * inv)), 0, g.ny - 1);
    seed_row_gap_[static_cast<std::size_t>(iy / kTile) * tx_n + static_cast<std::size_t>(ix / kTile)] = 0;
  }
  // Per column of tiles: the distance in tile rows to the nearest seed tile of that column.
  for (int tx = 0; tx < tiles_x_; ++tx) {
    std::int32_t run = kNone;
    for (int ty = 0; ty < tiles_y_; ++ty) {
      std::int32_t& v = seed_row_gap_[static_cast<std::size_t>(ty) * tx_n + static_cast<std::size_t>(tx)];
      run = v == 0 ? 0 : std::min(run + 1, kNone);
      v = run;
    }
    run = kNone;
    for (int ty = tiles_y_ - 1; ty >= 0; --ty) {
      std::int32_t& v = seed_row_gap_[static_cast<std::size_t>(ty) * tx_n + static_cast<std::size_t>(tx)];
      run = v == 0 ? 0 : std::min(run + 1, kNone);
      v = std::min(v, run);
    }
  }
  // Tiles a and b tiles apart have cells max(a - 1, 0) and max(b - 1, 0) tile widths apart at
  // least; a tile is active when that gap to some seed tile is within reach.
  const double tile_m = kTile * g.resolution;
  const double reach_tiles = reach / tile_m;
  const double reach2 = reach_tiles * reach_tiles;
  const int span = static_cast<int>(std::ceil(reach_tiles)) + 1;
  auto gap = [](std::int32_t k) { return static_cast<double>(std::max(k - 1, 0)); };
  for (int ty = 0; ty < tiles_y_; ++ty) {
    for (int tx = 0; tx < tiles_x_; ++tx) {
      bool on = false;
      for (int c = std::max(tx - span, 0); c <= std::min(tx + span, tiles_x_ - 1) && !on; ++c) {
        const std::int32_t rows = seed_row_gap_[static_cast<std::size_t>(ty) * tx_n + static_cast<std::size_t>(c)];
        if (rows >= kNone) continue;
        const double gx = gap(std::abs(c - tx)), gy = gap(rows);
        on = gx * gx + gy * gy <= reach2;
      }
      active_[static_cast<std::size_t>(ty) * tx_n + static_cast<std::size_t>(tx)] = on ? 1 : 0;
    }
  }
}

void propagate_features(const GridFrame& g, const LocalFeature* features, std::vector<std::int32_t>& nearest_v,
                        std::vector<float>& dist2_v, const ActiveTiles* tiles) {
  const int nx = g.nx, ny = g.ny;
  const std::size_t row = static_cast<std::size_t>(nx);
  const float h = static_cast<float>(g.resolution);
  // Cell centres along either axis (the same values for x and y); read, not recomputed, so that
  // no offer fuses one into an FMA.
  const int longest = std::max(nx, ny);
  float stack_centres[kStackColumns];
  std::vector<float> heap_centres;
  float* centres = stack_centres;
  if (longest > kStackColumns) {
    heap_centres.resize(static_cast<std::size_t>(longest));
    centres = heap_centres.data();
  }
  for (int i = 0; i < longest; ++i) centres[i] = (static_cast<float>(i) + 0.5f) * h;
  const Raster r{features, nearest_v.data(), dist2_v.data(), centres};
  // Cells outside the spans hold no feature, so the spans need no special borders: a neighbour
  // there offers nothing.
  auto spans = [&](int iy, auto&& f) {
    if (tiles == nullptr) f(0, nx);
    else tiles->for_each_span(nx, iy, f);
  };
  // Forward: rows bottom to top; backward: rows top to bottom (the 8SSEDT mask). The forward
  // pass starts at the lowest row holding a feature: below it every offer comes from an empty
  // cell (left, or the rows beneath), so those rows would come out as they went in. Looking for
  // that row costs a load a cell; the pass costs about 30.
  const std::int32_t* cells = nearest_v.data();
  const auto first_nonempty = std::find_if(cells, cells + static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny),
                                           [](std::int32_t f) { return f >= 0; });
  const int first_row = static_cast<int>(static_cast<std::size_t>(first_nonempty - cells) / row);
  for (int iy = first_row; iy < ny; ++iy) {
    const float cy = centres[iy];
    const std::size_t base = static_cast<std::size_t>(iy) * row;
    spans(iy, [&](int first, int end) { forward_span(r, base, row, iy, nx, first, end, cy); });
  }
  for (int iy = ny - 1; iy >= 0; --iy) {
    const float cy = centres[iy];
    const std::size_t base = static_cast<std::size_t>(iy) * row;
    spans(iy, [&](int first, int end) { backward_span(r, base, row, iy, ny, nx, first, end, cy); });
  }
}

}  // namespace ddpnav::detail
