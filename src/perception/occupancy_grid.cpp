#include "perception/occupancy_grid.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#include "perception/scan_processing.hpp"

namespace ddpnav {
namespace {

// Every grid takes its occupancy stamps from one counter, so that a stamp names one state of one
// grid (copies share the state they copied, and so may share its stamp).
std::atomic<std::uint64_t> g_next_stamp{1};

// Flipped cells kept per scan: a 720-beam scan flips a few dozen once the map has settled, a few
// hundred on its first look at a dense obstacle field.
constexpr std::size_t kChangedCapacity = 4096;

}  // namespace

const ParamTable<OccupancyGridConfig>& occupancy_grid_params() {
  using C = OccupancyGridConfig;
  static const ParamTable<C> table = {
      {"resolution", &C::resolution, 0.01, 2.0},
      {"width", &C::width, 1.0, 500.0},
      {"height", &C::height, 1.0, 500.0},
      {"max_ray_range", &C::max_ray_range, 0.1, 100.0},
      {"hit_log_odds", &C::hit_log_odds, 0.01, 10.0},
      {"miss_log_odds", &C::miss_log_odds, -10.0, 0.0},
      {"occupied_threshold", &C::occupied_threshold, -10.0, 10.0},
      {"min_log_odds", &C::min_log_odds, -50.0, 0.0},
      {"max_log_odds", &C::max_log_odds, 0.0, 50.0},
  };
  return table;
}

OccupancyGridConfig OccupancyGridConfig::from_config(const ConfigNode& section) {
  const OccupancyGridConfig c = read_params(section, occupancy_grid_params());
  if (c.occupied_threshold < c.min_log_odds || c.occupied_threshold >= c.max_log_odds)
    throw ConfigError(section.file() + ": key '" + section.qualified("occupied_threshold") +
                      "': must lie in [min_log_odds, max_log_odds)");
  return c;
}

OccupancyGrid::OccupancyGrid(const OccupancyGridConfig& config) : config_(config) {
  if (!(config.resolution > 0.0) || !std::isfinite(config.resolution) || !(config.width >= config.resolution) ||
      !(config.height >= config.resolution) || !std::isfinite(config.width) || !std::isfinite(config.height) ||
      !std::isfinite(config.origin.x) || !std::isfinite(config.origin.y) || !(config.max_ray_range > 0.0) ||
      !(config.min_log_odds <= 0.0) || !(config.max_log_odds >= 0.0))
    throw std::invalid_argument("OccupancyGrid: need finite resolution > 0, width/height >= resolution, max_ray_range > 0");
  nx_ = static_cast<int>(std::ceil(config.width / config.resolution - 1e-9));
  ny_ = static_cast<int>(std::ceil(config.height / config.resolution - 1e-9));
  if (static_cast<double>(nx_) * ny_ > 64e6) throw std::invalid_argument("OccupancyGrid: grid too large");
  const std::size_t cells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
  log_odds_.assign(cells, 0.0f);
  visit_.assign(cells, 0);
  beam_cells_.reserve(2048);
  changed_.reserve(kChangedCapacity);
  // The largest float not above the threshold: for the float cells, log_odds > threshold_ then
  // says exactly what log_odds > occupied_threshold says in double.
  threshold_ = static_cast<float>(config.occupied_threshold);
  if (static_cast<double>(threshold_) > config.occupied_threshold)
    threshold_ = std::nextafter(threshold_, -std::numeric_limits<float>::infinity());
  new_stamp();
}

void OccupancyGrid::new_stamp() { occupancy_stamp_ = g_next_stamp.fetch_add(1, std::memory_order_relaxed); }

void OccupancyGrid::note_flip(std::size_t cell) {
  if (changed_.size() < changed_.capacity()) changed_.push_back(static_cast<std::int32_t>(cell));
  else changed_overflow_ = true;
}

void OccupancyGrid::grow_bounds(std::size_t cell) {
  const int x = static_cast<int>(cell % static_cast<std::size_t>(nx_)), y = static_cast<int>(cell / static_cast<std::size_t>(nx_));
  if (bound_x1_ < bound_x0_) {
    bound_x0_ = bound_x1_ = x;
    bound_y0_ = bound_y1_ = y;
    return;
  }
  bound_x0_ = std::min(bound_x0_, x);
  bound_x1_ = std::max(bound_x1_, x);
  bound_y0_ = std::min(bound_y0_, y);
  bound_y1_ = std::max(bound_y1_, y);
}

bool OccupancyGrid::occupied_bounds(int& x0, int& y0, int& x1, int& y1) const {
  if (bound_x1_ < bound_x0_) return false;
  x0 = bound_x0_;
  y0 = bound_y0_;
  x1 = bound_x1_;
  y1 = bound_y1_;
  return true;
}

void OccupancyGrid::set_log_odds(int ix, int iy, float value) {
  const std::size_t c = index(ix, iy);
  log_odds_[c] = value;
  if (value > threshold_) grow_bounds(c);
  ++revision_;
  new_stamp();
}

void OccupancyGrid::clear() {
  std::fill(log_odds_.begin(), log_odds_.end(), 0.0f);
  std::fill(visit_.begin(), visit_.end(), 0u);
  scan_id_ = 0;
  ++revision_;
  changed_.clear();
  changed_overflow_ = false;
  bound_x0_ = bound_y0_ = 0;
  bound_x1_ = bound_y1_ = -1;
  new_stamp();
}

void OccupancyGrid::recenter(Vec2 center) {
  config_.origin = {center.x - 0.5 * nx_ * config_.resolution, center.y - 0.5 * ny_ * config_.resolution};
  clear();
}

bool OccupancyGrid::to_cell(Vec2 p, int& ix, int& iy) const {
  const double fx = std::floor((p.x - config_.origin.x) / config_.resolution);
  const double fy = std::floor((p.y - config_.origin.y) / config_.resolution);
  if (!(fx >= 0.0 && fy >= 0.0 && fx < nx_ && fy < ny_)) return false;  // also false for NaN
  ix = static_cast<int>(fx);
  iy = static_cast<int>(fy);
  return true;
}

Vec2 OccupancyGrid::cell_center(int ix, int iy) const {
  return {config_.origin.x + (ix + 0.5) * config_.resolution, config_.origin.y + (iy + 0.5) * config_.resolution};
}

void OccupancyGrid::trace_ray(int x0, int y0, int x1, int y1, bool skip_last) {
  // Bresenham over cells (8-connected: max(|dx|, |dy|) + 1 of them); cells outside the grid are
  // stepped over, not stopped at, so a laser that has left the grid still clears where its rays
  // come back in.
  const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
  const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  const float miss = static_cast<float>(config_.miss_log_odds);
  const float lo = static_cast<float>(config_.min_log_odds);
  const std::uint32_t untouched_below = hit_mark(), done = done_mark();
  const int cells = std::max(dx, -dy) + (skip_last ? 0 : 1);
  auto miss_cell = [&](std::size_t c) {
    if (visit_[c] >= untouched_below) return;  // hit by this scan, or already missed
    visit_[c] = done;
    const float before = log_odds_[c];
    log_odds_[c] = std::max(lo, before + miss);
    if (before > threshold_ && !(log_odds_[c] > threshold_)) note_flip(c);
  };
  int err = dx + dy;
  if (in_bounds(x0, y0) && in_bounds(x1, y1)) {
    // The whole line lies in the (convex) grid: no bounds checks, the index moves by strides.
    const std::ptrdiff_t stride_x = sx, stride_y = static_cast<std::ptrdiff_t>(sy) * nx_;
    std::ptrdiff_t c = static_cast<std::ptrdiff_t>(index(x0, y0));
    for (int i = 0; i < cells; ++i) {
      miss_cell(static_cast<std::size_t>(c));
      const int e2 = 2 * err;
      if (e2 >= dy) {
        err += dy;
        c += stride_x;
      }
      if (e2 <= dx) {
        err += dx;
        c += stride_y;
      }
    }
    return;
  }
  int x = x0, y = y0;
  for (int i = 0; i < cells; ++i) {
    if (in_bounds(x, y)) miss_cell(index(x, y));
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y += sy;
    }
  }
}

