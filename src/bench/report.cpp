#include "bench/report.hpp"

#include "config/config.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "bench/completeness.hpp"
#include "bench/config_hash.hpp"
#include "bench/paper_results.hpp"
#include "bench/svg_plot.hpp"
#include "bench/sweep.hpp"
#include "bench/sweep_file.hpp"
#include "bench/world_list.hpp"
#include "config/config.hpp"
#include "planning/planner_catalog.hpp"

namespace ddpnav {
namespace {

constexpr const char* kPaper = "paper (Gazebo)";
constexpr const char* kDash = "—";

struct Episode {
  std::string key, world, planner, status;
  double speed = 0.0;
  long long speed_key = 0;  // cm/s: the key's precision, so 1.5 and 1.50 group together
  std::optional<double> time;
  double score = 0.0;
  // Compute cost, when the line has it: the episode's wall time on its worker thread, its control
  // cycles and the median wall time of one controller cycle (plan_ms_median: the navigator's
  // compute_command, i.e. perception, global path and planner together).
  std::optional<double> wall_s, cycles, plan_ms_median;
};

constexpr double kMaxReportSpeed = 1000.0;  // m/s; keeps speed_key's llround in range
long long speed_key(double v) { return std::llround(v * 100.0); }

struct Stats {
  std::size_t n = 0, success = 0, collision = 0, timeout = 0;
  double success_time_sum = 0.0, score_sum = 0.0;
  std::size_t success_time_n = 0;

  void add(const Episode& e) {
    ++n;
    score_sum += e.score;
    if (e.status == "success") {
      ++success;
      if (e.time) {
        success_time_sum += *e.time;
        ++success_time_n;
      }
    } else if (e.status == "collision") {
      ++collision;
    } else if (e.status == "timeout") {
      ++timeout;
    }
  }
  double pct(std::size_t k) const { return n ? 100.0 * static_cast<double>(k) / static_cast<double>(n) : std::nan(""); }
  std::optional<double> avg_time() const {
    if (!success_time_n) return std::nullopt;
    return success_time_sum / static_cast<double>(success_time_n);
  }
  double score() const { return n ? score_sum / static_cast<double>(n) : std::nan(""); }
};

struct FileInfo {
  std::string path, hash, shard;
  std::size_t episodes = 0, sessions = 0;
  std::optional<double> wall_s, compute_s, first_start, last_end;
  bool partial = false;
  std::size_t missing_worlds = 0;
};

struct Group {
  std::string hash, version;
  nlohmann::json config;
  std::vector<std::string> files;
  std::vector<nlohmann::json> headers;  // for the completeness check
  std::vector<Episode> episodes;
  std::set<std::string> keys;
  std::size_t duplicates = 0;
  std::map<std::string, nlohmann::json> swept;  // the swept keys' values in this configuration
  std::string label;
};

// ---- document model: rendered both as Markdown and as HTML ----
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::set<std::size_t> paper_columns;
};
struct Block {
  enum class Kind { h1, h2, h3, paragraph, table, svg } kind;
  std::string text;
  Table table;
};
using Document = std::vector<Block>;

void heading(Document& d, int level, const std::string& t) {
  d.push_back({level == 1 ? Block::Kind::h1 : level == 2 ? Block::Kind::h2 : Block::Kind::h3, t, {}});
}
void paragraph(Document& d, const std::string& t) { d.push_back({Block::Kind::paragraph, t, {}}); }
void table(Document& d, Table t) { d.push_back({Block::Kind::table, "", std::move(t)}); }
void svg(Document& d, std::string s) { d.push_back({Block::Kind::svg, std::move(s), {}}); }

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return kDash;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}
std::string fixed(const std::optional<double>& v, int decimals) { return v ? fixed(*v, decimals) : std::string(kDash); }

std::string speed_text(double v) {
  std::string s = fixed(v, 2);
  if (s.size() > 3 && s.back() == '0') s.pop_back();  // 1.50 -> 1.5, 1.25 stays
  return s;
}

std::string duration_text(const std::optional<double>& s) {
  if (!s) return "not recorded";
  return format_duration(*s) + " (" + fixed(*s, 1) + " s)";
}

std::string json_value_text(const nlohmann::json& j) { return j.is_string() ? j.get<std::string>() : j.dump(); }

int planner_rank(const std::string& p) {
  const PlannerInfo* info = find_planner_info(p);
  return static_cast<int>(info ? info - kPlannerCatalog.data() : static_cast<std::ptrdiff_t>(kPlannerCatalog.size()));
}

