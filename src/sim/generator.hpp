// BARN-style world generator (gen:SEED): the dataset's 30 x 30 cellular automaton, kept only when a
// 5 x 5-cell robot C-space path joins column 0 to column 29, written out on the BARN cylinder lattice.
#pragma once

#include <cstdint>
#include <vector>

#include "sim/world.hpp"

namespace ddpnav {

/// How a generated world came about (for tests and reports).
struct GeneratorInfo {
  double initial_fill = 0.0;     // one of 0.15, 0.20, 0.25, 0.30
  int smoothing_iterations = 0;  // one of 2, 3, 4
  int attempts = 0;              // maps drawn until one had a C-space path
  std::vector<std::uint8_t> grid;    // 30 x 30 row-major, 1 = filled
  std::vector<std::uint8_t> cspace;  // 30 x 30 row-major, 1 = blocked for the robot centre
  double fill_inner = 0.0;       // filled fraction of rows 1 .. 28 (summary.csv's fill_inner)
  int obstacle_cylinders = 0;    // kind O (summary.csv's n_obst)
};

/// Same seed, same world, on every platform (std::mt19937_64 with our own draws). Throws
/// WorldError if no acceptable map turns up within a generous number of attempts.
World generate_world(std::uint64_t seed, GeneratorInfo* info = nullptr);

/// One smoothing pass of the BARN automaton: a cell fills with >= 5 filled 8-neighbours and
/// empties with <= 1; off-map neighbours above and below count as filled, left and right do not.
void smooth_barn_grid(const std::vector<std::uint8_t>& in, std::vector<std::uint8_t>& out);

/// The robot C-space of a grid: a cell is blocked when any cell of the 5 x 5 block around it is filled.
std::vector<std::uint8_t> barn_cspace(const std::vector<std::uint8_t>& grid);

/// 8-connected A* on a C-space (diagonals only where both side cells are free, so the path never
/// cuts a blocked corner). Returns the cells from `from` to `to`, or nothing if they are not joined.
std::vector<GridCell> cspace_astar(const std::vector<std::uint8_t>& cspace, GridCell from, GridCell to);

}  // namespace ddpnav
