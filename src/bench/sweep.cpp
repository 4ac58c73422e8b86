#include "bench/sweep.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <exception>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <time.h>
#include <unistd.h>

#include "bench/config_hash.hpp"
#include "bench/sweep_file.hpp"
#include "bench/sweep_output.hpp"
#include "sim/world.hpp"

namespace ddpnav {
namespace {

constexpr int kMaxJobs = 1024;
constexpr int kMaxTrials = 100000;

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// The calling thread's CPU time (s): an episode runs on one worker thread, so the difference over
// it is the core-seconds the episode used, which other processes sharing the cores inflate far
// less than its wall time.
double thread_cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

double steady_now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "";
  return buf;
}

std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : sep) + s;
  return out;
}

}  // namespace

const std::vector<std::string>& paper_planner_names() {
  static const std::vector<std::string> names = {"dwa", "dwa-ddp", "mppi", "mppi-ddp", "log-mppi", "log-mppi-ddp", "ddp"};
  return names;
}

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  auto bad = [&](const std::string& why) {
    return std::invalid_argument("--shard '" + text + "': " + why + " (expected K/N with 1 <= K <= N, e.g. 2/8)");
  };
  if (slash == std::string::npos) throw bad("no '/'");
  const std::string k = text.substr(0, slash), n = text.substr(slash + 1);
  auto number = [&](const std::string& s) {
    if (s.empty() || s.size() > 9 || !std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); }))
      throw bad("'" + s + "' is not a positive integer");
    return std::stoi(s);
  };
  Shard shard{number(k), number(n)};
  if (shard.count < 1 || shard.index < 1 || shard.index > shard.count) throw bad("K out of range");
  return shard;
}

bool in_shard(const EpisodeJob& job, const Shard& shard) {
  return fnv1a64(job.key()) % static_cast<std::uint64_t>(shard.count) == static_cast<std::uint64_t>(shard.index - 1);
}

EpisodeFn with_config_per_thread(const ConfigStore& prototype, ConfiguredEpisodeFn fn) {
  struct Shared {
    Shared(ConfigStore p, ConfiguredEpisodeFn f) : prototype(std::move(p)), fn(std::move(f)) {}
    ConfigStore prototype;  // a clone: shares the file text read once, parses nothing itself
    ConfiguredEpisodeFn fn;
    std::mutex mutex;
    std::map<std::thread::id, std::unique_ptr<ConfigStore>> stores;
  };
  auto shared = std::make_shared<Shared>(prototype.clone(), std::move(fn));
  return [shared](const EpisodeJob& job) {
    ConfigStore* store = nullptr;
    {
      std::lock_guard<std::mutex> lock(shared->mutex);
      auto& slot = shared->stores[std::this_thread::get_id()];
      if (!slot) slot = std::make_unique<ConfigStore>(shared->prototype.clone());
      store = slot.get();
    }
    return shared->fn(job, *store);
  };
}

// Progress of planning a sweep, shown only for a large one (a gen: range of a million worlds plans
// for seconds): what is being done, then up to ten lines of episodes planned, then the time taken.
class PlanProgress {
 public:
  explicit PlanProgress(const SweepOptions& options)
      : err_(options.progress_stream ? *options.progress_stream : std::cerr),
        on_(options.progress != ProgressMode::none && large(options.worlds)),
        t0_(std::chrono::steady_clock::now()) {}
  void note(const std::string& what) {
    if (on_) err_ << "bench: planning: " << what << '\n' << std::flush;
  }
  void planned(std::size_t n, std::size_t total) {
    const std::size_t step = std::max(kPlanProgressStep, total / 10);  // ten lines at most
    if (on_ && n % step == 0) err_ << "bench: planning: " << n << " of " << total << " episodes\n" << std::flush;
  }
  void done(std::size_t n) {
    if (!on_) return;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    err_ << "bench: planning: " << n << " episodes planned in " << std::round(s * 10.0) / 10.0 << " s\n" << std::flush;
  }