std::vector<std::string> ordered_planners(const std::vector<Episode>& episodes) {
  std::set<std::string> set;
  for (const auto& e : episodes) set.insert(e.planner);
  std::vector<std::string> v(set.begin(), set.end());
  std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& b) {
    return planner_rank(a) != planner_rank(b) ? planner_rank(a) < planner_rank(b) : a < b;
  });
  return v;
}

std::string planner_color(const std::string& p) {
  if (const PlannerInfo* info = find_planner_info(p)) return std::string(info->colour);
  // A planner not shipped (registered by an experiment): a colour from its name, stable across runs.
  static const char* extra[] = {"#ff7f00", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  return extra[fnv1a64(p) % 6];
}

std::string planner_cell(const std::string& p) {
  const std::string label = paper_planner_label(p);
  return label == p ? p : p + " (" + label + ")";
}

// ---- reading ----
const nlohmann::json& field(const nlohmann::json& e, const char* name, const std::string& where) {
  if (!e.contains(name)) throw SweepFileError(where + ": episode line without \"" + name + "\"");
  return e[name];
}

Episode parse_episode(const nlohmann::json& e, const std::string& where) {
  Episode ep;
  ep.key = e["key"].get<std::string>();
  const std::string at = where + " (" + ep.key + ")";
  const auto& planner = field(e, "planner", at);
  const auto& speed = field(e, "max_speed", at);
  const auto& status = field(e, "status", at);
  if (!planner.is_string() || !speed.is_number() || !status.is_string())
    throw SweepFileError(at + ": planner must be text, max_speed a number, status text");
  ep.planner = planner.get<std::string>();
  ep.speed = speed.get<double>();
  // Files come from other machines: a speed beyond any robot's would overflow the cm/s key.
  if (!(ep.speed > 0.0 && ep.speed <= kMaxReportSpeed))
    throw SweepFileError(at + ": max_speed " + one_line(speed.dump(), 40) + " outside (0, 1000] m/s");
  ep.speed_key = speed_key(ep.speed);
  ep.status = status.get<std::string>();
  ep.world = e.contains("world") && e["world"].is_string() ? e["world"].get<std::string>() : "?";
  if (e.contains("time") && e["time"].is_number()) ep.time = e["time"].get<double>();
  if (e.contains("score") && e["score"].is_number()) ep.score = e["score"].get<double>();
  if (e.contains("timing") && e["timing"].is_object() && e["timing"].contains("wall_s") && e["timing"]["wall_s"].is_number())
    ep.wall_s = e["timing"]["wall_s"].get<double>();
  if (e.contains("cycles") && e["cycles"].is_number()) ep.cycles = e["cycles"].get<double>();
  if (e.contains("plan_ms_median") && e["plan_ms_median"].is_number()) ep.plan_ms_median = e["plan_ms_median"].get<double>();
  return ep;
}

FileInfo file_info(const SweepFile& f) {
  FileInfo info;
  info.path = f.path;
  info.hash = f.header["config_hash"].get<std::string>();
  const auto& sweep = f.header.contains("sweep") ? f.header["sweep"] : nlohmann::json::object();
  info.shard = sweep.contains("shard") && sweep["shard"].is_string() ? sweep["shard"].get<std::string>() : "?";
  if (sweep.contains("missing_worlds") && sweep["missing_worlds"].is_array()) info.missing_worlds = sweep["missing_worlds"].size();
  info.episodes = f.episodes.size();
  info.partial = f.trailing_partial_line;
  std::map<double, double> session_end;
  double compute = 0.0;
  bool timed = false;
  for (const auto& e : f.episodes) {
    if (!e.contains("timing") || !e["timing"].is_object()) continue;
    const auto& t = e["timing"];
    if (t.contains("wall_s") && t["wall_s"].is_number()) {
      compute += t["wall_s"].get<double>();
      timed = true;
    }
    if (t.contains("session") && t["session"].is_number() && t.contains("finished_unix") && t["finished_unix"].is_number()) {
      const double s = t["session"].get<double>(), end = t["finished_unix"].get<double>();
      auto [it, inserted] = session_end.emplace(s, end);
      if (!inserted) it->second = std::max(it->second, end);
    }
  }
  if (timed) info.compute_s = compute;
  if (!session_end.empty()) {
    double wall = 0.0;
    for (const auto& [start, end] : session_end) wall += std::max(0.0, end - start);
    info.wall_s = wall;
    info.sessions = session_end.size();
    info.first_start = session_end.begin()->first;
    double last = 0.0;
    for (const auto& [start, end] : session_end) last = std::max(last, end);
    info.last_end = last;
  }
  return info;
}

// ---- tables ----
Table table1(const Group& g) {
  Table t;
  t.header = {"planner", "max v (m/s)", "success %", kPaper, "avg time s", kPaper, "score", kPaper,
              "collision %", kPaper, "timeout %", kPaper, "episodes"};
  t.paper_columns = {3, 5, 7, 9, 11};
  std::map<std::pair<std::string, long long>, Stats> stats;
  std::map<long long, double> speeds;
  for (const auto& e : g.episodes) {
    stats[{e.planner, e.speed_key}].add(e);
    speeds.emplace(e.speed_key, e.speed);
  }
  for (const auto& p : ordered_planners(g.episodes)) {
    for (const auto& [sk, v] : speeds) {
      auto it = stats.find({p, sk});
      if (it == stats.end()) continue;
      const Stats& s = it->second;
      const auto paper = paper_table1(p, v);
      auto pp = [&](std::optional<double> PaperFigures::*m, int dec) { return paper ? fixed((*paper).*m, dec) : std::string(kDash); };
      t.rows.push_back({planner_cell(p), speed_text(v), fixed(s.pct(s.success), 2), pp(&PaperFigures::success_pct, 2),
                        fixed(s.avg_time(), 2), pp(&PaperFigures::avg_time_s, 2), fixed(s.score(), 3),
                        pp(&PaperFigures::score, 3), fixed(s.pct(s.collision), 2), pp(&PaperFigures::collision_pct, 2),
                        fixed(s.pct(s.timeout), 2), pp(&PaperFigures::timeout_pct, 2), std::to_string(s.n)});
    }
  }
  return t;
}

/// Where the sweep's compute time went, per planner: what dominates a sweep's throughput.
void compute_table(Document& d, const Group& g, const std::string& suffix) {
  struct Cost {
    std::size_t n = 0;
    double wall = 0.0, cycles = 0.0;
    std::vector<double> plan_ms;
  };
  std::map<std::string, Cost> cost;
  double total = 0.0;
  for (const auto& e : g.episodes) {
    if (!e.wall_s || !e.cycles) continue;
    Cost& c = cost[e.planner];
    ++c.n;
    c.wall += *e.wall_s;
    c.cycles += *e.cycles;
    if (e.plan_ms_median) c.plan_ms.push_back(*e.plan_ms_median);
    total += *e.wall_s;
  }
  if (cost.empty() || total <= 0.0) return;
  heading(d, 2, "Compute cost per planner" + suffix);
  paragraph(d, "Compute per episode is its wall time on one worker thread (simulation, perception, navigation and "
               "planning); per cycle, that over its control cycles. Controller is the robot side of a cycle (the "
               "navigator's compute_command: scan processing, distance field, occupancy grid, A* when due, and the "
               "planner): the median over episodes of each episode's median (plan_ms_median), and its share is of "
               "the mean cycle; the rest of a cycle is the simulation (plant, lidar, collision).");
  Table t;
  t.header = {"planner", "episodes", "compute s / episode", "share of compute %", "cycles / episode", "ms / cycle",
              "controller ms", "controller share %"};
  for (const auto& p : ordered_planners(g.episodes)) {
    auto it = cost.find(p);
    if (it == cost.end()) continue;
    Cost& c = it->second;
    const double per_cycle_ms = c.cycles > 0.0 ? 1e3 * c.wall / c.cycles : 0.0;
    std::string plan = std::string(kDash), share = std::string(kDash);
    if (!c.plan_ms.empty()) {
      auto mid = c.plan_ms.begin() + static_cast<std::ptrdiff_t>(c.plan_ms.size() / 2);
      std::nth_element(c.plan_ms.begin(), mid, c.plan_ms.end());
      plan = fixed(*mid, 2);
      if (per_cycle_ms > 0.0) share = fixed(100.0 * *mid / per_cycle_ms, 0);
    }
    t.rows.push_back({planner_cell(p), std::to_string(c.n), fixed(c.wall / static_cast<double>(c.n), 3),
                      fixed(100.0 * c.wall / total, 1), fixed(c.cycles / static_cast<double>(c.n), 0),
                      fixed(per_cycle_ms, 2), plan, share});
  }
  table(d, std::move(t));
}

void table2(Document& d, const Group& g, const ReportOptions& options) {
  std::vector<std::string> baselines;
  for (const auto& b : options.baselines)
    if (std::any_of(g.episodes.begin(), g.episodes.end(), [&](const Episode& e) { return e.planner == b; })) baselines.push_back(b);
  std::string basis;
  for (const auto& b : baselines) basis += (basis.empty() ? "" : ", ") + b;
  const bool fallback = baselines.empty();

  std::map<std::string, Stats> per_world;
  for (const auto& e : g.episodes)
    if (fallback || std::find(baselines.begin(), baselines.end(), e.planner) != baselines.end()) per_world[e.world].add(e);
  std::vector<std::pair<std::string, Stats>> worlds(per_world.begin(), per_world.end());
  std::stable_sort(worlds.begin(), worlds.end(), [](const auto& a, const auto& b) {
    const double sa = a.second.pct(a.second.success), sb = b.second.pct(b.second.success);
    if (sa != sb) return sa < sb;
    if (a.second.score() != b.second.score()) return a.second.score() < b.second.score();
    return a.first < b.first;
  });
  const std::size_t n = std::min(options.hardest_worlds, worlds.size());
  worlds.resize(n);
  std::set<std::string> hard;
  for (const auto& w : worlds) hard.insert(w.first);

  // The table's speed: the requested one, else the nearest speed present on those worlds.
  const long long want = speed_key(options.hard_speed);
  std::optional<long long> chosen;
  double chosen_speed = options.hard_speed;
  for (const auto& e : g.episodes) {
    if (!hard.count(e.world)) continue;
    if (!chosen || std::llabs(e.speed_key - want) < std::llabs(*chosen - want) ||
        (std::llabs(e.speed_key - want) == std::llabs(*chosen - want) && e.speed_key < *chosen)) {
      chosen = e.speed_key;
      chosen_speed = e.speed;
    }
  }

  const std::string who = fallback ? "all planners (these files hold none of the baselines)" : "the baselines (" + basis + ")";
  std::string def = "Hardest worlds, defined from these data: the " + std::to_string(options.hardest_worlds) +
                    " worlds with the lowest mean success of " + who +
                    " over all their speeds and trials; ties are broken by the lower mean score, then by "
                    "world name. The paper selects its 25 \"most difficult BARN environments\" without saying how, so "
                    "its worlds need not be these.";
  if (n < options.hardest_worlds) def += " These files hold only " + std::to_string(n) + " world(s), so all of them are used.";
  paragraph(d, def);
  if (n == 0) return;
  std::string list;
  for (const auto& [w, s] : worlds) list += (list.empty() ? "" : ", ") + w + " (" + fixed(s.pct(s.success), 1) + " %)";
  paragraph(d, "The worlds, hardest first, with their mean baseline success: " + list + ".");
  if (*chosen != want)
    paragraph(d, "No episodes at " + speed_text(options.hard_speed) + " m/s on these worlds: the table uses " +
                     speed_text(chosen_speed) + " m/s, the nearest speed present (the paper's figures are at 1.5 m/s).");

  std::map<std::string, Stats> per_planner;
  std::vector<Episode> used;
  for (const auto& e : g.episodes)
    if (hard.count(e.world) && e.speed_key == *chosen) {
      per_planner[e.planner].add(e);
      used.push_back(e);
    }
  Table t;
  t.header = {"planner", "success % at " + speed_text(chosen_speed) + " m/s", kPaper, "avg time s", kPaper, "score", kPaper,
              "worlds", "episodes"};
  t.paper_columns = {2, 4, 6};
  for (const auto& p : ordered_planners(used)) {
    const Stats& s = per_planner[p];
    const auto paper = paper_table2(p);
    std::set<std::string> w;
    for (const auto& e : used)
      if (e.planner == p) w.insert(e.world);
    auto pp = [&](std::optional<double> PaperFigures::*m, int dec) { return paper ? fixed((*paper).*m, dec) : std::string(kDash); };
    t.rows.push_back({planner_cell(p), fixed(s.pct(s.success), 2), pp(&PaperFigures::success_pct, 2), fixed(s.avg_time(), 2),
                      pp(&PaperFigures::avg_time_s, 2), fixed(s.score(), 3), pp(&PaperFigures::score, 3),
                      std::to_string(w.size()), std::to_string(s.n)});
  }
  table(d, std::move(t));
}

// The swept parameter of Table V: the configuration leaves that differ between groups.
std::vector<std::string> find_swept_keys(std::vector<Group>& groups) {
  std::map<std::string, std::vector<nlohmann::json>> values;
  for (std::size_t i = 0; i < groups.size(); ++i) {
    for (auto& [k, v] : flatten_json(groups[i].config)) {
      auto& slot = values[k];
      slot.resize(groups.size(), nlohmann::json("(absent)"));
      slot[i] = v;
    }
  }
  std::vector<std::string> swept;
  for (auto& [k, vs] : values) {
    vs.resize(groups.size(), nlohmann::json("(absent)"));
    if (vs.empty()) continue;
    const nlohmann::json& first = vs.front();  // clang 14 cannot capture a structured binding
    if (std::any_of(vs.begin(), vs.end(), [&](const nlohmann::json& v) { return v != first; })) {
      swept.push_back(k);
      for (std::size_t i = 0; i < groups.size(); ++i) groups[i].swept[k] = vs[i];
    }
  }
  const bool versions_differ =
      std::any_of(groups.begin(), groups.end(), [&](const Group& g) { return g.version != groups.front().version; });
  if (versions_differ) {
    swept.push_back("version");
    for (auto& g : groups) g.swept["version"] = g.version;
  }
  for (auto& g : groups) {
    std::string label;
    for (const auto& k : swept) label += (label.empty() ? "" : ", ") + k + " = " + json_value_text(g.swept[k]);
    g.label = label.empty() ? "configuration " + g.hash : label;
  }
  return swept;
}

// The paper's Table V varies the DDP system's integration-interval exponent p (ddp.yaml).
bool is_ddp_exponent_key(const std::string& key) {
  if (key.rfind("ddp.", 0) != 0) return false;
  const auto dot = key.rfind('.');
  const std::string last = dot == std::string::npos ? key : key.substr(dot + 1);
  return last.find("exponent") != std::string::npos || last == "p";
}

void table5(Document& d, std::vector<Group*> groups, const std::vector<std::string>& swept) {
  if (groups.size() < 2) {
    paragraph(d, "No swept parameter: every file has the same configuration. Table V needs sweeps that differ in one "
                 "--set value, e.g. one file per ddp.schedule.exponent in {1.2, 1.4, 1.7, 2.0}, reported together.");
    return;
  }
  std::string keys;
  for (const auto& k : swept) keys += (keys.empty() ? "" : ", ") + k;
  paragraph(d, "Swept: " + keys + " (the configuration values that differ between the files' headers; one row group per configuration).");
  const bool numeric_single = swept.size() == 1 && std::all_of(groups.begin(), groups.end(), [&](const Group* g) {
                                return g->swept.at(swept[0]).is_number();
                              });
  if (numeric_single)
    std::stable_sort(groups.begin(), groups.end(), [&](const Group* a, const Group* b) {
      return a->swept.at(swept[0]).get<double>() < b->swept.at(swept[0]).get<double>();
    });
  const bool paper_applies = swept.size() == 1 && numeric_single && is_ddp_exponent_key(swept[0]);
  if (paper_applies) paragraph(d, "The paper's Table V is the DDP system at 1.5 m/s; its figures appear on those rows.");

  // Compare like with like: only (planner, speed) cells that at least two configurations have,
  // unless no cell is shared at all.
  std::map<std::pair<std::string, long long>, std::size_t> shared;
  for (const Group* g : groups) {
    std::set<std::pair<std::string, long long>> cells;
    for (const auto& e : g->episodes) cells.insert({e.planner, e.speed_key});
    for (const auto& c : cells) ++shared[c];
  }
  const bool any_shared = std::any_of(shared.begin(), shared.end(), [](const auto& kv) { return kv.second > 1; });
  if (any_shared)
    paragraph(d, "Rows: the planner and speed combinations that at least two configurations ran.");

  Table t;
  t.header = {swept.size() == 1 ? swept[0] : "configuration", "planner", "max v (m/s)", "success %", kPaper, "avg time s",
              kPaper, "score", kPaper, "collision %", "episodes"};
  t.paper_columns = {4, 6, 8};
  for (const Group* g : groups) {
    std::map<std::pair<std::string, long long>, Stats> stats;
    std::map<long long, double> speeds;
    for (const auto& e : g->episodes) {
      stats[{e.planner, e.speed_key}].add(e);
      speeds.emplace(e.speed_key, e.speed);
    }
    const std::string value = swept.size() == 1 ? json_value_text(g->swept.at(swept[0])) : g->label;
    for (const auto& p : ordered_planners(g->episodes))
      for (const auto& [sk, v] : speeds) {
        auto it = stats.find({p, sk});
        if (it == stats.end() || (any_shared && shared[{p, sk}] < 2)) continue;
        const Stats& s = it->second;
        std::optional<PaperFigures> paper;
        if (paper_applies && p == "ddp" && sk == 150) paper = paper_table5(g->swept.at(swept[0]).get<double>());
        auto pp = [&](std::optional<double> PaperFigures::*m, int dec) { return paper ? fixed((*paper).*m, dec) : std::string(kDash); };
        t.rows.push_back({value, planner_cell(p), speed_text(v), fixed(s.pct(s.success), 2), pp(&PaperFigures::success_pct, 2),
                          fixed(s.avg_time(), 2), pp(&PaperFigures::avg_time_s, 2), fixed(s.score(), 3),
                          pp(&PaperFigures::score, 3), fixed(s.pct(s.collision), 2), std::to_string(s.n)});
      }
  }
  table(d, std::move(t));
}

void plots(Document& d, const Group& g) {
  std::map<std::pair<std::string, long long>, Stats> stats;
  std::map<long long, double> speeds;
  for (const auto& e : g.episodes) {
    stats[{e.planner, e.speed_key}].add(e);
    speeds.emplace(e.speed_key, e.speed);
  }
  const auto planners = ordered_planners(g.episodes);
  for (int metric = 0; metric < 2; ++metric) {
    LineChart c;
    c.title = metric == 0 ? "Success against speed" : "Score against speed";
    c.x_label = "max linear velocity (m/s)";
    c.y_label = metric == 0 ? "success (%)" : "score (mean over episodes)";
    c.y_min = 0.0;
    c.y_max = metric == 0 ? 100.0 : 0.5;
    c.legend_note = "dashed: " + std::string(kPaper);
    std::set<double> ticks;
    for (const auto& [sk, v] : speeds) ticks.insert(v);
    for (const auto& p : planners) {
      PlotSeries ours{paper_planner_label(p), planner_color(p), {}, false, true};
      PlotSeries paper{paper_planner_label(p) + " " + kPaper, planner_color(p), {}, true, false};
      for (const auto& [sk, v] : speeds) {
        auto it = stats.find({p, sk});
        if (it != stats.end()) ours.points.emplace_back(v, metric == 0 ? it->second.pct(it->second.success) : it->second.score());
      }
      for (double v : {1.0, 1.5, 2.0})
        if (const auto f = paper_table1(p, v)) {
          paper.points.emplace_back(v, metric == 0 ? *f->success_pct : *f->score);
          ticks.insert(v);
        }
      c.series.push_back(ours);
      if (!paper.points.empty()) c.series.push_back(paper);
    }
    c.x_ticks.assign(ticks.begin(), ticks.end());
    svg(d, svg_line_chart(c));
  }
  std::vector<HistogramPanel> panels;
  double t_max = 0.0;
  for (const auto& p : planners) {
    HistogramPanel h{paper_planner_label(p), planner_color(p), {}};
    for (const auto& e : g.episodes)
      if (e.planner == p && e.status == "success" && e.time) {
        h.values.push_back(*e.time);
        t_max = std::max(t_max, *e.time);
      }
    panels.push_back(std::move(h));
  }
  const double x_max = t_max > 0 ? t_max : 10.0;
  svg(d, svg_histograms("Episode times of successful episodes (all speeds)", "time (s)", panels, 20, x_max));
}

// ---- rendering ----
std::string md_cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += "\\|";
    else out += c;
  }
  return out;
}

