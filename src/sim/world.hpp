// A navigation world: cylinders, start, goal, reference path and the harness's optimal time.
// Loaded from BARN text files, original Gazebo SDF + .npy, or generated (gen:SEED).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "geometry/geometry.hpp"

namespace ddpnav {

class WorldError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What a cylinder is in a BARN world (the text format's `kind` column).
enum class CylinderKind : char { containment = 'C', border = 'B', obstacle = 'O' };

/// A cell of the 30 x 30 BARN grid.
struct GridCell {
  int row = 0;
  int col = 0;
  constexpr bool operator==(const GridCell&) const = default;
};

struct World {
  std::string name;              // "barn:0", "gen:42", or the file path
  std::vector<Circle> cylinders; // all collision cylinders (containment, border, obstacles)
  Pose2 start{-2.25, 3.0, 1.57};
  Vec2 goal{-2.25, 13.0};
  std::vector<Vec2> reference_path;  // harness frame (x = 0.15 row - 4.575, y = 0.15 col + 5.075)
  double path_length = 0.0;      // start -> path -> goal, harness transform (m)
  double optimal_time = 0.0;     // path_length / 2 m/s (s)
  /// Parallel to `cylinders` when known (BARN and generated worlds); empty for hand-made worlds.
  std::vector<CylinderKind> cylinder_kinds;
  /// The reference path as grid cells (BARN and generated worlds; empty otherwise).
  std::vector<GridCell> reference_cells;
};

/// Resolves a world name: a file path (.txt or .world), "barn:N" (needs barn_dir: a BARN Challenge
/// checkout or the plain-text folder), or "gen:SEED". Throws WorldError naming the file and problem.
World load_world(const std::string& spec, const std::string& barn_dir = "");

/// The BARN layout (barn/README.md): 0.15 m cells, cylinder lattice, harness transform and rules.
namespace barn {
inline constexpr int grid_rows = 30;
inline constexpr int grid_cols = 30;
inline constexpr double cell_size = 0.15;        // m
inline constexpr double cylinder_radius = 0.075; // m
inline constexpr double harness_speed = 2.0;     // m/s: OT = path length / 2 (run.py)
inline constexpr Pose2 start_pose{-2.25, 3.0, 1.57};
inline constexpr Vec2 goal{-2.25, 13.0};

/// Centre of the cylinder of cell (row, col): x = -4.425 + 0.15 row, y = 5.175 + 0.15 col.
constexpr Vec2 lattice_position(int row, int col) { return {-4.425 + cell_size * row, 5.175 + cell_size * col}; }
/// The harness's transform for path length: x = 0.15 row - 4.575, y = 0.15 col + 5.075.
constexpr Vec2 harness_position(int row, int col) { return {cell_size * row - 4.575, cell_size * col + 5.075}; }
/// The 96 containment cylinders common to all BARN worlds (back wall at y = 0.075, side walls at
/// x = -0.075 and x = -4.425 for y = 0.225 ... 5.025), generated as the BARN world writer does.
std::vector<Circle> containment_cylinders();
}  // namespace barn

/// |start - p_first| + sum of segments + |p_last - goal|; |goal - start| for an empty path.
double harness_path_length(Vec2 start, const std::vector<Vec2>& path, Vec2 goal);

/// Sets reference_cells, reference_path (harness transform), path_length and optimal_time.
void set_reference_path(World& world, const std::vector<GridCell>& cells);

/// Text world (`x y radius kind row col` lines); its path is ../paths/path_N.txt from the worlds dir.
World load_text_world(const std::string& world_file);
/// Gazebo SDF world; its path is path_files/path_N.npy beside it.
World load_gazebo_world(const std::string& world_file);

/// A C-order int64 array from an NPY file (v1, v2 or v3 header; dtype '<i8'; fortran_order False).
struct NpyInt64Array {
  std::vector<std::size_t> shape;
  std::vector<std::int64_t> values;  // row-major
};
/// Throws WorldError naming the file on a bad magic, version, dtype, order, shape or size.
NpyInt64Array read_npy_int64(const std::string& path);
/// Reads a BARN path file: shape (n, 2), rows (row, col) within the 30 x 30 grid.
std::vector<GridCell> read_npy_path(const std::string& path);

/// Test and tool helper: a world from explicit cylinders with the harness start and goal. The
/// reference path (harness frame) defaults to none, so OT = |goal - start| / 2 = 5 s.
World make_world_from_cylinders(std::vector<Circle> cylinders, std::string name = "custom",
                                std::vector<Vec2> reference_path = {});
/// The BARN frame with nothing in it but the 96 containment cylinders (an open field ahead).
World make_containment_only_world();

/// The largest |coordinate| (and radius) a world may hold, in metres. BARN worlds span 10 m; a
/// value beyond 100 km is a broken file, and bounding it keeps grid and pixel arithmetic in range.
inline constexpr double kMaxWorldCoordinate = 1e5;

/// Throws WorldError if the start position lies inside (or on) a cylinder, a value is not finite, or
/// a coordinate lies beyond kMaxWorldCoordinate.
void check_world(const World& world);

}  // namespace ddpnav
