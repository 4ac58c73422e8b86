#include "navigation/global_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>


namespace ddpnav {

const ParamTable<GlobalPlannerConfig>& global_planner_params() {
  using C = GlobalPlannerConfig;
  static const ParamTable<C> table = {
      {"inflation_radius", &C::inflation_radius, 0.0, 5.0},
      {"cost_range", &C::cost_range, 0.0, 20.0},
      {"cost_weight", &C::cost_weight, 0.0, 1000.0},
      {"cost_decay", &C::cost_decay, 0.0, 100.0},
      {"max_expansions", &C::max_expansions, 0, 100000000},
  };
  return table;
}

GlobalPlannerConfig GlobalPlannerConfig::from_config(const ConfigNode& section) {
  return read_params(section, global_planner_params());
}

GlobalPlanner::GlobalPlanner(const GlobalPlannerConfig& config) : config_(config) {
  if (!(config.inflation_radius >= 0.0) || !(config.cost_range >= 0.0) || !(config.cost_weight >= 0.0) ||
      !(config.cost_decay >= 0.0) || config.max_expansions < 0)
    throw std::invalid_argument("GlobalPlanner: radii, cost weight and decay must be >= 0, max_expansions >= 0");
}

void GlobalPlanner::reserve(std::size_t cells) {
  // Cells outside the obstacle window are never written by compute_costs: they start far and free.
  step_factor_.assign(cells, 1.0f);
  keep_out_.assign(cells, kFarCells2);
  keep_out_count_ = 0;
  dist2_.assign(cells, kFarCells2);
  window_ = {};
  costs_stamp_ = 0;
  if (nodes_.size() < cells) {
    nodes_.assign(cells, Node{});
    search_id_ = 0;
  }
  heap_.reserve(4 * cells);
  reverse_.reserve(cells);
}

void GlobalPlanner::add_keep_out(const OccupancyGrid& grid, Vec2 centre, double radius) {
  const std::size_t cells = static_cast<std::size_t>(grid.width_cells()) * static_cast<std::size_t>(grid.height_cells());
  if (keep_out_.size() != cells) reserve(cells);
  if (!std::isfinite(centre.x) || !std::isfinite(centre.y) || !(radius > 0.0)) return;
  grid.for_each_cell_within(centre, radius, [&](std::size_t cell, double d2) {
    keep_out_[cell] = std::min(keep_out_[cell], static_cast<float>(d2));
  });
  ++keep_out_count_;
}

void GlobalPlanner::clear_keep_outs() {
  if (keep_out_count_ == 0) return;
  std::fill(keep_out_.begin(), keep_out_.end(), kFarCells2);
  keep_out_count_ = 0;
}

namespace {
// Row-major index of cell (ix, iy) in a grid `row` cells wide.
inline std::size_t cell_at(int ix, int iy, std::size_t row) {
  return static_cast<std::size_t>(iy) * row + static_cast<std::size_t>(ix);
}
}  // namespace

void GlobalPlanner::compute_costs(const OccupancyGrid& grid) {
  // The same obstacles as last time (the stamp names them): the costs still hold.
  if (grid.occupancy_stamp() == costs_stamp_) return;
  costs_stamp_ = grid.occupancy_stamp();
  refresh_factor_table(grid.resolution());
  const Window w = obstacle_window(grid);
  const bool covers = window_.empty() || (!w.empty() && w.x0 <= window_.x0 && w.y0 <= window_.y0 && w.x1 >= window_.x1 &&
                                          w.y1 >= window_.y1);
  if (!covers) {  // the obstacles shrank (a cleared map): reset what the old window wrote
    std::fill(step_factor_.begin(), step_factor_.end(), 1.0f);
    std::fill(dist2_.begin(), dist2_.end(), kFarCells2);
  }
  window_ = w;
  if (w.empty()) return;
  // Exact squared Euclidean distance (in cells) to the nearest occupied cell by the separable
  // transform of Felzenszwalb and Huttenlocher: a column sweep, then per row the lower envelope of
  // parabolas. Every occupied cell lies inside the window, so inside it the distances are exact.
  column_distances(grid, w);
  row_distances(grid.width_cells(), w);
  step_factors_from_distances(grid.width_cells(), w);
}

void GlobalPlanner::refresh_factor_table(double h) {
  // Features are cell centres, so a squared distance is an integer number of squared cells: the
  // step factor comes from a table instead of an exp() per cell. The table changes only with the
  // resolution (the config is fixed), so it is built on the first call and kept.
  const double far = config_.inflation_radius + config_.cost_range;
  const std::size_t table_size = static_cast<std::size_t>(std::ceil(far * far / (h * h))) + 2;
  if (factor_table_.size() == table_size && table_resolution_ == h) return;
  factor_table_.resize(table_size);
  table_resolution_ = h;
  for (std::size_t k = 0; k < table_size; ++k) {
    const double d = std::sqrt(static_cast<double>(k)) * h;
    factor_table_[k] = d < config_.inflation_radius - 1e-9 ? -1.0f
                       : d < far ? static_cast<float>(1.0 + config_.cost_weight *
                                                                  std::exp(-config_.cost_decay * (d - config_.inflation_radius)))
                                 : 1.0f;
  }
}

GlobalPlanner::Window GlobalPlanner::obstacle_window(const OccupancyGrid& grid) const {
  // Only cells within reach of an occupied cell can cost more than free space; the window is the
  // box of every cell occupied so far, grown by that reach, and the rest of the grid stays free.
  Window w;
  int bx0, by0, bx1, by1;
  if (grid.occupied_bounds(bx0, by0, bx1, by1)) {
    const double far = config_.inflation_radius + config_.cost_range;
    const int reach = static_cast<int>(std::ceil(far / grid.resolution())) + 1;
    const int nx = grid.width_cells(), ny = grid.height_cells();
    w = {std::max(bx0 - reach, 0), std::max(by0 - reach, 0), std::min(bx1 + reach, nx - 1), std::min(by1 + reach, ny - 1)};
  }
  return w;
}

void GlobalPlanner::column_distances(const OccupancyGrid& grid, const Window& w) {
  // Per column, the distance to the nearest occupied cell above or below (a sweep each way),
  // squared: the row pass then needs only the squared values.
  const std::size_t row = static_cast<std::size_t>(grid.width_cells());
  for (int ix = w.x0; ix <= w.x1; ++ix) {
    int last = -1;
    for (int iy = w.y0; iy <= w.y1; ++iy) {
      const std::size_t c = cell_at(ix, iy, row);
      if (grid.occupied_cell(c)) last = iy;
      dist2_[c] = last < 0 ? kFarCells2 : static_cast<float>(iy - last);
    }
    last = -1;
    for (int iy = w.y1; iy >= w.y0; --iy) {
      const std::size_t c = cell_at(ix, iy, row);
      if (dist2_[c] == 0.0f) last = iy;
      float d = dist2_[c];
      if (last >= 0) d = std::min(d, static_cast<float>(last - iy));
      dist2_[c] = d >= kFarCells2 ? kFarCells2 : d * d;
    }
  }
}

void GlobalPlanner::row_distances(int nx, const Window& w) {
  // Per row, the lower envelope of the parabolas (x - q)^2 + column distance^2 of q gives each
  // cell's exact squared distance; the row is copied first because it is overwritten in place.
  const std::size_t row = static_cast<std::size_t>(nx);
  const int wn = w.x1 - w.x0 + 1;
  envelope_vertex_.resize(static_cast<std::size_t>(nx));
  envelope_bound_.resize(static_cast<std::size_t>(nx) + 1);
  row_.resize(static_cast<std::size_t>(nx));
  for (int iy = w.y0; iy <= w.y1; ++iy) {
    float* out = dist2_.data() + cell_at(w.x0, iy, row);  // window-local column q is grid column w.x0 + q
    std::copy(out, out + wn, row_.begin());
    int k = -1;
    for (int q = 0; q < wn; ++q) {
      const float fq = row_[static_cast<std::size_t>(q)];
      if (fq >= kFarCells2) continue;
      float s = -std::numeric_limits<float>::infinity();
      while (k >= 0) {
        const int v = envelope_vertex_[static_cast<std::size_t>(k)];
        s = ((fq + static_cast<float>(q) * q) - (row_[static_cast<std::size_t>(v)] + static_cast<float>(v) * v)) /
            (2.0f * static_cast<float>(q - v));
        if (s > envelope_bound_[static_cast<std::size_t>(k)]) break;
        --k;
      }
      ++k;
      envelope_vertex_[static_cast<std::size_t>(k)] = q;
      envelope_bound_[static_cast<std::size_t>(k)] = k == 0 ? -std::numeric_limits<float>::infinity() : s;
      envelope_bound_[static_cast<std::size_t>(k) + 1] = std::numeric_limits<float>::infinity();
    }
    if (k < 0) continue;  // nothing occupied in any column's reach: the row stays far
    int j = 0;
    for (int x = 0; x < wn; ++x) {
      while (envelope_bound_[static_cast<std::size_t>(j) + 1] < static_cast<float>(x)) ++j;
      const int v = envelope_vertex_[static_cast<std::size_t>(j)];
      const float dx = static_cast<float>(x - v);
      out[x] = dx * dx + row_[static_cast<std::size_t>(v)];
    }
  }
}

void GlobalPlanner::step_factors_from_distances(int nx, const Window& w) {
  // Squared distances are whole squared cells (up to float rounding, hence the + 0.5): a table
  // look-up; beyond the table's last entry the cell is free space.
  const std::size_t row = static_cast<std::size_t>(nx);
  const float last = static_cast<float>(factor_table_.size() - 1);
  for (int iy = w.y0; iy <= w.y1; ++iy) {
    for (std::size_t c = cell_at(w.x0, iy, row), end = cell_at(w.x1, iy, row) + 1; c < end; ++c) {
      const float k = dist2_[c];
      step_factor_[c] = k >= last ? 1.0f : factor_table_[static_cast<std::size_t>(k + 0.5f)];
    }
  }
}

namespace {
// Orders the A* heap as a min-heap on f, ties broken on h (the entry nearer the goal first).
struct HeapLess {
  template <class Entry>
  bool operator()(const Entry& a, const Entry& b) const {
    return a.f > b.f || (a.f == b.f && a.h > b.h);
  }
};
}  // namespace

/// What one A* search holds fixed: the grid's shape, the goal cell and the step lengths.
struct GlobalPlanner::SearchFrame {
  int nx, ny;
  int gx, gy;  // goal cell
  std::int32_t goal_cell;
  float h, diag;        // straight and diagonal step, m
  float climb_factor;   // step factor from one blocked cell to a farther-from-obstacle blocked one
  std::uint32_t id;     // search id marking the nodes this search touched