std::string render_markdown(const Document& doc) {
  std::ostringstream s;
  for (const auto& b : doc) {
    switch (b.kind) {
      case Block::Kind::h1: s << "# " << b.text << "\n\n"; break;
      case Block::Kind::h2: s << "## " << b.text << "\n\n"; break;
      case Block::Kind::h3: s << "### " << b.text << "\n\n"; break;
      case Block::Kind::paragraph: s << b.text << "\n\n"; break;
      case Block::Kind::svg: break;  // plots are in the HTML page
      case Block::Kind::table: {
        s << "|";
        for (const auto& h : b.table.header) s << " " << md_cell(h) << " |";
        s << "\n|";
        for (std::size_t i = 0; i < b.table.header.size(); ++i) s << (i == 0 ? " --- |" : " ---: |");
        s << "\n";
        for (const auto& row : b.table.rows) {
          s << "|";
          for (const auto& c : row) s << " " << md_cell(c) << " |";
          s << "\n";
        }
        s << "\n";
        break;
      }
    }
  }
  return s.str();
}

std::string render_html(const Document& doc, const std::string& title) {
  std::ostringstream s;
  s << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" << xml_escape(title) << "</title>\n"
    << "<style>\n"
       "body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222;line-height:1.4}\n"
       "table{border-collapse:collapse;margin:1em 0;font-size:13px}\n"
       "th,td{border:1px solid #ccc;padding:3px 7px;text-align:right}\n"
       "th{background:#f0f0f0}\n"
       "td:first-child,th:first-child{text-align:left}\n"
       ".paper{color:#666;background:#f8f8f8;font-style:italic}\n"
       "figure{margin:1em 0}\n"
       "</style>\n</head>\n<body>\n";
  for (const auto& b : doc) {
    switch (b.kind) {
      case Block::Kind::h1: s << "<h1>" << xml_escape(b.text) << "</h1>\n"; break;
      case Block::Kind::h2: s << "<h2>" << xml_escape(b.text) << "</h2>\n"; break;
      case Block::Kind::h3: s << "<h3>" << xml_escape(b.text) << "</h3>\n"; break;
      case Block::Kind::paragraph: s << "<p>" << xml_escape(b.text) << "</p>\n"; break;
      case Block::Kind::svg: s << "<figure>" << b.text << "</figure>\n"; break;
      case Block::Kind::table: {
        s << "<table>\n<tr>";
        for (std::size_t i = 0; i < b.table.header.size(); ++i)
          s << (b.table.paper_columns.count(i) ? "<th class=\"paper\">" : "<th>") << xml_escape(b.table.header[i]) << "</th>";
        s << "</tr>\n";
        for (const auto& row : b.table.rows) {
          s << "<tr>";
          for (std::size_t i = 0; i < row.size(); ++i)
            s << (b.table.paper_columns.count(i) ? "<td class=\"paper\">" : "<td>") << xml_escape(row[i]) << "</td>";
          s << "</tr>\n";
        }
        s << "</table>\n";
        break;
      }
    }
  }
  s << "</body>\n</html>\n";
  return s.str();
}

}  // namespace

