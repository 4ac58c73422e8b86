#include "bench/sweep.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <exception>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bench/config_hash.hpp"
#include "bench/sweep_file.hpp"
#include "sim/world.hpp"

namespace ddpnav {
namespace {

constexpr int kMaxJobs = 1024;
constexpr int kMaxTrials = 100000;

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

double steady_now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "";
  return buf;
}

std::string errno_text() { return std::strerror(errno); }

// The output file, opened for append and locked against a second writer. Every line goes out in
// one write(2): a kill leaves at most the last line incomplete, and resume truncates that away.
class SweepWriter {
 public:
  explicit SweepWriter(const std::string& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd_ < 0) throw SweepFileError(path + ": cannot open for writing: " + errno_text());
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int e = errno;
      ::close(fd_);
      if (e == EWOULDBLOCK) throw SweepFileError(path + ": another process is writing this file (a sweep is running)");
      throw SweepFileError(path + ": cannot lock: " + std::strerror(e));
    }
  }
  ~SweepWriter() {
    if (fd_ >= 0) ::close(fd_);  // closing releases the lock
  }
  SweepWriter(const SweepWriter&) = delete;
  SweepWriter& operator=(const SweepWriter&) = delete;

  /// The whole content (read under the lock).
  std::string read_all() const {
    std::string content;
    char buf[1 << 16];
    off_t offset = 0;
    while (true) {
      const ssize_t n = ::pread(fd_, buf, sizeof buf, offset);
      if (n < 0) {
        if (errno == EINTR) continue;
        throw SweepFileError(path_ + ": read failed: " + errno_text());
      }
      if (n == 0) break;
      content.append(buf, static_cast<std::size_t>(n));
      offset += n;
    }
    return content;
  }

  void truncate(std::size_t size) {
    if (::ftruncate(fd_, static_cast<off_t>(size)) != 0) throw SweepFileError(path_ + ": cannot truncate: " + errno_text());
  }

  /// A full disk (ENOSPC) or a file-size limit (EFBIG) can take part of a line and refuse the
  /// rest. The file is then cut back to where the line began: a line another thread writes later
  /// (once space is free again) would otherwise be glued to the fragment, leaving a damaged line
  /// in the middle of the file that no resume may append to.
  void write_line(const std::string& line) {
    struct stat st {};
    const off_t line_start = ::fstat(fd_, &st) == 0 ? st.st_size : -1;  // O_APPEND: the line goes at the end
    const char* p = line.data();
    std::size_t left = line.size();
    while (left > 0) {  // a regular file takes it in one call; the loop only covers EINTR/short writes
      const ssize_t n = ::write(fd_, p, left);
      if (n < 0) {
        if (errno == EINTR) continue;
        const std::string why = errno_text();
        const bool cut = line_start >= 0 && ::ftruncate(fd_, line_start) == 0;  // else a resume truncates it
        throw SweepFileError(path_ + ": write failed: " + why + (cut ? "" : " (a partial last line is left)"));
      }
      p += n;
      left -= static_cast<std::size_t>(n);
    }
  }

 private:
  std::string path_;
  int fd_ = -1;
};

// What the existing file already holds (after dropping a partial last line).
struct ExistingFile {
  nlohmann::json header;
  std::set<std::string> keys;
  std::map<std::string, bool> success;  // key -> success, for the progress count
};

