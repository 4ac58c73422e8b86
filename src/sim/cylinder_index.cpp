#include "sim/cylinder_index.hpp"

#include "sim/fast_math.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace ddpnav {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kMaxCells = std::size_t(1) << 22;
// A sparse world (a few cylinders kilometres apart) gets no more cells than its cylinders need:
// fuzz_barn_text_world found two cylinders 26 km apart spending the whole kMaxCells grid (4M cells,
// 1.6 s and 150 MB under ASan) on every load. BARN and gen worlds use ~10 cells per cylinder.
constexpr std::size_t kMinCells = std::size_t(1) << 16;
constexpr std::size_t kCellsPerCylinder = 1024;

/// Cell index of a coordinate already scaled to cells, clamped into [0, n - 1]. The clamp comes
/// first so that the conversion is always defined; truncation equals floor for the values left.
inline int cell_of(double scaled, int n) {
  return static_cast<int>(std::clamp(scaled, 0.0, static_cast<double>(n - 1)));
}

/// The ray parameter of the first crossing of a circle (f = origin - centre, d unit, c = |f|^2 -
/// r^2 > 0, origin outside), or +inf. One function for the march and the sweep, so both give the
/// same bits.
inline double ray_circle_root(double fx, double fy, double dx, double dy, double r2, double c) {
  const double b = fx * dx + fy * dy;
  if (b >= 0.0) return kInf;  // moving away from the centre while outside: no hit ahead
  // r^2 - (perpendicular distance)^2 rather than b^2 - c, which cancels catastrophically for
  // near-tangent rays far from the cylinder.
  const double px = fx - b * dx, py = fy - b * dy;
  const double disc = r2 - (px * px + py * py);
  if (disc < 0.0) return kInf;
  // -b - sqrt(disc) loses digits when the hit is far and grazing; c / (-b + sqrt) does not.
  return c / (-b + std::sqrt(disc));
}
}  // namespace

CylinderIndex::CylinderIndex(const std::vector<Circle>& cylinders, double cell_size) : count_(cylinders.size()) {
  if (!(cell_size > 0.0) || !std::isfinite(cell_size))
    throw std::invalid_argument("CylinderIndex: cell size must be a positive finite number");
  h_ = cell_size;
  if (cylinders.empty()) {
    start_.assign(1, 0);
    return;
  }
  fit_grid(cylinders);
  list_cylinders(cylinders);
  compute_clearance();
}

void CylinderIndex::fit_grid(const std::vector<Circle>& cylinders) {
  double xmin = kInf, ymin = kInf, xmax = -kInf, ymax = -kInf;
  for (const Circle& c : cylinders) {
    if (!std::isfinite(c.center.x) || !std::isfinite(c.center.y) || !std::isfinite(c.radius) || c.radius <= 0.0)
      throw std::invalid_argument("CylinderIndex: a cylinder has a non-finite position or a radius <= 0");
    xmin = std::min(xmin, c.center.x - c.radius);
    ymin = std::min(ymin, c.center.y - c.radius);
    xmax = std::max(xmax, c.center.x + c.radius);
    ymax = std::max(ymax, c.center.y + c.radius);
  }
  // Cell edges on multiples of the cell size keep the BARN lattice (cell edges at multiples of
  // 0.15 m) aligned with the grid. Huge worlds coarsen the grid instead of exhausting memory.
  // The cell counts stay in double until they are known to fit: a cylinder at 4e8 m would give
  // more cells than an int holds (converting such a double to int is undefined behaviour).
  if (!std::isfinite(xmax - xmin) || !std::isfinite(ymax - ymin))
    throw std::invalid_argument("CylinderIndex: the cylinders span more than a double can hold");
  const double max_cells = static_cast<double>(std::clamp(kCellsPerCylinder * cylinders.size(), kMinCells, kMaxCells));
  while (true) {
    x0_ = std::floor(xmin / h_) * h_;
    y0_ = std::floor(ymin / h_) * h_;
    const double wx = std::max(1.0, std::ceil((xmax - x0_) / h_));
    const double wy = std::max(1.0, std::ceil((ymax - y0_) / h_));
    if (wx * wy <= max_cells) {
      nx_ = static_cast<int>(wx);
      ny_ = static_cast<int>(wy);
      break;
    }
    h_ *= 2.0;
  }
  inv_h_ = 1.0 / h_;
}

