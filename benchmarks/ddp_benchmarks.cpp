// Per-cycle cost of the DDP system planner on the fixed BARN world 0 scene of barn_scene.hpp (scan
// and distance field built outside the timing), then plan().
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "barn_scene.hpp"
#include "model/robot_spec.hpp"
#include "planning/ddp_system_config.hpp"
#include "planning/ddp_system_planner.hpp"

namespace ddpnav {
namespace {

using benchmarks::Scene;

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
    scene.cycles[i % scene.cycles.size()].odometry.stamp += 0.05;  // time moves on, as on a robot
    const PlanningRequest r = scene.request(i++);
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