ExistingFile inspect_existing(SweepWriter& writer, const std::string& path, std::size_t& truncated) {
  ExistingFile existing;
  std::string content = writer.read_all();
  const std::size_t last_newline = content.rfind('\n');
  const std::size_t keep = last_newline == std::string::npos ? 0 : last_newline + 1;
  truncated = content.size() - keep;
  if (truncated > 0) {
    writer.truncate(keep);
    content.resize(keep);
  }
  std::size_t start = 0;
  int line_number = 0;
  while (start < content.size()) {
    const std::size_t nl = content.find('\n', start);
    ++line_number;
    const std::string line = content.substr(start, nl - start);
    start = nl + 1;
    if (line.empty()) continue;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line);
    } catch (const nlohmann::json::exception& e) {
      throw SweepFileError(path + ":" + std::to_string(line_number) +
                           ": not a JSON line; refusing to append to a damaged file (" + e.what() + ")");
    }
    const std::string type = j.is_object() && j.contains("type") && j["type"].is_string() ? j["type"].get<std::string>() : "";
    if (existing.header.is_null()) {
      if (type != "header" || !j.contains("config_hash"))
        throw SweepFileError(path + ": exists but is not a ddpnav bench file (its first line is no header); "
                             "refusing to append (choose another --out)");
      existing.header = std::move(j);
      continue;
    }
    if (type != "episode") continue;
    if (!j.contains("key") || !j["key"].is_string())
      throw SweepFileError(path + ":" + std::to_string(line_number) + ": episode line without a \"key\"");
    const std::string key = j["key"].get<std::string>();
    existing.keys.insert(key);
    existing.success[key] = j.contains("status") && j["status"] == "success";
  }
  return existing;
}