ReportTexts make_report(const std::vector<std::string>& paths, const ReportOptions& options) {
  if (paths.empty()) throw SweepFileError("report: no sweep files given");
  std::vector<Group> groups;
  std::vector<FileInfo> infos;
  for (const auto& path : paths) {
    const SweepFile f = read_sweep_file(path);
    infos.push_back(file_info(f));
    const std::string hash = f.header["config_hash"].get<std::string>();
    auto it = std::find_if(groups.begin(), groups.end(), [&](const Group& g) { return g.hash == hash; });
    if (it == groups.end()) {
      Group g;
      g.hash = hash;
      g.version = f.header.contains("version") && f.header["version"].is_string() ? f.header["version"].get<std::string>() : "?";
      g.config = f.header.contains("config") ? f.header["config"] : nlohmann::json::object();
      groups.push_back(std::move(g));
      it = groups.end() - 1;
    }
    it->files.push_back(path);
    it->headers.push_back(f.header);
    std::size_t index = 0;
    for (const auto& e : f.episodes) {
      ++index;
      Episode ep = parse_episode(e, path + ": episode " + std::to_string(index));
      if (!it->keys.insert(ep.key).second) {
        ++it->duplicates;  // the same episode from an overlapping shard or a merged copy
        continue;
      }
      it->episodes.push_back(std::move(ep));
    }
  }
  const std::vector<std::string> swept = find_swept_keys(groups);

  Document doc;
  heading(doc, 1, options.title);
  std::size_t total = 0, duplicates = 0;
  for (const auto& g : groups) {
    total += g.episodes.size();
    duplicates += g.duplicates;
  }
  std::optional<double> wall, compute, first, last;
  for (const auto& i : infos) {
    if (i.wall_s) wall = wall.value_or(0.0) + *i.wall_s;
    if (i.compute_s) compute = compute.value_or(0.0) + *i.compute_s;
    if (i.first_start) first = std::min(first.value_or(*i.first_start), *i.first_start);
    if (i.last_end) last = std::max(last.value_or(*i.last_end), *i.last_end);
  }
  std::string summary = std::to_string(total) + " episodes (distinct keys) from " + std::to_string(paths.size()) +
                        " file(s) in " + std::to_string(groups.size()) + " configuration(s)";
  if (duplicates) summary += "; " + std::to_string(duplicates) + " repeated episode line(s) from overlapping files were counted once";
  summary += ". Sweep wall time: " + duration_text(wall) +
             ", summed over files and over each run's span from its start to its last episode (a resumed sweep has "
             "several runs); first start to last episode: " +
             duration_text(first && last ? std::optional<double>(*last - *first) : std::nullopt) +
             "; compute time (sum of per-episode wall times): " + duration_text(compute) + ".";
  paragraph(doc, summary);
  // Partial results (shards still running or failed) are reported too, saying what is missing.
  ReportTexts texts;
  for (const auto& g : groups) {
    const Completeness c = sweep_completeness(g.headers, g.keys);
    const std::string who = groups.size() > 1 ? g.label + ": " : "";
    paragraph(doc, who + completeness_text(c));
    texts.complete = texts.complete && c.complete();
    texts.completeness += (texts.completeness.empty() ? "" : "; ") + who + completeness_line(c);
  }
  paragraph(doc, "Definitions: success, collision and timeout are percentages of all episodes; avg time is the mean "
                 "traversal time (from 0.1 m of motion, as the BARN harness) of successful episodes; score is the mean "
                 "harness score over all episodes (success * OT / clip(AT, 2 OT, 8 OT), failures 0). Columns labelled \"" +
                     std::string(kPaper) + "\" are the paper's figures (Lu et al., Tables I, II, V), measured in Gazebo on "
                     "300 BARN worlds x 3 runs; ours come from the ddpnav simulator and are not the same experiment.");

  Table files;
  files.header = {"file", "configuration", "shard", "episodes", "runs", "wall time", "compute time", "note"};
  for (const auto& i : infos) {
    std::string note;
    if (i.partial) note = "last line incomplete (still running or killed), ignored";
    if (i.missing_worlds) note += std::string(note.empty() ? "" : "; ") + std::to_string(i.missing_worlds) + " absent world(s) left out";
    files.rows.push_back({i.path, i.hash, i.shard, std::to_string(i.episodes), std::to_string(i.sessions), duration_text(i.wall_s),
                          duration_text(i.compute_s), note.empty() ? std::string(kDash) : note});
  }
  heading(doc, 2, "Files");
  table(doc, std::move(files));

  for (const auto& g : groups) {
    const std::string suffix = groups.size() > 1 ? " — " + g.label : "";
    heading(doc, 2, "Table I: navigation performance per planner and speed" + suffix);
    if (groups.size() > 1) paragraph(doc, "Configuration " + g.hash + " (files: " + [&] {
      std::string s;
      for (const auto& f : g.files) s += (s.empty() ? "" : ", ") + f;
      return s;
    }() + ").");
    table(doc, table1(g));
    heading(doc, 2, "Table II: the " + std::to_string(options.hardest_worlds) + " hardest worlds" + suffix);
    table2(doc, g, options);
    compute_table(doc, g, suffix);
  }
  heading(doc, 2, "Table V: swept parameter");
  std::vector<Group*> group_ptrs;
  for (auto& g : groups) group_ptrs.push_back(&g);
  table5(doc, group_ptrs, swept);

  Document html_doc = doc;
  for (const auto& g : groups) {
    html_doc.push_back({Block::Kind::h2, "Plots" + (groups.size() > 1 ? " — " + g.label : std::string()), {}});
    plots(html_doc, g);
  }
  paragraph(doc, "Plots (success and score against speed, episode time histograms) are in the HTML report.");
  texts.markdown = render_markdown(doc);
  texts.html = render_html(html_doc, options.title);
  return texts;
}

