// Per-cycle cost of the perception products and the global planner on BARN world 0, from a
// synthetic 720-beam scan (ray-circle intersection against the world's cylinders, parsed here so
// that the benchmark needs no simulator).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "navigation/global_planner.hpp"
#include "navigation/navigator.hpp"
#include "perception/costmap.hpp"
#include "perception/distance_field.hpp"
#include "perception/occupancy_grid.hpp"
#include "perception/scan_processing.hpp"

namespace ddpnav {
namespace {

/// navigation.yaml's distance_field section (the config structs carry no defaults).
DistanceFieldConfig shipped_field_config() {
  return DistanceFieldConfig::from_config(ConfigStore().get("navigation").child("distance_field"));
}

std::vector<Circle> barn_cylinders(int index) {
  std::ifstream in(std::string(DDPNAV_BARN_DIR) + "/worlds/world_" + std::to_string(index) + ".txt");
  std::vector<Circle> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    Circle c;
    s >> c.center.x >> c.center.y >> c.radius;
    if (s) out.push_back(c);
  }
  return out;
}

std::vector<Vec2> barn_reference_path(int index) {
  std::ifstream in(std::string(DDPNAV_BARN_DIR) + "/paths/path_" + std::to_string(index) + ".txt");
  std::vector<Vec2> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    double row, col, xh, yh, xg, yg;
    s >> row >> col >> xh >> yh >> xg >> yg;
    if (s) out.push_back({xg, yg});
  }
  return out;
}

LaserScan scan_at(const std::vector<Circle>& cylinders, const Pose2& base) {
  LaserScan s;
  s.angle_min = -2.35619449;
  s.angle_increment = 2.0 * 2.35619449 / 719.0;
  s.range_min = 0.1;
  s.range_max = 30.0;
  s.mount = {0.055, 0.0, 0.0};
  s.ranges.assign(720, std::numeric_limits<float>::infinity());
  const Pose2 laser = base.compose(s.mount);
  for (std::size_t i = 0; i < 720; ++i) {
    const double a = laser.yaw + s.angle(i);
    const Vec2 d{std::cos(a), std::sin(a)};
    double best = std::numeric_limits<double>::infinity();
    for (const Circle& c : cylinders) {
      const Vec2 m = laser.position() - c.center;
      const double b = m.dot(d), q = m.squared_norm() - c.radius * c.radius, disc = b * b - q;
      if (disc < 0.0) continue;
      const double t = -b - std::sqrt(disc);
      if (t > 0.0 && t < best) best = t;
    }
    if (best < s.range_max) s.ranges[i] = static_cast<float>(best);
  }
  return s;
}

