#include "bench/sweep.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include <sys/resource.h>
#include <sys/wait.h>

#include "bench/config_hash.hpp"
#include "bench/sweep_file.hpp"
#include "bench_test_support.hpp"
#include "../barn_data.hpp"

namespace ddpnav {
namespace {

using testing::FakeEpisode;
using testing::lines_of;
using testing::read_text;
using testing::reproducible_lines;
using testing::ScratchDir;
using testing::write_text;

std::size_t lines_of_text(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) n += line.find(needle) != std::string::npos;
  return n;
}

SweepOptions small_sweep(const std::string& out) {
  SweepOptions o;
  o.worlds = {"gen:1-6"};
  o.planners = {"dwa", "mppi-ddp", "ddp"};
  o.speeds = {1.0, 2.0};
  o.trials = 2;
  o.seed = 7;
  o.out_path = out;
  o.program_version = "test-1";
  o.progress = ProgressMode::none;
  return o;
}

std::set<std::string> keys_of(const std::vector<EpisodeJob>& jobs) {
  std::set<std::string> keys;
  for (const auto& j : jobs) keys.insert(j.key());
  return keys;
}

TEST(Sweep, ParseShard) {
  const Shard s = parse_shard("3/8");
  EXPECT_EQ(s.index, 3);
  EXPECT_EQ(s.count, 8);
  EXPECT_EQ(s.text(), "3/8");
  for (const char* bad : {"0/4", "5/4", "3", "a/b", "1/", "/2", "-1/2", "1/0"}) EXPECT_THROW(parse_shard(bad), std::invalid_argument) << bad;
}

TEST(Sweep, ProductOrderAndValidation) {
  SweepOptions o = small_sweep("unused.jsonl");
  const SweepPlan plan = plan_sweep(o);
  ASSERT_EQ(plan.all.size(), 6u * 3 * 2 * 2);
  // trial > world > planner > speed
  EXPECT_EQ(plan.all[0].key(), (EpisodeJob{"gen:1", "dwa", 1.0, 7, 0}).key());
  EXPECT_EQ(plan.all[1].key(), (EpisodeJob{"gen:1", "dwa", 2.0, 7, 0}).key());
  EXPECT_EQ(plan.all[2].key(), (EpisodeJob{"gen:1", "mppi-ddp", 1.0, 7, 0}).key());
  EXPECT_EQ(plan.all[6].key(), (EpisodeJob{"gen:2", "dwa", 1.0, 7, 0}).key());
  EXPECT_EQ(plan.all[36].key(), (EpisodeJob{"gen:1", "dwa", 1.0, 7, 1}).key());
  EXPECT_EQ(plan.shard.size(), plan.all.size());

  auto rejects = [&](auto change, const std::string& expected) {
    SweepOptions bad = small_sweep("unused.jsonl");
    change(bad);
    try {
      plan_sweep(bad);
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      return;
    }
    ADD_FAILURE() << "accepted; expected an error containing " << expected;
  };
  rejects([](SweepOptions& b) { b.planners = {"dwa", "teb"}; }, "unknown planner 'teb'");
  rejects([](SweepOptions& b) { b.planners.clear(); }, "no planners");
  rejects([](SweepOptions& b) { b.speeds = {1.0, -1.0}; }, "speed -1");
  rejects([](SweepOptions& b) { b.speeds = {1.0, 1.001}; }, "share the key");
  rejects([](SweepOptions& b) { b.trials = 0; }, "--trials 0");
  rejects([](SweepOptions& b) { b.jobs = 0; }, "--jobs 0");
  rejects([](SweepOptions& b) { b.worlds = {"barn:5"}; b.barn_exists = [](int) { return false; }; }, "barn:5");
}

TEST(Sweep, ALargePlanShowsProgressASmallOneStaysQuiet) {
  // gen:0-999999 planned silently for seconds before the first line (issue 14): a large product
  // now says what it is and how far planning got; a small one prints nothing extra.
  SweepOptions o = small_sweep("unused.jsonl");
  o.worlds = {"gen:0-99999", "gen:100000-149999"};
  o.planners = {"dwa"};
  o.speeds = {1.0};
  o.trials = 1;
  o.progress = ProgressMode::lines;
  std::ostringstream lines;
  o.progress_stream = &lines;
  EXPECT_EQ(plan_sweep(o).all.size(), 150000u);
  EXPECT_NE(lines.str().find("bench: planning: expanding --worlds\n"), std::string::npos) << lines.str();
  EXPECT_NE(lines.str().find("150000 worlds x 1 planner(s) x 1 speed(s) x 1 trial(s) = 150000 episodes"), std::string::npos)
      << lines.str();
  EXPECT_NE(lines.str().find("bench: planning: 100000 of 150000 episodes\n"), std::string::npos) << lines.str();
  EXPECT_NE(lines.str().find("150000 episodes planned in"), std::string::npos) << lines.str();
  o.progress = ProgressMode::none;
  std::ostringstream quiet;
  o.progress_stream = &quiet;
  plan_sweep(o);
  EXPECT_EQ(quiet.str(), "");
  SweepOptions small = small_sweep("unused.jsonl");
  small.progress = ProgressMode::lines;
  small.progress_stream = &quiet;
  plan_sweep(small);
  EXPECT_EQ(quiet.str(), "");
}

TEST(Sweep, ShardsPartitionTheJobsStably) {
  SweepOptions o = small_sweep("unused.jsonl");
  o.worlds = {"gen:1-40"};
  const std::set<std::string> all = keys_of(plan_sweep(o).all);
  ASSERT_EQ(all.size(), 40u * 3 * 2 * 2);
  for (int n : {1, 2, 3, 7}) {
    std::set<std::string> seen;
    std::size_t sum = 0;
    for (int k = 1; k <= n; ++k) {
      SweepOptions s = o;
      s.shard = {k, n};
      const auto shard = keys_of(plan_sweep(s).shard);
      EXPECT_FALSE(shard.empty()) << k << "/" << n;
      sum += shard.size();
      seen.insert(shard.begin(), shard.end());
      // Membership depends on the key alone: other list orders and --jobs give the same shard.
      SweepOptions r = s;
      r.planners = {"ddp", "dwa", "mppi-ddp"};
      r.speeds = {2.0, 1.0};
      r.jobs = 2;
      EXPECT_EQ(keys_of(plan_sweep(r).shard), shard);
    }
    EXPECT_EQ(sum, all.size()) << "shards overlap for N = " << n;
    EXPECT_EQ(seen, all) << "shards miss jobs for N = " << n;
  }
}

TEST(Sweep, HeaderRecordsConfigurationHashAndOptions) {
  ScratchDir dir("header");
  ConfigStore store(testing::make_config_dir(dir));
  store.add_override("ddp.schedule.exponent=1.4");
  const std::string out = dir.file("a.jsonl");
  const SweepSummary s = run_sweep(small_sweep(out), FakeEpisode{}, store);
  EXPECT_EQ(s.total, 72u);
  EXPECT_EQ(s.ran, 72u);
  EXPECT_TRUE(s.complete());

  const auto lines = lines_of(out);
  ASSERT_EQ(lines.size(), 73u);
  const auto header = nlohmann::json::parse(lines[0]);
  EXPECT_EQ(header["type"], "header");
  EXPECT_EQ(header["version"], "test-1");
  EXPECT_EQ(header["format"], kSweepFileFormat);
  EXPECT_DOUBLE_EQ(header["config"]["robot"]["limits"]["max_linear_velocity"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(header["config"]["ddp"]["schedule"]["exponent"].get<double>(), 1.4);
  EXPECT_EQ(header["config"]["ddp"]["schedule"]["steps"], 20);
  EXPECT_EQ(header["config"]["ddp"]["name"], "ddp");
  EXPECT_EQ(header["config_hash"], configuration_hash(header["config"], "test-1"));
  EXPECT_EQ(header["config_hash"], s.config_hash);
  EXPECT_EQ(header["sweep"]["shard"], "1/1");
  EXPECT_EQ(header["sweep"]["trials"], 2);
  EXPECT_EQ(header["sweep"]["overrides"], nlohmann::json::array({"ddp.schedule.exponent=1.4"}));

  std::set<std::string> keys;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto e = nlohmann::json::parse(lines[i]);
    EXPECT_EQ(e["type"], "episode");
    EXPECT_EQ(e["config_hash"], s.config_hash);
    EXPECT_TRUE(e["timing"].contains("wall_s"));
    EXPECT_TRUE(e.contains("trial"));
    keys.insert(e["key"].get<std::string>());
  }
  EXPECT_EQ(keys, keys_of(plan_sweep(small_sweep(out)).all));
}

TEST(Sweep, HashIgnoresCommentsAndNumberSpellingButNotValues) {
  ScratchDir dir("hash");
  const std::string config = testing::make_config_dir(dir);
  const std::string h1 = configuration_hash(configuration_json(ConfigStore(config)), "v");
  write_text(config + "/robot.yaml", "limits:   # same values, other layout\n  max_linear_velocity: 2.00\n  max_angular_velocity: 3.0\n");
  EXPECT_EQ(configuration_hash(configuration_json(ConfigStore(config)), "v"), h1);
  EXPECT_NE(configuration_hash(configuration_json(ConfigStore(config)), "w"), h1);
  ConfigStore changed(config);
  changed.add_override("robot.limits.max_angular_velocity=2.5");
  EXPECT_NE(configuration_hash(configuration_json(changed), "v"), h1);
  EXPECT_EQ(hex64(fnv1a64("")), "cbf29ce484222325");  // the FNV-1a 64 offset basis
  EXPECT_EQ(hex64(fnv1a64("a")), "af63dc4c8601ec8c");  // published test vector
}

TEST(Sweep, SameResultsWithOneOrTwoJobs) {
  ScratchDir dir("jobs");
  ConfigStore store(testing::make_config_dir(dir));
  SweepOptions one = small_sweep(dir.file("one.jsonl"));
  SweepOptions two = small_sweep(dir.file("two.jsonl"));
  one.jobs = 1;
  two.jobs = 2;
  run_sweep(one, FakeEpisode{}, store);
  run_sweep(two, FakeEpisode{}, store);
  const auto a = reproducible_lines(one.out_path), b = reproducible_lines(two.out_path);
  EXPECT_EQ(a.size(), 72u);
  EXPECT_EQ(a, b);
  // The volatile fields are really there, and really left out of the comparison.
  const auto e = read_sweep_file(one.out_path).episodes.front();
  EXPECT_TRUE(e.contains("plan_ms_median"));
  EXPECT_FALSE(reproducible_part(e).contains("plan_ms_median"));
  EXPECT_FALSE(reproducible_part(e).contains("timing"));
  // The worker thread's CPU time is recorded beside the wall time (core-seconds per episode).
  ASSERT_TRUE(e["timing"].contains("cpu_s"));
  EXPECT_GE(e["timing"]["cpu_s"].get<double>(), 0.0);
}

// The real proof of "nothing lost": kill -9 a sweep in a child process part-way, then resume.
TEST(Sweep, ResumesAfterKillNineWithEveryEpisodeExactlyOnce) {
  ScratchDir dir("kill");
  ConfigStore store(testing::make_config_dir(dir));
  SweepOptions options = small_sweep(dir.file("killed.jsonl"));
  options.jobs = 2;
  const std::size_t total = plan_sweep(options).all.size();

  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    try {
      run_sweep(options, FakeEpisode{25}, store);  // 72 x 25 ms / 2 threads: about 0.9 s
    } catch (...) {
    }
    ::_exit(0);
  }
  // Kill once a few episodes are on disk.
  std::size_t lines_at_kill = 0;
  for (int i = 0; i < 4000 && lines_at_kill < 6; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const std::string text = read_text(options.out_path);
    lines_at_kill = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
  }
  ::kill(child, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the child finished before it was killed";
  EXPECT_EQ(WTERMSIG(status), SIGKILL);

  const SweepFile killed = read_sweep_file(options.out_path);
  const std::size_t done_before = killed.episodes.size();
  ASSERT_GE(done_before, 5u);
  ASSERT_LT(done_before, total) << "nothing left to resume";

  const SweepSummary resumed = run_sweep(options, FakeEpisode{}, store);
  EXPECT_EQ(resumed.already_done, done_before);
  EXPECT_EQ(resumed.ran, total - done_before);
  EXPECT_TRUE(resumed.complete());

  // Every key exactly once, one header, and the same lines as a clean run.
  const SweepFile final_file = read_sweep_file(options.out_path);
  EXPECT_FALSE(final_file.trailing_partial_line);
  std::map<std::string, int> count;
  for (const auto& e : final_file.episodes) ++count[e["key"].get<std::string>()];
  EXPECT_EQ(count.size(), total);
  for (const auto& [key, n] : count) EXPECT_EQ(n, 1) << key;

  SweepOptions clean = options;
  clean.out_path = dir.file("clean.jsonl");
  clean.jobs = 1;
  run_sweep(clean, FakeEpisode{}, store);
  EXPECT_EQ(reproducible_lines(options.out_path), reproducible_lines(clean.out_path));
  EXPECT_EQ(read_sweep_file(options.out_path).header["config_hash"], read_sweep_file(clean.out_path).header["config_hash"]);

  // Running again has nothing to do.
  const SweepSummary again = run_sweep(options, FakeEpisode{}, store);
  EXPECT_EQ(again.ran, 0u);
  EXPECT_EQ(again.already_done, total);
}

// A full disk or a file-size limit (here RLIMIT_FSIZE, with SIGXFSZ ignored as bench_main does)
// takes part of a line and refuses the rest. The writer cuts the file back to the line's start, so
// a line written later (space freed) cannot be glued to the fragment; the sweep then resumes.
TEST(Sweep, WriteCutShortByAFileSizeLimitLeavesWholeLinesAndResumes) {
  ScratchDir dir("fsize");
  ConfigStore store(testing::make_config_dir(dir));
  SweepOptions clean = small_sweep(dir.file("clean.jsonl"));
  run_sweep(clean, FakeEpisode{}, store);
  const auto lines = lines_of(clean.out_path);
  // Room for the header, three episodes and half of the fourth (lines differ by a few bytes in timing).
  std::size_t limit = lines[0].size() + 1 + lines[4].size() / 2;
  for (int i = 1; i <= 3; ++i) limit += lines[static_cast<std::size_t>(i)].size() + 1;

  SweepOptions limited = clean;
  limited.out_path = dir.file("limited.jsonl");
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = old;
  small.rlim_cur = static_cast<rlim_t>(limit);
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string error;
  try {
    run_sweep(limited, FakeEpisode{}, store);
  } catch (const SweepFileError& e) {
    error = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_NE(error.find("write failed: File too large"), std::string::npos) << error;
  EXPECT_EQ(error.find("partial last line"), std::string::npos) << error;

  const std::string text = read_text(limited.out_path);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n') << "the file ends in a fragment of a line";
  EXPECT_FALSE(read_sweep_file(limited.out_path).trailing_partial_line);
  EXPECT_EQ(read_sweep_file(limited.out_path).episodes.size(), 3u);

  const SweepSummary s = run_sweep(limited, FakeEpisode{}, store);
  EXPECT_EQ(s.truncated_bytes, 0u);
  EXPECT_EQ(s.already_done, 3u);
  EXPECT_TRUE(s.complete());
  EXPECT_EQ(reproducible_lines(limited.out_path), reproducible_lines(clean.out_path));
}

TEST(Sweep, ResumeTruncatesAPartialLastLine) {
  ScratchDir dir("partial");
  ConfigStore store(testing::make_config_dir(dir));
  SweepOptions options = small_sweep(dir.file("full.jsonl"));
  run_sweep(options, FakeEpisode{}, store);
  const auto lines = lines_of(options.out_path);

  // Header, 5 complete episodes, and half of the 6th as a kill mid-write would leave it.
  const std::string broken = dir.file("broken.jsonl");
  std::string text;
  for (int i = 0; i <= 5; ++i) text += lines[static_cast<std::size_t>(i)] + "\n";
  const std::string half = lines[6].substr(0, lines[6].size() / 2);
  write_text(broken, text + half);
  EXPECT_TRUE(read_sweep_file(broken).trailing_partial_line);

  SweepOptions resume = options;
  resume.out_path = broken;
  const SweepSummary s = run_sweep(resume, FakeEpisode{}, store);
  EXPECT_EQ(s.truncated_bytes, half.size());
  EXPECT_EQ(s.already_done, 5u);
  EXPECT_EQ(s.ran, 72u - 5u);
  EXPECT_EQ(reproducible_lines(broken), reproducible_lines(options.out_path));
  EXPECT_EQ(lines_of(broken).size(), 73u);
}

TEST(Sweep, RefusesAFileOfAnotherConfiguration) {
  ScratchDir dir("mismatch");
  const std::string config = testing::make_config_dir(dir);
  SweepOptions options = small_sweep(dir.file("a.jsonl"));
  options.worlds = {"gen:1"};
  run_sweep(options, FakeEpisode{}, ConfigStore(config));
  const std::string before = read_text(options.out_path);

  ConfigStore other(config);
  other.add_override("ddp.schedule.exponent=1.2");
  try {
    run_sweep(options, FakeEpisode{}, other);
    FAIL() << "expected SweepFileError";
  } catch (const SweepFileError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("refusing"), std::string::npos) << what;
    EXPECT_NE(what.find("ddp.schedule.exponent: 1.7 -> 1.2"), std::string::npos) << what;
  }
  SweepOptions new_version = options;
  new_version.program_version = "test-2";
  EXPECT_THROW(run_sweep(new_version, FakeEpisode{}, ConfigStore(config)), SweepFileError);
  EXPECT_EQ(read_text(options.out_path), before) << "a refused run must not touch the file";

  // A file that is not a sweep file at all is refused too, and left alone.
  write_text(dir.file("notes.jsonl"), "{\"hello\": 1}\n");
  SweepOptions foreign = options;
  foreign.out_path = dir.file("notes.jsonl");
  EXPECT_THROW(run_sweep(foreign, FakeEpisode{}, ConfigStore(config)), SweepFileError);
  EXPECT_EQ(read_text(foreign.out_path), "{\"hello\": 1}\n");
}

// Issue 14: a refused resume printed one line per difference; now one line, the detail behind verbose.
TEST(Sweep, RefusedResumeIsOneLineWithEveryDifferenceBehindVerbose) {
  ScratchDir dir("mismatch_many");
  const std::string config = testing::make_config_dir(dir);
  SweepOptions options = small_sweep(dir.file("a.jsonl"));
  options.worlds = {"gen:1"};
  run_sweep(options, FakeEpisode{}, ConfigStore(config));
  ConfigStore other(config);
  for (const char* o : {"ddp.schedule.exponent=1.2", "ddp.schedule.steps=10", "ddp.name=x", "robot.limits.max_linear_velocity=1.5"})
    other.add_override(o);
  for (const bool verbose : {false, true}) {
    std::ostringstream progress;
    options.verbose = verbose;
    options.progress_stream = &progress;
    try {
      run_sweep(options, FakeEpisode{}, other);
      FAIL() << "expected SweepFileError";
    } catch (const SweepFileError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
      EXPECT_NE(what.find("and 1 more difference(s)"), std::string::npos) << what;
    }
    const std::size_t listed = lines_of_text(progress.str(), "configuration difference");
    EXPECT_EQ(listed, verbose ? 4u : 0u) << progress.str();
  }
}

TEST(Sweep, CreatesDirectoriesAndWarnsWhenResumedWithOtherOptions) {
  ScratchDir dir("warn");
  ConfigStore store(testing::make_config_dir(dir));
  SweepOptions first = small_sweep(dir.file("results/deeper/a.jsonl"));
  first.shard = {1, 2};
  run_sweep(first, FakeEpisode{}, store);
  SweepOptions wrong = first;
  wrong.shard = {2, 2};
  std::ostringstream err;
  wrong.progress_stream = &err;
  const SweepSummary s = run_sweep(wrong, FakeEpisode{}, store);
  EXPECT_NE(err.str().find("warning: " + first.out_path + " was started with other sweep options (shard)"), std::string::npos)
      << err.str();
  // Both shards' episodes are now in the file, each once: still a valid (merged) sweep.
  EXPECT_EQ(read_sweep_file(first.out_path).episodes.size(), 72u);
  EXPECT_EQ(s.already_done, 0u);
}

TEST(Sweep, RefusesASecondWriterOfTheSameFile) {
  ScratchDir dir("lock");
  ConfigStore store(testing::make_config_dir(dir));
  SweepOptions options = small_sweep(dir.file("a.jsonl"));
  options.worlds = {"gen:1"};
  std::string inner_error;
  auto episode = [&](const EpisodeJob& job) {
    if (inner_error.empty()) {
      try {
        run_sweep(options, FakeEpisode{}, store);
        inner_error = "no error";
      } catch (const SweepFileError& e) {
        inner_error = e.what();
      }
    }
    return FakeEpisode{}(job);
  };
  run_sweep(options, episode, store);
  EXPECT_NE(inner_error.find("another process is writing"), std::string::npos) << inner_error;
  EXPECT_EQ(read_sweep_file(options.out_path).episodes.size(), 12u);
}

TEST(Sweep, EpisodeErrorStopsAndResumeFinishes) {
  ScratchDir dir("error");
  ConfigStore store(testing::make_config_dir(dir));
  SweepOptions options = small_sweep(dir.file("a.jsonl"));
  std::ostringstream err;
  options.progress_stream = &err;
  int calls = 0;
  auto flaky = [&](const EpisodeJob& job) -> nlohmann::json {
    if (++calls == 10) throw std::invalid_argument("bad world file");
    return FakeEpisode{}(job);
  };
  EXPECT_THROW(run_sweep(options, flaky, store), std::invalid_argument);
  EXPECT_NE(err.str().find("failed"), std::string::npos);
  EXPECT_EQ(read_sweep_file(options.out_path).episodes.size(), 9u);
  const SweepSummary s = run_sweep(options, FakeEpisode{}, store);
  EXPECT_EQ(s.already_done, 9u);
  EXPECT_TRUE(s.complete());

  // An object without a status is an error too, not a silent success.
  SweepOptions o2 = small_sweep(dir.file("b.jsonl"));
  o2.progress_stream = &err;
  EXPECT_THROW(run_sweep(o2, [](const EpisodeJob&) { return nlohmann::json{{"time", 1}}; }, store), std::runtime_error);
}

TEST(Sweep, StopFlagEndsCleanlyAndBenchMainMapsStatuses) {
  ScratchDir dir("stop");
  ConfigStore store(testing::make_config_dir(dir));
  SweepOptions options = small_sweep(dir.file("a.jsonl"));
  std::atomic<bool> stop{false};
  options.stop = &stop;
  int calls = 0;
  auto episode = [&](const EpisodeJob& job) {
    if (++calls == 4) stop = true;
    return FakeEpisode{}(job);
  };
  std::ostringstream err;
  EXPECT_EQ(bench_main(options, episode, store, err), kExitInterrupted);
  EXPECT_NE(err.str().find("interrupted"), std::string::npos);
  EXPECT_EQ(read_sweep_file(options.out_path).episodes.size(), 4u);
  stop = false;
  EXPECT_EQ(bench_main(options, FakeEpisode{}, store, err), kExitOk);

  SweepOptions bad = options;
  bad.planners = {"nope"};
  std::ostringstream bad_err;
  EXPECT_EQ(bench_main(bad, FakeEpisode{}, store, bad_err), kExitBadInput);
  EXPECT_NE(bad_err.str().find("unknown planner 'nope'"), std::string::npos) << bad_err.str();
}

TEST(Sweep, ConfigPerThreadGivesEachThreadItsOwnStore) {
  ScratchDir dir("perthread");
  ConfigStore store(testing::make_config_dir(dir));
  store.add_override("ddp.schedule.exponent=2.0");
  std::mutex m;
  std::set<const ConfigStore*> stores;
  std::set<double> exponents;
  EpisodeFn fn = with_config_per_thread(store, [&](const EpisodeJob& job, const ConfigStore& cfg) {
    const double p = cfg.get("ddp").child("schedule").get_double("exponent", 1.0, 3.0);
    {
      std::lock_guard<std::mutex> lock(m);
      stores.insert(&cfg);
      exponents.insert(p);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    return FakeEpisode{}(job);
  });
  SweepOptions options = small_sweep(dir.file("a.jsonl"));
  options.jobs = 2;
  run_sweep(options, fn, store);
  EXPECT_EQ(stores.size(), 2u);
  EXPECT_EQ(exponents, (std::set<double>{2.0}));
  EXPECT_EQ(stores.count(&store), 0u);
}

// The soak of issue 14 found a sweep whose config/ was replaced part-way: episodes started after
// that read the new files, while the header's hash still named the old ones. Every file is read
// when the store is built; what the worker threads parse is that text.
TEST(Sweep, EpisodesUseTheConfigurationInTheHeaderEvenWhenTheFilesChangeDuringTheRun) {
  ScratchDir dir("frozen");
  const std::string config = testing::make_config_dir(dir);
  ConfigStore store(config);
  std::mutex m;
  std::set<double> exponents;
  EpisodeFn fn = with_config_per_thread(store, [&](const EpisodeJob& job, const ConfigStore& cfg) {
    const double p = cfg.get("ddp").child("schedule").get_double("exponent", 1.0, 3.0);
    {
      std::lock_guard<std::mutex> lock(m);
      exponents.insert(p);
    }
    return FakeEpisode{}(job);
  });
  // Edited after the store was built and before any thread has parsed anything, then removed.
  testing::write_text(config + "/ddp.yaml", "schedule:\n  exponent: 2.9\n  steps: 20\nname: \"ddp\"\n");
  SweepOptions options = small_sweep(dir.file("a.jsonl"));
  options.jobs = 2;
  run_sweep(options, fn, store);
  std::filesystem::remove(config + "/ddp.yaml");
  SweepOptions again = small_sweep(dir.file("b.jsonl"));
  run_sweep(again, fn, store);
  EXPECT_EQ(exponents, (std::set<double>{1.7}));
  const auto header = nlohmann::json::parse(testing::lines_of(options.out_path).at(0));
  EXPECT_DOUBLE_EQ(header["config"]["ddp"]["schedule"]["exponent"].get<double>(), 1.7);
}

TEST(Sweep, ShardsMergeIntoTheSingleRunResult) {
  ScratchDir dir("merge");
  ConfigStore store(testing::make_config_dir(dir));
  SweepOptions single = small_sweep(dir.file("single.jsonl"));
  run_sweep(single, FakeEpisode{}, store);

  std::vector<std::string> parts;
  std::size_t sum = 0;
  for (int k = 1; k <= 3; ++k) {
    SweepOptions s = small_sweep(dir.file("part" + std::to_string(k) + ".jsonl"));
    s.shard = {k, 3};
    s.jobs = k;  // differing --jobs per shard must not matter
    sum += run_sweep(s, FakeEpisode{}, store).total;
    parts.push_back(s.out_path);
  }
  EXPECT_EQ(sum, 72u);
  const MergeSummary m = merge_sweep_files(parts, dir.file("merged.jsonl"));
  EXPECT_EQ(m.files, 3u);
  EXPECT_EQ(m.episodes, 72u);
  EXPECT_EQ(m.duplicates, 0u);
  EXPECT_EQ(reproducible_lines(dir.file("merged.jsonl")), reproducible_lines(single.out_path));
  const SweepFile merged = read_sweep_file(dir.file("merged.jsonl"));
  EXPECT_EQ(merged.header["sweep"]["shard"], "1/1");
  EXPECT_EQ(merged.header["merged_from"].size(), 3u);

  // The merged file is a complete sweep: resuming it runs nothing.
  SweepOptions resume = small_sweep(dir.file("merged.jsonl"));
  EXPECT_EQ(run_sweep(resume, FakeEpisode{}, store).ran, 0u);

  // Overlap is deduplicated; another configuration is refused.
  EXPECT_EQ(merge_sweep_files({parts[0], parts[0], parts[1]}, dir.file("overlap.jsonl")).duplicates,
            read_sweep_file(parts[0]).episodes.size());
  ConfigStore other(store.directory());
  other.add_override("robot.limits.max_linear_velocity=1.5");
  SweepOptions o = small_sweep(dir.file("other.jsonl"));
  run_sweep(o, FakeEpisode{}, other);
  EXPECT_THROW(merge_sweep_files({parts[0], o.out_path}, dir.file("bad.jsonl")), SweepFileError);
}

TEST(Sweep, MergeRefusesDifferentResultsForOneKey) {
  ScratchDir dir("merge_conflict");
  ConfigStore store(testing::make_config_dir(dir));
  SweepOptions a = small_sweep(dir.file("a.jsonl"));
  a.worlds = {"gen:1"};
  run_sweep(a, FakeEpisode{}, store);
  auto lines = lines_of(a.out_path);
  auto e = nlohmann::json::parse(lines[1]);
  e["score"] = 0.123456;
  lines[1] = e.dump();
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  write_text(dir.file("b.jsonl"), text);
  try {
    merge_sweep_files({a.out_path, dir.file("b.jsonl")}, dir.file("m.jsonl"));
    FAIL() << "expected SweepFileError";
  } catch (const SweepFileError& err) {
    EXPECT_NE(std::string(err.what()).find(e["key"].get<std::string>()), std::string::npos) << err.what();
  }
}

TEST(Progress, PlainLinesWithEstimatedTimeLeft) {
  double now = 100.0;
  std::ostringstream out;
  Progress p(100, 20, 10, ProgressMode::automatic, out, /*terminal=*/false, 10.0, [&] { return now; });
  EXPECT_EQ(p.mode(), ProgressMode::lines);
  EXPECT_LT(p.seconds_left(), 0.0);  // unknown before this run finished anything
  for (int i = 0; i < 8; ++i) {
    now += 1.0;
    p.episode_done(i % 2 == 0);
  }
  // 8 episodes in 8 s, 72 to go: 72 s; success (10 + 4) / 28.
  EXPECT_DOUBLE_EQ(p.seconds_left(), 72.0);
  EXPECT_EQ(p.status_text(), "28/100 (28.0%)  success 50.0%  elapsed 8s  left ~1m12s");
  EXPECT_EQ(out.str(), "");  // under the 10 s interval: no line yet
  now += 2.5;
  p.episode_done(true);
  EXPECT_NE(out.str().find("bench: 29/100 (29.0%)  success 51.7%"), std::string::npos) << out.str();
  p.finish();
  const std::string text = out.str();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 2) << text;
  EXPECT_EQ(format_duration(3725), "1h02m");
  EXPECT_EQ(format_duration(59.6), "1m00s");
}

TEST(Progress, BarRedrawsInPlaceOnATerminal) {
  double now = 0.0;
  std::ostringstream out;
  Progress p(4, 0, 0, ProgressMode::automatic, out, /*terminal=*/true, 10.0, [&] { return now; });
  EXPECT_EQ(p.mode(), ProgressMode::bar);
  for (int i = 0; i < 4; ++i) {
    now += 1.0;
    p.episode_done(true);
  }
  p.finish();
  const std::string s = out.str();
  EXPECT_NE(s.find("\r\033[K["), std::string::npos);
  EXPECT_NE(s.find("4/4 (100.0%)  success 100.0%"), std::string::npos) << s;
  EXPECT_EQ(s.back(), '\n');
  EXPECT_EQ(std::count(s.begin(), s.end(), '\n'), 1) << "a bar is one line, redrawn";
}

}  // namespace
}  // namespace ddpnav

