#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "sim/cylinder_index.hpp"
#include "sim/world.hpp"
#include "test_util.hpp"
#include "../barn_data.hpp"

namespace ddpnav {
namespace {

using ::testing::HasSubstr;
using test::barn_dir;
using test::ScratchDir;

struct SummaryRow {
  int n_cyl = 0, n_obst = 0;
  double fill_inner = 0, L_new = 0, OT_new = 0;
};

std::map<int, SummaryRow> read_summary() {
  std::ifstream in(barn_dir() + "/summary.csv");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::stringstream h(line);
    for (std::string f; std::getline(h, f, ',');) header.push_back(f);
  }
  const auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  std::map<int, SummaryRow> out;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream s(line);
    for (std::string x; std::getline(s, x, ',');) f.push_back(x);
    SummaryRow r;
    r.n_cyl = std::stoi(f[col("n_cyl")]);
    r.n_obst = std::stoi(f[col("n_obst")]);
    r.fill_inner = std::stod(f[col("fill_inner")]);
    r.L_new = std::stod(f[col("L_new")]);
    r.OT_new = std::stod(f[col("OT_new")]);
    out[std::stoi(f[0])] = r;
  }
  return out;
}

std::set<std::pair<long, long>> cylinder_set(const World& w) {
  std::set<std::pair<long, long>> s;
  for (const Circle& c : w.cylinders) {
    EXPECT_NEAR(c.radius, 0.075, 1e-9);
    s.insert({std::lround(c.center.x * 1e4), std::lround(c.center.y * 1e4)});
  }
  return s;
}

TEST(BarnWorlds, TextWorldsMatchSummaryOptimalTimeAndCounts) {
  DDPNAV_REQUIRE_BARN();
  const auto summary = read_summary();
  ASSERT_EQ(summary.size(), 240u);
  for (const auto& [index, row] : summary) {
    SCOPED_TRACE("world " + std::to_string(index));
    const World w = load_world("barn:" + std::to_string(index), barn_dir());
    EXPECT_EQ(w.name, "barn:" + std::to_string(index));
    EXPECT_NEAR(w.optimal_time, row.OT_new, 1e-3);
    EXPECT_NEAR(w.path_length, row.L_new, 2e-3);
    EXPECT_EQ(static_cast<int>(w.cylinders.size()), row.n_cyl);
    EXPECT_EQ(std::count(w.cylinder_kinds.begin(), w.cylinder_kinds.end(), CylinderKind::obstacle), row.n_obst);
    EXPECT_EQ(std::count(w.cylinder_kinds.begin(), w.cylinder_kinds.end(), CylinderKind::containment), 96);
    EXPECT_EQ(w.reference_path.size(), w.reference_cells.size());
  }
}

TEST(BarnWorlds, GazeboAndTextFormsAgree) {
  DDPNAV_REQUIRE_BARN();
  for (int index : {0, 1, 150}) {
    SCOPED_TRACE("world " + std::to_string(index));
    const std::string n = std::to_string(index);
    const World text = load_world(barn_dir() + "/worlds/world_" + n + ".txt");
    const World gazebo = load_world(barn_dir() + "/gazebo/world_" + n + ".world");
    EXPECT_EQ(cylinder_set(text), cylinder_set(gazebo));
    EXPECT_EQ(text.cylinders.size(), gazebo.cylinders.size());  // each model taken once, not twice
    EXPECT_NEAR(text.optimal_time, gazebo.optimal_time, 1e-9);
    EXPECT_EQ(text.reference_cells, gazebo.reference_cells);
    // Kinds from position (Gazebo) agree with the text file's column.
    std::map<std::pair<long, long>, CylinderKind> kinds;
    for (std::size_t i = 0; i < text.cylinders.size(); ++i)
      kinds[{std::lround(text.cylinders[i].center.x * 1e4), std::lround(text.cylinders[i].center.y * 1e4)}] =
          text.cylinder_kinds[i];
    for (std::size_t i = 0; i < gazebo.cylinders.size(); ++i)
      EXPECT_EQ(gazebo.cylinder_kinds[i],
                (kinds[{std::lround(gazebo.cylinders[i].center.x * 1e4), std::lround(gazebo.cylinders[i].center.y * 1e4)}]));
  }
}

