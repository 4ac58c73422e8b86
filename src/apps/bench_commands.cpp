#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "apps/commands.hpp"
#include "bench/report.hpp"
#include "bench/sweep.hpp"
#include "bench/sweep_file.hpp"
#include "planning/planner_registry.hpp"

namespace ddpnav {
namespace {

/// A file name from a job's key: world specs contain ':' and '/', which file names should not.
std::string picture_name(const EpisodeJob& job) {
  std::string world = std::filesystem::path(job.world).stem().string();
  if (job.world.find(':') != std::string::npos) world = job.world;
  for (char& c : world)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  char speed[16];
  std::snprintf(speed, sizeof speed, "%.2f", job.max_speed);
  return world + "_" + job.planner + "_" + speed + "_t" + std::to_string(job.trial) + ".png";
}

}  // namespace

CLI::Validator seed_validator() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const std::string why = "a seed is an integer in [0, 18446744073709551615], got '" + one_line(text, 40) + "'";
        if (text.empty() || text.size() > 20) return why;
        for (char c : text)
          if (c < '0' || c > '9') return why;
        if (text.size() == 20 && text > "18446744073709551615") return why;
        return {};
      },
      "SEED");
}

std::vector<std::string> split_list_option(const std::vector<std::string>& values, const std::string& option) {
  std::vector<std::string> items;
  for (const auto& value : values) {
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = value.find(',', start);
      const std::string item = value.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      if (item.empty())
        throw std::invalid_argument(option + " '" + one_line(value, 80) + "': an empty item (two commas, or one at an end)");
      items.push_back(item);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  return items;
}

std::vector<double> parse_speed_list(const std::vector<std::string>& values) {
  std::vector<double> speeds;
  for (const auto& item : split_list_option(values, "--speeds")) {
    double v = 0.0;
    const auto r = std::from_chars(item.data(), item.data() + item.size(), v);
    if (r.ec != std::errc() || r.ptr != item.data() + item.size() || !std::isfinite(v))
      throw std::invalid_argument("--speeds: '" + one_line(item, 40) + "' is not a number (m/s)");
    speeds.push_back(v);
  }
  return speeds;
}

void add_bench_options(CLI::App& command, BenchCliOptions& options) {
  command.add_option("--worlds", options.worlds, "a directory, barn:0-299 (with --barn-dir), gen:1-500, or world specs")
      ->required()
      ->delimiter(' ');
  command.add_option("--planners", options.planners, "comma-separated planner names")->required();
  command.add_option("--speeds", options.speeds, "comma-separated maximum speeds (m/s)")->required();
  command.add_option("--trials", options.trials, "trials per world x planner x speed")->default_val(1);
  command.add_option("--jobs", options.jobs, "worker threads")->default_val(1);
  command.add_option("--out", options.out_path, "output file (.jsonl); resumed when it exists")->required();
  command.add_option("--shard", options.shard, "run shard K of N (K/N)")->default_val("1/1");
  command.add_option("--seed", options.seed, "base seed")->default_val(1)->check(seed_validator());
  command.add_flag("--quiet", options.quiet, "no progress output");
  command.add_flag("--verbose", options.verbose, "when a resume is refused, list every configuration difference");
  command.add_flag("--skip-missing-worlds", options.skip_missing_worlds,
                   "leave out (and list) barn:N absent from --barn-dir instead of failing");
  command.add_option("--render-dir", options.render_dir, "draw every episode as DIR/<world>_<planner>_<speed>_t<trial>.png");
  command.add_flag("--render-failures", options.render_failures_only, "with --render-dir: draw only collisions and timeouts");
  command.add_flag("--dry-run", options.dry_run, "check the options and print the episode counts; run nothing");
}

int command_bench(const GlobalOptions& global, const BenchCliOptions& cli) {
  const ConfigStore store = make_config_store(global);
  SweepOptions options;
  options.worlds = cli.worlds;
  options.barn_dir = global.barn_dir;
  options.planners = split_list_option(cli.planners, "--planners");
  options.speeds = parse_speed_list(cli.speeds);
  // Checked here, not inside the first episode, so a bad speed fails before the file is written.
  for (const double v : options.speeds) check_max_speed(v, store);
  options.trials = cli.trials;
  options.seed = cli.seed;
  options.skip_missing_worlds = cli.skip_missing_worlds;
  options.jobs = cli.jobs;
  options.out_path = cli.out_path;
  options.shard = parse_shard(cli.shard);
  options.program_version = DDPNAV_VERSION;
  options.allowed_planners = planner_names();
  if (cli.quiet) options.progress = ProgressMode::none;
  options.dry_run = cli.dry_run;
  options.verbose = cli.verbose;
  const std::string barn_dir = global.barn_dir;
  if (!cli.render_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(cli.render_dir, ec);
    if (ec) throw std::invalid_argument("--render-dir " + cli.render_dir + ": cannot create directory: " + ec.message());
  }
  const EpisodeFn episode = with_config_per_thread(store, [barn_dir, cli](const EpisodeJob& job, const ConfigStore& config) {
    if (cli.render_dir.empty()) return run_episode_job(job, config, barn_dir);
    EpisodeArtifacts artifacts;
    artifacts.render_path = cli.render_dir + "/" + picture_name(job);
    // Drawing costs tens of milliseconds, so failures-only keeps a large sweep cheap; the episode
    // itself is identical either way (drawing happens after it ended).
    artifacts.render_failures_only = cli.render_failures_only;
    return run_episode_job(job, config, barn_dir, &artifacts);
  });
  return bench_main(options, episode, store, std::cerr);
}

int command_merge(const MergeOptions& options) { return merge_main(options.inputs, options.out_path, std::cerr); }

int command_report(const GlobalOptions&, const ReportCliOptions& options) {
  return report_main(options.files, options.markdown_path, options.html_path, std::cout, std::cerr, options.require_complete);
}

}  // namespace ddpnav
