#include "sim/generator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <queue>

#include "sim/random.hpp"

namespace ddpnav {

namespace {

constexpr int R = barn::grid_rows;
constexpr int C = barn::grid_cols;
constexpr int kMaxAttempts = 100000;
constexpr std::uint64_t kGeneratorStream = 0x67656e;  // "gen"

inline int at(int r, int c) { return r * C + c; }

/// Diagonal moves need both side cells free; that rule is shared by the connectivity check and A*.
bool can_move(const std::vector<std::uint8_t>& cs, int r, int c, int dr, int dc) {
  const int nr = r + dr, nc = c + dc;
  if (nr < 0 || nr >= R || nc < 0 || nc >= C || cs[at(nr, nc)]) return false;
  if (dr != 0 && dc != 0 && (cs[at(r + dr, c)] || cs[at(r, c + dc)])) return false;
  return true;
}

constexpr std::array<std::array<int, 2>, 8> kMoves{{{-1, 0}, {1, 0}, {0, -1}, {0, 1}, {-1, -1}, {-1, 1}, {1, -1}, {1, 1}}};

}  // namespace

void smooth_barn_grid(const std::vector<std::uint8_t>& in, std::vector<std::uint8_t>& out) {
  out = in;
  for (int r = 0; r < R; ++r) {
    for (int c = 0; c < C; ++c) {
      int filled = 0;
      for (int i = r - 1; i <= r + 1; ++i) {
        for (int j = c - 1; j <= c + 1; ++j) {
          if (i == r && j == c) continue;
          if (i < 0 || i >= R) ++filled;             // beyond the side walls: solid
          else if (j >= 0 && j < C) filled += in[at(i, j)];  // beyond entry/exit: open
        }
      }
      if (filled >= 5) out[at(r, c)] = 1;
      else if (filled <= 1) out[at(r, c)] = 0;
    }
  }
}

std::vector<std::uint8_t> barn_cspace(const std::vector<std::uint8_t>& grid) {
  std::vector<std::uint8_t> cs(static_cast<std::size_t>(R * C), 0);
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c) {
      bool blocked = false;
      for (int i = std::max(0, r - 2); i <= std::min(R - 1, r + 2) && !blocked; ++i)
        for (int j = std::max(0, c - 2); j <= std::min(C - 1, c + 2) && !blocked; ++j) blocked = grid[at(i, j)] != 0;
      cs[at(r, c)] = blocked ? 1 : 0;
    }
  return cs;
}

std::vector<GridCell> cspace_astar(const std::vector<std::uint8_t>& cs, GridCell from, GridCell to) {
  const auto inside = [](GridCell g) { return g.row >= 0 && g.row < R && g.col >= 0 && g.col < C; };
  if (!inside(from) || !inside(to) || cs[at(from.row, from.col)] || cs[at(to.row, to.col)]) return {};
  const auto octile = [](int dr, int dc) {
    dr = std::abs(dr);
    dc = std::abs(dc);
    return std::sqrt(2.0) * std::min(dr, dc) + std::abs(dr - dc);
  };
  std::vector<double> g(static_cast<std::size_t>(R * C), INFINITY);
  std::vector<int> parent(static_cast<std::size_t>(R * C), -1);
  std::vector<std::uint8_t> closed(static_cast<std::size_t>(R * C), 0);
  using Entry = std::pair<double, int>;  // (f, cell): ties broken by cell index, so the result is unique
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  const int start = at(from.row, from.col), goal = at(to.row, to.col);
  g[start] = 0.0;
  open.push({octile(from.row - to.row, from.col - to.col), start});
  while (!open.empty()) {
    const int cur = open.top().second;
    open.pop();
    if (closed[cur]) continue;
    closed[cur] = 1;
    if (cur == goal) break;
    const int r = cur / C, c = cur % C;
    for (const auto& m : kMoves) {
      if (!can_move(cs, r, c, m[0], m[1])) continue;
      const int n = at(r + m[0], c + m[1]);
      const double ng = g[cur] + ((m[0] != 0 && m[1] != 0) ? std::sqrt(2.0) : 1.0);
      if (ng < g[n]) {
        g[n] = ng;
        parent[n] = cur;
        open.push({ng + octile(r + m[0] - to.row, c + m[1] - to.col), n});
      }
    }
  }
  if (!closed[goal]) return {};
  std::vector<GridCell> path;
  for (int n = goal; n != -1; n = parent[n]) path.push_back({n / C, n % C});
  std::reverse(path.begin(), path.end());
  return path;
}

namespace {

/// One random map as BARN draws it: each inner cell filled with probability `fill` and the side
/// walls solid, then `iterations` passes of the smoothing automaton; the walls are set once more
/// after them, so that the map is closed whatever the automaton did.
void draw_barn_grid(RandomStream& rng, double fill, int iterations, std::vector<std::uint8_t>& grid,
                    std::vector<std::uint8_t>& scratch) {
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c) grid[at(r, c)] = (r == 0 || r == R - 1) ? 1 : (rng.uniform() < fill ? 1 : 0);
  for (int k = 0; k < iterations; ++k) {
    smooth_barn_grid(grid, scratch);
    grid.swap(scratch);
  }
  for (int c = 0; c < C; ++c) grid[at(0, c)] = grid[at(R - 1, c)] = 1;
}

