// Small inline-SVG charts for the HTML report (no scripts, no external files): line charts of a
// metric against speed per planner, and per-planner histograms of episode times.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace ddpnav {

/// &, <, >, " and ' as XML entities.
std::string xml_escape(const std::string& text);

struct PlotSeries {
  std::string name;
  std::string color;                          // CSS colour, e.g. "#1f77b4"
  std::vector<std::pair<double, double>> points;  // (x, y), drawn in x order
  bool dashed = false;                        // e.g. the paper's figures beside ours
  bool in_legend = true;
};

struct LineChart {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;
  std::vector<double> x_ticks;  // the speeds; the x range covers them with a margin
  double y_min = 0.0, y_max = 1.0;
  int y_tick_count = 5;
  std::string legend_note;      // one extra legend line, e.g. "dashed: paper (Gazebo)"
};
/// One <svg> element.
std::string svg_line_chart(const LineChart& chart);

struct HistogramPanel {
  std::string name;
  std::string color;
  std::vector<double> values;
};
/// Small multiples, one panel per entry, all on the same bins over [0, x_max] (x_max rounded up to
/// whole tick steps).
std::string svg_histograms(const std::string& title, const std::string& x_label, const std::vector<HistogramPanel>& panels,
                           int bins, double x_max);

}  // namespace ddpnav