namespace {
// The cell index along one axis of the point at coordinate v, for a grid whose origin is at
// `origin` and whose cells are 1 / inv wide; unbounded, since a beam may end outside the grid.
int scan_cell(double v, double origin, double inv) { return static_cast<int>(std::floor((v - origin) * inv)); }
// A beam end this close (in cells) to a cell edge is placed by the direct cos and sin: about 500
// times the worst difference between the two ways within their bounds (under 2e-9 cells at 200 cells a metre).
constexpr double kEdgeGuard = 1e-6;
}  // namespace

void OccupancyGrid::integrate_scan(const LaserScan& scan, const Pose2& base_pose) {
  validate_scan_fields(scan);
  if (++scan_id_ >= (1u << 31)) {  // the marks would wrap and collide with stale ones
    std::fill(visit_.begin(), visit_.end(), 0u);
    scan_id_ = 1;
  }
  const Pose2 laser = base_pose.compose(scan.mount);
  // A pose we cannot place (non-finite, or absurdly far from the map) carries no usable rays, and
  // its cell indices would overflow.
  const double far = 1e6 + config_.width + config_.height;
  if (!(std::abs(laser.x - config_.origin.x) < far && std::abs(laser.y - config_.origin.y) < far && std::isfinite(laser.yaw)))
    return;
  ++revision_;
  changed_.clear();
  changed_overflow_ = false;
  const double inv = 1.0 / config_.resolution;
  find_beam_ends(scan, laser, inv);
  trace_free_space(scan_cell(laser.x, config_.origin.x, inv), scan_cell(laser.y, config_.origin.y, inv));
  apply_hits();
  if (!changed_.empty() || changed_overflow_) new_stamp();
}