  /// Octile distance to the goal: admissible, since every step costs at least its length.
  float heuristic(int x, int y) const {
    const float dx = static_cast<float>(std::abs(x - gx)), dy = static_cast<float>(std::abs(y - gy));
    return h * (std::max(dx, dy) - std::min(dx, dy)) + diag * std::min(dx, dy);
  }
};

GlobalPlanResult GlobalPlanner::plan(const OccupancyGrid& grid, Vec2 start, Vec2 goal, std::vector<Vec2>& path) {
  GlobalPlanResult result;
  result.partial = true;
  path.clear();
  const int nx = grid.width_cells(), ny = grid.height_cells();
  const std::size_t cells = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  if (step_factor_.size() != cells) reserve(cells);
  int sx, sy;
  if (!grid.to_cell(start, sx, sy)) return result;  // start outside the map: nothing to plan on
  compute_costs(grid);
  int gx, gy;
  const bool goal_inside = goal_cell(grid, goal, sx, sy, gx, gy);
  if (++search_id_ == 0) {  // the ids wrapped: old marks could pass for this search's
    std::fill(nodes_.begin(), nodes_.end(), Node{});
    search_id_ = 1;
  }
  const float h = static_cast<float>(grid.resolution());
  const SearchFrame frame{nx, ny, gx, gy, gy * nx + gx, h, static_cast<float>(std::numbers::sqrt2) * h,
                          static_cast<float>(1.0 + 10.0 * (config_.cost_weight + 1.0)), search_id_};
  bool reached = false;
  const std::int32_t end_cell = search(frame, sy * nx + sx, static_cast<int>(cells), result.expansions, reached);
  trace_path(grid, start, end_cell, path);
  result.reached_goal = reached && goal_inside;
  result.partial = !result.reached_goal;
  if (result.reached_goal) {
    if (path.size() > 1) path.back() = goal;  // end exactly at the goal, not its cell centre
    else path.push_back(goal);
  }
  result.length = path_length(path);
  return result;
}

bool GlobalPlanner::goal_cell(const OccupancyGrid& grid, Vec2 goal, int sx, int sy, int& gx, int& gy) {
  if (grid.to_cell(goal, gx, gy)) return true;
  // A goal outside the grid is aimed at through the grid cell nearest to it. Clamped while still
  // a double: converting a NaN or a value beyond int's range (a goal at 1e300 m) to int is
  // undefined behaviour (UBSan found the NaN case). A non-finite goal has no nearest cell: its
  // cell is the start's, so the search ends at once and the path is the start alone.
  const double h = grid.resolution();
  const auto cell = [h](double v, double origin, int n) {
    return static_cast<int>(std::clamp(std::floor((v - origin) / h), 0.0, static_cast<double>(n - 1)));
  };
  if (std::isfinite(goal.x) && std::isfinite(goal.y)) {
    gx = cell(goal.x, grid.origin().x, grid.width_cells());
    gy = cell(goal.y, grid.origin().y, grid.height_cells());
  } else {
    gx = sx, gy = sy;
  }
  return false;
}

std::int32_t GlobalPlanner::search(const SearchFrame& s, std::int32_t start_cell, int cells, int& expansions,
                                   bool& reached) {
  // A* from start_cell; when the goal is not reached (unreachable, or max_expansions spent) the
  // search ends at the expanded cell nearest the goal by the heuristic (cheapest among equals),
  // which is where the best partial path leads.
  heap_.clear();
  nodes_[static_cast<std::size_t>(start_cell)] = {0.0f, -1, s.id, 0};
  const float h0 = s.heuristic(start_cell % s.nx, start_cell / s.nx);
  heap_.push_back({h0, h0, start_cell});
  std::int32_t best_cell = start_cell;
  float best_h = h0, best_g = 0.0f;
  const int max_exp = config_.max_expansions > 0 ? config_.max_expansions : cells;
  reached = false;
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), HeapLess{});
    const HeapEntry top = heap_.back();
    heap_.pop_back();
    Node& here = nodes_[static_cast<std::size_t>(top.cell)];
    if (here.closed == s.id) continue;  // a stale duplicate
    here.closed = s.id;
    ++expansions;
    if (top.h < best_h || (top.h == best_h && here.g < best_g)) {
      best_h = top.h;
      best_g = here.g;
      best_cell = top.cell;
    }
    if (top.cell == s.goal_cell) {
      reached = true;
      return s.goal_cell;
    }
    if (expansions >= max_exp) break;
    relax_neighbours(s, top.cell, here.g);
  }
  return best_cell;
}

