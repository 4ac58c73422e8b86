// Simulator hot paths: one 720-beam scan (BARN world 0 and the dense world 299), one physics step
// with its collision check, and one full 50 ms control period of simulation.
#include <benchmark/benchmark.h>

#include <string>

#include "barn_scene.hpp"
#include "sim/cylinder_index.hpp"
#include "sim/episode.hpp"
#include "sim/lidar.hpp"
#include "sim/ode_plant.hpp"
#include "sim/plant.hpp"
#include "sim/simulation_config.hpp"
#include "sim/world.hpp"

namespace {

using namespace ddpnav;

World barn_or_skip(benchmark::State& state, int index) {
  try {
    return load_world("barn:" + std::to_string(index), DDPNAV_BARN_DIR);
  } catch (const WorldError& e) {
    state.SkipWithError(e.what());
    return {};
  }
}

/// Poses along the world's reference path (so scans see what a driving robot sees), looked at in turn.
std::vector<Pose2> poses_along(const World& w) {
  std::vector<Pose2> out{w.start};
  for (std::size_t i = 1; i < w.reference_path.size(); ++i) {
    const Vec2 a = w.reference_path[i - 1], b = w.reference_path[i];
    const Vec2 d = b - a;
    if (d.squared_norm() > 0) out.push_back({a.x + 0.15, a.y + 0.10, std::atan2(d.y, d.x)});  // lattice frame
  }
  return out;
}

void scan_benchmark(benchmark::State& state, int world_index, bool noise) {
  const World w = barn_or_skip(state, world_index);
  if (w.cylinders.empty()) return;
  const CylinderIndex index(w.cylinders);
  LidarConfig config = benchmarks::shipped_lidar();
  if (!noise) config.range_noise_stddev = 0.0;
  const Lidar lidar(config);
  LaserScan scan;
  lidar.prepare(scan);
  RandomStream rng(1, 2);
  const std::vector<Pose2> poses = poses_along(w);
  std::size_t k = 0;
  for (auto _ : state) {
    lidar.scan(index, poses[k], 0.0, noise ? &rng : nullptr, scan);
    benchmark::DoNotOptimize(scan.ranges.data());
    k = (k + 1) % poses.size();
  }
  state.SetItemsProcessed(state.iterations() * config.beams);
}

void BM_Scan720_World0(benchmark::State& s) { scan_benchmark(s, 0, false); }
void BM_Scan720_World0_Noise(benchmark::State& s) { scan_benchmark(s, 0, true); }
void BM_Scan720_World299(benchmark::State& s) { scan_benchmark(s, 299, false); }
void BM_Scan720_World299_Noise(benchmark::State& s) { scan_benchmark(s, 299, true); }
BENCHMARK(BM_Scan720_World0);
BENCHMARK(BM_Scan720_World0_Noise);
BENCHMARK(BM_Scan720_World299);
BENCHMARK(BM_Scan720_World299_Noise);

/// The same 720 rays as single DDA marches (CylinderIndex::raycast), for comparison with the sweep.
void march_benchmark(benchmark::State& state, int world_index) {
  const World w = barn_or_skip(state, world_index);
  if (w.cylinders.empty()) return;
  const CylinderIndex index(w.cylinders);
  const LidarConfig config = benchmarks::shipped_lidar();
  const Lidar lidar(config);
  const std::vector<Pose2> poses = poses_along(w);
  std::vector<double> ranges(720);
  std::size_t k = 0;
  for (auto _ : state) {
    const Pose2 sensor = poses[k].compose(config.mount);
    for (int i = 0; i < 720; ++i) {
      const double a = sensor.yaw - 2.35619 + lidar.angle_increment() * i;
      ranges[static_cast<std::size_t>(i)] = index.raycast(sensor.position(), {std::cos(a), std::sin(a)}, 30.0);
    }
    benchmark::DoNotOptimize(ranges.data());
    k = (k + 1) % poses.size();
  }
}
void BM_Scan720_World0_DdaMarch(benchmark::State& s) { march_benchmark(s, 0); }
void BM_Scan720_World299_DdaMarch(benchmark::State& s) { march_benchmark(s, 299); }
BENCHMARK(BM_Scan720_World0_DdaMarch);
BENCHMARK(BM_Scan720_World299_DdaMarch);

void BM_Scan720_StartPose_World0(benchmark::State& state) {
  const World w = barn_or_skip(state, 0);
  if (w.cylinders.empty()) return;
  const CylinderIndex index(w.cylinders);
  const Lidar lidar(benchmarks::shipped_lidar());
  LaserScan scan;
  lidar.prepare(scan);
  for (auto _ : state) {
    lidar.scan(index, w.start, 0.0, nullptr, scan);
    benchmark::DoNotOptimize(scan.ranges.data());
  }
}
BENCHMARK(BM_Scan720_StartPose_World0);

/// The shipped configuration under plant profile `profile` (the structs have no defaults).
SimulationConfig shipped_config(const std::string& profile = "gazebo") {
  ConfigStore store;
  store.add_override("plant.profile=" + profile);
  return SimulationConfig::from_config(store);
}

/// The fast plant as its struct defaults were before they were deleted (for the "former" row of
/// docs/PLANT.md's speed table).
SimulationConfig former_plant_config() {
  ConfigStore store;
  for (const char* o : {"plant.profile=ideal", "plants/ideal.tracking.velocity_time_constant=0.05",
                        "plants/ideal.tracking.command_latency_cycles=1", "plants/ideal.slip.yaw_rate_efficiency=0.95",
                        "plants/ideal.slip.lateral_slip_coefficient=0.01", "plants/ideal.noise.linear_velocity=0.02",
                        "plants/ideal.noise.angular_velocity=0.02", "plants/ideal.odometry.linear_velocity_noise=0.01",
                        "plants/ideal.odometry.angular_velocity_noise=0.01", "plants/ideal.laser.range_noise_stddev=0.001"})
    store.add_override(o);
  return SimulationConfig::from_config(store);
}

void BM_PhysicsStep_World299(benchmark::State& state) {
  const World w = barn_or_skip(state, 299);
  if (w.cylinders.empty()) return;
  const CylinderIndex index(w.cylinders);
  const SimulationConfig config = former_plant_config();
  Plant plant(config.plant, 1);
  plant.reset(w.start);
  plant.set_target({0.3, 0.2});
  const double dt = 1.0 / config.physics_rate;
  const CollisionBody body = config.body_geometry.body();
  int k = 0;
  for (auto _ : state) {
    plant.step(dt);
    const bool hit = body.intersects(index, plant.state().pose);
    benchmark::DoNotOptimize(hit);
    if (++k == 2000) {  // stay near the start area, in reach of obstacles
      plant.reset(w.start);
      k = 0;
    }
  }
}
BENCHMARK(BM_PhysicsStep_World299);

void BM_CollisionCheck_World299(benchmark::State& state) {
  const World w = barn_or_skip(state, 299);
  if (w.cylinders.empty()) return;
  const CylinderIndex index(w.cylinders);
  const std::vector<Pose2> poses = poses_along(w);
  const CollisionBody body = shipped_config().body_geometry.body();
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(body.intersects(index, poses[k]));
    k = (k + 1) % poses.size();
  }
}
BENCHMARK(BM_CollisionCheck_World299);

