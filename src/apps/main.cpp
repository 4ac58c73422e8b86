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

using namespace ddpnav;

constexpr int kUsageError = 2;

// Every subcommand's options, filled by CLI11, and the subcommand objects that say which one ran.
struct CommandLine {
  GlobalOptions global;
  WorldOptions world;
  RunOptions run;
  BenchCliOptions bench;
  MergeOptions merge;
  ReportCliOptions report;
  CalibrateCliOptions calibrate;
  CLI::App* world_cmd = nullptr;
  CLI::App* run_cmd = nullptr;
  CLI::App* bench_cmd = nullptr;
  CLI::App* merge_cmd = nullptr;
  CLI::App* report_cmd = nullptr;
  CLI::App* calibrate_cmd = nullptr;
};

void add_global_options(CLI::App& app, GlobalOptions& global) {
  app.add_option("--barn-dir", global.barn_dir,
                 "BARN worlds: a BARN Challenge checkout or the plain-text folder (for barn:N); "
                 "default $DDPNAV_BARN_DIR");
  app.add_option("--config-dir", global.config_dir, "directory of YAML parameter files")
      ->default_str(ConfigStore::default_directory());
  app.add_option("--set", global.overrides, "override a parameter: FILE.KEY=VALUE, e.g. ddp.schedule.exponent=1.4")
      ->take_all();
  app.add_option("--plant", global.plant,
                 "plant profile: ideal, gazebo (default), field, ode, or a profile .yaml file (docs/PLANT.md)");
}

CLI::App* add_world_command(CLI::App& app, WorldOptions& world) {
  auto* cmd = app.add_subcommand("world", "print a world's summary as JSON");
  cmd->add_option("world", world.world, "file path (.txt or .world), barn:N or gen:SEED")->required();
  cmd->add_flag("--cylinders", world.list_cylinders, "also list every cylinder");
  cmd->add_option("--render", world.render_path, "draw the world (.png or .svg)");
  return cmd;
}

CLI::App* add_run_command(CLI::App& app, RunOptions& run) {
  auto* cmd = app.add_subcommand("run", "run one episode and print its result as JSON");
  cmd->add_option("--world", run.job.world, "file path, barn:N or gen:SEED")->required();
  cmd->add_option("--planner", run.job.planner, planner_list_text())->required();
  cmd->add_option("--max-speed", run.job.max_speed, "maximum linear velocity (m/s)")->default_val(1.0);
  cmd->add_option("--seed", run.job.seed, "seed for noise and sampling")->default_val(1)->check(seed_validator());
  cmd->add_option("--trial", run.job.trial, "trial index (enters the episode seed)")
      ->default_val(0)
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--render", run.render_path, "draw the episode (.png or .svg)");
  cmd->add_option("--render-cycles", run.render_cycles, "control cycles whose rollouts to draw")->delimiter(',');
  cmd->add_option("--trace", run.trace_path, "write one JSON line per control cycle");
  return cmd;
}

CLI::App* add_merge_command(CLI::App& app, MergeOptions& merge) {
  auto* cmd = app.add_subcommand("merge", "merge the shard files of one sweep into one file");
  cmd->add_option("out", merge.out_path, "merged output (.jsonl)")->required();
  cmd->add_option("inputs", merge.inputs, "shard files")->required()->check(CLI::ExistingFile);
  return cmd;
}

CLI::App* add_report_command(CLI::App& app, ReportCliOptions& report) {
  auto* cmd = app.add_subcommand("report", "tables (Markdown) and an HTML page from sweep files");
  cmd->add_option("files", report.files, "sweep files (.jsonl)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--markdown", report.markdown_path, "write the Markdown tables here (default stdout)");
  cmd->add_option("--html", report.html_path, "write the self-contained HTML page here");
  cmd->add_flag("--require-complete", report.require_complete,
                "exit status 1 (after writing the report) when planned episodes are missing");
  return cmd;
}

void add_commands(CLI::App& app, CommandLine& cli) {
  add_global_options(app, cli.global);
  cli.world_cmd = add_world_command(app, cli.world);
  cli.run_cmd = add_run_command(app, cli.run);
  cli.bench_cmd = app.add_subcommand("bench", "run a sweep of episodes into a JSON-lines file");
  add_bench_options(*cli.bench_cmd, cli.bench);
  cli.merge_cmd = add_merge_command(app, cli.merge);
  cli.report_cmd = add_report_command(app, cli.report);
  cli.calibrate_cmd = app.add_subcommand("calibrate", "fit the fast plant to the ODE Jackal: profile, report, plots");
  add_calibrate_options(*cli.calibrate_cmd, cli.calibrate);
}

// The subcommand that was given, with every user error mapped to one line and exit status 2.
int run_command(const CommandLine& cli) {
  try {
    if (*cli.world_cmd) return command_world(cli.global, cli.world);
    if (*cli.run_cmd) return command_run(cli.global, cli.run);
    if (*cli.bench_cmd) return command_bench(cli.global, cli.bench);
    if (*cli.merge_cmd) return command_merge(cli.merge);
    if (*cli.report_cmd) return command_report(cli.global, cli.report);
    if (*cli.calibrate_cmd) return command_calibrate(cli.global, cli.calibrate);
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ddpnav: Decremental Dynamics Planning for robot navigation"};
  app.set_version_flag("--version", DDPNAV_VERSION);
  app.require_subcommand(1);
  // Global options may also follow the subcommand (`ddpnav run --barn-dir DIR ...`).
  app.fallthrough();
  CommandLine cli;
  add_commands(app, cli);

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
  if (cli.global.barn_dir.empty()) {
    if (const char* env = std::getenv("DDPNAV_BARN_DIR")) cli.global.barn_dir = env;
  }
  if (cli.global.config_dir.empty()) cli.global.config_dir = ConfigStore::default_directory();
  return run_command(cli);
}
