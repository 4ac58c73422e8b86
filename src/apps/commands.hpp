// The subcommands of the ddpnav program, each a thin layer over the library: parse, call, print.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "bench/episode_job.hpp"

namespace ddpnav {

struct GlobalOptions {
  std::string barn_dir;
  std::string config_dir;
  std::vector<std::string> overrides;
  std::string plant;  // --plant: a profile name or file (empty: plant.yaml's `profile`)
};

struct WorldOptions {
  std::string world;
  bool list_cylinders = false;
  std::string render_path;
};

struct RunOptions {
  EpisodeJob job;
  std::string render_path;
  std::vector<int> render_cycles;
  std::string trace_path;
};

struct BenchCliOptions {
  std::vector<std::string> worlds;    // directory, barn:0-299, gen:1-500, or single specs
  std::vector<std::string> planners;  // as given: items may hold comma-separated lists
  std::vector<std::string> speeds;    // as given; parsed by parse_speed_list
  int trials = 1;
  int jobs = 1;
  std::string out_path;
  std::string shard = "1/1";          // K/N
  std::uint64_t seed = 1;
  bool quiet = false;
  bool verbose = false;               // list every configuration difference when a resume is refused
  bool skip_missing_worlds = false;   // barn:N absent from the barn dir: leave out (listed) instead of failing
  std::string render_dir;             // when set, a picture per episode goes here
  bool render_failures_only = false;  // ... or only for collisions and timeouts
  bool dry_run = false;               // plan and check only
};
void add_bench_options(CLI::App& command, BenchCliOptions& options);

/// A --seed value: decimal digits only, within 0 .. 2^64 - 1 (CLI11 alone would wrap "-1" to 2^64 - 1,
/// saturate larger values and read "" as 0).
CLI::Validator seed_validator();
/// The items of a list option given as "a,b" and/or as separate arguments. An empty item ("a,,b",
/// a trailing comma) is an error naming the option: silently dropping it would run another sweep.
std::vector<std::string> split_list_option(const std::vector<std::string>& values, const std::string& option);
/// --speeds items as numbers; a non-number is an error naming the option.
std::vector<double> parse_speed_list(const std::vector<std::string>& values);

struct ReportCliOptions {
  std::vector<std::string> files;
  std::string markdown_path;
  std::string html_path;
  bool require_complete = false;  // exit 1 when the files lack planned episodes
};

int command_world(const GlobalOptions& global, const WorldOptions& options);
int command_run(const GlobalOptions& global, const RunOptions& options);
int command_bench(const GlobalOptions& global, const BenchCliOptions& options);
struct MergeOptions {
  std::string out_path;
  std::vector<std::string> inputs;
};
int command_merge(const MergeOptions& options);
int command_report(const GlobalOptions& global, const ReportCliOptions& options);

struct CalibrateCliOptions {
  std::string out_dir;
  std::string reference = "ode";
  std::string start = "gazebo";
  std::uint64_t seed = 1;
};
void add_calibrate_options(CLI::App& command, CalibrateCliOptions& options);
int command_calibrate(const GlobalOptions& global, const CalibrateCliOptions& options);

/// The configuration store of the global options, overrides applied.
ConfigStore make_config_store(const GlobalOptions& global);

}  // namespace ddpnav
