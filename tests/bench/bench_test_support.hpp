// Test support for the bench module: a fake episode function (deterministic in the job's key, fast,
// optionally slow to give a kill something to interrupt) and scratch directories with a config.
#pragma once

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "bench/config_hash.hpp"
#include "bench/episode_job.hpp"
#include "bench/sweep_file.hpp"
#include "sim/random.hpp"

namespace ddpnav::testing {

/// Results that depend on the key alone (like the real runner, through episode_seed), with a
/// wall-clock field that does not (like plan_ms_median), so tests see both kinds.
struct FakeEpisode {
  int sleep_ms = 0;

  nlohmann::json operator()(const EpisodeJob& job) const {
    const auto t0 = std::chrono::steady_clock::now();
    if (sleep_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(sleep_ms));
    const std::uint64_t h = splitmix64_mix(fnv1a64(job.key()) ^ episode_seed(job));
    const double u = static_cast<double>(h % 10000) / 10000.0;
    const double p_success = (job.planner == "ddp" ? 0.9 : 0.75) - 0.1 * (job.max_speed - 1.0);
    const double ot = 5.0 + static_cast<double>((h >> 16) % 200) / 100.0;
    std::string status = "success";
    if (u >= p_success) status = ((h >> 40) & 1) ? "collision" : "timeout";
    const double time = status == "timeout" ? 100.0 : ot * (1.5 + static_cast<double>((h >> 24) % 600) / 100.0);
    const double score = status == "success" ? ot / std::clamp(time, 2 * ot, 8 * ot) : 0.0;
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return {{"world", job.world},   {"planner", job.planner}, {"max_speed", job.max_speed}, {"seed", job.seed},
            {"trial", job.trial},   {"status", status},       {"time", time},             {"optimal_time", ot},
            {"score", score},       {"cycles", static_cast<int>(time * 20)},
            {"plan_ms_median", ms}, {"plan_ms_max", ms},      {"distance", time * 0.9}};
  }
};

/// A fresh directory under the system temp dir, removed on destruction.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name) {
    path_ = std::filesystem::temp_directory_path() /
            ("ddpnav_bench_" + name + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter()++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  static int& counter() {
    static int c = 0;
    return c;
  }
  std::filesystem::path path_;
};

inline void write_text(const std::string& path, const std::string& text) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A small configuration directory: two files, one with a comment.
inline std::string make_config_dir(const ScratchDir& dir) {
  const std::string config = dir.file("config");
  write_text(config + "/robot.yaml", "# test robot\nlimits:\n  max_linear_velocity: 2.0\n  max_angular_velocity: 3.0\n");
  write_text(config + "/ddp.yaml", "schedule:\n  exponent: 1.7\n  steps: 20\nname: \"ddp\"\n");
  return config;
}

/// The episode lines of a sweep file as a set of their reproducible parts (dumped JSON text).
inline std::multiset<std::string> reproducible_lines(const std::string& path) {
  std::multiset<std::string> out;
  for (const auto& e : read_sweep_file(path).episodes) out.insert(reproducible_part(e).dump());
  return out;
}

inline std::vector<std::string> lines_of(const std::string& path) {
  std::vector<std::string> lines;
  std::istringstream in(read_text(path));
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

}  // namespace ddpnav::testing
