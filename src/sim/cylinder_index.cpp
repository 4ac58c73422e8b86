#include "sim/cylinder_index.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ddpnav {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kMaxCells = std::size_t(1) << 22;
}  // namespace

CylinderIndex::CylinderIndex(const std::vector<Circle>& cylinders, double cell_size) : count_(cylinders.size()) {
  if (!(cell_size > 0.0) || !std::isfinite(cell_size))
    throw std::invalid_argument("CylinderIndex: cell size must be a positive finite number");
  h_ = cell_size;
  if (cylinders.empty()) {
    start_.assign(1, 0);
    return;
  }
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
  while (true) {
    x0_ = std::floor(xmin / h_) * h_;
    y0_ = std::floor(ymin / h_) * h_;
    nx_ = std::max(1, static_cast<int>(std::ceil((xmax - x0_) / h_)));
    ny_ = std::max(1, static_cast<int>(std::ceil((ymax - y0_) / h_)));
    if (static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_) <= kMaxCells) break;
    h_ *= 2.0;
  }
  inv_h_ = 1.0 / h_;

  // A cylinder is listed in each cell its disc overlaps or touches. Touching matters on the BARN
  // lattice: a ray running exactly along a cell edge (x = -2.25 at the start, say) never enters
  // the cell of a cylinder tangent to that edge, so the tangent cylinder must be listed on the
  // ray's side too.
  const auto cells_of = [&](const Circle& c, auto&& emit) {
    // One cell of slack each way: the exact test below decides, rounding in floor() must not.
    const int i0 = std::clamp(static_cast<int>(std::floor((c.center.x - c.radius - x0_) * inv_h_)) - 1, 0, nx_ - 1);
    const int i1 = std::clamp(static_cast<int>(std::floor((c.center.x + c.radius - x0_) * inv_h_)) + 1, 0, nx_ - 1);
    const int j0 = std::clamp(static_cast<int>(std::floor((c.center.y - c.radius - y0_) * inv_h_)) - 1, 0, ny_ - 1);
    const int j1 = std::clamp(static_cast<int>(std::floor((c.center.y + c.radius - y0_) * inv_h_)) + 1, 0, ny_ - 1);
    const double reach = c.radius * (1.0 + 1e-9);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const double cx0 = x0_ + i * h_, cy0 = y0_ + j * h_;
        const double dx = std::max({cx0 - c.center.x, 0.0, c.center.x - (cx0 + h_)});
        const double dy = std::max({cy0 - c.center.y, 0.0, c.center.y - (cy0 + h_)});
        if (dx * dx + dy * dy <= reach * reach) emit(j * nx_ + i);
      }
  };
  std::vector<std::uint32_t> counts(static_cast<std::size_t>(nx_) * ny_ + 1, 0);
  for (const Circle& c : cylinders) cells_of(c, [&](int k) { ++counts[static_cast<std::size_t>(k) + 1]; });
  for (std::size_t k = 1; k < counts.size(); ++k) counts[k] += counts[k - 1];
  start_ = counts;
  items_.resize(start_.back());
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t n = 0; n < cylinders.size(); ++n) {
    const Circle& c = cylinders[n];
    cells_of(c, [&](int k) {
      items_[fill[static_cast<std::size_t>(k)]++] = {c.center.x, c.center.y, c.radius, c.radius * c.radius,
                                                     static_cast<int>(n)};
    });
  }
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

  const double px = o.x + d.x * t0, py = o.y + d.y * t0;
  int i = std::clamp(static_cast<int>(std::floor((px - x0_) * inv_h_)), 0, nx_ - 1);
  int j = std::clamp(static_cast<int>(std::floor((py - y0_) * inv_h_)), 0, ny_ - 1);
  const int si = d.x > 0.0 ? 1 : -1, sj = d.y > 0.0 ? 1 : -1;
  const double dtx = d.x != 0.0 ? h_ / std::abs(d.x) : kInf;
  const double dty = d.y != 0.0 ? h_ / std::abs(d.y) : kInf;
  double tx = d.x != 0.0 ? (x0_ + (i + (si > 0 ? 1 : 0)) * h_ - o.x) / d.x : kInf;
  double ty = d.y != 0.0 ? (y0_ + (j + (sj > 0 ? 1 : 0)) * h_ - o.y) / d.y : kInf;

  // The nearest root found so far; it is final once it lies before the current cell's exit,
  // since any nearer surface would have been listed in a cell already visited.
  double best = kInf;
  constexpr double kEdge = 1e-9;
  while (true) {
    const std::size_t k = static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(i);
    for (std::uint32_t n = start_[k], e = start_[k + 1]; n < e; ++n) {
      const Item& it = items_[n];
      const double fx = o.x - it.x, fy = o.y - it.y;
      const double c = fx * fx + fy * fy - it.r2;
      if (c <= 0.0) return 0.0;
      const double b = fx * d.x + fy * d.y;
      if (b >= 0.0) continue;  // moving away from the centre while outside: no hit ahead
      // r^2 - (perpendicular distance)^2 rather than b^2 - c, which cancels catastrophically for
      // near-tangent rays far from the cylinder.
      const double px = fx - b * d.x, py = fy - b * d.y;
      const double disc = it.r2 - (px * px + py * py);
      if (disc < 0.0) continue;
      // -b - sqrt(disc) loses digits when the hit is far and grazing; c / (-b + sqrt) does not.
      const double t = c / (-b + std::sqrt(disc));
      best = std::min(best, t);
    }
    const double t_exit = std::min(tx, ty);
    if (best <= t_exit + kEdge) return best <= max_range ? best : kInf;
    if (t_exit > t1) return kInf;
    if (tx < ty) {
      i += si;
      if (i < 0 || i >= nx_) return kInf;
      tx += dtx;
    } else {
      j += sj;
      if (j < 0 || j >= ny_) return kInf;
      ty += dty;
    }
  }
}

template <typename F>
bool CylinderIndex::for_each_in_box(double xmin, double ymin, double xmax, double ymax, F&& f) const {
  if (items_.empty()) return false;
  const int i0 = std::max(0, static_cast<int>(std::floor((xmin - x0_) * inv_h_)));
  const int i1 = std::min(nx_ - 1, static_cast<int>(std::floor((xmax - x0_) * inv_h_)));
  const int j0 = std::max(0, static_cast<int>(std::floor((ymin - y0_) * inv_h_)));
  const int j1 = std::min(ny_ - 1, static_cast<int>(std::floor((ymax - y0_) * inv_h_)));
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
