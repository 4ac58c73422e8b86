#include "bench/report.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "bench/paper_results.hpp"
#include "bench/sweep.hpp"
#include "bench/sweep_file.hpp"
#include "bench_test_support.hpp"

namespace ddpnav {
namespace {

using nlohmann::json;
using testing::ScratchDir;
using testing::write_text;

json header(const std::string& hash, double exponent, const std::string& shard = "1/1") {
  return {{"type", "header"},
          {"format", 1},
          {"version", "t"},
          {"config", {{"ddp", {{"schedule", {{"exponent", exponent}, {"steps", 20}}}}}, {"robot", {{"width", 0.43}}}}},
          {"config_hash", hash},
          {"sweep", {{"shard", shard}}}};
}

json episode(const std::string& planner, double speed, const std::string& world, const std::string& status, double time,
             double score, int trial = 0, double session = 1000.0, double finished = 1010.0) {
  std::ostringstream key;
  key << world << "|" << planner << "|" << speed << "|" << trial;
  return {{"type", "episode"}, {"key", key.str()},  {"planner", planner}, {"max_speed", speed},
          {"world", world},    {"status", status},  {"time", time},       {"score", score},
          {"trial", trial},    {"timing", {{"wall_s", 2.0}, {"session", session}, {"finished_unix", finished}}}};
}

std::string jsonl(const json& head, const std::vector<json>& episodes) {
  std::string s = head.dump() + "\n";
  for (const auto& e : episodes) s += e.dump() + "\n";
  return s;
}

// Numbers worked out by hand in the comments.
std::vector<json> synthetic_episodes() {
  return {
      // dwa 1.0: 2 of 4 succeed (50 %), times 10 and 20 (avg 15), score (0.30 + 0.26) / 4 = 0.140,
      // 1 collision (25 %), 1 timeout (25 %).
      episode("dwa", 1.0, "w1", "success", 10, 0.30), episode("dwa", 1.0, "w1", "collision", 3, 0, 1),
      episode("dwa", 1.0, "w2", "success", 20, 0.26), episode("dwa", 1.0, "w3", "timeout", 100, 0),
      // ddp 1.0: 3 of 3, avg time 14, score 0.35.
      episode("ddp", 1.0, "w1", "success", 12, 0.40), episode("ddp", 1.0, "w2", "success", 14, 0.35),
      episode("ddp", 1.0, "w3", "success", 16, 0.30),
      // dwa 1.5: 1 of 3 (33.33 %), time 8, score 0.45 / 3 = 0.150, collisions 66.67 %.
      episode("dwa", 1.5, "w1", "collision", 2, 0), episode("dwa", 1.5, "w2", "success", 8, 0.45),
      episode("dwa", 1.5, "w3", "collision", 4, 0),
      // ddp 1.5: 2 of 3 (66.67 %), avg time (9 + 11) / 2 = 10, score 0.76 / 3 = 0.253, collision 33.33 %.
      episode("ddp", 1.5, "w1", "success", 9, 0.40, 0, 2000.0, 2005.0), episode("ddp", 1.5, "w2", "success", 11, 0.36),
      episode("ddp", 1.5, "w3", "collision", 5, 0),
  };
}

TEST(Report, TableOneMatchesHandComputedNumbers) {
  ScratchDir dir("report1");
  write_text(dir.file("a.jsonl"), jsonl(header("h1", 1.7), synthetic_episodes()));
  const ReportTexts r = make_report({dir.file("a.jsonl")});
  const std::string& md = r.markdown;
  EXPECT_NE(md.find("| dwa (DWA) | 1.0 | 50.00 | 90.75 | 15.00 | 10.00 | 0.140 | 0.454 | 25.00 | 9.25 | 25.00 | 0.00 | 4 |"),
            std::string::npos) << md;
  EXPECT_NE(md.find("| ddp (DDP system) | 1.0 | 100.00 | 93.98 | 14.00 | 12.97 | 0.350 | 0.463 | 0.00 | 2.01 | 0.00 | 4.01 | 3 |"),
            std::string::npos) << md;
  EXPECT_NE(md.find("| dwa (DWA) | 1.5 | 33.33 | 81.83 | 8.00 | 7.14 | 0.150 | 0.409 | 66.67 | 18.17 | 0.00 | 0.00 | 3 |"),
            std::string::npos) << md;
  EXPECT_NE(md.find("| ddp (DDP system) | 1.5 | 66.67 | 94.75 | 10.00 | 10.81 | 0.253 | 0.478 | 33.33 | 2.90 | 0.00 | 2.35 | 3 |"),
            std::string::npos) << md;
  // Paper order: dwa rows before ddp rows.
  EXPECT_LT(md.find("| dwa (DWA) | 1.5"), md.find("| ddp (DDP system) | 1.0"));
  EXPECT_NE(md.find("paper (Gazebo)"), std::string::npos);
  EXPECT_NE(md.find("13 episodes (distinct keys) from 1 file(s) in 1 configuration(s)"), std::string::npos) << md;
  // Wall time: run 1000 -> 1010 (10 s) plus run 2000 -> 2005 (5 s); compute 13 x 2 s.
  EXPECT_NE(md.find("Sweep wall time: 15s (15.0 s)"), std::string::npos) << md;
  EXPECT_NE(md.find("compute time (sum of per-episode wall times): 26s (26.0 s)"), std::string::npos) << md;
  EXPECT_NE(md.find("No swept parameter"), std::string::npos);
  // These lines carry no timing.cpu_s: no CPU sentence.
  EXPECT_EQ(md.find("core-seconds per episode"), std::string::npos) << md;
}

TEST(Report, SumsTheEpisodesCpuTime) {
  ScratchDir dir("report_cpu");
  std::vector<json> episodes = synthetic_episodes();
  for (std::size_t i = 0; i < episodes.size(); ++i) {
    episodes[i]["timing"]["cpu_s"] = i < 3 ? 0.5 : 0.1;  // 1.5 + 10 x 0.1
    episodes[i]["cycles"] = 100;
    episodes[i]["plan_cpu_ms_median"] = episodes[i]["planner"] == "dwa" ? 0.25 : 0.5;
  }
  write_text(dir.file("a.jsonl"), jsonl(header("h1", 1.7), episodes));
  const std::string md = make_report({dir.file("a.jsonl")}).markdown;
  // Per planner: dwa has 7 episodes (3 x 0.5 + 4 x 0.1 = 1.9 s), ddp 6 x 0.1.
  EXPECT_NE(md.find("| CPU s / episode | controller CPU ms |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 0.271 | 0.25 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 0.100 | 0.50 |"), std::string::npos) << md;
  EXPECT_NE(md.find("CPU time (sum of per-episode worker-thread CPU times, 13 episodes): 3s (2.5 s), 0.1923 core-seconds per episode."),
            std::string::npos) << md;
}

TEST(Report, TableTwoUsesTheHardestWorldsByBaselineSuccess) {
  ScratchDir dir("report2");
  write_text(dir.file("a.jsonl"), jsonl(header("h1", 1.7), synthetic_episodes()));
  ReportOptions options;
  options.hardest_worlds = 2;
  const std::string md = make_report({dir.file("a.jsonl")}, options).markdown;
  // Baseline (dwa) success per world over both speeds: w1 1/3, w2 2/2, w3 0/2 -> hardest w3, w1.
  EXPECT_NE(md.find("the 2 worlds with the lowest mean success of the baselines (dwa)"), std::string::npos) << md;
  EXPECT_NE(md.find("w3 (0.0 %), w1 (33.3 %)."), std::string::npos) << md;
  // At 1.5 m/s on {w1, w3}: dwa 0 of 2; ddp 1 of 2 (time 9, score 0.40 / 2).
  EXPECT_NE(md.find("| dwa (DWA) | 0.00 | 36.67 | — | 7.60 | 0.000 | 0.183 | 2 | 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| ddp (DDP system) | 50.00 | 45.67 | 9.00 | 11.21 | 0.200 | 0.301 | 2 | 2 |"), std::string::npos) << md;
}

TEST(Report, HardestWorldTiesBrokenByScoreThenName) {
  ScratchDir dir("report_ties");
  // All three worlds: 1 of 2 baseline episodes succeed. Scores: wB 0.10, wA 0.20, wC 0.20.
  write_text(dir.file("a.jsonl"),
             jsonl(header("h1", 1.7), {episode("mppi", 1.5, "wA", "success", 10, 0.40), episode("mppi", 1.5, "wA", "collision", 1, 0, 1),
                                       episode("mppi", 1.5, "wB", "success", 10, 0.20), episode("mppi", 1.5, "wB", "timeout", 100, 0, 1),
                                       episode("mppi", 1.5, "wC", "success", 10, 0.40), episode("mppi", 1.5, "wC", "collision", 1, 0, 1)}));
  ReportOptions options;
  options.hardest_worlds = 2;
  const std::string md = make_report({dir.file("a.jsonl")}, options).markdown;
  EXPECT_NE(md.find("wB (50.0 %), wA (50.0 %)."), std::string::npos) << md;
}

TEST(Report, TableFiveGroupsBySweptOverrideWithPaperFigures) {
  ScratchDir dir("report5");
  write_text(dir.file("p14.jsonl"), jsonl(header("h14", 1.4), {episode("ddp", 1.5, "w1", "success", 8, 0.5),
                                                               episode("ddp", 1.5, "w2", "collision", 2, 0)}));
  // p = 2.0 also ran dwa, which p = 1.4 did not: no comparison, so no Table V row for it.
  write_text(dir.file("p20.jsonl"), jsonl(header("h20", 2.0), {episode("ddp", 1.5, "w1", "success", 9, 0.45),
                                                               episode("ddp", 1.5, "w2", "success", 11, 0.41),
                                                               episode("dwa", 1.0, "w1", "success", 10, 0.3)}));
  // Listed high value first: the table sorts by the swept value.
  const std::string md = make_report({dir.file("p20.jsonl"), dir.file("p14.jsonl")}).markdown;
  EXPECT_NE(md.find("Swept: ddp.schedule.exponent"), std::string::npos) << md;
  const auto row14 = md.find("| 1.4 | ddp (DDP system) | 1.5 | 50.00 | 98.32 | 8.00 | 7.37 | 0.250 | 0.484 | 50.00 | 2 |");
  const auto row20 = md.find("| 2.0 | ddp (DDP system) | 1.5 | 100.00 | 98.65 | 10.00 | 8.11 | 0.430 | 0.481 | 0.00 | 2 |");
  EXPECT_NE(row14, std::string::npos) << md;
  EXPECT_NE(row20, std::string::npos) << md;
  EXPECT_LT(row14, row20);
  EXPECT_EQ(md.find("| 2.0 | dwa (DWA)"), std::string::npos) << md;
  EXPECT_NE(md.find("| dwa (DWA) | 1.0 | 100.00"), std::string::npos) << "Table I of p = 2.0 still has it";
  // Table I per configuration, labelled by the swept value.
  EXPECT_NE(md.find("Table I: navigation performance per planner and speed — ddp.schedule.exponent = 1.4"), std::string::npos);
}

TEST(Report, ShardsAreUnitedByKey) {
  ScratchDir dir("report_shards");
  const auto all = synthetic_episodes();
  std::vector<json> a(all.begin(), all.begin() + 7), b(all.begin() + 5, all.end());  // 2 lines in both
  write_text(dir.file("s1.jsonl"), jsonl(header("h1", 1.7, "1/2"), a));
  write_text(dir.file("s2.jsonl"), jsonl(header("h1", 1.7, "2/2"), b));
  write_text(dir.file("all.jsonl"), jsonl(header("h1", 1.7), all));
  const std::string split = make_report({dir.file("s1.jsonl"), dir.file("s2.jsonl")}).markdown;
  const std::string whole = make_report({dir.file("all.jsonl")}).markdown;
  EXPECT_NE(split.find("13 episodes (distinct keys) from 2 file(s) in 1 configuration(s); 2 repeated"), std::string::npos) << split;
  auto table_one = [](const std::string& md) {
    const auto start = md.find("## Table I");
    return md.substr(start, md.find("## Table II") - start);
  };
  EXPECT_EQ(table_one(split), table_one(whole));
}

TEST(Report, HtmlIsOneSelfContainedPageWithPlots) {
  ScratchDir dir("report_html");
  write_text(dir.file("a.jsonl"), jsonl(header("h1", 1.7), synthetic_episodes()));
  std::ostringstream md_out;
  write_report({dir.file("a.jsonl")}, "", dir.file("r.html"), md_out);
  EXPECT_NE(md_out.str().find("## Table I"), std::string::npos);
  const std::string html = testing::read_text(dir.file("r.html"));
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("</html>"), std::string::npos);
  std::size_t svgs = 0;
  for (auto p = html.find("<svg"); p != std::string::npos; p = html.find("<svg", p + 1)) ++svgs;
  EXPECT_EQ(svgs, 3u);  // success vs speed, score vs speed, time histograms
  EXPECT_EQ(std::count(html.begin(), html.end(), '\0'), 0);
  for (const char* external : {"<script", "<link", " src=", "url(", "@import", "<img"})
    EXPECT_EQ(html.find(external), std::string::npos) << external;
  EXPECT_NE(html.find("<table>"), std::string::npos);
  EXPECT_NE(html.find("class=\"paper\">90.75</td>"), std::string::npos);
  EXPECT_NE(html.find("Success against speed"), std::string::npos);
  EXPECT_NE(html.find("DDP system (n = 5)"), std::string::npos);  // successful ddp episodes in the histogram
  EXPECT_NE(html.find("<polyline"), std::string::npos);
}

TEST(Report, ErrorsNameTheFileAndLine) {
  ScratchDir dir("report_err");
  write_text(dir.file("bad.jsonl"), jsonl(header("h1", 1.7), {{{"type", "episode"}, {"key", "k"}, {"status", "success"}}}));
  std::ostringstream out, err;
  EXPECT_EQ(report_main({dir.file("bad.jsonl")}, "", "", out, err), 2);
  EXPECT_NE(err.str().find("bad.jsonl"), std::string::npos) << err.str();
  EXPECT_NE(err.str().find("\"planner\""), std::string::npos) << err.str();

  write_text(dir.file("garbage.jsonl"), header("h1", 1.7).dump() + "\n{not json\n");
  std::ostringstream err2;
  EXPECT_EQ(report_main({dir.file("garbage.jsonl")}, "", "", out, err2), 2);
  EXPECT_NE(err2.str().find("garbage.jsonl:2"), std::string::npos) << err2.str();

  std::ostringstream err3;
  EXPECT_EQ(report_main({dir.file("none.jsonl")}, "", "", out, err3), 2);
  EXPECT_NE(err3.str().find("none.jsonl"), std::string::npos);
}

// Issue 14: a huge max_speed overflowed llround(v * 100) in the speed key (UB).
TEST(Report, SpeedOutsideAnyRobotsRangeIsAFileError) {
  ScratchDir dir("report_speed");
  for (const double v : {1e300, -1.0, 0.0}) {
    write_text(dir.file("fast.jsonl"),
               jsonl(header("h1", 1.7), {{{"type", "episode"}, {"key", "k"}, {"planner", "dwa"}, {"max_speed", v},
                                          {"status", "success"}, {"world", "gen:1"}}}));
    std::ostringstream out, err;
    EXPECT_EQ(report_main({dir.file("fast.jsonl")}, "", "", out, err), 2) << v;
    EXPECT_NE(err.str().find("max_speed"), std::string::npos) << err.str();
  }
}

TEST(Report, ReportsARealSweepFile) {
  // End to end with the sweep's own output: every planner x speed appears, and counts add up.
  ScratchDir dir("report_sweep");
  ConfigStore store(testing::make_config_dir(dir));
  SweepOptions o;
  o.worlds = {"gen:1-30"};
  o.planners = planner_names();
  o.speeds = {1.0, 1.5, 2.0};
  o.out_path = dir.file("s.jsonl");
  o.progress = ProgressMode::none;
  run_sweep(o, testing::FakeEpisode{}, store);
  const ReportTexts r = make_report({o.out_path});
  EXPECT_NE(r.markdown.find("630 episodes (distinct keys)"), std::string::npos);
  for (const auto& p : planner_names())
    EXPECT_NE(r.markdown.find("| " + p + " (" + paper_planner_label(p) + ") | 2.0 |"), std::string::npos) << p;
  EXPECT_NE(r.markdown.find("the 25 worlds with the lowest mean success of the baselines (dwa, mppi, log-mppi)"), std::string::npos);
}

TEST(PaperResults, FiguresAsPublished) {
  EXPECT_DOUBLE_EQ(*paper_table1("mppi-ddp", 2.0)->success_pct, 79.26);
  EXPECT_DOUBLE_EQ(*paper_table1("log-mppi", 1.0)->timeout_pct, 7.02);
  EXPECT_DOUBLE_EQ(*paper_table1("ddp", 1.5)->score, 0.478);
  EXPECT_FALSE(paper_table1("ddp", 1.2).has_value());
  EXPECT_FALSE(paper_table1("teb", 1.0).has_value());
  EXPECT_DOUBLE_EQ(*paper_table2("mppi-ddp")->success_pct, 40.00);
  EXPECT_FALSE(paper_table2("log-mppi")->avg_time_s.has_value());
  EXPECT_DOUBLE_EQ(*paper_table5(1.4)->score, 0.484);
  EXPECT_FALSE(paper_table5(1.5).has_value());
  // Each Table I row's success + collision + timeout is 100 % up to the paper's rounding.
  for (const auto& p : planner_names())
    for (double v : {1.0, 1.5, 2.0}) {
      const auto f = *paper_table1(p, v);
      EXPECT_NEAR(*f.success_pct + *f.collision_pct + *f.timeout_pct, 100.0, 0.25) << p << " " << v;
    }
}

}  // namespace
}  // namespace ddpnav
