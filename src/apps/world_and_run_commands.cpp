#include <nlohmann/json.hpp>

#include <fstream>
#include <iostream>

#include "apps/commands.hpp"
#include "render/renderer.hpp"
#include "sim/simulation_config.hpp"
#include "sim/world.hpp"

namespace ddpnav {

ConfigStore make_config_store(const GlobalOptions& global) {
  ConfigStore store(global.config_dir);
  for (const auto& o : global.overrides) store.add_override(o);
  // --plant picks the profile; an unknown name or a bad profile file fails in the validation below.
  if (!global.plant.empty()) store.add_override("plant.profile=" + global.plant);
  validate_configuration(store);
  return store;
}

int command_world(const GlobalOptions& global, const WorldOptions& options) {
  // A malformed --set must fail, not be ignored; a picture draws the harness's body and goal circle.
  const ConfigStore store = make_config_store(global);
  if (!options.render_path.empty()) check_render_path(options.render_path);
  const World world = load_world(options.world, global.barn_dir);
  nlohmann::json out = {
      {"name", world.name},
      {"cylinders", world.cylinders.size()},
      {"path_length", world.path_length},
      {"optimal_time", world.optimal_time},
      {"start", {world.start.x, world.start.y, world.start.yaw}},
      {"goal", {world.goal.x, world.goal.y}},
      {"reference_path_points", world.reference_path.size()},
  };
  if (options.list_cylinders) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& c : world.cylinders) list.push_back({c.center.x, c.center.y, c.radius});
    out["cylinder_list"] = list;
  }
  if (!options.render_path.empty()) {
    RenderOptions render = harness_render_options(SimulationConfig::from_config(store));
    render.title = world.name;
    render_world(world, render, options.render_path);
  }
  std::cout << out.dump() << '\n';
  return 0;
}

int command_run(const GlobalOptions& global, const RunOptions& options) {
  const ConfigStore store = make_config_store(global);
  // Output paths are checked before the episode runs, not after it.
  if (!options.render_path.empty()) check_render_path(options.render_path);
  if (!options.trace_path.empty()) {
    std::ofstream probe(options.trace_path, std::ios::app);
    if (!probe) throw std::invalid_argument("--trace " + options.trace_path + ": cannot open the file for writing");
  }
  EpisodeArtifacts artifacts;
  artifacts.render_path = options.render_path;
  artifacts.render_rollout_cycles = options.render_cycles;
  artifacts.trace_path = options.trace_path;
  const nlohmann::json result = run_episode_job(options.job, store, global.barn_dir, &artifacts);
  std::cout << result.dump() << '\n';
  return 0;
}

}  // namespace ddpnav