namespace ddpnav {
namespace {

// The real episode runner through the sweep: per-thread configuration, same lines for 1 and 2 jobs.
TEST(SweepRealEpisodes, SameResultsWithOneOrTwoJobs) {
  DDPNAV_REQUIRE_BARN();
  testing::ScratchDir dir("real");
  const ConfigStore store(ConfigStore::default_directory());
  const std::string barn = test::barn_data_dir();
  const EpisodeFn episode = with_config_per_thread(
      store, [barn](const EpisodeJob& job, const ConfigStore& config) { return run_episode_job(job, config, barn); });
  SweepOptions options;
  options.worlds = {"gen:1-2", "barn:0"};
  options.barn_dir = barn;
  options.planners = {"dwa"};
  options.speeds = {2.0};
  options.progress = ProgressMode::none;
  options.program_version = "test";
  SweepOptions two = options;
  options.out_path = dir.file("one.jsonl");
  two.out_path = dir.file("two.jsonl");
  two.jobs = 2;
  run_sweep(options, episode, store);
  run_sweep(two, episode, store);
  const auto a = testing::reproducible_lines(options.out_path);
  EXPECT_EQ(a.size(), 3u);
  EXPECT_EQ(a, testing::reproducible_lines(two.out_path));
  for (const auto& e : read_sweep_file(options.out_path).episodes) {
    EXPECT_TRUE(e["status"] == "success" || e["status"] == "collision" || e["status"] == "timeout") << e.dump();
    EXPECT_TRUE(e.contains("optimal_time")) << e.dump();
  }
}

}  // namespace
}  // namespace ddpnav

