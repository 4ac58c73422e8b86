// Internal to the report (src/bench/report*.cpp): the episodes and files read from sweep files,
// grouped by configuration, and the document model that the tables fill and the Markdown and HTML
// renderers print. Loading and grouping: report_load.cpp; tables and plots: report_tables.cpp;
// renderers: report_render.cpp; make_report and the command: report.cpp.
#pragma once

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstddef>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "bench/report.hpp"

namespace ddpnav::report_detail {

inline constexpr const char* kPaper = "paper (Gazebo)";
inline constexpr const char* kDash = "—";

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
  // The same from CPU clocks (timing.cpu_s: the worker thread's; plan_cpu_ms_median: the
  // controller's), which time sharing with other processes inflates far less.
  std::optional<double> cpu_s, plan_cpu_ms_median;
};

inline constexpr double kMaxReportSpeed = 1000.0;  // m/s; keeps speed_key's llround in range
inline long long speed_key(double v) { return std::llround(v * 100.0); }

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
  std::optional<double> cpu_s;   // sum of the episodes' timing.cpu_s (worker-thread CPU seconds)
  std::size_t cpu_episodes = 0;  // episodes that carry it (older files have none)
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

inline void heading(Document& d, int level, const std::string& t) {
  d.push_back({level == 1 ? Block::Kind::h1 : level == 2 ? Block::Kind::h2 : Block::Kind::h3, t, {}});
}
inline void paragraph(Document& d, const std::string& t) { d.push_back({Block::Kind::paragraph, t, {}}); }
inline void table(Document& d, Table t) { d.push_back({Block::Kind::table, "", std::move(t)}); }
inline void svg(Document& d, std::string s) { d.push_back({Block::Kind::svg, std::move(s), {}}); }

// ---- loading and grouping (report_load.cpp) ----
struct ReportInputs {
  std::vector<Group> groups;  // one per configuration, in order of first appearance
  std::vector<FileInfo> infos;  // one per file
};
/// Reads the files and unites episodes by key within each configuration. Throws SweepFileError.
ReportInputs load_report_inputs(const std::vector<std::string>& paths);
/// The configuration leaves that differ between groups (Table V's swept parameters); fills each
/// group's `swept` values and `label`.
std::vector<std::string> find_swept_keys(std::vector<Group>& groups);

// ---- cell text and planner presentation (report_tables.cpp) ----
std::string fixed(double v, int decimals);
std::string fixed(const std::optional<double>& v, int decimals);
std::string speed_text(double v);
std::string duration_text(const std::optional<double>& s);
std::string json_value_text(const nlohmann::json& j);
std::vector<std::string> ordered_planners(const std::vector<Episode>& episodes);
std::string planner_color(const std::string& p);
std::string planner_cell(const std::string& p);

// ---- tables and plots (report_tables.cpp) ----
Table table1(const Group& g);
void compute_table(Document& d, const Group& g, const std::string& suffix);
void table2(Document& d, const Group& g, const ReportOptions& options);
void table5(Document& d, std::vector<Group*> groups, const std::vector<std::string>& swept);
void plots(Document& d, const Group& g);

// ---- renderers (report_render.cpp) ----
std::string render_markdown(const Document& doc);
std::string render_html(const Document& doc, const std::string& title);

}  // namespace ddpnav::report_detail