/// Labels the connected free C-space regions (the moves A* may take), so that a start and an
/// end drawn from one region are sure to be joined by a path.
void label_regions(const std::vector<std::uint8_t>& cs, std::vector<int>& label) {
  std::fill(label.begin(), label.end(), -1);
  int regions = 0;
  std::vector<int> stack;
  for (int s = 0; s < R * C; ++s) {
    if (cs[s] || label[s] >= 0) continue;
    label[s] = regions;
    stack.assign(1, s);
    while (!stack.empty()) {
      const int cur = stack.back();
      stack.pop_back();
      for (const auto& m : kMoves) {
        const int r = cur / C, c = cur % C;
        if (!can_move(cs, r, c, m[0], m[1])) continue;
        const int n = at(r + m[0], c + m[1]);
        if (label[n] < 0) label[n] = regions, stack.push_back(n);
      }
    }
    ++regions;
  }
}

/// The reference path of a map: a start row on column 0 drawn among those whose region reaches
/// the last column, an end row drawn from that region's cells there, and A* between them. Empty
/// when no region joins the two edges (the map is drawn again).
std::vector<GridCell> draw_reference_path(RandomStream& rng, const std::vector<std::uint8_t>& cs,
                                          const std::vector<int>& label) {
  std::vector<int> entries;
  for (int r = 0; r < R; ++r) {
    const int s = at(r, 0);
    if (cs[s]) continue;
    for (int r2 = 0; r2 < R; ++r2)
      if (!cs[at(r2, C - 1)] && label[at(r2, C - 1)] == label[s]) {
        entries.push_back(r);
        break;
      }
  }
  if (entries.empty()) return {};
  const int start_row = entries[rng.below(entries.size())];
  std::vector<int> exits;
  for (int r2 = 0; r2 < R; ++r2)
    if (!cs[at(r2, C - 1)] && label[at(r2, C - 1)] == label[at(start_row, 0)]) exits.push_back(r2);
  const int end_row = exits[rng.below(exits.size())];
  return cspace_astar(cs, {start_row, 0}, {end_row, C - 1});
}

/// The world's cylinders for a filled grid, as the BARN world writer places them (containment
/// first, then one cylinder per filled cell it keeps); counts the obstacle cylinders and the
/// filled inner cells for GeneratorInfo.
void add_grid_cylinders(const std::vector<std::uint8_t>& grid, World& w, int& obstacles, int& inner_filled) {
  for (int r = 0; r < R; ++r) {
    for (int c = 0; c < C; ++c) {
      if (!grid[at(r, c)]) continue;
      if (r > 0 && r < R - 1) ++inner_filled;
      // The BARN world writer skips a cell whose 8 neighbours are all inside the map and filled.
      bool surrounded = true;
      for (int i = r - 1; i <= r + 1 && surrounded; ++i)
        for (int j = c - 1; j <= c + 1 && surrounded; ++j)
          if (i < 0 || i >= R || j < 0 || j >= C || !grid[at(i, j)]) surrounded = false;
      if (surrounded) continue;
      const bool border = r == 0 || r == R - 1;
      w.cylinders.push_back({barn::lattice_position(r, c), barn::cylinder_radius});
      w.cylinder_kinds.push_back(border ? CylinderKind::border : CylinderKind::obstacle);
      if (!border) ++obstacles;
    }
  }
}

}  // namespace

World generate_world(std::uint64_t seed, GeneratorInfo* info) {
  static constexpr std::array<double, 4> kFills{0.15, 0.20, 0.25, 0.30};
  static constexpr std::array<int, 3> kIterations{2, 3, 4};
  RandomStream rng(seed, kGeneratorStream);
  const double fill = kFills[rng.below(kFills.size())];
  const int iterations = kIterations[rng.below(kIterations.size())];

  // Maps are drawn until one has a C-space path between the edges (one stream: the draws of the
  // rejected maps fix the next one, so a seed names one world).
  std::vector<std::uint8_t> grid(static_cast<std::size_t>(R * C)), next;
  std::vector<std::uint8_t> cs;
  std::vector<GridCell> path;
  std::vector<int> label(static_cast<std::size_t>(R * C));
  int attempts = 0;
  while (path.empty()) {
    if (++attempts > kMaxAttempts)
      throw WorldError("gen:" + std::to_string(seed) + ": no map with a C-space path from column 0 to column 29 in " +
                       std::to_string(kMaxAttempts) + " attempts");
    draw_barn_grid(rng, fill, iterations, grid, next);
    cs = barn_cspace(grid);
    label_regions(cs, label);
    path = draw_reference_path(rng, cs, label);
  }

  World w;
  w.name = "gen:" + std::to_string(seed);
  w.cylinders = barn::containment_cylinders();
  w.cylinder_kinds.assign(w.cylinders.size(), CylinderKind::containment);
  int obstacles = 0, inner_filled = 0;
  add_grid_cylinders(grid, w, obstacles, inner_filled);
  set_reference_path(w, path);
  check_world(w);
  if (info) {
    info->initial_fill = fill;
    info->smoothing_iterations = iterations;
    info->attempts = attempts;
    info->grid = grid;
    info->cspace = cs;
    info->fill_inner = inner_filled / double((R - 2) * C);
    info->obstacle_cylinders = obstacles;
  }
  return w;
}

}  // namespace ddpnav