template <typename F>
void CylinderIndex::for_each_cell_touching(const Circle& c, F&& emit) const {
  // A cylinder is listed in each cell its disc overlaps or touches. Touching matters on the BARN
  // lattice: a ray running exactly along a cell edge (x = -2.25 at the start, say) never enters
  // the cell of a cylinder tangent to that edge, so the tangent cylinder must be listed on the
  // ray's side too. One cell of slack each way: the exact test below decides, rounding in
  // floor() must not.
  const int i0 = cell_of(std::floor((c.center.x - c.radius - x0_) * inv_h_) - 1.0, nx_);
  const int i1 = cell_of(std::floor((c.center.x + c.radius - x0_) * inv_h_) + 1.0, nx_);
  const int j0 = cell_of(std::floor((c.center.y - c.radius - y0_) * inv_h_) - 1.0, ny_);
  const int j1 = cell_of(std::floor((c.center.y + c.radius - y0_) * inv_h_) + 1.0, ny_);
  const double reach = c.radius * (1.0 + 1e-9);
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const double cx0 = x0_ + i * h_, cy0 = y0_ + j * h_;
      const double dx = std::max({cx0 - c.center.x, 0.0, c.center.x - (cx0 + h_)});
      const double dy = std::max({cy0 - c.center.y, 0.0, c.center.y - (cy0 + h_)});
      if (dx * dx + dy * dy <= reach * reach) emit(j * nx_ + i);
    }
}

void CylinderIndex::list_cylinders(const std::vector<Circle>& cylinders) {
  // Compressed rows (CSR): count each cell's entries, prefix-sum the counts into row starts, then
  // place the entries; every cell's list then lies in one contiguous run of items_.
  std::vector<std::uint32_t> counts(static_cast<std::size_t>(nx_) * ny_ + 1, 0);
  for (const Circle& c : cylinders) for_each_cell_touching(c, [&](int k) { ++counts[static_cast<std::size_t>(k) + 1]; });
  for (std::size_t k = 1; k < counts.size(); ++k) counts[k] += counts[k - 1];
  start_ = counts;
  items_.resize(start_.back());
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t n = 0; n < cylinders.size(); ++n) {
    const Circle& c = cylinders[n];
    const int home = cell_of((c.center.y - y0_) * inv_h_, ny_) * nx_ + cell_of((c.center.x - x0_) * inv_h_, nx_);
    const Item item{c.center.x, c.center.y, c.radius, c.radius * c.radius, static_cast<int>(n), false};
    bool placed_home = false;
    for_each_cell_touching(c, [&](int k) {
      Item& slot = items_[fill[static_cast<std::size_t>(k)]++];
      slot = item;
      slot.home = k == home;
      placed_home = placed_home || slot.home;
    });
    if (!placed_home) throw std::logic_error("CylinderIndex: a cylinder is not listed in its own cell");
    unique_.push_back(item);
    max_radius_ = std::max(max_radius_, c.radius);
  }
}

void CylinderIndex::compute_clearance() {
  // Clearance in whole cells: every cylinder lies inside the cells that list it, so a cell at
  // Chebyshev distance m from the nearest listing cell is at least (m - 1) cells from any
  // surface. Two chamfer passes give the exact Chebyshev distance transform.
  const int big = nx_ + ny_ + 2;  // more than any Chebyshev distance in the grid
  std::vector<int> m(static_cast<std::size_t>(nx_) * ny_);
  for (std::size_t k = 0; k < m.size(); ++k) m[k] = start_[k] == start_[k + 1] ? big : 0;
  const auto relax = [&](int ci, int cj, int ni, int nj) {
    if (ni < 0 || ni >= nx_ || nj < 0 || nj >= ny_) return;
    int& here = m[static_cast<std::size_t>(cj) * nx_ + ci];
    here = std::min(here, m[static_cast<std::size_t>(nj) * nx_ + ni] + 1);
  };
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) {
      relax(i, j, i - 1, j);
      relax(i, j, i - 1, j - 1);
      relax(i, j, i, j - 1);
      relax(i, j, i + 1, j - 1);
    }
  for (int j = ny_ - 1; j >= 0; --j)
    for (int i = nx_ - 1; i >= 0; --i) {
      relax(i, j, i + 1, j);
      relax(i, j, i + 1, j + 1);
      relax(i, j, i, j + 1);
      relax(i, j, i - 1, j + 1);
    }
  clear_.resize(m.size());
  for (std::size_t k = 0; k < m.size(); ++k) clear_[k] = static_cast<float>(std::max(0, m[k] - 1) * h_ * (1.0 - 1e-6));
  leap_min_ = static_cast<float>(h_);
}

