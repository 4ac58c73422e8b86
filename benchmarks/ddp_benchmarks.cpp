// Per-cycle cost of the DDP system planner on a fixed BARN-like scene: BARN world 0, a simulated
// 720-beam scan at poses along the reference path, the distance field built from it, then plan().
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "model/robot_spec.hpp"
#include "perception/distance_field.hpp"
#include "perception/scan_processing.hpp"
#include "planning/ddp_system_config.hpp"
#include "planning/ddp_system_planner.hpp"
#include "sim/cylinder_index.hpp"
#include "sim/lidar.hpp"
#include "sim/world.hpp"

namespace ddpnav {
namespace {

/// Perception products at a handful of poses along world 0's reference path, heading along it.
struct Scene {
  struct Cycle {
    Odometry odometry;
    std::vector<Vec2> points;
    DistanceField field;
    Vec2 local_goal;
  };
  std::vector<Cycle> cycles;
  std::vector<Vec2> path;

  explicit Scene(double speed) {
    const World world = load_world("barn:0", DDPNAV_BARN_DIR);
    const CylinderIndex index(world.cylinders);
    const Lidar lidar{LidarConfig{}};
    LaserScan scan;
    lidar.prepare(scan);
    path.push_back(world.start.position());
    for (const Vec2& p : world.reference_path) path.push_back(p + Vec2{0.15, 0.10});  // harness -> lattice frame
    path.push_back(world.goal);
    // Poses inside the obstacle field (y from 5.5 to 9.5 m).
    for (std::size_t i = 1; i + 3 < path.size(); ++i) {
      if (path[i].y < 5.5 || path[i].y > 9.5 || i % 3 != 0) continue;
      Cycle c;
      const Vec2 d = path[i + 3] - path[i];
      c.odometry.pose = {path[i].x, path[i].y, std::atan2(d.y, d.x)};
      c.odometry.linear_velocity = speed;
      lidar.scan(index, c.odometry.pose, 0.0, nullptr, scan);
      scan_to_points(scan, c.odometry.pose, 6.0, c.points);
      c.field.build(c.points, c.odometry.pose.position());
      c.local_goal = path[std::min(path.size() - 1, i + static_cast<std::size_t>((2.0 * speed + 1.0) / 0.15))];
      cycles.push_back(std::move(c));
    }
  }
};

void run(benchmark::State& state, double max_speed, int samples) {
  PlannerOptions options;
  options.max_speed = max_speed;
  options.robot = RobotSpec::from_config(ConfigNode::load_file(std::string(DDPNAV_CONFIG_DIR) + "/robot.yaml"));
  DdpSystemConfig config = DdpSystemConfig::from_config(ConfigNode::load_file(std::string(DDPNAV_CONFIG_DIR) + "/ddp.yaml"));
  if (samples > 0) config.high_speed.samples = samples;
  // The low-speed thresholds would switch modes on a static scene; stay in one mode.
  config.transitions.high_to_low_time = 1e9;
  DdpSystemPlanner planner(config, options);
  Scene scene(max_speed);
  PlanDiagnostics diagnostics;
  std::size_t i = 0;
  double valid = 0.0;
  for (auto _ : state) {
    Scene::Cycle& c = scene.cycles[i++ % scene.cycles.size()];
    c.odometry.stamp += 0.05;
    PlanningRequest r;
    r.odometry = &c.odometry;
    r.distance_field = &c.field;
    r.obstacle_points = &c.points;
    r.local_goal = c.local_goal;
    r.global_goal = scene.path.back();
    r.global_path = &scene.path;
    benchmark::DoNotOptimize(planner.plan(r, diagnostics));
    valid += diagnostics.samples_valid;
  }
  state.counters["valid_samples"] = benchmark::Counter(valid, benchmark::Counter::kAvgIterations);
  state.counters["samples"] = config.high_speed.samples;
}

void BM_DdpSystemCycle(benchmark::State& state) { run(state, 1.5, static_cast<int>(state.range(0))); }
BENCHMARK(BM_DdpSystemCycle)->Arg(0)->Arg(400)->Arg(800)->Unit(benchmark::kMicrosecond);

void BM_DdpSystemCycleBySpeed(benchmark::State& state) { run(state, state.range(0) / 10.0, 0); }
BENCHMARK(BM_DdpSystemCycleBySpeed)->Arg(10)->Arg(20)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace ddpnav