// inline: it runs once per expansion, and a member function (external linkage) is otherwise kept
// as a call: BM_GlobalPlanBarn/0 (A* alone) took 337 us that way against 311 us before the split
// and 298 us inlined (minimum CPU time of 15 runs each, on the loaded 2-core machine).
inline void GlobalPlanner::relax_neighbours(const SearchFrame& s, std::int32_t cell, float g_here) {
  static constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static constexpr int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  const std::size_t c = static_cast<std::size_t>(cell);
  const std::size_t row = static_cast<std::size_t>(s.nx);
  const int x = cell % s.nx, y = cell / s.nx;
  const float factor_here = step_factor_[c];
  const float d2_here = dist2_[c];
  for (int k = 0; k < 8; ++k) {  // k >= 4: the diagonals
    const int x2 = x + kDx[k], y2 = y + kDy[k];
    if (x2 < 0 || y2 < 0 || x2 >= s.nx || y2 >= s.ny) continue;
    const std::size_t n = static_cast<std::size_t>(y2) * row + static_cast<std::size_t>(x2);
    Node& next = nodes_[n];
    if (next.closed == s.id) continue;
    if (keep_out_[n] < kFarCells2 && !(keep_out_[c] < kFarCells2 && keep_out_[n] > keep_out_[c])) continue;
    float factor = step_factor_[n];
    if (factor < 0.0f) {
      // Blocked, unless both cells are blocked and the move leads away from the obstacle: the
      // robot (or a start estimate) inside the inflation must still be able to climb out.
      if (!(factor_here < 0.0f && dist2_[n] >= d2_here)) continue;
      factor = s.climb_factor;
    }
    if (k >= 4) {  // no corner cutting past blocked cells
      const std::size_t side_a = static_cast<std::size_t>(y) * row + static_cast<std::size_t>(x2);
      const std::size_t side_b = static_cast<std::size_t>(y2) * row + static_cast<std::size_t>(x);
      if ((step_factor_[side_a] < 0.0f || step_factor_[side_b] < 0.0f) && factor_here >= 0.0f) continue;
    }
    const float step = (k >= 4 ? s.diag : s.h) * 0.5f * (factor + std::max(factor_here, 1.0f));
    const float g2 = g_here + step;
    if (next.visit == s.id && g2 >= next.g) continue;
    next.visit = s.id;
    next.g = g2;
    next.parent = cell;
    const float h2 = s.heuristic(x2, y2);
    heap_.push_back({g2 + h2, h2, static_cast<std::int32_t>(n)});
    std::push_heap(heap_.begin(), heap_.end(), HeapLess{});
  }
}