TEST(BarnWorlds, World0KnownValues) {
  DDPNAV_REQUIRE_BARN();
  const World w = load_world("barn:0", barn_dir());
  EXPECT_EQ(w.cylinders.size(), 209u);
  EXPECT_NEAR(w.optimal_time, 6.7961, 1e-4);
  // The first path point is duplicated as in the .npy; the harness transform is applied.
  ASSERT_GE(w.reference_path.size(), 2u);
  EXPECT_EQ(w.reference_cells[0], (GridCell{26, 0}));
  EXPECT_NEAR(w.reference_path[0].x, -0.675, 1e-12);
  EXPECT_NEAR(w.reference_path[0].y, 5.075, 1e-12);
  EXPECT_DOUBLE_EQ(w.start.x, -2.25);
  EXPECT_DOUBLE_EQ(w.goal.y, 13.0);
}

TEST(BarnWorlds, ContainmentCylindersMatchTheDataFile) {
  DDPNAV_REQUIRE_BARN();
  std::ifstream in(barn_dir() + "/containment_wall.txt");
  std::set<std::pair<long, long>> file;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    double x, y, r;
    s >> x >> y >> r;
    file.insert({std::lround(x * 1e4), std::lround(y * 1e4)});
  }
  std::set<std::pair<long, long>> ours;
  for (const Circle& c : barn::containment_cylinders()) ours.insert({std::lround(c.center.x * 1e4), std::lround(c.center.y * 1e4)});
  EXPECT_EQ(file.size(), 96u);
  EXPECT_EQ(ours, file);
}

TEST(BarnWorlds, ResolvesBarnIndexInAChallengeCheckoutLayout) {
  DDPNAV_REQUIRE_BARN();
  ScratchDir dir;
  const std::string base = dir.path("jackal_helper/worlds/BARN");
  std::filesystem::create_directories(base + "/path_files");
  std::filesystem::copy_file(barn_dir() + "/gazebo/world_1.world", base + "/world_1.world");
  std::filesystem::copy_file(barn_dir() + "/gazebo/path_files/path_1.npy", base + "/path_files/path_1.npy");
  const World w = load_world("barn:1", dir.path());
  EXPECT_EQ(w.name, "barn:1");
  EXPECT_NEAR(w.optimal_time, load_world("barn:1", barn_dir()).optimal_time, 1e-9);
  // And the flat layout (world_N.world directly in barn_dir).
  ScratchDir flat;
  std::filesystem::create_directories(flat.path("path_files"));
  std::filesystem::copy_file(barn_dir() + "/gazebo/world_150.world", flat.path("world_150.world"));
  std::filesystem::copy_file(barn_dir() + "/gazebo/path_files/path_150.npy", flat.path("path_files/path_150.npy"));
  EXPECT_EQ(load_world("barn:150", flat.path()).cylinders.size(), load_world("barn:150", barn_dir()).cylinders.size());
}

TEST(BarnWorlds, HarnessPathLengthFormula) {
  // start (-2.25, 3) -> (-2.25, 5) -> (-1.25, 5) -> goal (-2.25, 13): 2 + 1 + sqrt(1 + 64).
  EXPECT_NEAR(harness_path_length({-2.25, 3}, {{-2.25, 5}, {-1.25, 5}}, {-2.25, 13}), 3.0 + std::sqrt(65.0), 1e-12);
  EXPECT_DOUBLE_EQ(harness_path_length({-2.25, 3}, {}, {-2.25, 13}), 10.0);
  const World w = make_world_from_cylinders({{{0.0, 0.0}, 0.1}});
  EXPECT_DOUBLE_EQ(w.optimal_time, 5.0);
}

// ---- errors ----

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const WorldError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no WorldError thrown";
  return "";
}

TEST(WorldErrors, MissingFileAndIndexAndBadSpecs) {
  DDPNAV_REQUIRE_BARN();
  EXPECT_THAT(error_of([] { load_world("/nonexistent/worlds/world_3.txt"); }), HasSubstr("world_3.txt: file not found"));
  EXPECT_THAT(error_of([] { load_world("barn:3", barn_dir()); }), HasSubstr("no world 3"));
  EXPECT_THAT(error_of([] { load_world("barn:7"); }), HasSubstr("--barn-dir"));
  EXPECT_THAT(error_of([] { load_world("barn:x", barn_dir()); }), HasSubstr("barn:N"));
  EXPECT_THAT(error_of([] { load_world("barn:1", "/nonexistent_barn"); }), HasSubstr("not found"));
  EXPECT_THAT(error_of([] { load_world("gen:-4"); }), HasSubstr("gen:SEED"));
  EXPECT_THAT(error_of([] { load_world("world.pgm"); }), HasSubstr("not a world"));
}