ReportTexts write_report(const std::vector<std::string>& files, const std::string& markdown_path, const std::string& html_path,
                         std::ostream& markdown_out, const ReportOptions& options) {
  const ReportTexts texts = make_report(files, options);
  auto write = [](const std::string& path, const std::string& content) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) throw SweepFileError(path + ": cannot open for writing");
    out << content;
    out.flush();
    if (!out) throw SweepFileError(path + ": write failed");
  };
  if (markdown_path.empty()) markdown_out << texts.markdown;
  else write(markdown_path, texts.markdown);
  if (!html_path.empty()) write(html_path, texts.html);
  return texts;
}

int report_main(const std::vector<std::string>& files, const std::string& markdown_path, const std::string& html_path,
                std::ostream& out, std::ostream& err, bool require_complete) {
  try {
    const ReportTexts texts = write_report(files, markdown_path, html_path, out);
    if (texts.complete) return kExitOk;
    err << "report: " << texts.completeness << '\n';
    return require_complete ? kExitFailure : kExitOk;
  } catch (const SweepFileError& e) {
    err << "error: " << e.what() << '\n';
    return kExitBadInput;
  } catch (const std::exception& e) {
    err << "error: " << e.what() << '\n';
    return kExitFailure;
  }
}

}  // namespace ddpnav