 private:
  static constexpr std::size_t kPlanProgressStep = 100'000;
  // Only index lists of at least kLargeWorldCount worlds are worth the lines; counting them is
  // cheap (a vector of numbers, no names).
  static bool large(const std::vector<std::string>& specs) {
    constexpr std::size_t kLargeWorldCount = 100'000;
    std::size_t worlds = 0;
    for (const auto& spec : specs) {
      if (spec.rfind("gen:", 0) != 0 && spec.rfind("barn:", 0) != 0) continue;
      try {
        worlds += parse_index_list(spec.substr(spec.find(':') + 1), spec).size();
      } catch (const WorldSpecError&) {
        return false;  // the expansion reports the bad spec
      }
    }
    return worlds >= kLargeWorldCount;
  }
  std::ostream& err_;
  bool on_;
  std::chrono::steady_clock::time_point t0_;
};

SweepPlan plan_sweep(const SweepOptions& options) {
  if (options.planners.empty()) throw std::invalid_argument("no planners given (e.g. --planners dwa,ddp)");
  if (!options.allowed_planners.empty()) {
    for (const auto& p : options.planners)
      if (std::find(options.allowed_planners.begin(), options.allowed_planners.end(), p) == options.allowed_planners.end())
        throw std::invalid_argument("unknown planner '" + p + "' (one of: " + join(options.allowed_planners, ", ") + ")");
  }
  if (options.speeds.empty()) throw std::invalid_argument("no speeds given (e.g. --speeds 1.0,1.5,2.0)");
  for (double v : options.speeds)
    if (!std::isfinite(v) || v <= 0.0) {
      std::ostringstream s;
      s << "speed " << v << " m/s: must be a positive number";
      throw std::invalid_argument(s.str());
    }
  if (options.trials < 1 || options.trials > kMaxTrials)
    throw std::invalid_argument("--trials " + std::to_string(options.trials) + " outside [1, " + std::to_string(kMaxTrials) + "]");
  if (options.jobs < 1 || options.jobs > kMaxJobs)
    throw std::invalid_argument("--jobs " + std::to_string(options.jobs) + " outside [1, " + std::to_string(kMaxJobs) + "]");
  if (options.shard.count < 1 || options.shard.index < 1 || options.shard.index > options.shard.count)
    throw std::invalid_argument("shard " + options.shard.text() + ": expected K/N with 1 <= K <= N");

  SweepPlan plan;
  WorldListOptions wl;
  wl.barn_dir = options.barn_dir;
  wl.exists = options.barn_exists;
  wl.skip_missing = options.skip_missing_worlds;
  // A large product (gen:0-999999) takes seconds to plan: say so first, then report progress.
  PlanProgress planning(options);
  planning.note("expanding --worlds");
  plan.worlds = expand_world_specs(options.worlds, wl);

  // Duplicate planners or speeds in the lists are harmless repeats: keep the first.
  std::vector<std::string> planners;
  for (const auto& p : options.planners)
    if (std::find(planners.begin(), planners.end(), p) == planners.end()) planners.push_back(p);
  std::vector<double> speeds;
  for (double v : options.speeds)
    if (std::find(speeds.begin(), speeds.end(), v) == speeds.end()) speeds.push_back(v);

  // Trial outermost, then world, planner, speed: a sweep stopped early holds every planner on the
  // same worlds, so its partial tables still compare like with like.
  const std::size_t total = plan.worlds.worlds.size() * planners.size() * speeds.size() * static_cast<std::size_t>(options.trials);
  planning.note(std::to_string(plan.worlds.worlds.size()) + " worlds x " + std::to_string(planners.size()) + " planner(s) x " +
                std::to_string(speeds.size()) + " speed(s) x " + std::to_string(options.trials) + " trial(s) = " +
                std::to_string(total) + " episodes");
  std::set<std::string> keys;
  for (int trial = 0; trial < options.trials; ++trial)
    for (const auto& world : plan.worlds.worlds)
      for (const auto& planner : planners)
        for (double speed : speeds) {
          EpisodeJob job;
          job.world = world;
          job.planner = planner;
          job.max_speed = speed;
          job.seed = options.seed;
          job.trial = trial;
          if (!keys.insert(job.key()).second) {
            std::ostringstream s;
            s << "two jobs share the key '" << job.key() << "' (speeds that round to the same value in the key? "
              << "speed " << speed << ")";
            throw std::invalid_argument(s.str());
          }
          plan.all.push_back(job);
          planning.planned(plan.all.size(), total);
        }
  for (const auto& job : plan.all)
    if (in_shard(job, options.shard)) plan.shard.push_back(job);
  planning.done(plan.all.size());
  return plan;
}