TEST(WorldErrors, MalformedTextLineNamesTheLine) {
  ScratchDir dir;
  const std::string path_line = "# path\n15 0 -2.325 5.075 -2.175 5.175\n15 29 -2.325 9.425 -2.175 9.525\n";
  dir.write("paths/path_5.txt", path_line);
  const std::string w = dir.write("worlds/world_5.txt", "# comment\n-0.075 0.075 0.075 C -1 -1\n-0.2 0.075 oops C -1 -1\n");
  EXPECT_THAT(error_of([&] { load_world(w); }), HasSubstr("world_5.txt:3: expected 'x y radius kind row col'"));
  const std::string k = dir.write("worlds/world_5.txt", "-0.075 0.075 0.075 Q -1 -1\n");
  EXPECT_THAT(error_of([&] { load_world(k); }), HasSubstr(":1: kind must be C, B or O"));
  const std::string r = dir.write("worlds/world_5.txt", "-0.075 0.075 -1 C -1 -1\n");
  EXPECT_THAT(error_of([&] { load_world(r); }), HasSubstr(":1: radius must be > 0"));
  // A good world with a bad path line.
  dir.write("worlds/world_5.txt", "-0.075 0.075 0.075 C -1 -1\n");
  dir.write("paths/path_5.txt", "15 0 -2.325 5.075 0 0\n15 31 0 0 0 0\n");
  EXPECT_THAT(error_of([&] { load_world(w); }), HasSubstr("path_5.txt:2: cell (15, 31) is outside"));
  // Missing path file.
  std::filesystem::remove(dir.path("paths/path_5.txt"));
  EXPECT_THAT(error_of([&] { load_world(w); }), HasSubstr("reference path"));
  // Valid, minimal.
  dir.write("paths/path_5.txt", path_line);
  const World ok = load_world(w);
  EXPECT_EQ(ok.cylinders.size(), 1u);
  // OT: (|(-2.25,3)-(-2.325,5.075)| + 4.35 + |(-2.325,9.425)-(-2.25,13)|) / 2
  EXPECT_NEAR(ok.optimal_time, (std::hypot(0.075, 2.075) + 4.35 + std::hypot(0.075, 3.575)) / 2.0, 1e-12);
}

TEST(WorldErrors, StartInsideAnObstacle) {
  ScratchDir dir;
  dir.write("paths/path_2.txt", "15 0 -2.325 5.075 -2.175 5.175\n");
  const std::string w = dir.write("worlds/world_2.txt", "-2.2 3.05 0.075 O 3 3\n");
  EXPECT_THAT(error_of([&] { load_world(w); }), HasSubstr("lies inside cylinder 0"));
  EXPECT_THAT(error_of([] { make_world_from_cylinders({{{-2.25, 3.0}, 0.5}}); }), HasSubstr("start"));
}

// Issue 14: a cylinder near +-4e8 m made CylinderIndex convert an out-of-range double to int (UB,
// then "a cylinder is not listed in its own cell"). The loaders now bound every coordinate, and the
// index itself stays defined for whatever it is given.
TEST(WorldErrors, CoordinatesBeyondTheExtentAreRejected) {
  ScratchDir dir;
  dir.write("paths/path_4.txt", "15 0 -2.325 5.075 -2.175 5.175\n");
  const std::string w = dir.write("worlds/world_4.txt", "-0.075 0.075 0.075 C -1 -1\n4e8 0.075 0.075 O 3 3\n");
  EXPECT_THAT(error_of([&] { load_world(w); }), HasSubstr("cylinder 1 at (4e+08, 0.075), radius 0.075 lies outside"));
  EXPECT_THAT(error_of([] { make_world_from_cylinders({{{1.0, -2e5}, 0.1}}); }), HasSubstr("outside the allowed extent"));
  EXPECT_THAT(error_of([] { make_world_from_cylinders({{{1.0, 1.0}, 3e5}}); }), HasSubstr("outside the allowed extent"));
}

