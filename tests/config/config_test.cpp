#include "config/config.hpp"

#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace ddpnav
