// The sweep: the cartesian product worlds x planners x speeds x trials run on a thread pool into a
// JSON-lines file, sharded (K/N) and resumable after any kill, one complete line per episode.
#pragma once

#include <nlohmann/json.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "bench/episode_job.hpp"
#include "bench/progress.hpp"
#include "bench/world_list.hpp"
#include "config/config.hpp"
#include "planning/planner_registry.hpp"

namespace ddpnav {

/// One episode: job in, the run's JSON object out (at least "status"; usually the fields of
/// run_episode_job). Called from several threads at once, so it must be thread-safe, and its result
/// must depend on the job's key alone (use episode_seed(job)).
using EpisodeFn = std::function<nlohmann::json(const EpisodeJob&)>;
using ConfiguredEpisodeFn = std::function<nlohmann::json(const EpisodeJob&, const ConfigStore&)>;

/// Gives every worker thread its own ConfigStore, a clone of `prototype` (the same file text, read
/// once when `prototype` was built, and the same overrides): ConfigStore caches and ConfigNode's
/// read-key bookkeeping are not safe to share across threads. No thread reads the directory again.
/// Typical use: with_config_per_thread(store, [&](auto& job, auto& cfg) { return run_episode_job(job, cfg, barn); }).
EpisodeFn with_config_per_thread(const ConfigStore& prototype, ConfiguredEpisodeFn fn);

/// Shard K of N (1-based). A job belongs to shard K when fnv1a64(key) mod N == K - 1: stable, and
/// independent of --jobs, of the order of the lists and of which other jobs exist. (Hashing rather
/// than taking every N-th index avoids aliasing: with 3 speeds and N = 3, index mod N would give each
/// shard one speed, and the 2 m/s shard would finish long before the 1 m/s one.)
struct Shard {
  int index = 1;
  int count = 1;
  std::string text() const { return std::to_string(index) + "/" + std::to_string(count); }
};
/// Parses "K/N" (1 <= K <= N). Throws std::invalid_argument naming the text.
Shard parse_shard(const std::string& text);
bool in_shard(const EpisodeJob& job, const Shard& shard);

struct SweepOptions {
  std::vector<std::string> worlds;  // specs: directory, barn:0-299, barn:0,5,7, gen:1-500, files
  std::string barn_dir;             // for barn:N
  BarnExistsFn barn_exists;         // empty: barn_world_exists(barn_dir, N)
  bool skip_missing_worlds = false; // false: an absent barn:N is an error; true: left out and listed
  std::vector<std::string> planners;
  std::vector<double> speeds;       // m/s
  int trials = 1;
  std::uint64_t seed = 1;
  int jobs = 1;                     // worker threads
  std::string out_path;             // .jsonl; resumed when it exists
  Shard shard;
  std::string program_version = "unknown";  // enters the config hash: pass DDPNAV_VERSION
  /// Planner names accepted before any work starts; empty accepts anything.
  std::vector<std::string> allowed_planners = planner_names();

  ProgressMode progress = ProgressMode::automatic;
  std::ostream* progress_stream = nullptr;  // nullptr: std::cerr (and isatty(stderr) decides the mode)
  bool progress_stream_is_terminal = false; // for a given stream in `automatic` mode
  double progress_interval_s = 10.0;        // between plain lines
  /// Resuming a file of another configuration fails with one line naming the first differences;
  /// verbose also lists every difference on the progress stream first.
  bool verbose = false;

  /// When set and true, no new episode starts; those running finish and are written.
  const std::atomic<bool>* stop = nullptr;

  /// bench_main only: validate and plan, print the counts, run nothing and write no file.
  bool dry_run = false;
};

/// The jobs of a sweep, before resuming.
struct SweepPlan {
  WorldList worlds;
  std::vector<EpisodeJob> all;    // the full product, in the stable order trial > world > planner > speed
  std::vector<EpisodeJob> shard;  // those of options.shard, same order
};

/// Validates the options and expands the product. Throws std::invalid_argument (WorldSpecError for
/// worlds) naming what is wrong: no planner, unknown planner, bad speed, trials/jobs out of range,
/// two jobs with the same key.
SweepPlan plan_sweep(const SweepOptions& options);

struct SweepSummary {
  std::string out_path;
  std::string config_hash;
  std::size_t total = 0;             // jobs in this shard
  std::size_t already_done = 0;      // found in the file at start (skipped)
  std::size_t ran = 0;               // run and written now
  std::size_t successes = 0;         // over already_done + ran
  std::size_t truncated_bytes = 0;   // partial last line dropped at start
  std::vector<std::string> missing_worlds;  // left out (skip_missing_worlds)
  bool interrupted = false;          // stopped by options.stop before finishing
  double wall_s = 0.0;
  bool complete() const { return already_done + ran == total; }
};

/// Runs (or resumes) a sweep. The output file's first line is the header {"type":"header",
/// "format", "version", "config", "config_hash", "sweep"}; each episode is one line: the episode
/// function's object plus "type":"episode", "key", "trial", "config_hash" and "timing" {"wall_s",
/// "cpu_s" (the worker thread's CPU time), "finished_unix", "session", "host"}.
/// Resuming: a trailing partial line is truncated away, keys already present are skipped; a file
/// whose header has another config_hash is refused (SweepFileError listing the differences), as is
/// a file another process is writing. An exception from the episode function stops the sweep
/// (finished episodes stay written) and is rethrown after a line naming the job's key.
SweepSummary run_sweep(const SweepOptions& options, const EpisodeFn& episode, const ConfigStore& config);

/// A flag set by SIGINT/SIGTERM (handlers installed on first call). A second signal kills at once.
std::atomic<bool>& stop_on_interrupt_signal();

/// Exit statuses of bench_main / report_main.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;     // an unexpected error, or an incomplete sweep
inline constexpr int kExitBadInput = 2;    // bad options, worlds, configuration or sweep file
inline constexpr int kExitInterrupted = 130;

/// The whole `ddpnav bench` after parsing: runs the sweep with Ctrl-C stopping it cleanly, prints a
/// one-line summary to `err`, maps errors to exit statuses (messages on `err`). With
/// options.dry_run it only plans (and checks the configuration) and says what it would run.
int bench_main(SweepOptions options, const EpisodeFn& episode, const ConfigStore& config, std::ostream& err);

/// The whole `ddpnav merge OUT IN...`: merge_sweep_files with a summary line, or exit status 2 and
/// the reason on `err`.
int merge_main(const std::vector<std::string>& inputs, const std::string& output, std::ostream& err);

}  // namespace ddpnav
