// Scale-out end to end: two shards of a sweep as independent `ddpnav bench` processes started by GNU
// parallel, merged, must equal one single-process run of the same sweep (episode lines modulo timing).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include "bench/sweep.hpp"
#include "bench/sweep_file.hpp"

namespace ddpnav {
namespace {

namespace fs = std::filesystem;

int shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

std::multiset<std::string> reproducible_lines(const std::vector<std::string>& files) {
  std::multiset<std::string> out;
  for (const auto& f : files)
    for (const auto& e : read_sweep_file(f).episodes) out.insert(reproducible_part(e).dump());
  return out;
}

TEST(ShardingParallel, TwoShardsThroughGnuParallelMergeIntoTheSingleRun) {
  const std::string ddpnav = std::string(DDPNAV_BINARY_DIR) + "/ddpnav";
  if (!fs::exists(ddpnav)) GTEST_SKIP() << ddpnav << " is not built";
  if (shell(quoted(ddpnav) + " bench --help >/dev/null 2>&1") != 0) GTEST_SKIP() << "ddpnav has no bench command yet";
  if (shell("parallel --version >/dev/null 2>&1") != 0) GTEST_SKIP() << "GNU parallel is not installed";

  const fs::path dir = fs::temp_directory_path() / ("ddpnav_sharding_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);

  // The smallest sweep whose two shards are both non-empty (shard membership is a hash of the key).
  SweepOptions plan_options;
  plan_options.planners = {"dwa"};
  plan_options.speeds = {2.0};
  plan_options.out_path = "unused";
  std::string worlds;
  for (int k = 2; k <= 8 && worlds.empty(); ++k) {
    plan_options.worlds = {"gen:1-" + std::to_string(k)};
    bool both = true;
    for (int shard = 1; shard <= 2; ++shard) {
      plan_options.shard = {shard, 2};
      both = both && !plan_sweep(plan_options).shard.empty();
    }
    if (both) worlds = plan_options.worlds[0];
  }
  ASSERT_FALSE(worlds.empty());

  const std::string common = " bench --worlds " + worlds + " --planners dwa --speeds 2.0 --quiet";
  const std::string single = (dir / "single.jsonl").string();
  ASSERT_EQ(shell(quoted(ddpnav) + common + " --out " + quoted(single)), 0);

  // {} is the shard number; each shard is its own process, as on a cluster.
  const std::string shards = quoted(ddpnav) + common + " --shard {}/2 --out " + quoted((dir / "shard{}.jsonl").string());
  ASSERT_EQ(shell("parallel --will-cite --halt now,fail=1 -j 2 " + quoted(shards) + " ::: 1 2"), 0);

  const std::vector<std::string> parts = {(dir / "shard1.jsonl").string(), (dir / "shard2.jsonl").string()};
  const std::string merged = (dir / "merged.jsonl").string();
  const MergeSummary m = merge_sweep_files(parts, merged);
  const SweepFile one = read_sweep_file(single);
  EXPECT_EQ(m.episodes, one.episodes.size());
  EXPECT_EQ(m.duplicates, 0u);
  EXPECT_EQ(reproducible_lines({merged}), reproducible_lines({single}));
  EXPECT_EQ(read_sweep_file(merged).header["config_hash"], one.header["config_hash"]);
  // The shards really split the work.
  EXPECT_FALSE(read_sweep_file(parts[0]).episodes.empty());
  EXPECT_FALSE(read_sweep_file(parts[1]).episodes.empty());

  // The report reads the shards directly, too.
  const std::string html = (dir / "r.html").string();
  EXPECT_EQ(shell(quoted(ddpnav) + " report " + quoted(parts[0]) + " " + quoted(parts[1]) + " --html " + quoted(html) +
                  " >/dev/null"),
            0);
  EXPECT_TRUE(fs::exists(html));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ddpnav