/// Turns in place: the centre never moves, so the episode runs its full 100 s (2000 control
/// periods) while the scans sweep round the world. The cost measured is the simulator's alone.
class TurnInPlace : public Controller {
 public:
  void reset(Vec2) override {}
  VelocityCommand compute_command(const LaserScan& scan, const Odometry&) override {
    benchmark::DoNotOptimize(scan.ranges.data());
    return {0.0, 0.5};
  }
};

/// Runs whole turn-in-place episodes on `w`; items = control periods, so a rate reads per period.
void run_turn_in_place_episodes(benchmark::State& state, const World& w, const SimulationConfig& config) {
  TurnInPlace turn;
  long long cycles = 0;
  for (auto _ : state) {
    const EpisodeResult r = run_episode(w, turn, config, 1);
    cycles += r.cycles;
    benchmark::DoNotOptimize(r.sim_time);
  }
  state.SetItemsProcessed(cycles);
}

/// One 50 ms control period (10 physics steps with collision checks, 2.5 scans, odometry, one
/// controller call), the former default noisy plant and laser; episode setup amortised over 2000 periods.
void BM_ControlPeriod_World0(benchmark::State& state) {
  const World w = barn_or_skip(state, 0);
  if (w.cylinders.empty()) return;
  run_turn_in_place_episodes(state, w, former_plant_config());
}
BENCHMARK(BM_ControlPeriod_World0)->Unit(benchmark::kMillisecond);