std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : sep) + s;
  return out;
}

}  // namespace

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
    std::string directory;
    std::vector<std::string> overrides;
    ConfiguredEpisodeFn fn;
    std::mutex mutex;
    std::map<std::thread::id, std::unique_ptr<ConfigStore>> stores;
  };
  auto shared = std::make_shared<Shared>();
  shared->directory = prototype.directory();
  shared->overrides = prototype.overrides();
  shared->fn = std::move(fn);
  return [shared](const EpisodeJob& job) {
    ConfigStore* store = nullptr;
    {
      std::lock_guard<std::mutex> lock(shared->mutex);
      auto& slot = shared->stores[std::this_thread::get_id()];
      if (!slot) {
        slot = std::make_unique<ConfigStore>(shared->directory);
        for (const auto& o : shared->overrides) slot->add_override(o);
      }
      store = slot.get();
    }
    return shared->fn(job, *store);
  };
}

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
        }
  for (const auto& job : plan.all)
    if (in_shard(job, options.shard)) plan.shard.push_back(job);
  return plan;
}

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

  const nlohmann::json sweep = {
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

  const std::filesystem::path parent = std::filesystem::path(options.out_path).parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
    if (ec) throw SweepFileError(options.out_path + ": cannot create the directory " + parent.string() + ": " + ec.message());
  }
  SweepWriter writer(options.out_path);
  const ExistingFile existing = inspect_existing(writer, options.out_path, summary.truncated_bytes);
  if (!existing.header.is_null()) {
    const std::string old_hash = existing.header["config_hash"].is_string() ? existing.header["config_hash"].get<std::string>() : "?";
    if (old_hash != hash) {
      const auto diffs = configuration_differences(existing.header.value("config", nlohmann::json::object()), configuration);
      std::string msg = options.out_path + " was written with configuration " + old_hash + " (version " +
                        existing.header.value("version", std::string("?")) + "), this run's is " + hash + " (version " +
                        options.program_version + "); refusing to mix them in one file (use another --out, or the "
                        "same --config-dir and --set options): ";
      if (diffs.empty()) msg += "only the program version differs";
      // One line: the first few differences; --verbose lists them all.
      constexpr std::size_t kShown = 3;
      for (std::size_t i = 0; i < diffs.size() && i < kShown; ++i) msg += (i ? "; " : "") + one_line(diffs[i], 120);
      if (diffs.size() > kShown)
        msg += "; and " + std::to_string(diffs.size() - kShown) + " more difference(s)" +
               (options.verbose ? " (listed above)" : " (--verbose lists them all)");
      if (options.verbose)
        for (const auto& d : diffs) err << "bench: configuration difference: " << one_line(d, 500) << '\n';
      throw SweepFileError(msg);
    }
    // Same configuration but another product (e.g. a wrong --shard in a job array): the episodes are
    // still valid and merge correctly, but the file's header no longer describes them all. Say so.
    const nlohmann::json old_sweep = existing.header.value("sweep", nlohmann::json::object());
    std::string differing;
    for (const char* k : {"worlds", "planners", "speeds", "trials", "seed", "shard"})
      if (old_sweep.value(k, nlohmann::json()) != sweep[k]) differing += std::string(differing.empty() ? "" : ", ") + k;
    if (!differing.empty())
      err << "bench: warning: " << options.out_path << " was started with other sweep options (" << differing
          << "); appending this run's episodes to it\n";
  } else {
    const nlohmann::json header = {{"type", "header"},      {"format", kSweepFileFormat}, {"version", options.program_version},
                                   {"config", configuration}, {"config_hash", hash},        {"sweep", sweep}};
    writer.write_line(header.dump() + "\n");
  }

  std::vector<const EpisodeJob*> todo;
  std::size_t already_success = 0;
  for (const auto& job : plan.shard) {
    const std::string key = job.key();
    if (existing.keys.count(key)) {
      ++summary.already_done;
      if (existing.success.at(key)) ++already_success;
    } else {
      todo.push_back(&job);
    }
  }

  if (!plan.worlds.missing.empty())
    err << "bench: left out " << plan.worlds.missing.size() << " BARN world(s) absent from '" << options.barn_dir
        << "': " << compact_world_names(plan.worlds.missing) << '\n';
  if (options.progress != ProgressMode::none) {
    err << "bench: " << summary.total << " episodes in shard " << options.shard.text() << " of " << plan.all.size();
    if (summary.already_done) err << ", " << summary.already_done << " already in " << options.out_path << " (resumed)";
    if (summary.truncated_bytes) err << ", dropped a partial last line of " << summary.truncated_bytes << " bytes";
    err << "; " << options.jobs << " job(s), configuration " << hash << '\n' << std::flush;
  }

  Progress progress(summary.total, summary.already_done, already_success, options.progress, err, is_terminal,
                    options.progress_interval_s);
  const std::string host = host_name();
  std::mutex mutex;
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::string error_what;  // "episode 'KEY' failed" or "writing episode 'KEY' failed"
  std::size_t ran = 0;

  auto fail = [&](const std::string& what) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!error) {
      error = std::current_exception();
      error_what = what;
    }
    failed = true;
  };

  auto worker = [&] {
    while (!failed.load() && !(options.stop && options.stop->load())) {
      const std::size_t i = next.fetch_add(1);
      if (i >= todo.size()) return;
      const EpisodeJob& job = *todo[i];
      const std::string key = job.key();
      const double t0 = steady_now();
      nlohmann::json line;
      try {
        line = episode(job);
        if (!line.is_object()) throw std::runtime_error("the episode function returned no JSON object");
        if (!line.contains("status") || !line["status"].is_string())
          throw std::runtime_error("the episode function returned no \"status\"");
      } catch (...) {
        fail("episode '" + key + "' failed");
        return;
      }
      // Fill in the job's fields the episode function left out, so every line says what it is.
      if (!line.contains("world")) line["world"] = job.world;
      if (!line.contains("planner")) line["planner"] = job.planner;
      if (!line.contains("max_speed")) line["max_speed"] = job.max_speed;
      if (!line.contains("seed")) line["seed"] = job.seed;
      line["trial"] = job.trial;
      line["key"] = key;
      line["type"] = "episode";
      line["config_hash"] = hash;
      line["timing"] = {{"wall_s", std::round((steady_now() - t0) * 1e4) / 1e4},
                        {"finished_unix", std::round(unix_now() * 1000.0) / 1000.0},
                        {"session", session},
                        {"host", host}};
      const std::string text = line.dump() + "\n";
      try {
        std::lock_guard<std::mutex> lock(mutex);
        writer.write_line(text);
        ++ran;
        progress.episode_done(line["status"] == "success");
      } catch (...) {
        fail("writing episode '" + key + "' failed");
        return;
      }
    }
  };

  const int threads = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(options.jobs), std::max<std::size_t>(todo.size(), 1)));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();  // the calling thread works too
  for (auto& t : pool) t.join();
  progress.finish();

  summary.ran = ran;
  summary.successes = progress.successes();
  summary.wall_s = steady_now() - t_start;
  summary.interrupted = !error && !summary.complete();
  if (error) {
    err << "bench: " << error_what << "; " << ran << " episode(s) of this run were written to "
        << options.out_path << " and a restart resumes from there\n" << std::flush;
    std::rethrow_exception(error);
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