TEST(CylinderIndex, FarCylindersStayFindable) {
  const std::vector<Circle> cylinders = {{{0.0, 0.0}, 0.1}, {{4e8, -4e8}, 0.1}, {{-1e12, 3e11}, 2.0}};
  const CylinderIndex index(cylinders);
  EXPECT_EQ(index.size(), 3u);
  EXPECT_GE(index.entries(), 3u);  // each listed at least in its own cell
}

TEST(CylinderIndex, SparseWorldGetsASmallGridAndExactAnswers) {
  // Two cylinders 26 km apart (fuzz_barn_text_world's slow input) used to get the whole 4M-cell
  // grid; the cells now scale with the cylinder count, and the answers do not depend on the grid.
  const std::vector<Circle> cylinders = {{{0.0, 0.0}, 0.075}, {{-0.9, 26100.0}, 0.05}};
  const CylinderIndex index(cylinders);
  EXPECT_LE(static_cast<std::size_t>(index.cells_x()) * static_cast<std::size_t>(index.cells_y()), std::size_t(1) << 16);
  EXPECT_DOUBLE_EQ(index.raycast({0.0, -1.0}, {0.0, 1.0}, 30.0), 1.0 - 0.075);
  EXPECT_NEAR(index.raycast({-0.9, 26000.0}, {0.0, 1.0}, 200.0), 100.0 - 0.05, 1e-9);
  EXPECT_TRUE(std::isinf(index.raycast({5.0, 5.0}, {1.0, 0.0}, 30.0)));
  EXPECT_TRUE(index.intersects_rectangle({-0.9, 26100.2, 0.0}, RectangleFootprint{0.5, 0.4}));
  EXPECT_FALSE(index.intersects_rectangle({-0.9, 26101.0, 0.0}, RectangleFootprint{0.5, 0.4}));
}