void OccupancyGrid::find_beam_ends(const LaserScan& scan, const Pose2& laser, double inv) {
  const double clear_range = std::min(scan.range_max, config_.max_ray_range);
  const std::size_t n = scan.ranges.size();
  if (beam_cos_.size() != n || !(scan.angle_min == beam_angle_min_) || !(scan.angle_increment == beam_angle_increment_)) {
    beam_cos_.resize(n);
    beam_sin_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      beam_cos_[i] = std::cos(scan.angle(i));
      beam_sin_[i] = std::sin(scan.angle(i));
    }
    beam_angle_min_ = scan.angle_min;
    beam_angle_increment_ = scan.angle_increment;
  }
  // Turning the beams is used within the bounds its error bound was made for (cells of 5 mm or more, yaw within 100 rad,
  // the laser within 10 km of the grid origin, beams up to 100 m); the direct cos and sin elsewhere.
  const bool turn = turned_beams_ && inv <= 200.0 && std::abs(laser.yaw) <= 100.0 && std::abs(laser.x - config_.origin.x) <= 1e4 &&
                    std::abs(laser.y - config_.origin.y) <= 1e4 && clear_range <= 100.0 && config_.max_ray_range <= 100.0 &&
                    std::abs(scan.angle_min) <= 100.0 && std::abs(scan.angle(n == 0 ? 0 : n - 1)) <= 100.0;
  const double cos_yaw = std::cos(laser.yaw), sin_yaw = std::sin(laser.yaw);
  // The end of beam i and whether it is a hit; false return: the beam carries no information.
  auto beam_end = [&](std::size_t i, int& ex, int& ey, bool& hit) {
    const double r = scan.ranges[i];
    if (std::isnan(r) || r < 0.0) return false;
    double length;
    if (r >= scan.range_max) {
      length = clear_range;
      hit = false;
    } else if (r < scan.range_min) {
      return false;
    } else if (r > config_.max_ray_range) {
      length = config_.max_ray_range;
      hit = false;
    } else {
      length = r;
      hit = true;
    }
    if (turn) {
      // cos and sin of yaw + angle(i) by the angle sum: they differ from cos(a) and sin(a) below
      // by less than 1e-13 (a's rounding, at most ulp(100), and a few ulps of arithmetic), so a
      // beam end moves by far less than the guard; where the cell could still differ (a beam end
      // within the guard of a cell edge), the direct computation decides.
      const double c = cos_yaw * beam_cos_[i] - sin_yaw * beam_sin_[i];
      const double s = sin_yaw * beam_cos_[i] + cos_yaw * beam_sin_[i];
      const double tx = (laser.x + length * c - config_.origin.x) * inv, ty = (laser.y + length * s - config_.origin.y) * inv;
      if (std::floor(tx - kEdgeGuard) == std::floor(tx + kEdgeGuard) && std::floor(ty - kEdgeGuard) == std::floor(ty + kEdgeGuard)) {
        ex = static_cast<int>(std::floor(tx));
        ey = static_cast<int>(std::floor(ty));
        return true;
      }
    }
    const double a = laser.yaw + scan.angle(i);
    ex = scan_cell(laser.x + length * std::cos(a), config_.origin.x, inv);
    ey = scan_cell(laser.y + length * std::sin(a), config_.origin.y, inv);
    return true;
  };
  // Beam ends once per scan (the passes of trace_free_space and apply_hits reuse them); kind 0 =
  // ignored, 1 = clear only, 2 = hit. The scratch keeps its capacity, so this allocates only for a
  // longer scan than before.
  beam_cells_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    BeamCell& b = beam_cells_[i];
    bool hit = false;
    b.kind = beam_end(i, b.x, b.y, hit) ? (hit ? 2 : 1) : 0;
  }
}

void OccupancyGrid::trace_free_space(int lx, int ly) {
  // Hits first, so that this scan's own rays cannot clear a cell it also saw as an obstacle.
  for (const BeamCell& b : beam_cells_)
    if (b.kind == 2 && in_bounds(b.x, b.y)) visit_[index(b.x, b.y)] = hit_mark();
  // Neighbouring beams often end in the same cell (0.375 degrees apart is 5 cm at 8 m): the same
  // line again would find every cell already missed.
  const BeamCell* previous = nullptr;
  for (const BeamCell& b : beam_cells_) {
    if (b.kind == 0) continue;
    if (previous == nullptr || b.x != previous->x || b.y != previous->y || b.kind != previous->kind)
      trace_ray(lx, ly, b.x, b.y, b.kind == 2);
    previous = &b;
  }
}

void OccupancyGrid::apply_hits() {
  // Once per cell however many beams end there (the mark says whether it is still pending): a
  // cell's evidence grows by one hit per scan, not by one per beam.
  const float hit_lo = static_cast<float>(config_.hit_log_odds);
  const float hi = static_cast<float>(config_.max_log_odds);
  for (const BeamCell& b : beam_cells_) {
    if (b.kind != 2 || !in_bounds(b.x, b.y)) continue;
    const std::size_t c = index(b.x, b.y);
    if (visit_[c] != hit_mark()) continue;  // already applied for this scan
    visit_[c] = done_mark();
    const float before = log_odds_[c];
    log_odds_[c] = std::min(hi, before + hit_lo);
    if (!(before > threshold_) && log_odds_[c] > threshold_) {
      note_flip(c);
      grow_bounds(c);
    }
  }
}

}  // namespace ddpnav
