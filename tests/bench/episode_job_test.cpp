// Episode jobs: the seed derivation and the up-front configuration check (issue 14 regressions).
#include "bench/episode_job.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <climits>
#include <filesystem>
#include <fstream>
#include <string>

#include "bench_test_support.hpp"

namespace ddpnav {
namespace {

using testing::ScratchDir;

TEST(EpisodeSeed, LargestTrialIsDefined) {
  // trial + 1 overflowed int for --trial 2147483647 (UB, caught by UBSan); the sum is now taken in
  // 64 bits, which leaves every seed of trials below INT_MAX as it was.
  EpisodeJob job;
  job.world = "gen:1";
  job.trial = INT_MAX;
  const std::uint64_t top = episode_seed(job);
  job.trial = INT_MAX - 1;
  EXPECT_NE(episode_seed(job), top);
}

// Every recorded result depends on these values: a refactoring of the hash helpers must keep them
// (computed independently from the definition: FNV-1a of the world from 1469598103934665603, SplitMix64).
TEST(EpisodeSeed, ValuesAreStable) {
  auto seed = [](const char* world, std::uint64_t s, int trial) {
    EpisodeJob job;
    job.world = world;
    job.seed = s;
    job.trial = trial;
    return episode_seed(job);
  };
  EXPECT_EQ(seed("barn:0", 1, 0), 5173301771727614394ull);
  EXPECT_EQ(seed("gen:7", 42, 3), 13221170521019662648ull);
  EXPECT_EQ(seed("barn:299", 18446744073709551615ull, INT_MAX), 1122443172810913292ull);
}

std::string error_of(const ConfigStore& store) {
  try {
    validate_configuration(store);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ValidateConfiguration, ShippedConfigurationPasses) { EXPECT_EQ(error_of(ConfigStore()), ""); }

TEST(ValidateConfiguration, ChecksThePlannersThatWillNotRunToo) {
  // `bench --planners dwa --set ddp.schedule.exponent=nan` ran: only running planners were checked.
  ConfigStore store;
  store.add_override("ddp.schedule.exponent=nan");
  EXPECT_NE(error_of(store).find("schedule.exponent"), std::string::npos) << error_of(store);
}

TEST(ValidateConfiguration, UnknownKeysInEveryFileAreErrors) {
  // navigation.yaml and robot.yaml had no unknown-key check: a typo ran silently.
  for (const std::string stem : {"navigation", "robot", "plant", "lidar", "dwa", "ddp"}) {
    ScratchDir dir("unknown_" + stem);
    std::filesystem::copy(ConfigStore::default_directory(), dir.path() / "config", std::filesystem::copy_options::recursive);
    std::ofstream(dir.path() / "config" / (stem + ".yaml"), std::ios::app) << "\nbogus_key: 1\n";
    const std::string what = error_of(ConfigStore((dir.path() / "config").string()));
    EXPECT_NE(what.find(stem + ".yaml"), std::string::npos) << stem << ": " << what;
    EXPECT_NE(what.find("bogus_key"), std::string::npos) << stem << ": " << what;
  }
}

TEST(ValidateConfiguration, ARobotFootprintTypoSuggestsTheKey) {
  ScratchDir dir("footprint_typo");
  std::filesystem::copy(ConfigStore::default_directory(), dir.path() / "config", std::filesystem::copy_options::recursive);
  const auto robot = dir.path() / "config" / "robot.yaml";
  std::string text = testing::read_text(robot.string());
  const auto at = text.find("  points:");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 9, "  pionts:");
  testing::write_text(robot.string(), text);
  const std::string what = error_of(ConfigStore((dir.path() / "config").string()));
  EXPECT_NE(what.find("footprint.pionts"), std::string::npos) << what;
  EXPECT_NE(what.find("did you mean 'footprint.points'"), std::string::npos) << what;
}

/// The dotted path of the first scalar below `node` (depth first), or "" when it holds none.
std::string first_scalar_path(const YAML::Node& node, const std::string& path) {
  if (node.IsScalar()) return path;
  if (!node.IsMap()) return "";
  for (const auto& kv : node) {
    const std::string found = first_scalar_path(kv.second, path + "." + kv.first.as<std::string>());
    if (!found.empty()) return found;
  }
  return "";
}

TEST(ValidateConfiguration, ATypoAnywhereNamesTheFileTheKeyAndTheNearestKey) {
  // Every shipped file (planner files and plant profiles included), one typo per top-level section:
  // the first scalar key of the section gets a misspelt twin ("<key>x") beside it. Planner files
  // listed their unused keys without a suggestion; now every file names the nearest known key.
  const std::filesystem::path shipped = ConfigStore::default_directory();
  int checked = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(shipped)) {
    if (entry.path().extension() != ".yaml") continue;
    const std::string rel = std::filesystem::relative(entry.path(), shipped).string();  // "plants/ode.yaml"
    const YAML::Node original = YAML::LoadFile(entry.path().string());
    for (const auto& section : original) {
      const std::string top = section.first.as<std::string>();
      const std::string key = first_scalar_path(section.second, top);
      if (key.empty()) continue;
      ScratchDir dir("typo");
      const auto config = dir.path() / "config";
      std::filesystem::copy(shipped, config, std::filesystem::copy_options::recursive);
      YAML::Node edited = YAML::Clone(original);
      YAML::Node parent = edited;
      std::string leaf = key;
      for (auto dot = leaf.find('.'); dot != std::string::npos; dot = leaf.find('.')) {
        parent.reset(parent[leaf.substr(0, dot)]);
        leaf = leaf.substr(dot + 1);
      }
      parent[leaf + "x"] = YAML::Clone(parent[leaf]);
      YAML::Emitter out;
      out << edited;
      testing::write_text((config / rel).string(), out.c_str());
      ConfigStore store(config.string());
      if (rel.rfind("plants/", 0) == 0)  // a profile is read when plant.yaml selects it
        store.add_override("plant.profile=" + entry.path().stem().string());
      const std::string what = error_of(store);
      const std::string where = rel + " " + key + "x";
      EXPECT_NE(what.find(rel), std::string::npos) << where << ": " << what;
      EXPECT_NE(what.find("unknown key '" + key + "x'"), std::string::npos) << where << ": " << what;
      EXPECT_NE(what.find("did you mean '" + key + "'"), std::string::npos) << where << ": " << what;
      ++checked;
    }
  }
  EXPECT_GT(checked, 40);
}

}  // namespace
}  // namespace ddpnav
