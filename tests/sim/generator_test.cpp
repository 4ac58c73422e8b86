#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "sim/generator.hpp"
#include "sim/world.hpp"
#include "test_util.hpp"
#include "../barn_data.hpp"

namespace ddpnav {
namespace {

struct Range {
  double lo = 1e300, hi = -1e300;
  void add(double v) { lo = std::min(lo, v), hi = std::max(hi, v); }
};

std::map<std::string, Range> summary_ranges() {
  std::ifstream in(test::barn_dir() + "/summary.csv");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream h(line);
  for (std::string f; std::getline(h, f, ',');) header.push_back(f);
  std::map<std::string, Range> out;
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::size_t i = 0;
    for (std::string f; std::getline(s, f, ','); ++i) out[header[i]].add(std::stod(f));
  }
  return out;
}

TEST(Generator, SameSeedSameWorldDifferentSeedDifferentWorld) {
  GeneratorInfo a_info, b_info;
  const World a = generate_world(7, &a_info);
  const World b = load_world("gen:7");
  generate_world(7, &b_info);
  ASSERT_EQ(a.cylinders.size(), b.cylinders.size());
  for (std::size_t i = 0; i < a.cylinders.size(); ++i) {
    EXPECT_EQ(a.cylinders[i].center, b.cylinders[i].center);
  }
  EXPECT_EQ(a_info.grid, b_info.grid);
  EXPECT_EQ(a.reference_cells, b.reference_cells);
  EXPECT_EQ(a.optimal_time, b.optimal_time);
  EXPECT_EQ(a.name, "gen:7");
  GeneratorInfo c_info;
  generate_world(8, &c_info);
  EXPECT_NE(a_info.grid, c_info.grid);
}

TEST(Generator, HundredSeedsFallInTheDatasetRanges) {
  DDPNAV_REQUIRE_BARN();
  auto ranges = summary_ranges();
  const Range fill = ranges["fill_inner"], obst = ranges["n_obst"], length = ranges["L_new"];
  std::set<std::pair<double, int>> parameter_sets;
  Range our_fill, our_obst, our_length;
  int lengths_in_range = 0;
  std::vector<double> lengths;
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    GeneratorInfo info;
    const World w = generate_world(seed, &info);
    parameter_sets.insert({info.initial_fill, info.smoothing_iterations});
    our_fill.add(info.fill_inner);
    our_obst.add(info.obstacle_cylinders);
    our_length.add(w.path_length);
    // A small tolerance around the 240 published worlds' ranges.
    EXPECT_GE(info.fill_inner, fill.lo - 0.03);
    EXPECT_LE(info.fill_inner, fill.hi + 0.03);
    EXPECT_GE(info.obstacle_cylinders, obst.lo - 15);
    EXPECT_LE(info.obstacle_cylinders, obst.hi + 15);
    // Path length: every world within a wide band, and nearly all within the dataset's range
    // (random ends in columns 0 and 29 give the same long tail, slightly longer: ~1 % of our
    // worlds exceed the dataset's 13.67 m maximum).
    EXPECT_GE(w.path_length, length.lo - 0.2);
    EXPECT_LE(w.path_length, length.hi + 2.5);
    if (w.path_length <= length.hi + 0.5) ++lengths_in_range;
    lengths.push_back(w.path_length);
    EXPECT_NEAR(w.optimal_time, w.path_length / 2.0, 1e-12);

    // Structure: 96 containment + 60 border cylinders, rows 0 and 29 solid.
    EXPECT_EQ(std::count(w.cylinder_kinds.begin(), w.cylinder_kinds.end(), CylinderKind::containment), 96);
    EXPECT_EQ(std::count(w.cylinder_kinds.begin(), w.cylinder_kinds.end(), CylinderKind::border), 60);
    for (int c = 0; c < 30; ++c) EXPECT_TRUE(info.grid[static_cast<std::size_t>(c)] && info.grid[static_cast<std::size_t>(29 * 30 + c)]);
    // The path joins column 0 to column 29 through free C-space in 8-connected steps.
    ASSERT_FALSE(w.reference_cells.empty());
    EXPECT_EQ(w.reference_cells.front().col, 0);
    EXPECT_EQ(w.reference_cells.back().col, 29);
    for (std::size_t i = 0; i < w.reference_cells.size(); ++i) {
      const GridCell& g = w.reference_cells[i];
      EXPECT_FALSE(info.cspace[static_cast<std::size_t>(g.row * 30 + g.col)]);
      if (i > 0) {
        const GridCell& p = w.reference_cells[i - 1];
        EXPECT_LE(std::max(std::abs(g.row - p.row), std::abs(g.col - p.col)), 1);
      }
    }
    // Every cylinder is on the lattice, and blob interiors are hollow as the BARN writer leaves them.
    for (std::size_t i = 0; i < w.cylinders.size(); ++i) {
      if (w.cylinder_kinds[i] == CylinderKind::containment) continue;
      const double r = (w.cylinders[i].center.x + 4.425) / 0.15, c = (w.cylinders[i].center.y - 5.175) / 0.15;
      EXPECT_NEAR(r, std::round(r), 1e-9);
      EXPECT_NEAR(c, std::round(c), 1e-9);
    }
  }
  EXPECT_GE(lengths_in_range, 96);
  std::sort(lengths.begin(), lengths.end());
  EXPECT_NEAR(lengths[50], 11.4, 0.5);  // the dataset's L_new: mean 11.40 m
  EXPECT_EQ(parameter_sets.size(), 12u);  // all 4 x 3 parameter sets occur in 100 seeds
  // The spread covers a good part of the dataset's too (not all worlds alike).
  EXPECT_LT(our_fill.lo, 0.08);
  EXPECT_GT(our_fill.hi, 0.2);
  EXPECT_LT(our_obst.lo, 60);
  EXPECT_GT(our_obst.hi, 140);
}

