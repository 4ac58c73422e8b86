#include "bench/world_list.hpp"

#include <gtest/gtest.h>

#include "bench_test_support.hpp"
#include "../barn_data.hpp"

namespace ddpnav {
namespace {

using testing::ScratchDir;
using testing::write_text;

// Every fifth world from 3 absent, as in the plain-text BARN copy (3, 8, 13, ...).
bool like_text_copy(int i) { return i % 5 != 3; }

TEST(WorldList, BarnRangeWithAbsentWorldsIsAnErrorListingThem) {
  WorldListOptions options;
  options.exists = like_text_copy;
  options.barn_dir = "/some/barn";
  try {
    expand_world_specs({"barn:0-14"}, options);
    FAIL() << "expected WorldSpecError";
  } catch (const WorldSpecError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("3 BARN world(s)"), std::string::npos) << what;
    EXPECT_NE(what.find("barn:3,8,13"), std::string::npos) << what;
    EXPECT_NE(what.find("/some/barn"), std::string::npos) << what;
  }
}

TEST(WorldList, SkipMissingLeavesThemOutAndListsThem) {
  WorldListOptions options;
  options.exists = like_text_copy;
  options.skip_missing = true;
  const WorldList list = expand_world_specs({"barn:0-9"}, options);
  EXPECT_EQ(list.worlds, (std::vector<std::string>{"barn:0", "barn:1", "barn:2", "barn:4", "barn:5", "barn:6", "barn:7", "barn:9"}));
  EXPECT_EQ(list.missing, (std::vector<std::string>{"barn:3", "barn:8"}));
}

TEST(WorldList, ListsKeepWrittenOrderAndDropRepeats) {
  WorldListOptions options;
  options.exists = [](int) { return true; };
  const WorldList list = expand_world_specs({"barn:7,0,5", "barn:4-6", "gen:2"}, options);
  EXPECT_EQ(list.worlds, (std::vector<std::string>{"barn:7", "barn:0", "barn:5", "barn:4", "barn:6", "gen:2"}));
  EXPECT_TRUE(list.missing.empty());
}

TEST(WorldList, GeneratedRange) {
  const WorldList list = expand_world_specs({"gen:1-500"});
  ASSERT_EQ(list.worlds.size(), 500u);
  EXPECT_EQ(list.worlds.front(), "gen:1");
  EXPECT_EQ(list.worlds[41], "gen:42");
  EXPECT_EQ(list.worlds.back(), "gen:500");
}

TEST(WorldList, DirectoryInNaturalOrderOnlyWorldFiles) {
  ScratchDir dir("worldlist");
  const std::string d = dir.file("worlds");
  write_text(d + "/world_10.txt", "x");
  write_text(d + "/world_2.txt", "x");
  write_text(d + "/world_1.world", "x");
  write_text(d + "/notes.csv", "x");
  const WorldList list = expand_world_specs({d});
  EXPECT_EQ(list.worlds, (std::vector<std::string>{d + "/world_1.world", d + "/world_2.txt", d + "/world_10.txt"}));
  // A single file is itself.
  EXPECT_EQ(expand_world_specs({d + "/world_2.txt"}).worlds, (std::vector<std::string>{d + "/world_2.txt"}));
}

TEST(WorldList, BadSpecsNameTheProblem) {
  ScratchDir dir("worldlist_bad");
  std::filesystem::create_directories(dir.file("empty"));
  auto message = [](const std::vector<std::string>& specs) {
    try {
      WorldListOptions o;
      o.exists = [](int) { return true; };
      expand_world_specs(specs, o);
    } catch (const WorldSpecError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({"barn:5-2"}).find("runs backwards"), std::string::npos);
  EXPECT_NE(message({"barn:"}).find("no index"), std::string::npos);
  EXPECT_NE(message({"gen:1,x"}).find("'x' is not a non-negative integer"), std::string::npos);
  EXPECT_NE(message({"gen:1,,2"}).find("empty item"), std::string::npos);
  EXPECT_NE(message({"/no/such/place"}).find("not an existing file or directory"), std::string::npos);
  EXPECT_NE(message({dir.file("empty")}).find("no *.txt or *.world"), std::string::npos);
  EXPECT_NE(message({}).find("no worlds given"), std::string::npos);
  EXPECT_NE(message({"gen:0-99999999999"}).find("more than"), std::string::npos);
}

TEST(WorldList, DefaultExistsFindsThePlainTextCopy) {
  DDPNAV_REQUIRE_BARN();
  // The shipped copy has 240 of 300 worlds: 3, 8, 13, ... are absent.
  EXPECT_TRUE(barn_world_exists(test::barn_data_dir(), 0));
  EXPECT_FALSE(barn_world_exists(test::barn_data_dir(), 3));
  EXPECT_FALSE(barn_world_exists("", 0));
  WorldListOptions options;
  options.barn_dir = test::barn_data_dir();
  options.skip_missing = true;
  const WorldList list = expand_world_specs({"barn:0-299"}, options);
  EXPECT_EQ(list.worlds.size(), 240u);
  EXPECT_EQ(list.missing.size(), 60u);
}

TEST(WorldList, CompactNames) {
  EXPECT_EQ(compact_world_names({"barn:3", "barn:9", "barn:8", "barn:10", "gen:1", "a.txt"}), "barn:3,8-10 gen:1 a.txt");
  EXPECT_EQ(parse_index_list("4-6,1", "t"), (std::vector<std::uint64_t>{4, 5, 6, 1}));
}

}  // namespace
}  // namespace ddpnav