namespace {

// The episodes of the shard that the file does not hold yet, in plan order.
struct PendingJobs {
  std::vector<const EpisodeJob*> todo;
  std::size_t already_done = 0;     // in the file already (skipped)
  std::size_t already_success = 0;  // of those, successes (for the progress count)
};

PendingJobs pending_jobs(const std::vector<EpisodeJob>& shard, const ExistingFile& existing) {
  PendingJobs pending;
  for (const auto& job : shard) {
    const std::string key = job.key();
    if (existing.keys.count(key)) {
      ++pending.already_done;
      if (existing.success.at(key)) ++pending.already_success;
    } else {
      pending.todo.push_back(&job);
    }
  }
  return pending;
}

// The header's record of this run's options.
nlohmann::json sweep_record(const SweepOptions& options, const SweepPlan& plan, const ConfigStore& config, double session) {
  return {
      {"worlds", options.worlds},
      {"world_count", plan.worlds.worlds.size()},
      {"missing_worlds", plan.worlds.missing},
      {"planners", options.planners},
      {"speeds", options.speeds},
      {"trials", options.trials},
      {"seed", options.seed},
      {"shard", options.shard.text()},
      {"jobs", options.jobs},
      {"barn_dir", options.barn_dir},
      {"overrides", config.overrides()},
      {"config_dir", config.directory()},
      {"episodes", plan.all.size()},
      {"started_unix", session},
  };
}

void print_start(std::ostream& err, const SweepOptions& options, const SweepPlan& plan, const SweepSummary& summary) {
  if (!plan.worlds.missing.empty())
    err << "bench: left out " << plan.worlds.missing.size() << " BARN world(s) absent from '" << options.barn_dir
        << "': " << compact_world_names(plan.worlds.missing) << '\n';
  if (options.progress == ProgressMode::none) return;
  err << "bench: " << summary.total << " episodes in shard " << options.shard.text() << " of " << plan.all.size();
  if (summary.already_done) err << ", " << summary.already_done << " already in " << options.out_path << " (resumed)";
  if (summary.truncated_bytes) err << ", dropped a partial last line of " << summary.truncated_bytes << " bytes";
  err << "; " << options.jobs << " job(s), configuration " << summary.config_hash << '\n' << std::flush;
}

// The worker threads (the calling one too): each takes the next pending job, runs it and appends
// its line. The first error (an episode's, or a failed write) stops new episodes from starting;
// it is kept, with what failed, for run_sweep to report and rethrow.
class EpisodePool {
 public:
  EpisodePool(const std::vector<const EpisodeJob*>& todo, const SweepOptions& options, const EpisodeFn& episode,
              SweepWriter& writer, Progress& progress, std::string hash, double session)
      : todo_(todo), options_(options), episode_(episode), writer_(writer), progress_(progress), hash_(std::move(hash)),
        session_(session), host_(host_name()) {}

  void run() {
    const std::size_t threads = std::min<std::size_t>(static_cast<std::size_t>(options_.jobs), std::max<std::size_t>(todo_.size(), 1));
    std::vector<std::thread> pool;
    for (std::size_t t = 1; t < threads; ++t) pool.emplace_back([this] { work(); });
    work();
    for (auto& t : pool) t.join();
  }
  std::size_t ran() const { return ran_; }
  std::exception_ptr error() const { return error_; }
  const std::string& error_what() const { return error_what_; }  // "episode 'KEY' failed" or "writing episode 'KEY' failed"

 private:
  void work() {
    while (!failed_.load() && !(options_.stop && options_.stop->load())) {
      const std::size_t i = next_.fetch_add(1);
      if (i >= todo_.size() || !run_one(*todo_[i])) return;
    }
  }

