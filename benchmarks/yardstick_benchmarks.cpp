// BM_RolloutYardstick (issue 13): the reference that the rollout targets are ratios against. A plain
// structure-of-arrays loop, written the obvious way and unoptimised beyond what the compiler does:
// per sample-step one unicycle step with acceleration limits (semi-implicit Euler, heading first, as
// DiffDriveModel::step) and one lookup in a plain float distance grid, keeping each sample's
// smallest clearance. It has no cost terms, no footprint and no selection, so it is the floor a
// rollout with all of those is measured against: BM_MppiNav2Size's per_sample_step divided by this
// one's, from the same run, is the ratio the issue asks for.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "barn_scene.hpp"
#include "model/robot_spec.hpp"

namespace ddpnav {
namespace {

/// A distance field flattened to one float per cell (clearance at the cell centre), so that a
/// lookup is one bounds check and one load; built from the benchmark scene outside the timing.
struct PlainGrid {
  std::vector<float> cells;
  int size = 0;
  float origin_x = 0.0f, origin_y = 0.0f, inv_resolution = 0.0f, cap = 0.0f;

  explicit PlainGrid(const DistanceField& field) : size(field.cells_per_side()) {
    const double res = field.config().resolution;
    origin_x = static_cast<float>(field.origin().x);
    origin_y = static_cast<float>(field.origin().y);
    inv_resolution = static_cast<float>(1.0 / res);
    cap = static_cast<float>(field.config().max_distance);
    cells.resize(static_cast<std::size_t>(size) * static_cast<std::size_t>(size));
    for (int iy = 0; iy < size; ++iy)
      for (int ix = 0; ix < size; ++ix)
        cells[static_cast<std::size_t>(iy) * size + ix] =
            static_cast<float>(field.clearance(Vec2{field.origin().x + (ix + 0.5) * res, field.origin().y + (iy + 0.5) * res}));
  }
  float lookup(float x, float y) const {
    const int ix = static_cast<int>(std::floor((x - origin_x) * inv_resolution));
    const int iy = static_cast<int>(std::floor((y - origin_y) * inv_resolution));
    if (ix < 0 || iy < 0 || ix >= size || iy >= size) return cap;
    return cells[static_cast<std::size_t>(iy) * size + ix];
  }
};

/// Samples x steps controls (column-major: step t's column is contiguous over samples) and the
/// per-sample state, all plain vectors.
struct YardstickBatch {
  int samples, steps;
  std::vector<float> v_cmd, w_cmd;                 // samples * steps
  std::vector<float> x, y, yaw, v, w, min_clear;   // samples

  YardstickBatch(int s, int k, double speed) : samples(s), steps(k), v_cmd(s * k), w_cmd(s * k), x(s), y(s), yaw(s), v(s), w(s), min_clear(s) {
    std::mt19937 rng(13);  // fixed seed: the same controls every run
    std::normal_distribution<float> dv(static_cast<float>(speed), 0.4f), dw(0.0f, 1.0f);
    for (int i = 0; i < s * k; ++i) {
      v_cmd[i] = dv(rng);
      w_cmd[i] = dw(rng);
    }
  }
};

/// One rollout of every sample from `start`: the loop being measured.
void yardstick_rollout(const Odometry& start, const VelocityLimits& lim, float dt, const PlainGrid& grid, YardstickBatch& b) {
  const int n = b.samples;
  std::fill(b.x.begin(), b.x.end(), static_cast<float>(start.pose.x));
  std::fill(b.y.begin(), b.y.end(), static_cast<float>(start.pose.y));
  std::fill(b.yaw.begin(), b.yaw.end(), static_cast<float>(start.pose.yaw));
  std::fill(b.v.begin(), b.v.end(), static_cast<float>(start.linear_velocity));
  std::fill(b.w.begin(), b.w.end(), static_cast<float>(start.angular_velocity));
  std::fill(b.min_clear.begin(), b.min_clear.end(), grid.cap);
  const float dv = static_cast<float>(lim.max_linear_acceleration) * dt, dw = static_cast<float>(lim.max_angular_acceleration) * dt;
  const float vmin = static_cast<float>(lim.min_linear_velocity), vmax = static_cast<float>(lim.max_linear_velocity);
  const float wmax = static_cast<float>(lim.max_angular_velocity);
  for (int t = 0; t < b.steps; ++t) {
    const float* vc = &b.v_cmd[static_cast<std::size_t>(t) * n];
    const float* wc = &b.w_cmd[static_cast<std::size_t>(t) * n];
    for (int s = 0; s < n; ++s) {
      const float vt = std::clamp(vc[s], vmin, vmax), wt = std::clamp(wc[s], -wmax, wmax);
      b.v[s] += std::clamp(vt - b.v[s], -dv, dv);
      b.w[s] += std::clamp(wt - b.w[s], -dw, dw);
      b.yaw[s] += b.w[s] * dt;
      b.x[s] += b.v[s] * std::cos(b.yaw[s]) * dt;
      b.y[s] += b.v[s] * std::sin(b.yaw[s]) * dt;
      b.min_clear[s] = std::min(b.min_clear[s], grid.lookup(b.x[s], b.y[s]));
    }
  }
}

// Nav2's size (2000 samples x 56 steps of 0.05 s) on the planner benchmarks' scene (BARN world 0 at
// 2.0 m/s), cycling through its poses as BM_MppiNav2Size does.
void BM_RolloutYardstick(benchmark::State& state) {
  const int samples = static_cast<int>(state.range(0)), steps = static_cast<int>(state.range(1));
  const benchmarks::Scene scene(2.0);
  std::vector<PlainGrid> grids;
  for (const auto& c : scene.cycles) grids.emplace_back(*c.field);
  const VelocityLimits limits = benchmarks::shipped_robot().limits;
  YardstickBatch batch(samples, steps, 2.0);
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t c = i++ % scene.cycles.size();
    yardstick_rollout(scene.cycles[c].odometry, limits, 0.05f, grids[c], batch);
    benchmark::DoNotOptimize(batch.min_clear.data());
    benchmark::ClobberMemory();
  }
  state.counters["samples"] = samples;
  state.counters["steps"] = steps;
  // Seconds per sample-step, the same counter as the planner benchmarks' (e.g. 12n = 12 ns).
  state.counters["per_sample_step"] = benchmark::Counter(static_cast<double>(samples) * steps,
                                                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_RolloutYardstick)->Args({2000, 56})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace ddpnav