namespace ddpnav {
namespace {

// --dry-run (a submit script checks the options before queueing work): counts, no file, no episode;
// bad options still give exit status 2.
TEST(Sweep, DryRunPlansAndWritesNothing) {
  ScratchDir dir("dry_run");
  const ConfigStore store(testing::make_config_dir(dir));
  SweepOptions o = small_sweep(dir.file("never.jsonl"));
  o.dry_run = true;
  o.shard = {2, 3};
  const std::size_t in_shard2 = plan_sweep(o).shard.size();
  int episodes_run = 0;
  const EpisodeFn counting = [&](const EpisodeJob& job) {
    ++episodes_run;
    return FakeEpisode{}(job);
  };
  std::ostringstream err;
  EXPECT_EQ(bench_main(o, counting, store, err), kExitOk);
  EXPECT_EQ(episodes_run, 0);
  EXPECT_FALSE(std::filesystem::exists(o.out_path));
  EXPECT_NE(err.str().find("dry run: " + std::to_string(in_shard2) + " episodes in shard 2/3 of 72"), std::string::npos)
      << err.str();
  o.planners = {"no-such-planner"};
  std::ostringstream err2;
  EXPECT_EQ(bench_main(o, counting, store, err2), kExitBadInput);
  EXPECT_NE(err2.str().find("no-such-planner"), std::string::npos);
}

}  // namespace
}  // namespace ddpnav