double CylinderIndex::raycast(Vec2 o, Vec2 d, double max_range) const {
  if (items_.empty() || !(max_range > 0.0)) return kInf;
  // Clip the ray to the grid's box (slab method).
  const double bx0 = x0_, bx1 = x0_ + nx_ * h_, by0 = y0_, by1 = y0_ + ny_ * h_;
  double t0 = 0.0, t1 = max_range;
  if (d.x != 0.0) {
    const double inv = 1.0 / d.x;
    double ta = (bx0 - o.x) * inv, tb = (bx1 - o.x) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  } else if (o.x < bx0 || o.x > bx1) {
    return kInf;
  }
  if (d.y != 0.0) {
    const double inv = 1.0 / d.y;
    double ta = (by0 - o.y) * inv, tb = (by1 - o.y) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  } else if (o.y < by0 || o.y > by1) {
    return kInf;
  }
  if (t0 > t1) return kInf;

  const int si = d.x > 0.0 ? 1 : -1, sj = d.y > 0.0 ? 1 : -1;
  const double inv_dx = d.x != 0.0 ? 1.0 / d.x : 0.0, inv_dy = d.y != 0.0 ? 1.0 / d.y : 0.0;
  const double dtx = d.x != 0.0 ? h_ * std::abs(inv_dx) : kInf;
  const double dty = d.y != 0.0 ? h_ * std::abs(inv_dy) : kInf;
  int i = 0, j = 0;
  double tx = kInf, ty = kInf;
  // (Re)starts the cell walk at ray parameter t: the cell holding o + t d and its exit times.
  const auto enter = [&](double t) {
    i = cell_of((o.x + d.x * t - x0_) * inv_h_, nx_);
    j = cell_of((o.y + d.y * t - y0_) * inv_h_, ny_);
    tx = d.x != 0.0 ? (x0_ + (i + (si > 0 ? 1 : 0)) * h_ - o.x) * inv_dx : kInf;
    ty = d.y != 0.0 ? (y0_ + (j + (sj > 0 ? 1 : 0)) * h_ - o.y) * inv_dy : kInf;
  };
  enter(t0);
  double t_enter = t0;

  // The nearest root found so far; it is final once it lies before the current cell's exit,
  // since any nearer surface would have been listed in a cell already visited.
  double best = kInf;
  const auto result = [&] { return best <= max_range ? best : kInf; };
  while (true) {
    const std::size_t k = static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(i);
    const std::uint32_t first = start_[k], last = start_[k + 1];
    if (first == last && clear_[k] >= leap_min_) {
      // Open space: no surface lies within clear_[k] of any point of this cell, so the ray can
      // leap that far and resume the walk there (empty-space skipping).
      t_enter += clear_[k];
      if (t_enter > t1) return result();
      enter(t_enter);
      continue;
    }
    for (std::uint32_t n = first; n < last; ++n) {
      const Item& it = items_[n];
      const double fx = o.x - it.x, fy = o.y - it.y;
      const double c = fx * fx + fy * fy - it.r2;
      if (c <= 0.0) return 0.0;
      best = std::min(best, ray_circle_root(fx, fy, d.x, d.y, it.r2, c));
    }
    const double t_exit = std::min(tx, ty);
    if (best <= t_exit) return result();
    if (t_exit > t1) return result();
    t_enter = t_exit;
    if (tx < ty) {
      i += si;
      if (i < 0 || i >= nx_) return result();
      tx += dtx;
    } else {
      j += sj;
      if (j < 0 || j >= ny_) return result();
      ty += dty;
    }
  }
}

