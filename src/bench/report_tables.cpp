// The report's content: cell text, the planners' order, labels and colours (from the planner
// catalog), Tables I, II and V, the compute-cost table and the HTML page's plots.
#include <algorithm>
#include <cstdio>

#include "bench/config_hash.hpp"
#include "bench/paper_results.hpp"
#include "bench/progress.hpp"
#include "bench/report_model.hpp"
#include "bench/svg_plot.hpp"
#include "planning/planner_catalog.hpp"

namespace ddpnav::report_detail {
namespace {

int planner_rank(const std::string& p) {
  const PlannerInfo* info = find_planner_info(p);
  return static_cast<int>(info ? info - kPlannerCatalog.data() : static_cast<std::ptrdiff_t>(kPlannerCatalog.size()));
}

// The paper's Table V varies the DDP system's integration-interval exponent p (ddp.yaml).
bool is_ddp_exponent_key(const std::string& key) {
  if (key.rfind("ddp.", 0) != 0) return false;
  const auto dot = key.rfind('.');
  const std::string last = dot == std::string::npos ? key : key.substr(dot + 1);
  return last.find("exponent") != std::string::npos || last == "p";
}

}  // namespace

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
    double wall = 0.0, cycles = 0.0, cpu = 0.0;
    std::size_t cpu_n = 0;
    std::vector<double> plan_ms, plan_cpu_ms;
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
    if (e.plan_cpu_ms_median) c.plan_cpu_ms.push_back(*e.plan_cpu_ms_median);
    if (e.cpu_s) {
      c.cpu += *e.cpu_s;
      ++c.cpu_n;
    }
    total += *e.wall_s;
  }
  if (cost.empty() || total <= 0.0) return;
  heading(d, 2, "Compute cost per planner" + suffix);
  paragraph(d, "Compute per episode is its wall time on one worker thread (simulation, perception, navigation and "
               "planning); per cycle, that over its control cycles. Controller is the robot side of a cycle (the "
               "navigator's compute_command: scan processing, distance field, occupancy grid, A* when due, and the "
               "planner): the median over episodes of each episode's median (plan_ms_median), and its share is of "
               "the mean cycle; the rest of a cycle is the simulation (plant, lidar, collision).");
  const bool cpu = std::any_of(cost.begin(), cost.end(), [](const auto& kv) { return kv.second.cpu_n > 0; });
  if (cpu)
    paragraph(d, "CPU s / episode is the worker thread's CPU time (core-seconds) and controller CPU ms the median over "
                 "episodes of each episode's median controller CPU time per cycle (plan_cpu_ms_median): unlike wall "
                 "time they do not count the waits while other processes hold the cores.");
  auto median = [](std::vector<double>& v) {
    auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
  };
  Table t;
  t.header = {"planner", "episodes", "compute s / episode", "share of compute %", "cycles / episode", "ms / cycle",
              "controller ms", "controller share %"};
  if (cpu) t.header.insert(t.header.end(), {"CPU s / episode", "controller CPU ms"});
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
    if (cpu) {
      t.rows.back().push_back(c.cpu_n ? fixed(c.cpu / static_cast<double>(c.cpu_n), 3) : std::string(kDash));
      t.rows.back().push_back(c.plan_cpu_ms.empty() ? std::string(kDash) : fixed(median(c.plan_cpu_ms), 2));
    }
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

}  // namespace ddpnav::report_detail
