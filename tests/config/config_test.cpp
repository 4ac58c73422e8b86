#include "config/config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <vector>
#include <string>

namespace ddpnav {
namespace {

TEST(ConfigNode, ReadsValuesWithinRange) {
  const auto node = ConfigNode::load_string("a: 1.5\nb: 3\nc: true\nd: fast\nsub:\n  e: 0.25\n", "test.yaml");
  EXPECT_DOUBLE_EQ(node.get_double("a", 0.0, 2.0), 1.5);
  EXPECT_EQ(node.get_int("b", 0, 10), 3);
  EXPECT_TRUE(node.get_bool("c"));
  EXPECT_EQ(node.get_string("d", {"fast", "slow"}), "fast");
  EXPECT_DOUBLE_EQ(node.child("sub").get_double("e", 0.0, 1.0), 0.25);
  EXPECT_TRUE(node.unused_keys().empty());
}

TEST(ConfigNode, ErrorNamesFileKeyAndRange) {
  const auto node = ConfigNode::load_string("limits:\n  max_speed: 5.0\n", "robot.yaml");
  try {
    node.child("limits").get_double("max_speed", 0.0, 2.0);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("robot.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("limits.max_speed"), std::string::npos) << what;
    EXPECT_NE(what.find("[0, 2]"), std::string::npos) << what;
  }
}

TEST(ConfigNode, RejectsNonFiniteMissingAndWrongType) {
  const auto node = ConfigNode::load_string("x: .nan\ny: .inf\nz: hello\n", "t.yaml");
  EXPECT_THROW(node.get_double("x", -1e9, 1e9), ConfigError);
  EXPECT_THROW(node.get_double("y", -1e9, 1e9), ConfigError);
  EXPECT_THROW(node.get_double("z", -1e9, 1e9), ConfigError);
  EXPECT_THROW(node.get_double("missing", -1e9, 1e9), ConfigError);
  EXPECT_THROW(node.get_string("z", {"a", "b"}), ConfigError);
  EXPECT_DOUBLE_EQ(node.get_double_or("absent", 7.0, 0.0, 10.0), 7.0);
}

TEST(ConfigNode, ReportsUnusedKeysAndOverrides) {
  auto node = ConfigNode::load_string("a: 1\nsched:\n  p: 1.7\n  typo: 2\n", "ddp.yaml");
  node.override_value("sched.p", "1.4");
  EXPECT_DOUBLE_EQ(node.child("sched").get_double("p", 1.0, 3.0), 1.4);
  node.get_int("a", 0, 5);
  const auto unused = node.unused_keys();
  ASSERT_EQ(unused.size(), 1u);
  EXPECT_EQ(unused[0], "sched.typo");
  EXPECT_THROW(node.override_value("sched.nope", "1"), ConfigError);
  EXPECT_THROW(node.override_value("sched", "1"), ConfigError);
}

TEST(ConfigNode, BadYamlAndMissingFileAreErrors) {
  EXPECT_THROW(ConfigNode::load_string("a: [1, 2", "bad.yaml"), ConfigError);
  EXPECT_THROW(ConfigNode::load_file("/nonexistent/robot.yaml"), ConfigError);
}


// Regression tests of the bad-input campaign (issue 14): each failed, or exited 1, before its fix.
TEST(ConfigNode, OverrideThatIsNotYamlIsAConfigError) {
  for (const char* bad : {"[1,", "\"unterminated", "*a", "{a: [1}"}) {
    auto node = ConfigNode::load_string("a: 1\n", "t.yaml");
    try {
      node.override_value("a", bad);
      FAIL() << "accepted " << bad;
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("t.yaml"), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
}

TEST(ConfigNode, ComplexKeysAndDuplicateKeysAreErrors) {
  EXPECT_THROW(ConfigNode::load_string("? [a, b]\n: 1\n", "t.yaml"), ConfigError);
  EXPECT_THROW(ConfigNode::load_string("sub:\n  {x: 1}: 2\n", "t.yaml"), ConfigError);
  try {
    ConfigNode::load_string("harness:\n  timeout: 100\nharness:\n  timeout: -5\n", "plant.yaml");
    FAIL() << "a repeated section was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("'harness' appears twice"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ConfigNode::load_string("a:\n  b: 1\n  b: 2\n", "t.yaml"), ConfigError);
}

TEST(ConfigNode, ADirectoryIsNotAConfigFile) {
  const std::string dir = ::testing::TempDir() + "/ddpnav_config_dir_test.yaml";
  std::filesystem::create_directories(dir);
  EXPECT_THROW(ConfigNode::load_file(dir), ConfigError);
  std::filesystem::remove_all(dir);
}

TEST(ConfigNode, UnknownKeyNamesFileKeyAndNearestValidOne) {
  const auto node = ConfigNode::load_string("limits:\n  max_speed: 1.0\n  max_sped: 2.0\n", "robot.yaml");
  node.child("limits").get_double("max_speed", 0.0, 5.0);
  try {
    node.reject_unused_keys();
    FAIL() << "an unknown key was accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("robot.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("'limits.max_sped'"), std::string::npos) << what;
    EXPECT_NE(what.find("did you mean 'limits.max_speed'"), std::string::npos) << what;
  }
}

namespace fs = std::filesystem;

void write_file(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

/// A scratch configuration directory, removed at the end of the test.
struct ScratchConfig {
  fs::path dir = fs::temp_directory_path() / ("ddpnav-config-test-" + std::to_string(::getpid()) + "-" +
                                              ::testing::UnitTest::GetInstance()->current_test_info()->name());
  ScratchConfig() {
    fs::remove_all(dir);
    write_file(dir / "ddp.yaml", "schedule:\n  exponent: 1.7\n");
    write_file(dir / "plants" / "soft.yaml", "mu: 0.4\n");
  }
  ~ScratchConfig() { fs::remove_all(dir); }
};

TEST(ConfigStore, ReadsEveryFileWhenBuiltAndNeverAgain) {
  ScratchConfig scratch;
  ConfigStore store(scratch.dir.string());
  EXPECT_EQ(store.stems(), (std::vector<std::string>{"ddp", "plants/soft"}));
  const ConfigStore other_thread = store.clone();
  // Edited, removed and added after the store was built: neither the store nor a clone sees it.
  write_file(scratch.dir / "ddp.yaml", "schedule:\n  exponent: 2.9\n");
  fs::remove(scratch.dir / "plants" / "soft.yaml");
  write_file(scratch.dir / "late.yaml", "x: 1\n");
  EXPECT_DOUBLE_EQ(store.get("ddp").child("schedule").get_double("exponent", 1.0, 3.0), 1.7);
  EXPECT_DOUBLE_EQ(other_thread.get("ddp").child("schedule").get_double("exponent", 1.0, 3.0), 1.7);
  EXPECT_DOUBLE_EQ(store.clone().get("plants/soft").get_double("mu", 0.0, 1.0), 0.4);
  EXPECT_FALSE(store.exists("late"));
  try {
    store.get("late");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("late.yaml: created after the configuration directory was read"),
              std::string::npos) << e.what();
  }
}

TEST(ConfigStore, OverridesAndClonesAgree) {
  ScratchConfig scratch;
  ConfigStore store(scratch.dir.string());
  store.add_override("ddp.schedule.exponent=2.0");
  EXPECT_THROW(store.add_override("ddp.schedule.exponet=2.0"), ConfigError);
  EXPECT_THROW(store.add_override("nofile.key=1"), ConfigError);
  // A node handed out before another override keeps its values.
  const ConfigNode before = store.get("ddp");
  store.add_override("ddp.schedule.exponent=2.5");
  EXPECT_DOUBLE_EQ(before.child("schedule").get_double("exponent", 1.0, 3.0), 2.0);
  EXPECT_DOUBLE_EQ(store.get("ddp").child("schedule").get_double("exponent", 1.0, 3.0), 2.5);
  store.add_override("ddp.schedule.exponent=2.0");
  const ConfigStore copy = store.clone();
  EXPECT_EQ(copy.overrides(), store.overrides());
  EXPECT_DOUBLE_EQ(copy.get("ddp").child("schedule").get_double("exponent", 1.0, 3.0), 2.0);
}

TEST(ConfigStore, AFileOutsideTheDirectoryIsReadOnceForTheStoreAndItsClones) {
  ScratchConfig scratch;
  const fs::path outside = scratch.dir.parent_path() / (scratch.dir.filename().string() + "-profile.yaml");
  write_file(outside, "mu: 0.3\n");
  const ConfigStore store(scratch.dir.string());
  EXPECT_DOUBLE_EQ(store.get_path(outside.string()).get_double("mu", 0.0, 1.0), 0.3);
  write_file(outside, "mu: 0.9\n");
  EXPECT_DOUBLE_EQ(store.clone().get_path(outside.string()).get_double("mu", 0.0, 1.0), 0.3);
  fs::remove(outside);
  EXPECT_THROW(ConfigStore(scratch.dir.string()).get_path(outside.string()), ConfigError);
}

TEST(OneLine, CutsLongTextAndJoinsLines) {
  const std::string huge(10'000'000, 'x');
  EXPECT_EQ(one_line(huge).size(), 83u);
  EXPECT_EQ(one_line("a\nb\tc"), "a b c");
}

}  // namespace
}  // namespace ddpnav