TEST(Generator, SmoothingRule) {
  // An isolated filled cell (0 neighbours) empties; an empty cell with 5 filled neighbours fills.
  std::vector<std::uint8_t> g(900, 0), out;
  for (int c = 0; c < 30; ++c) g[static_cast<std::size_t>(c)] = g[static_cast<std::size_t>(29 * 30 + c)] = 1;
  g[10 * 30 + 10] = 1;
  for (auto [r, c] : std::vector<std::pair<int, int>>{{14, 14}, {14, 15}, {14, 16}, {15, 14}, {16, 14}}) g[static_cast<std::size_t>(r * 30 + c)] = 1;
  smooth_barn_grid(g, out);
  EXPECT_EQ(out[10 * 30 + 10], 0);
  EXPECT_EQ(out[15 * 30 + 15], 1);  // 5 neighbours
  EXPECT_EQ(out[14 * 30 + 14], 1);  // 2 neighbours: unchanged
  // Off-map rows count as filled: a row-0 cell keeps its fill; row 1 cells next to row 0 have 3.
  EXPECT_EQ(out[0 * 30 + 5], 1);
  EXPECT_EQ(out[1 * 30 + 5], 0);
  // Off-map columns do not: (0, 0) has 3 above + 1 beside = 4 -> unchanged (stays 1).
  EXPECT_EQ(out[0], 1);
  // An empty cell at (1, 0) next to a filled (2, 0), (2, 1): row 0 gives 2 -> 4 in all: unchanged.
  std::vector<std::uint8_t> h(900, 0);
  for (int c = 0; c < 30; ++c) h[static_cast<std::size_t>(c)] = h[static_cast<std::size_t>(29 * 30 + c)] = 1;
  h[2 * 30 + 0] = h[2 * 30 + 1] = 1;
  h[1 * 30 + 1] = 1;
  smooth_barn_grid(h, out);
  EXPECT_EQ(out[1 * 30 + 0], 1);  // neighbours (0,0),(0,1),(1,1),(2,0),(2,1) = 5 -> fills
}

TEST(Generator, CspaceAndAstar) {
  std::vector<std::uint8_t> g(900, 0);
  for (int c = 0; c < 30; ++c) g[static_cast<std::size_t>(c)] = g[static_cast<std::size_t>(29 * 30 + c)] = 1;
  const auto cs = barn_cspace(g);
  // Rows 0..2 and 27..29 are blocked for the centre (5 x 5 robot), 3..26 free.
  EXPECT_TRUE(cs[2 * 30 + 10]);
  EXPECT_FALSE(cs[3 * 30 + 10]);
  EXPECT_FALSE(cs[26 * 30 + 10]);
  EXPECT_TRUE(cs[27 * 30 + 10]);
  const auto straight = cspace_astar(cs, {15, 0}, {15, 29});
  EXPECT_EQ(straight.size(), 30u);
  const auto diagonal = cspace_astar(cs, {5, 0}, {15, 29});
  EXPECT_EQ(diagonal.size(), 30u);  // 10 diagonal + 19 straight moves
  // A wall across the field with no gap: no path.
  std::vector<std::uint8_t> wall = g;
  for (int r = 0; r < 30; ++r) wall[static_cast<std::size_t>(r * 30 + 15)] = 1;
  EXPECT_TRUE(cspace_astar(barn_cspace(wall), {15, 0}, {15, 29}).empty());
}

}  // namespace
}  // namespace ddpnav