std::string npy_bytes(const std::string& header_dict, const std::vector<std::int64_t>& values, int major = 1) {
  std::string header = header_dict;
  const std::size_t prefix = major == 1 ? 10 : 12;
  while ((prefix + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out = "\x93NUMPY";
  out += static_cast<char>(major);
  out += '\0';
  const std::size_t n = header.size();
  out += static_cast<char>(n & 0xff);
  out += static_cast<char>((n >> 8) & 0xff);
  if (major != 1) out += std::string(2, '\0');
  out += header;
  for (std::int64_t v : values) {
    std::uint64_t u = static_cast<std::uint64_t>(v);
    for (int b = 0; b < 8; ++b) out += static_cast<char>((u >> (8 * b)) & 0xff);
  }
  return out;
}

TEST(Npy, ReadsTheShippedPathFiles) {
  DDPNAV_REQUIRE_BARN();
  const NpyInt64Array a = read_npy_int64(barn_dir() + "/gazebo/path_files/path_0.npy");
  ASSERT_EQ(a.shape.size(), 2u);
  EXPECT_EQ(a.shape[0], 43u);
  EXPECT_EQ(a.shape[1], 2u);
  EXPECT_EQ(a.values[0], 26);
  EXPECT_EQ(a.values[1], 0);
}

TEST(Npy, HeaderVariantsAndErrors) {
  ScratchDir dir;
  const std::string good = dir.write("a.npy", npy_bytes("{'descr': '<i8', 'fortran_order': False, 'shape': (2, 2), }", {3, 0, 4, 29}));
  EXPECT_EQ(read_npy_path(good), (std::vector<GridCell>{{3, 0}, {4, 29}}));
  const std::string v2 = dir.write("b.npy", npy_bytes("{'shape': (1, 2), 'fortran_order': False, 'descr': '<i8'}", {5, 6}, 2));
  EXPECT_EQ(read_npy_path(v2), (std::vector<GridCell>{{5, 6}}));

  const auto err = [&](const std::string& name, const std::string& bytes) {
    const std::string p = dir.write(name, bytes);
    return error_of([&] { read_npy_path(p); });
  };
  EXPECT_THAT(err("c.npy", npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (1, 2), }", {0, 0})),
              HasSubstr("dtype '<f8'"));
  EXPECT_THAT(err("d.npy", npy_bytes("{'descr': '>i8', 'fortran_order': False, 'shape': (1, 2), }", {0, 0})),
              HasSubstr("dtype '>i8'"));
  EXPECT_THAT(err("e.npy", npy_bytes("{'descr': '<i8', 'fortran_order': True, 'shape': (1, 2), }", {0, 0})),
              HasSubstr("fortran_order"));
  EXPECT_THAT(err("f.npy", npy_bytes("{'descr': '<i8', 'fortran_order': False, 'shape': (2, 3), }", {0, 0, 0, 0, 0, 0})),
              HasSubstr("shape (2, 3)"));
  EXPECT_THAT(err("g.npy", npy_bytes("{'descr': '<i8', 'fortran_order': False, 'shape': (4,), }", {0, 0, 0, 0})),
              HasSubstr("shape (4)"));
  EXPECT_THAT(err("h.npy", npy_bytes("{'descr': '<i8', 'fortran_order': False, 'shape': (3, 2), }", {0, 0})),
              HasSubstr("does not match shape"));
  EXPECT_THAT(err("i.npy", "PK\x03\x04 not numpy"), HasSubstr("bad magic"));
  std::string v9 = npy_bytes("{'descr': '<i8', 'fortran_order': False, 'shape': (1, 2), }", {0, 0});
  v9[6] = 9;
  EXPECT_THAT(err("j.npy", v9), HasSubstr("unsupported NPY version 9"));
  EXPECT_THAT(err("k.npy", npy_bytes("{'descr': '<i8', 'fortran_order': False, 'shape': (1, 2), }", {30, 0})),
              HasSubstr("outside the 30 x 30 grid"));
  EXPECT_THAT(err("l.npy", npy_bytes("{'descr': '<i8' 'fortran_order': False}", {})), HasSubstr("malformed NPY header"));
  EXPECT_THAT(err("m.npy", std::string("\x93NUMPY\x01\x00\xff\x00", 10)), HasSubstr("truncated"));
  EXPECT_THAT(error_of([] { read_npy_int64("/nonexistent.npy"); }), HasSubstr("file not found"));
}

TEST(GazeboErrors, MalformedXmlMissingPathAndNoCylinders) {
  ScratchDir dir;
  const std::string bad = dir.write("world_4.world", "<sdf version='1.6'><world name='default'><model name='a'>");
  EXPECT_THAT(error_of([&] { load_world(bad); }), HasSubstr("world_4.world: malformed XML"));
  const std::string empty = dir.write("world_5.world", "<sdf version='1.6'><world name='default'></world></sdf>");
  EXPECT_THAT(error_of([&] { load_world(empty); }), HasSubstr("no model with a cylinder"));
  const std::string one =
      "<sdf version='1.6'><world name='default'><model name='c0'><pose>-1 6 0 0 0 0</pose><link name='link'>"
      "<collision name='collision'><geometry><cylinder><radius>0.075</radius><length>1</length></cylinder></geometry>"
      "</collision></link></model><state world_name='default'><model name='c0'><pose>-1.5 6 0 0 0 0</pose>"
      "</model></state></world></sdf>";
  const std::string nopath = dir.write("world_6.world", one);
  EXPECT_THAT(error_of([&] { load_world(nopath); }), HasSubstr("path_files"));
  dir.write("path_files/path_6.npy", npy_bytes("{'descr': '<i8', 'fortran_order': False, 'shape': (1, 2), }", {15, 3}));
  const World w = load_world(nopath);
  ASSERT_EQ(w.cylinders.size(), 1u);
  EXPECT_DOUBLE_EQ(w.cylinders[0].center.x, -1.5);  // the state pose wins, as Gazebo applies it
  const std::string badradius = dir.write("world_7.world",
      "<sdf><world><model name='c'><link name='l'><collision name='c'><geometry><cylinder><radius>abc</radius>"
      "</cylinder></geometry></collision></link></model></world></sdf>");
  EXPECT_THAT(error_of([&] { load_world(badradius); }), HasSubstr("model 'c'"));
  dir.write("path_files/path_8.npy", npy_bytes("{'descr': '<i4', 'fortran_order': False, 'shape': (1, 2), }", {0}));
  std::string copy = one;
  const std::string wrongdtype = dir.write("world_8.world", copy);
  EXPECT_THAT(error_of([&] { load_world(wrongdtype); }), HasSubstr("dtype '<i4'"));
}

}  // namespace
}  // namespace ddpnav