// Inside the obstacle field of world 0, facing the goal: a dense scan.
struct Fixture {
  std::vector<Circle> cylinders = barn_cylinders(0);
  Pose2 pose{-2.1, 6.0, 1.57};
  LaserScan scan = scan_at(cylinders, pose);
  std::vector<Vec2> points;
  Fixture() { scan_to_points(scan, pose, 6.0, points); }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void BM_ScanToPoints(benchmark::State& state) {
  const Fixture& f = fixture();
  std::vector<Vec2> points;
  points.reserve(1024);
  for (auto _ : state) {
    scan_to_points(f.scan, f.pose, 6.0, points);
    benchmark::DoNotOptimize(points.data());
  }
  state.counters["points"] = static_cast<double>(points.size());
}
BENCHMARK(BM_ScanToPoints);

// Half extents in cm: 600 = the configured upper bound (240 x 240 cells); 260 / 365 / 470 = what
// the navigator builds at 1.0 / 1.5 / 2.0 m/s (navigation.yaml local_reach_*: 104 / 146 / 188).
void half_extents(benchmark::internal::Benchmark* b) {
  for (int cm : {600, 260, 365, 470}) b->Arg(cm);
}

void BM_DistanceFieldBuild(benchmark::State& state) {
  const Fixture& f = fixture();
  DistanceFieldConfig config = shipped_field_config();
  config.half_extent = static_cast<double>(state.range(0)) / 100.0;
  DistanceField field(config);
  for (auto _ : state) {
    field.build(f.points, f.pose.position());
    benchmark::ClobberMemory();
  }
  state.counters["points"] = static_cast<double>(f.points.size());
  state.counters["cells"] = static_cast<double>(field.cells_per_side()) * field.cells_per_side();
}
BENCHMARK(BM_DistanceFieldBuild)->Apply(half_extents)->Unit(benchmark::kMicrosecond);

// The 2.0 m/s window (4.7 m half extent) with the clearance cap (max_distance) in cm as the
// second argument: the propagation runs only in tiles within the cap of a point, so the cap
// sizes the work in an obstacle field seen from inside.
void BM_DistanceFieldBuildCap(benchmark::State& state) {
  const Fixture& f = fixture();
  DistanceFieldConfig config = shipped_field_config();
  config.half_extent = static_cast<double>(state.range(0)) / 100.0;
  config.max_distance = static_cast<double>(state.range(1)) / 100.0;
  DistanceField field(config);
  for (auto _ : state) {
    field.build(f.points, f.pose.position());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_DistanceFieldBuildCap)->Args({470, 100})->Args({470, 150})->Args({470, 200})->Args({470, 300})->Unit(benchmark::kMicrosecond);

// update() of a stopped robot: the 2.0 m/s window, the shipped reuse_tolerance, and the same
// points each cycle but for a sub-millimetre jitter (two inputs alternating), so the last build
// stands and the cost is the comparison with its input.
void BM_DistanceFieldUpdateKept(benchmark::State& state) {
  const Fixture& f = fixture();
  DistanceFieldConfig config = shipped_field_config();
  config.half_extent = 4.7;
  DistanceField field(config);
  std::vector<Vec2> jittered = f.points;
  for (std::size_t i = 0; i < jittered.size(); ++i) jittered[i].x += (i % 2 ? 1.0 : -1.0) * 0.4 * config.reuse_tolerance;
  field.update(f.points, f.pose.position());
  int rebuilt = 0;
  bool odd = false;
  for (auto _ : state) {
    rebuilt += field.update(odd ? jittered : f.points, f.pose.position()) ? 1 : 0;
    odd = !odd;
    benchmark::ClobberMemory();
  }
  state.counters["rebuilt"] = rebuilt;
}
BENCHMARK(BM_DistanceFieldUpdateKept)->Unit(benchmark::kMicrosecond);

void BM_ScanToDistanceField(benchmark::State& state) {
  const Fixture& f = fixture();
  DistanceField field(shipped_field_config());
  std::vector<Vec2> points;
  points.reserve(1024);
  for (auto _ : state) {
    scan_to_points(f.scan, f.pose, 6.0, points);
    field.build(points, f.pose.position());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ScanToDistanceField)->Unit(benchmark::kMicrosecond);

template <bool kRefined>
void BM_Clearance(benchmark::State& state) {
  const Fixture& f = fixture();
  DistanceField field(shipped_field_config());
  field.build(f.points, f.pose.position());
  // Query points where rollouts go: within 4 m of the robot. Precomputed, so only the query is timed.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  std::vector<Vec2> queries(4096);
  for (Vec2& q : queries) q = f.pose.position() + Vec2{u(rng), u(rng)};
  std::size_t i = 0;
  for (auto _ : state) {
    const Vec2 q = queries[i++ & 4095];
    benchmark::DoNotOptimize(kRefined ? field.clearance_refined(q) : field.clearance(q));
  }
}
BENCHMARK(BM_Clearance<false>)->Name("BM_Clearance");
BENCHMARK(BM_Clearance<true>)->Name("BM_ClearanceRefined");

void BM_CostmapUpdate(benchmark::State& state) {
  const Fixture& f = fixture();
  RollingCostmap costmap(CostmapConfig{0.05, static_cast<double>(state.range(0)) / 100.0, 0.22, 0.55, 10.0, 4096});
  for (auto _ : state) {
    costmap.update(f.points, f.pose.position());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_CostmapUpdate)->Apply(half_extents)->Unit(benchmark::kMicrosecond);

OccupancyGridConfig barn_grid() {
  // navigation.yaml's grid: 24 x 24 m at 0.1 m, laid around start and goal
  OccupancyGridConfig c = OccupancyGridConfig::from_config(ConfigStore().get("navigation").child("occupancy_grid"));
  c.origin = {-2.25 - 12.0, 8.0 - 12.0};
  return c;
}

void BM_OccupancyIntegrate(benchmark::State& state) {
  const Fixture& f = fixture();
  OccupancyGrid grid(barn_grid());
  for (auto _ : state) {
    grid.integrate_scan(f.scan, f.pose);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_OccupancyIntegrate)->Unit(benchmark::kMicrosecond);

OccupancyGrid barn_map_after_driving() {
  const Fixture& f = fixture();
  OccupancyGrid grid(barn_grid());
  const auto reference = barn_reference_path(0);
  for (std::size_t i = 1; i < reference.size(); ++i) {
    const Vec2 d = reference[i] - reference[i - 1];
    const Pose2 p{reference[i].x, reference[i].y, std::atan2(d.y, d.x)};
    grid.integrate_scan(scan_at(f.cylinders, p), p);
  }
  return grid;
}

// A* from the start to the goal over the whole 24 x 24 m map, after the map has been built from
// scans along the reference path (so the search meets every obstacle of the field). Arg 1: the
// map changes before every plan (obstacle distances and step costs recomputed, as after a scan
// that flipped a cell); 0: the same map (the costs are reused, A* alone).
void BM_GlobalPlanBarn(benchmark::State& state) {
  OccupancyGrid grid = barn_map_after_driving();
  GlobalPlanner planner(GlobalPlannerConfig::from_config(ConfigStore().get("navigation").child("global_planner")));
  std::vector<Vec2> path;
  GlobalPlanResult r;
  const bool changing = state.range(0) != 0;
  int cx, cy;  // a cell of a cylinder on the map: rewriting its (occupied) log-odds changes the stamp
  grid.to_cell(fixture().cylinders.back().center, cx, cy);
  for (auto _ : state) {
    if (changing) grid.set_log_odds(cx, cy, grid.log_odds(cx, cy) == 3.0f ? 2.5f : 3.0f);
    r = planner.plan(grid, {-2.25, 3.0}, {-2.25, 13.0}, path);
    benchmark::DoNotOptimize(path.data());
  }
  state.counters["expansions"] = r.expansions;
  state.counters["path_m"] = r.length;
  state.counters["reached"] = r.reached_goal ? 1 : 0;
}
BENCHMARK(BM_GlobalPlanBarn)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

// One navigator cycle with a planner that costs nothing: the navigation overhead a real planner's
// time adds to (scan points, distance field, costmap, occupancy update, A*, local goal).
class NullPlanner final : public Planner {
 public:
  const std::string& name() const override { return name_; }
  void reset() override {}
  VelocityCommand plan(const PlanningRequest& r, PlanDiagnostics&) override {
    return {0.0, r.local_goal.x > r.odometry->pose.x ? 0.1 : -0.1};
  }

 private:
  std::string name_ = "null";
};

// Arg: the speed setting in tenths of m/s (it sizes the distance field).
void BM_NavigatorCycleWithoutPlanner(benchmark::State& state) {
  const Fixture& f = fixture();
  const ConfigNode yaml = ConfigNode::load_file(ConfigStore::default_directory() + "/navigation.yaml");
  Navigator nav(std::make_unique<NullPlanner>(), RobotSpec::from_config(ConfigStore().get("robot")), NavigatorConfig::from_config(yaml), yaml,
                static_cast<double>(state.range(0)) / 10.0);
  nav.reset({-2.25, 13.0});
  Odometry odom;
  odom.pose = f.pose;
  for (auto _ : state) benchmark::DoNotOptimize(nav.compute_command(f.scan, odom));
  state.counters["expansions"] = nav.last_cycle().global_expansions;
}
BENCHMARK(BM_NavigatorCycleWithoutPlanner)->Arg(10)->Arg(15)->Arg(20)->Unit(benchmark::kMicrosecond);

// Scans along world 0's reference path, one per control period at the given speed: what the
// navigator sees in an episode (new obstacles, a moving robot, replanning when it is due).
struct Drive {
  std::vector<Pose2> poses;
  std::vector<LaserScan> scans;
};

Drive drive_along_reference(double speed) {
  const Fixture& f = fixture();
  const auto reference = barn_reference_path(0);
  std::vector<Vec2> line{{-2.25, 3.0}};
  line.insert(line.end(), reference.begin(), reference.end());
  line.push_back({-2.25, 13.0});
  Drive d;
  const double step = speed * 0.05;
  std::size_t seg = 1;
  double seg_start = 0.0;  // arc length at line[seg - 1]
  for (double s = 0.0;; s += step) {
    while (seg < line.size() && s > seg_start + distance(line[seg - 1], line[seg])) {
      seg_start += distance(line[seg - 1], line[seg]);
      ++seg;
    }
    if (seg == line.size()) break;
    const Vec2 a = line[seg - 1], b = line[seg];
    const double len = distance(a, b);
    const Vec2 p = len > 0.0 ? a + (b - a) * ((s - seg_start) / len) : a;
    d.poses.push_back({p.x, p.y, std::atan2(b.y - a.y, b.x - a.x)});
    d.scans.push_back(scan_at(f.cylinders, d.poses.back()));
  }
  return d;
}

// One cycle of such an episode (the drive restarts, after a reset, when it reaches the goal).
// Arg: the speed setting in tenths of m/s.
void BM_NavigatorDriveWithoutPlanner(benchmark::State& state) {
  const double speed = static_cast<double>(state.range(0)) / 10.0;
  static std::map<int, Drive> drives;
  auto it = drives.find(static_cast<int>(state.range(0)));
  if (it == drives.end()) it = drives.emplace(static_cast<int>(state.range(0)), drive_along_reference(speed)).first;
  const Drive& d = it->second;
  const ConfigNode yaml = ConfigNode::load_file(ConfigStore::default_directory() + "/navigation.yaml");
  Navigator nav(std::make_unique<NullPlanner>(), RobotSpec::from_config(ConfigStore().get("robot")), NavigatorConfig::from_config(yaml), yaml, speed);
  nav.reset({-2.25, 13.0});
  Odometry odom;
  std::size_t i = 0;
  long cycles = 0, replans = 0;
  for (auto _ : state) {
    if (i == d.poses.size()) {
      i = 0;
      nav.reset({-2.25, 13.0});
    }
    odom.pose = d.poses[i];
    benchmark::DoNotOptimize(nav.compute_command(d.scans[i], odom));
    replans += nav.last_cycle().replanned;
    ++cycles;
    ++i;
  }
  state.counters["cycles_per_drive"] = static_cast<double>(d.poses.size());
  state.counters["replans_per_cycle"] = static_cast<double>(replans) / static_cast<double>(std::max(cycles, 1L));
}
BENCHMARK(BM_NavigatorDriveWithoutPlanner)->Arg(10)->Arg(15)->Arg(20)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace ddpnav