  bool run_one(const EpisodeJob& job) {
    const std::string key = job.key();
    const double t0 = steady_now();
    const double cpu0 = thread_cpu_now();
    nlohmann::json line;
    try {
      line = episode_(job);
      if (!line.is_object()) throw std::runtime_error("the episode function returned no JSON object");
      if (!line.contains("status") || !line["status"].is_string())
        throw std::runtime_error("the episode function returned no \"status\"");
    } catch (...) {
      fail("episode '" + key + "' failed");
      return false;
    }
    complete_line(line, job, key, t0, cpu0);
    const std::string text = line.dump() + "\n";
    try {
      std::lock_guard<std::mutex> lock(mutex_);
      writer_.write_line(text);
      ++ran_;
      progress_.episode_done(line["status"] == "success");
    } catch (...) {
      fail("writing episode '" + key + "' failed");
      return false;
    }
    return true;
  }

  // Fill in the job's fields the episode function left out, so every line says what it is.
  void complete_line(nlohmann::json& line, const EpisodeJob& job, const std::string& key, double t0, double cpu0) const {
    if (!line.contains("world")) line["world"] = job.world;
    if (!line.contains("planner")) line["planner"] = job.planner;
    if (!line.contains("max_speed")) line["max_speed"] = job.max_speed;
    if (!line.contains("seed")) line["seed"] = job.seed;
    line["trial"] = job.trial;
    line["key"] = key;
    line["type"] = "episode";
    line["config_hash"] = hash_;
    line["timing"] = {{"wall_s", std::round((steady_now() - t0) * 1e4) / 1e4},
                      {"cpu_s", std::round((thread_cpu_now() - cpu0) * 1e4) / 1e4},
                      {"finished_unix", std::round(unix_now() * 1000.0) / 1000.0},
                      {"session", session_},
                      {"host", host_}};
  }

  void fail(const std::string& what) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!error_) {
      error_ = std::current_exception();
      error_what_ = what;
    }
    failed_ = true;
  }

  const std::vector<const EpisodeJob*>& todo_;
  const SweepOptions& options_;
  const EpisodeFn& episode_;
  SweepWriter& writer_;
  Progress& progress_;
  const std::string hash_;
  const double session_;
  const std::string host_;
  std::mutex mutex_;  // the writer, the progress and the error
  std::atomic<std::size_t> next_{0};
  std::atomic<bool> failed_{false};
  std::exception_ptr error_;
  std::string error_what_;
  std::size_t ran_ = 0;
};

}  // namespace

SweepSummary run_sweep(const SweepOptions& options, const EpisodeFn& episode, const ConfigStore& config) {
  if (!episode) throw std::invalid_argument("run_sweep: no episode function");
  if (options.out_path.empty()) throw std::invalid_argument("no output file given (--out FILE.jsonl)");
  const double t_start = steady_now();
  const double session = std::round(unix_now() * 1000.0) / 1000.0;
  const SweepPlan plan = plan_sweep(options);

  std::ostream& err = options.progress_stream ? *options.progress_stream : std::cerr;
  const bool is_terminal = options.progress_stream ? options.progress_stream_is_terminal : stderr_is_terminal();

  // Reading every file also fills the store's cache before any thread starts.
  const nlohmann::json configuration = configuration_json(config);
  const std::string hash = configuration_hash(configuration, options.program_version);

  SweepSummary summary;
  summary.out_path = options.out_path;
  summary.config_hash = hash;
  summary.total = plan.shard.size();
  summary.missing_worlds = plan.worlds.missing;

  SweepOutput output = open_or_resume(options, configuration, hash, sweep_record(options, plan, config, session), err);
  summary.truncated_bytes = output.truncated_bytes;
  const PendingJobs pending = pending_jobs(plan.shard, output.existing);
  summary.already_done = pending.already_done;
  print_start(err, options, plan, summary);

  Progress progress(summary.total, summary.already_done, pending.already_success, options.progress, err, is_terminal,
                    options.progress_interval_s);
  EpisodePool pool(pending.todo, options, episode, *output.writer, progress, hash, session);
  pool.run();
  progress.finish();

  summary.ran = pool.ran();
  summary.successes = progress.successes();
  summary.wall_s = steady_now() - t_start;
  summary.interrupted = !pool.error() && !summary.complete();
  if (pool.error()) {
    err << "bench: " << pool.error_what() << "; " << pool.ran() << " episode(s) of this run were written to "
        << options.out_path << " and a restart resumes from there\n" << std::flush;
    std::rethrow_exception(pool.error());
  }
  return summary;
}

