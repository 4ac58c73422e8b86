// The global planner: A* over the scan-built occupancy grid, 8-connected, with the robot's radius
// as C-space inflation and a cost that rises near obstacles (navfn-like), so paths keep to the
// middle of gaps. Unknown cells are free; an unreachable goal gives the best partial path.
#pragma once

#include <cstdint>
#include <vector>

#include "config/config.hpp"
#include "config/param_table.hpp"
#include "geometry/geometry.hpp"
#include "perception/occupancy_grid.hpp"

namespace ddpnav {

// No defaults (members are zero until read): navigation.yaml's `global_planner` values, declared
// once in global_planner_params().
struct GlobalPlannerConfig {
  double inflation_radius{};  // m: cells whose centre is closer to an occupied cell are blocked
  double cost_range{};         // m beyond inflation_radius over which obstacles add cost
  double cost_weight{};        // extra cost per metre at the inflation boundary (1 = double length)
  double cost_decay{};         // 1/m: the extra cost is cost_weight exp(-cost_decay (d - inflation_radius))
  int max_expansions{};          // bound on A* expansions per plan (0: the whole grid)
  /// Reads a `global_planner` section (all fields; inflation_radius may be overridden by the navigator).
  static GlobalPlannerConfig from_config(const ConfigNode& section);
};

/// The `global_planner` keys, members and ranges (one declaration; from_config walks it).
const ParamTable<GlobalPlannerConfig>& global_planner_params();

struct GlobalPlanResult {
  bool reached_goal = false;  // the path ends at the goal
  bool partial = false;       // the goal was unreachable (or outside the grid): path to the nearest reachable cell
  int expansions = 0;
  double length = 0.0;        // m, along the returned path
};

class GlobalPlanner {
 public:
  explicit GlobalPlanner(const GlobalPlannerConfig& config);

  /// Plans from start to goal on `grid` (odometry frame). `path` is cleared and filled from the
  /// start to the goal (or to the reachable cell nearest the goal). Never throws for geometry; an
  /// empty path means the start lies outside the grid. Allocation-free once the buffers have grown
  /// to the grid's size (the first call, or construction with reserve()).
  GlobalPlanResult plan(const OccupancyGrid& grid, Vec2 start, Vec2 goal, std::vector<Vec2>& path);
  /// Sizes the internal buffers for a grid of `cells` cells.
  void reserve(std::size_t cells);

  const GlobalPlannerConfig& config() const { return config_; }

  /// Keep-out zones: cells whose centre lies within `radius` of `centre` are blocked for every
  /// later plan, whatever the map says (the navigator closes a gap the robot failed to pass). A
  /// search that starts in a zone may leave it (moving away from its centre), never enter one.
  /// The zones are cells of `grid`: clear them when the grid moves.
  void add_keep_out(const OccupancyGrid& grid, Vec2 centre, double radius);
  void clear_keep_outs();
  int keep_out_count() const { return keep_out_count_; }
  /// Squared obstacle distance of each cell in the last plan, in cells^2 (multiply by the grid's
  /// resolution squared for m^2), row-major; exact within inflation_radius + cost_range of an
  /// occupied cell, and 1e20 where no cell is occupied or (possibly) beyond that reach. For drawing
  /// and tests.
  const std::vector<float>& obstacle_distance_squared() const { return dist2_; }

 private:
  struct HeapEntry {
    float f;
    float h;
    std::int32_t cell;
  };
  /// Inclusive cell box; empty when x1 < x0.
  struct Window {
    int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
    bool empty() const { return x1 < x0 || y1 < y0; }
  };
  static constexpr float kFarCells2 = 1e20f;
  /// Recomputes obstacle distances and step factors, unless the grid's obstacles are those of the
  /// last call (same occupancy stamp).
  void compute_costs(const OccupancyGrid& grid);
  // compute_costs' steps, in order: the distance-to-factor table, the box of cells obstacles can
  // reach, the column and row passes of the distance transform, then the factors.
  void refresh_factor_table(double resolution);
  Window obstacle_window(const OccupancyGrid& grid) const;
  void column_distances(const OccupancyGrid& grid, const Window& w);
  void row_distances(int nx, const Window& w);
  void step_factors_from_distances(int nx, const Window& w);

  GlobalPlannerConfig config_;
  std::vector<float> dist2_;             // per cell: squared distance (cells^2) to the nearest occupied cell
  std::vector<int> envelope_vertex_;     // distance-transform scratch, one row
  std::vector<float> envelope_bound_;
  std::vector<float> row_;
  std::vector<float> step_factor_;       // per cell: 1 + extra cost, or < 0 when blocked
  // per cell: squared distance (m^2) to the centre of the nearest keep-out zone holding it, or
  // kFarCells2 outside every zone; a search inside a zone may only move away from its centre
  std::vector<float> keep_out_;
  int keep_out_count_ = 0;
  std::vector<float> factor_table_;      // step factor by squared distance in cells
  double table_resolution_ = 0.0;
  /// One cell's search state, together so that a neighbour costs one cache line, not four.
  struct Node {
    float g = 0.0f;
    std::int32_t parent = -1;
    std::uint32_t visit = 0;   // search id when g was set
    std::uint32_t closed = 0;  // search id when expanded
  };
  std::vector<Node> nodes_;
  std::vector<HeapEntry> heap_;
  std::vector<std::int32_t> reverse_;    // path reconstruction scratch
  std::uint32_t search_id_ = 0;
  std::uint64_t costs_stamp_ = 0;        // occupancy stamp the costs were computed for (0: none)
  Window window_;                        // cells the last cost computation wrote

  // plan's steps: the goal's cell, the A* search and its neighbour relaxation, the path back.
  struct SearchFrame;
  static bool goal_cell(const OccupancyGrid& grid, Vec2 goal, int sx, int sy, int& gx, int& gy);
  std::int32_t search(const SearchFrame& s, std::int32_t start_cell, int cells, int& expansions, bool& reached);
  void relax_neighbours(const SearchFrame& s, std::int32_t cell, float g_here);
  void trace_path(const OccupancyGrid& grid, Vec2 start, std::int32_t end_cell, std::vector<Vec2>& path);
};

/// The point at arc length `lookahead` along `path`, measured from the point of the path nearest
/// to `robot` (projected onto the segments). If the path is shorter, its last point. Empty path:
/// `robot`. `nearest_segment` (optional) receives the segment index of the projection.
Vec2 point_ahead_on_path(const std::vector<Vec2>& path, Vec2 robot, double lookahead, int* nearest_segment = nullptr);

/// Distance from p to the nearest point of the polyline (a single point: to it); infinity for an
/// empty path.
double distance_to_path(const std::vector<Vec2>& path, Vec2 p);

/// Length of a polyline.
double path_length(const std::vector<Vec2>& path);

}  // namespace ddpnav