void GlobalPlanner::trace_path(const OccupancyGrid& grid, Vec2 start, std::int32_t end_cell, std::vector<Vec2>& path) {
  // The parents lead back from end_cell to the start; reverse_ keeps them so that path is
  // written start first without a second pass over it.
  const int nx = grid.width_cells();
  reverse_.clear();
  for (std::int32_t c = end_cell; c >= 0; c = nodes_[static_cast<std::size_t>(c)].parent) reverse_.push_back(c);
  path.push_back(start);
  // Skip the start cell's centre (the robot's own position replaces it).
  for (std::size_t i = reverse_.size() - 1; i-- > 0;) {
    const std::int32_t c = reverse_[i];
    path.push_back(grid.cell_center(c % nx, c / nx));
  }
}

double path_length(const std::vector<Vec2>& path) {
  double len = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) len += distance(path[i - 1], path[i]);
  return len;
}

double distance_to_path(const std::vector<Vec2>& path, Vec2 p) {
  if (path.empty()) return std::numeric_limits<double>::infinity();
  double best2 = (path.front() - p).squared_norm();
  for (std::size_t i = 0; i + 1 < path.size(); ++i)
    best2 = std::min(best2, (closest_point_on_segment(p, path[i], path[i + 1]) - p).squared_norm());
  return std::sqrt(best2);
}

Vec2 point_ahead_on_path(const std::vector<Vec2>& path, Vec2 robot, double lookahead, int* nearest_segment) {
  if (nearest_segment) *nearest_segment = 0;
  if (path.empty()) return robot;
  if (path.size() == 1) return path.front();
  std::size_t best_seg = 0;
  Vec2 best_point = path.front();
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Vec2 q = closest_point_on_segment(robot, path[i], path[i + 1]);
    const double d2 = (q - robot).squared_norm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best_seg = i;
      best_point = q;
    }
  }
  if (nearest_segment) *nearest_segment = static_cast<int>(best_seg);
  double remaining = std::max(lookahead, 0.0);
  Vec2 from = best_point;
  for (std::size_t i = best_seg + 1; i < path.size(); ++i) {
    const double seg = distance(from, path[i]);
    if (seg >= remaining && seg > 0.0) return from + (path[i] - from) * (remaining / seg);
    remaining -= seg;
    from = path[i];
  }
  return path.back();
}

}  // namespace ddpnav
