// The ddpnav command line: inspect worlds, run one episode, sweep benchmarks, write reports.
// Every user error (unknown planner, bad value, missing or malformed file) is one line on stderr
// and exit status 2; a crash is always a bug.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/commands.hpp"
#include "config/config.hpp"
#include "perception/scan_processing.hpp"
#include "planning/planner_catalog.hpp"
#include "sim/world.hpp"

namespace {

constexpr int kUsageError = 2;

}  // namespace

int main(int argc, char** argv) {
  using namespace ddpnav;
  CLI::App app{"ddpnav: Decremental Dynamics Planning for robot navigation"};
  app.set_version_flag("--version", DDPNAV_VERSION);
  app.require_subcommand(1);
  // Global options may also follow the subcommand (`ddpnav run --barn-dir DIR ...`).
  app.fallthrough();

  GlobalOptions global;
  app.add_option("--barn-dir", global.barn_dir,
                 "BARN worlds: a BARN Challenge checkout or the plain-text folder (for barn:N); "
                 "default $DDPNAV_BARN_DIR");
  app.add_option("--config-dir", global.config_dir, "directory of YAML parameter files")
      ->default_str(ConfigStore::default_directory());
  app.add_option("--set", global.overrides, "override a parameter: FILE.KEY=VALUE, e.g. ddp.schedule.exponent=1.4")
      ->take_all();
  app.add_option("--plant", global.plant,
                 "plant profile: ideal, gazebo (default), field, ode, or a profile .yaml file (docs/PLANT.md)");

  WorldOptions world_options;
  auto* world_cmd = app.add_subcommand("world", "print a world's summary as JSON");
  world_cmd->add_option("world", world_options.world, "file path (.txt or .world), barn:N or gen:SEED")->required();
  world_cmd->add_flag("--cylinders", world_options.list_cylinders, "also list every cylinder");
  world_cmd->add_option("--render", world_options.render_path, "draw the world (.png or .svg)");

  RunOptions run_options;
  auto* run_cmd = app.add_subcommand("run", "run one episode and print its result as JSON");
  run_cmd->add_option("--world", run_options.job.world, "file path, barn:N or gen:SEED")->required();
  run_cmd->add_option("--planner", run_options.job.planner, planner_list_text())
      ->required();
  run_cmd->add_option("--max-speed", run_options.job.max_speed, "maximum linear velocity (m/s)")->default_val(1.0);
  run_cmd->add_option("--seed", run_options.job.seed, "seed for noise and sampling")->default_val(1)->check(seed_validator());
  run_cmd->add_option("--trial", run_options.job.trial, "trial index (enters the episode seed)")
      ->default_val(0)
      ->check(CLI::NonNegativeNumber);
  run_cmd->add_option("--render", run_options.render_path, "draw the episode (.png or .svg)");
  run_cmd->add_option("--render-cycles", run_options.render_cycles, "control cycles whose rollouts to draw")
      ->delimiter(',');
  run_cmd->add_option("--trace", run_options.trace_path, "write one JSON line per control cycle");

  BenchCliOptions bench_options;
  auto* bench_cmd = app.add_subcommand("bench", "run a sweep of episodes into a JSON-lines file");
  add_bench_options(*bench_cmd, bench_options);

  MergeOptions merge_options;
  auto* merge_cmd = app.add_subcommand("merge", "merge the shard files of one sweep into one file");
  merge_cmd->add_option("out", merge_options.out_path, "merged output (.jsonl)")->required();
  merge_cmd->add_option("inputs", merge_options.inputs, "shard files")->required()->check(CLI::ExistingFile);

  ReportCliOptions report_options;
  auto* report_cmd = app.add_subcommand("report", "tables (Markdown) and an HTML page from sweep files");
  report_cmd->add_option("files", report_options.files, "sweep files (.jsonl)")->required()->check(CLI::ExistingFile);
  report_cmd->add_option("--markdown", report_options.markdown_path, "write the Markdown tables here (default stdout)");
  report_cmd->add_option("--html", report_options.html_path, "write the self-contained HTML page here");
  report_cmd->add_flag("--require-complete", report_options.require_complete,
                       "exit status 1 (after writing the report) when planned episodes are missing");

  CalibrateCliOptions calibrate_options;
  auto* calibrate_cmd = app.add_subcommand("calibrate", "fit the fast plant to the ODE Jackal: profile, report, plots");
  add_calibrate_options(*calibrate_cmd, calibrate_options);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, as for every other user error (CLI11's own message adds a "Run with --help" line).
    std::cerr << "ddpnav: " << one_line(e.what(), 500) << " (see --help)\n";
    return kUsageError;
  }
  if (global.barn_dir.empty()) {
    if (const char* env = std::getenv("DDPNAV_BARN_DIR")) global.barn_dir = env;
  }
  if (global.config_dir.empty()) global.config_dir = ConfigStore::default_directory();

  try {
    if (*world_cmd) return command_world(global, world_options);
    if (*run_cmd) return command_run(global, run_options);
    if (*bench_cmd) return command_bench(global, bench_options);
    if (*merge_cmd) return command_merge(merge_options);
    if (*report_cmd) return command_report(global, report_options);
    if (*calibrate_cmd) return command_calibrate(global, calibrate_options);
  } catch (const WorldError& e) {
    std::cerr << "ddpnav: world error: " << one_line(e.what(), 500) << '\n';
    return kUsageError;
  } catch (const ConfigError& e) {
    std::cerr << "ddpnav: configuration error: " << one_line(e.what(), 500) << '\n';
    return kUsageError;
  } catch (const ScanError& e) {
    std::cerr << "ddpnav: scan error: " << one_line(e.what(), 500) << '\n';
    return kUsageError;
  } catch (const std::invalid_argument& e) {
    std::cerr << "ddpnav: " << one_line(e.what(), 500) << '\n';
    return kUsageError;
  } catch (const std::exception& e) {
    std::cerr << "ddpnav: error: " << one_line(e.what(), 500) << '\n';
    return 1;
  }
  return kUsageError;
}
