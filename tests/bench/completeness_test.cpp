#include "bench/completeness.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "bench/report.hpp"
#include "bench/sweep.hpp"
#include "bench/sweep_file.hpp"
#include "bench_test_support.hpp"

namespace ddpnav {
namespace {

using testing::FakeEpisode;
using testing::ScratchDir;

SweepOptions sweep_of_shard(const std::string& out, int shard, int shards) {
  SweepOptions o;
  o.worlds = {"gen:1-5"};
  o.planners = {"dwa", "ddp"};
  o.speeds = {1.0, 2.0};
  o.seed = 3;
  o.out_path = out;
  o.shard = {shard, shards};
  o.program_version = "test-1";
  o.progress = ProgressMode::none;
  return o;
}

std::set<std::string> keys_in(const std::vector<std::string>& paths) {
  std::set<std::string> keys;
  for (const auto& p : paths)
    for (const auto& e : read_sweep_file(p).episodes) keys.insert(e["key"].get<std::string>());
  return keys;
}

std::vector<nlohmann::json> headers_of(const std::vector<std::string>& paths) {
  std::vector<nlohmann::json> headers;
  for (const auto& p : paths) headers.push_back(read_sweep_file(p).header);
  return headers;
}

// Two of three shards of a 20-episode sweep ran: the third shard's episodes are missing, named by key
// and by shard, in the shard files, in their merge and in the report (which still renders).
TEST(Completeness, NamesTheMissingShardAndEpisodes) {
  ScratchDir dir("completeness");
  const ConfigStore store(testing::make_config_dir(dir));
  const std::vector<std::string> parts = {dir.file("s1.jsonl"), dir.file("s2.jsonl")};
  run_sweep(sweep_of_shard(parts[0], 1, 3), FakeEpisode{}, store);
  run_sweep(sweep_of_shard(parts[1], 2, 3), FakeEpisode{}, store);
  const SweepPlan third = plan_sweep(sweep_of_shard("-", 3, 3));
  ASSERT_FALSE(third.shard.empty());
  std::vector<std::string> expected_missing;
  for (const auto& job : third.shard) expected_missing.push_back(job.key());

  const Completeness c = sweep_completeness(headers_of(parts), keys_in(parts));
  ASSERT_TRUE(c.known) << c.unknown_reason;
  EXPECT_FALSE(c.complete());
  EXPECT_EQ(c.planned, third.all.size());
  EXPECT_EQ(c.present, third.all.size() - third.shard.size());
  EXPECT_EQ(c.unplanned, 0u);
  EXPECT_EQ(c.missing, expected_missing);  // in the sweep's order
  ASSERT_EQ(c.gaps.size(), 1u);
  EXPECT_EQ(c.gaps[0].index, 3);
  EXPECT_EQ(c.gaps[0].count, 3);
  EXPECT_FALSE(c.gaps[0].file_seen);
  EXPECT_EQ(c.gaps[0].planned, third.shard.size());
  EXPECT_EQ(c.gaps[0].present, 0u);
  EXPECT_NE(completeness_line(c).find("incomplete: " + std::to_string(c.present) + " of " + std::to_string(c.planned)),
            std::string::npos);
  EXPECT_NE(completeness_line(c).find("3/3 (no file"), std::string::npos);

  // A merge of the two keeps the shards it came from, so the same gap shows.
  const std::string merged = dir.file("merged.jsonl");
  merge_sweep_files(parts, merged);
  const Completeness m = sweep_completeness(headers_of({merged}), keys_in({merged}));
  EXPECT_EQ(m.missing, expected_missing);
  ASSERT_EQ(m.gaps.size(), 1u);
  EXPECT_EQ(m.gaps[0].index, 3);

  // The report works on the partial files and says what is missing; --require-complete fails.
  const ReportTexts r = make_report({merged});
  EXPECT_FALSE(r.complete);
  EXPECT_NE(r.markdown.find("Incomplete: " + std::to_string(c.present) + " of " + std::to_string(c.planned)), std::string::npos);
  EXPECT_NE(r.markdown.find(expected_missing.front()), std::string::npos);
  EXPECT_NE(r.markdown.find("## Table I"), std::string::npos);
  std::ostringstream out, err;
  EXPECT_EQ(report_main({merged}, "", "", out, err, true), kExitFailure);
  EXPECT_NE(err.str().find("report: incomplete"), std::string::npos);
  std::ostringstream out2, err2;
  EXPECT_EQ(report_main({merged}, "", "", out2, err2), kExitOk);  // partial results still report

  // The third shard runs: complete, and --require-complete passes.
  const std::string s3 = dir.file("s3.jsonl");
  run_sweep(sweep_of_shard(s3, 3, 3), FakeEpisode{}, store);
  const Completeness all = sweep_completeness(headers_of({parts[0], parts[1], s3}), keys_in({parts[0], parts[1], s3}));
  EXPECT_TRUE(all.complete());
  EXPECT_TRUE(all.gaps.empty());
  EXPECT_EQ(completeness_text(all), "Complete: all " + std::to_string(third.all.size()) + " planned episodes are present.");
  std::ostringstream out3, err3;
  EXPECT_EQ(report_main({parts[0], parts[1], s3}, "", "", out3, err3, true), kExitOk);
  EXPECT_EQ(err3.str(), "");
}

// BARN worlds a sweep left out (--skip-missing-worlds) are not planned, so they are not "missing";
// no BARN copy is needed to plan barn:N again.
TEST(Completeness, WorldsLeftOutAreNotMissing) {
  ScratchDir dir("completeness_barn");
  const ConfigStore store(testing::make_config_dir(dir));
  SweepOptions o = sweep_of_shard(dir.file("b.jsonl"), 1, 1);
  o.worlds = {"barn:0-3"};
  o.barn_exists = [](int i) { return i != 2; };
  o.skip_missing_worlds = true;
  run_sweep(o, FakeEpisode{}, store);
  const Completeness c = sweep_completeness(headers_of({o.out_path}), keys_in({o.out_path}));
  ASSERT_TRUE(c.known) << c.unknown_reason;
  EXPECT_TRUE(c.complete());
  EXPECT_EQ(c.planned, 3u * 2u * 2u);
}

// A header whose worlds cannot be planned again here (a directory that is gone), or that records no
// sweep options at all: completeness is unknown, said with the reason, and not taken as complete.
TEST(Completeness, UnknownWhenTheSweepCannotBePlannedAgain) {
  ScratchDir dir("completeness_unknown");
  const ConfigStore store(testing::make_config_dir(dir));
  const std::string worlds = dir.file("worlds");
  testing::write_text(worlds + "/a.txt", "x");
  SweepOptions o = sweep_of_shard(dir.file("d.jsonl"), 1, 1);
  o.worlds = {worlds};
  run_sweep(o, FakeEpisode{}, store);
  std::filesystem::remove_all(worlds);
  const Completeness c = sweep_completeness(headers_of({o.out_path}), keys_in({o.out_path}));
  EXPECT_FALSE(c.known);
  EXPECT_FALSE(c.complete());
  EXPECT_NE(c.unknown_reason.find(worlds), std::string::npos) << c.unknown_reason;
  EXPECT_NE(completeness_text(c).find("Completeness not known"), std::string::npos);

  const Completeness bare = sweep_completeness({nlohmann::json{{"type", "header"}, {"sweep", {{"shard", "1/1"}}}}}, {});
  EXPECT_FALSE(bare.known);
  EXPECT_NE(bare.unknown_reason.find("worlds"), std::string::npos);
}

}  // namespace
}  // namespace ddpnav
