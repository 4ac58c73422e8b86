// The ddpnav program as a user meets it: every bad input is one line on stderr and exit status 2,
// found before any work starts (issue 14's bad-input campaign, each case a regression test).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

struct Outcome {
  int status = -1;
  std::string err;
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// Runs the built ddpnav with `args` (already shell-quoted where needed), stdout discarded.
Outcome run_ddpnav(const std::string& args) {
  const std::string err_file = ::testing::TempDir() + "/ddpnav_cli_test_" + std::to_string(::getpid()) + ".err";
  const std::string cmd = std::string(DDPNAV_BINARY_DIR) + "/ddpnav " + args + " >/dev/null 2>" + quote(err_file);
  const int raw = std::system(cmd.c_str());
  Outcome o;
  o.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream in(err_file);
  std::ostringstream s;
  s << in.rdbuf();
  o.err = s.str();
  std::filesystem::remove(err_file);
  return o;
}

/// Exit status 2 and exactly one line on stderr that contains `needle`.
void expect_user_error(const std::string& args, const std::string& needle) {
  const Outcome o = run_ddpnav(args);
  EXPECT_EQ(o.status, 2) << args << "\n" << o.err;
  ASSERT_FALSE(o.err.empty()) << args;
  EXPECT_EQ(o.err.find('\n'), o.err.size() - 1) << args << ": not one line:\n" << o.err;
  EXPECT_NE(o.err.find(needle), std::string::npos) << args << ": " << o.err;
}

TEST(Cli, SetValueThatIsNotYaml) {
  expect_user_error("world gen:1 --set 'ddp.schedule.exponent=[1,'", "not valid YAML");
  expect_user_error("world gen:1 --set 'ddp.schedule.exponent=\"open'", "not valid YAML");
  expect_user_error("world gen:1 --set 'ddp.schedule.exponent=*a'", "not valid YAML");
}

TEST(Cli, MalformedOverrideIsNotIgnoredByWorld) { expect_user_error("world gen:1 --set bogus", "FILE.KEY=VALUE"); }

TEST(Cli, PlannerThatWillNotRunIsStillChecked) {
  expect_user_error("world gen:1 --set ddp.schedule.exponent=nan", "schedule.exponent");
}

TEST(Cli, ConfigFileThatIsADirectory) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / ("ddpnav_cli_cfg_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::copy(std::string(DDPNAV_SOURCE_DIR) + "/config", dir);
  std::filesystem::remove(dir / "lidar.yaml");
  std::filesystem::create_directory(dir / "lidar.yaml");
  expect_user_error("world gen:1 --config-dir " + quote(dir.string()), "lidar.yaml: not a regular file");
  std::filesystem::remove_all(dir);
}

TEST(Cli, UnwritableOutputsFailBeforeTheEpisode) {
  expect_user_error("run --world gen:1 --planner dwa --render /nonexistent-dir/x.png", "cannot write");
  expect_user_error("run --world gen:1 --planner dwa --trace /nonexistent-dir/x.jsonl", "cannot open");
  expect_user_error("world gen:1 --render /nonexistent-dir/x.png", "cannot write");
}

TEST(Cli, ParseErrorsAreOneLine) {
  expect_user_error("run --world gen:1", "--planner");
  expect_user_error("bench --worlds gen:1 --planners dwa --speeds 1 --out x.jsonl --no-such-option", "no-such-option");
}

TEST(Cli, BadSeedsAreRejected) {
  expect_user_error("run --world gen:1 --planner dwa --seed -1", "seed");
  expect_user_error("run --world gen:1 --planner dwa --seed 18446744073709551616", "seed");
  expect_user_error("run --world gen:1 --planner dwa --seed ''", "seed");
  expect_user_error("run --world gen:1 --planner dwa --trial -1", "trial");
}

TEST(Cli, EmptyListItemsAreRejected) {
  const std::string out = ::testing::TempDir() + "/ddpnav_cli_never_written.jsonl";
  expect_user_error("bench --worlds gen:1 --planners 'dwa,,ddp' --speeds 1 --quiet --out " + out, "--planners");
  expect_user_error("bench --worlds gen:1 --planners dwa --speeds '1,,2' --quiet --out " + out, "--speeds");
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(Cli, BadSpeedFailsBeforeTheFileIsWritten) {
  const std::string out = ::testing::TempDir() + "/ddpnav_cli_speed_" + std::to_string(::getpid()) + ".jsonl";
  expect_user_error("bench --worlds gen:1 --planners dwa --speeds 5 --out " + out, "max speed 5");
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
