// Per-cycle cost of the sampling planners (DWA, MPPI, Log-MPPI; baseline and DDP) on a fixed scene:
// BARN world 0, a simulated 720-beam scan at poses along the reference path, the distance field and
// costmap built from it (outside the timing), then plan(). Also MPPI at Nav2's 2000 x 56 size, and
// one planner under uniform and decremental schedules at equal horizon.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "barn_scene.hpp"
#include "model/robot_spec.hpp"
#include "planning/planner_registry.hpp"
#include "planning/sampling_planner.hpp"

namespace ddpnav {
namespace {

using benchmarks::Scene;

PlannerOptions options(double max_speed) {
  PlannerOptions o;
  o.max_speed = max_speed;
  o.robot = RobotSpec::from_config(ConfigNode::load_file(std::string(DDPNAV_CONFIG_DIR) + "/robot.yaml"));
  return o;
}

/// Times plan() of `name` built with `overrides`; counters: samples, steps, valid samples, field
/// lookups per plan and nanoseconds per sample-step.
void run(benchmark::State& state, const std::string& name, const std::vector<std::string>& overrides, double max_speed = 2.0) {
  ConfigStore config;
  for (const auto& o : overrides) config.add_override(o);
  std::unique_ptr<Planner> planner = make_planner(name, config, options(max_speed));
  const auto& sp = dynamic_cast<const SamplingPlanner&>(*planner);
  const Scene scene(max_speed);
  PlanDiagnostics diagnostics;
  std::size_t i = 0;
  double valid = 0.0, queries = 0.0, samples = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(planner->plan(scene.request(i++), diagnostics));
    valid += diagnostics.samples_valid;
    samples += diagnostics.samples_evaluated;
    queries += static_cast<double>(sp.collision_statistics().field_queries);
  }
  const double steps = sp.schedule().steps();
  state.counters["samples"] = benchmark::Counter(samples, benchmark::Counter::kAvgIterations);
  state.counters["steps"] = steps;
  state.counters["horizon_s"] = sp.schedule().horizon();
  state.counters["valid"] = benchmark::Counter(valid, benchmark::Counter::kAvgIterations);
  state.counters["lookups"] = benchmark::Counter(queries, benchmark::Counter::kAvgIterations);
  // Seconds per sample-step (shown with an SI prefix, e.g. 8n = 8 ns).
  state.counters["per_sample_step"] = benchmark::Counter(samples * steps, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// One plan() of every planner with its shipped configuration at 2.0 m/s.
void BM_Plan(benchmark::State& state, const char* name) { run(state, name, {}); }
BENCHMARK_CAPTURE(BM_Plan, dwa, "dwa")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Plan, dwa_ddp, "dwa-ddp")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Plan, mppi, "mppi")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Plan, mppi_ddp, "mppi-ddp")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Plan, log_mppi, "log-mppi")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Plan, log_mppi_ddp, "log-mppi-ddp")->Unit(benchmark::kMicrosecond);

// Nav2 MPPI's benchmark size: 2000 samples x 56 steps of 0.05 s (2.8 s), footprint checks on.
void BM_MppiNav2Size(benchmark::State& state) {
  run(state, "mppi", {"mppi.sampling.samples=2000", "mppi.schedule.baseline.steps=56", "mppi.schedule.baseline.dt=0.05"});
}
BENCHMARK(BM_MppiNav2Size)->Unit(benchmark::kMillisecond);

// Scaling (issue 13): MPPI plan() at 100 to 10,000 samples x 10 to 100 steps of 0.05 s, footprint
// checks on, so per_sample_step against work (samples x steps) shows where cost stops being linear
// (fixed per-plan overhead at the small end, cache sizes at the large end). Plotted by
// scripts/plot_scaling.py; numbers in docs/PERFORMANCE.md.
void BM_MppiScaling(benchmark::State& state) {
  run(state, "mppi",
      {"mppi.sampling.samples=" + std::to_string(state.range(0)), "mppi.schedule.baseline.steps=" + std::to_string(state.range(1)),
       "mppi.schedule.baseline.dt=0.05"});
}
BENCHMARK(BM_MppiScaling)
    ->ArgsProduct({{100, 300, 1000, 3000, 10000}, {10, 20, 56, 100}})
    ->ArgNames({"samples", "steps"})
    ->Unit(benchmark::kMillisecond);

// The same with the footprint points queried only where the whole-body circle cannot prove the
// margin (as Nav2 checks the footprint only where the centre cost reaches the circumscribed cost).
void BM_MppiNav2SizeCircleFirst(benchmark::State& state) {
  run(state, "mppi",
      {"mppi.sampling.samples=2000", "mppi.schedule.baseline.steps=56", "mppi.schedule.baseline.dt=0.05",
       "mppi.collision.exact_check_distance=0.02"});
}
BENCHMARK(BM_MppiNav2SizeCircleFirst)->Unit(benchmark::kMillisecond);

// The same 2000 samples over the same 2.8 s in 56 steps under the decremental schedule (p = 1.7):
// fewer footprint points checked at later steps.
void BM_MppiNav2SizeDecremental(benchmark::State& state) {
  run(state, "mppi-ddp", {"mppi.sampling.samples=2000", "mppi.schedule.ddp.steps=56", "mppi.schedule.ddp.horizon=2.8"});
}
BENCHMARK(BM_MppiNav2SizeDecremental)->Unit(benchmark::kMillisecond);

// Equal horizon (2.0 s), 1000 samples: uniform 40 x 0.05 s (fine), uniform 20 x 0.1 s (coarse,
// every point), decremental K = 20, p = 1.7 (DDP).
void BM_MppiEqualHorizon(benchmark::State& state) {
  switch (state.range(0)) {
    case 0: run(state, "mppi", {"mppi.schedule.baseline.steps=40", "mppi.schedule.baseline.dt=0.05"}); break;
    case 1: run(state, "mppi", {"mppi.schedule.baseline.steps=20", "mppi.schedule.baseline.dt=0.1"}); break;
    default: run(state, "mppi-ddp", {"mppi.schedule.ddp.steps=20", "mppi.schedule.ddp.horizon=2.0"}); break;
  }
}
BENCHMARK(BM_MppiEqualHorizon)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

// DWA at equal horizon 1.8 s: uniform 36 x 0.05 s, uniform 20 x 0.09 s, decremental K = 20, p = 1.3.
void BM_DwaEqualHorizon(benchmark::State& state) {
  switch (state.range(0)) {
    case 0: run(state, "dwa", {"dwa.schedule.baseline.steps=36", "dwa.schedule.baseline.dt=0.05"}); break;
    case 1: run(state, "dwa", {"dwa.schedule.baseline.steps=20", "dwa.schedule.baseline.dt=0.09"}); break;
    default: run(state, "dwa-ddp", {}); break;
  }
}
BENCHMARK(BM_DwaEqualHorizon)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace ddpnav