/// The ODE Jackal's 5 ms episode step (five 1 ms quick-steps, contacts, controller, odometry and
/// the obstacle contact test) in the dense world, driving a slow arc near the start.
void BM_OdePhysicsStep_World299(benchmark::State& state) {
  const World w = barn_or_skip(state, 299);
  if (w.cylinders.empty()) return;
  const SimulationConfig config = shipped_config("ode");
  const PlantConfig& p = config.plant;
  const DriveLimits limits{p.max_linear_velocity, p.max_angular_velocity, p.max_linear_acceleration,
                           p.max_angular_acceleration};
  OdeJackalPlant plant(config.ode, limits, w.cylinders);
  plant.reset(w.start);
  plant.set_target({0.3, 0.2});
  const CylinderIndex index(w.cylinders);
  const CollisionBody body = config.body_geometry.body();
  int k = 0;
  for (auto _ : state) {
    plant.step(1.0 / config.physics_rate);
    benchmark::DoNotOptimize(plant.collided(index, body, nullptr));
    if (++k == 2000) {
      plant.reset(w.start);
      k = 0;
    }
  }
  state.SetItemsProcessed(state.iterations());  // items = 5 ms of simulated time
}
BENCHMARK(BM_OdePhysicsStep_World299);

/// BM_ControlPeriod_World0 under each shipped plant profile, and under the fast plant's former
/// struct defaults ("former": first-order lag, kinematic slip and noise, written as overrides of
/// the ideal profile now that the structs have no defaults): what a plant costs per control
/// period, the planner left out. Real-time factor = 50 ms / time per period.
void control_period_benchmark(benchmark::State& state, const std::string& profile) {
  const World w = barn_or_skip(state, 0);
  if (w.cylinders.empty()) return;
  const SimulationConfig config = profile == "former" ? former_plant_config() : shipped_config(profile);
  run_turn_in_place_episodes(state, w, config);
}
void BM_ControlPeriod_World0_Former(benchmark::State& s) { control_period_benchmark(s, "former"); }
void BM_ControlPeriod_World0_Gazebo(benchmark::State& s) { control_period_benchmark(s, "gazebo"); }
void BM_ControlPeriod_World0_Field(benchmark::State& s) { control_period_benchmark(s, "field"); }
void BM_ControlPeriod_World0_Ode(benchmark::State& s) { control_period_benchmark(s, "ode"); }
BENCHMARK(BM_ControlPeriod_World0_Former)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ControlPeriod_World0_Gazebo)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ControlPeriod_World0_Field)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ControlPeriod_World0_Ode)->Unit(benchmark::kMillisecond);

/// Per-episode setup: the cylinder grid of a dense world.
void BM_IndexBuild_World299(benchmark::State& state) {
  const World w = barn_or_skip(state, 299);
  if (w.cylinders.empty()) return;
  for (auto _ : state) {
    const CylinderIndex index(w.cylinders);
    benchmark::DoNotOptimize(index.entries());
  }
}
BENCHMARK(BM_IndexBuild_World299);

}  // namespace