void CylinderIndex::raycast_fan(Vec2 o, double first_angle, double increment, std::span<const double> dir_x,
                                std::span<const double> dir_y, double max_range, std::span<double> out) const {
  const std::size_t n = out.size();
  if (dir_x.size() != n || dir_y.size() != n || !(increment > 0.0) ||
      increment * static_cast<double>(n > 0 ? n - 1 : 0) > 2.0 * std::numbers::pi + 1e-9)
    throw std::invalid_argument("CylinderIndex::raycast_fan: directions and outputs must match, 0 < increment, span <= 2 pi");
  std::fill(out.begin(), out.end(), kInf);
  if (n == 0 || items_.empty() || !(max_range > 0.0) || !std::isfinite(o.x) || !std::isfinite(o.y)) return;
  const double inv_inc = 1.0 / increment, two_pi = 2.0 * std::numbers::pi;
  const double last_beam = static_cast<double>(n - 1), span = increment * last_beam;
  const double first = wrap_angle(first_angle);

  bool inside = false;
  const auto visit = [&](const Item& it) {
    const double fx = o.x - it.x, fy = o.y - it.y;
    const double dist2 = fx * fx + fy * fy;
    const double c = dist2 - it.r2;
    if (c <= 0.0) {
      inside = true;
      return;
    }
    const double dist = std::sqrt(dist2);
    if (dist - it.r > max_range) return;  // every root is at least dist - r
    // Bearing of the centre relative to the first ray, in [0, 2 pi), and the half-width of the
    // cylinder's angular extent. Rays within one increment of that extent are tested exactly;
    // the margin dwarfs the bearing's error (2e-6 rad against 6.5e-3 for the UST-10).
    double rel = fast_atan2(-fy, -fx) - first;
    if (rel < 0.0) rel += two_pi;
    if (rel >= two_pi) rel -= two_pi;
    const double half = std::asin(std::min(1.0, it.r / dist));
    const auto sweep = [&](double centre) {
      const double lo = (centre - half) * inv_inc - 1.0, hi = (centre + half) * inv_inc + 1.0;
      if (hi < 0.0 || lo > last_beam) return;
      // Truncation of the clamped, non-negative values: one more ray of margin at the low end.
      const std::size_t i0 = static_cast<std::size_t>(std::max(lo, 0.0));
      const std::size_t i1 = static_cast<std::size_t>(std::min(hi, last_beam));
      for (std::size_t i = i0; i <= i1; ++i) out[i] = std::min(out[i], ray_circle_root(fx, fy, dir_x[i], dir_y[i], it.r2, c));
    };
    sweep(rel);
    if (rel + half > two_pi - 2.0 * increment) sweep(rel - two_pi);              // extent crosses the first ray
    if (rel - half < span - two_pi + 2.0 * increment) sweep(rel + two_pi);      // near-full fans only
  };
  // Cylinders whose home cell lies within reach of the origin; all of them when the reach covers
  // the grid (BARN worlds and a 30 m laser).
  const double reach = max_range + 2.0 * max_radius_ + h_;
  const double bx0 = o.x - reach, bx1 = o.x + reach, by0 = o.y - reach, by1 = o.y + reach;
  if (bx0 <= x0_ && by0 <= y0_ && bx1 >= x0_ + nx_ * h_ && by1 >= y0_ + ny_ * h_) {
    for (const Item& it : unique_) visit(it);
  } else {
    for_each_in_box(bx0, by0, bx1, by1, [&](const Item& it) {
      if (it.home) visit(it);
      return false;
    });
  }
  for (double& r : out)
    if (inside) r = 0.0;
    else if (r > max_range) r = kInf;
}

template <typename F>
bool CylinderIndex::for_each_in_box(double xmin, double ymin, double xmax, double ymax, F&& f) const {
  if (items_.empty()) return false;
  const double sx0 = (xmin - x0_) * inv_h_, sx1 = (xmax - x0_) * inv_h_;
  const double sy0 = (ymin - y0_) * inv_h_, sy1 = (ymax - y0_) * inv_h_;
  if (!(sx1 >= 0.0 && sy1 >= 0.0 && sx0 < nx_ && sy0 < ny_)) return false;  // also rejects NaN
  const int i0 = cell_of(sx0, nx_), i1 = cell_of(sx1, nx_), j0 = cell_of(sy0, ny_), j1 = cell_of(sy1, ny_);
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(i);
      for (std::uint32_t n = start_[k], e = start_[k + 1]; n < e; ++n)
        if (f(items_[n])) return true;
    }
  return false;
}

bool CylinderIndex::intersects_rectangle(const Pose2& pose, const RectangleFootprint& rect, int* which) const {
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const double hl = rect.half_length(), hw = rect.half_width();
  // A hair of margin so that rounding in the cell arithmetic never drops a touching disc.
  const double ex = std::abs(c) * hl + std::abs(s) * hw + 1e-6, ey = std::abs(s) * hl + std::abs(c) * hw + 1e-6;
  return for_each_in_box(pose.x - ex, pose.y - ey, pose.x + ex, pose.y + ey, [&](const Item& it) {
    const double dx = it.x - pose.x, dy = it.y - pose.y;
    const double lx = std::abs(c * dx + s * dy) - hl, ly = std::abs(-s * dx + c * dy) - hw;
    const double qx = std::max(lx, 0.0), qy = std::max(ly, 0.0);
    if (qx * qx + qy * qy > it.r2) return false;
    if (which) *which = it.index;
    return true;
  });
}

double CylinderIndex::clearance(const Pose2& pose, const RectangleFootprint& rect, double search_radius) const {
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const double hl = rect.half_length(), hw = rect.half_width();
  const double ex = std::abs(c) * hl + std::abs(s) * hw + search_radius;
  const double ey = std::abs(s) * hl + std::abs(c) * hw + search_radius;
  double best = kInf;
  for_each_in_box(pose.x - ex, pose.y - ey, pose.x + ex, pose.y + ey, [&](const Item& it) {
    const double dx = it.x - pose.x, dy = it.y - pose.y;
    const double lx = std::abs(c * dx + s * dy) - hl, ly = std::abs(-s * dx + c * dy) - hw;
    // Signed distance from the centre to the rectangle, minus the radius.
    const double outside = std::hypot(std::max(lx, 0.0), std::max(ly, 0.0));
    const double inside = std::min(std::max(lx, ly), 0.0);
    const double dist = outside + inside - it.r;
    if (dist <= search_radius) best = std::min(best, dist);
    return false;
  });
  return best;
}

}  // namespace ddpnav
