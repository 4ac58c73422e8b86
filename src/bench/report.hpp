// Reports from sweep files: the paper's Tables I, II and V with its Gazebo figures beside ours, as
// Markdown and as one self-contained HTML page with inline SVG plots.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace ddpnav {

struct ReportOptions {
  std::size_t hardest_worlds = 25;                              // Table II size
  double hard_speed = 1.5;                                      // Table II speed (m/s)
  std::vector<std::string> baselines = {"dwa", "mppi", "log-mppi"};  // define "hardest"
  std::string title = "ddpnav benchmark report";
};

struct ReportTexts {
  std::string markdown;
  std::string html;
  bool complete = true;      // every planned episode of every configuration is present (and that is known)
  std::string completeness;  // one line per configuration: completeness_line
};

/// Reads the files (shards of one sweep are united by episode key; files of different
/// configurations become Table V's rows) and renders both forms. Throws SweepFileError naming the
/// file and line for unreadable input or episode lines that lack planner, max_speed or status.
ReportTexts make_report(const std::vector<std::string>& files, const ReportOptions& options = {});

/// make_report, then writes the Markdown to `markdown_path` (or to `markdown_out` when empty) and
/// the HTML to `html_path` (skipped when empty). Returns what it wrote.
ReportTexts write_report(const std::vector<std::string>& files, const std::string& markdown_path, const std::string& html_path,
                  std::ostream& markdown_out, const ReportOptions& options = {});

/// The whole `ddpnav report` after parsing: exit status 0, or 2 with a message on `err`. Partial
/// results are reported (what is missing goes on `err` as one line too); with `require_complete`
/// they give exit status 1 after the report is written.
int report_main(const std::vector<std::string>& files, const std::string& markdown_path, const std::string& html_path,
                std::ostream& out, std::ostream& err, bool require_complete = false);

}  // namespace ddpnav