namespace {
std::atomic<bool> g_stop_requested{false};

extern "C" void handle_stop_signal(int sig) {
  g_stop_requested.store(true);
  std::signal(sig, SIG_DFL);  // a second Ctrl-C ends the process at once
}
}  // namespace

std::atomic<bool>& stop_on_interrupt_signal() {
  static std::once_flag once;
  std::call_once(once, [] {
    std::signal(SIGINT, handle_stop_signal);
    std::signal(SIGTERM, handle_stop_signal);
  });
  return g_stop_requested;
}

int bench_main(SweepOptions options, const EpisodeFn& episode, const ConfigStore& config, std::ostream& err) {
  try {
    if (options.dry_run) {  // e.g. a cluster submit script checking the options before queueing tasks
      const SweepPlan plan = plan_sweep(options);
      err << "bench: dry run: " << plan.shard.size() << " episodes in shard " << options.shard.text() << " of "
          << plan.all.size() << ", configuration " << configuration_hash(configuration_json(config), options.program_version)
          << '\n';
      return kExitOk;
    }
    if (!options.stop) options.stop = &stop_on_interrupt_signal();
    // Under a file-size limit the write past it then fails with EFBIG, which run_sweep reports and
    // cleans up after (the line is cut back), instead of SIGXFSZ killing the process mid-line.
    std::signal(SIGXFSZ, SIG_IGN);
    const SweepSummary s = run_sweep(options, episode, config);
    std::ostringstream line;
    line.setf(std::ios::fixed);
    line.precision(1);
    line << "bench: " << s.already_done + s.ran << "/" << s.total << " episodes in " << s.out_path << " (" << s.ran
         << " run now, " << s.already_done << " resumed), success "
         << (s.already_done + s.ran ? 100.0 * static_cast<double>(s.successes) / static_cast<double>(s.already_done + s.ran) : 0.0)
         << "%, " << format_duration(s.wall_s);
    if (options.progress != ProgressMode::none) err << line.str() << '\n';
    if (s.interrupted) {
      err << "bench: interrupted; run the same command again to continue\n";
      return kExitInterrupted;
    }
    return s.complete() ? kExitOk : kExitFailure;
  } catch (const WorldSpecError& e) {
    err << "error: " << e.what() << '\n';
    return kExitBadInput;
  } catch (const SweepFileError& e) {
    err << "error: " << e.what() << '\n';
    return kExitBadInput;
  } catch (const ConfigError& e) {
    err << "error: " << e.what() << '\n';
    return kExitBadInput;
  } catch (const WorldError& e) {
    err << "error: " << e.what() << '\n';
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    err << "error: " << e.what() << '\n';
    return kExitBadInput;
  } catch (const std::exception& e) {
    err << "error: " << e.what() << '\n';
    return kExitFailure;
  }
}

int merge_main(const std::vector<std::string>& inputs, const std::string& output, std::ostream& err) {
  try {
    const MergeSummary m = merge_sweep_files(inputs, output);
    err << "merge: " << m.episodes << " episodes from " << m.files << " file(s) into " << output;
    if (m.duplicates) err << " (" << m.duplicates << " repeated line(s) counted once)";
    err << '\n';
    return kExitOk;
  } catch (const SweepFileError& e) {
    err << "error: " << e.what() << '\n';
    return kExitBadInput;
  } catch (const std::exception& e) {
    err << "error: " << e.what() << '\n';
    return kExitFailure;
  }
}

}  // namespace ddpnav
