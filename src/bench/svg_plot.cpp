#include "bench/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace ddpnav {
namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

// Tick labels without trailing zeros: 0.5, 1, 1.5, 20.
std::string tick_label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  std::string s = buf;
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

std::string text(double x, double y, const std::string& content, const char* anchor = "middle", int size = 12,
                 const std::string& extra = "") {
  std::ostringstream s;
  s << "<text x=\"" << num(x) << "\" y=\"" << num(y) << "\" text-anchor=\"" << anchor << "\" font-size=\"" << size << "\""
    << extra << ">" << xml_escape(content) << "</text>";
  return s.str();
}

std::string svg_open(int width, int height, const std::string& title) {
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height << "\" viewBox=\"0 0 "
    << width << " " << height << "\" font-family=\"sans-serif\" role=\"img\" aria-label=\"" << xml_escape(title) << "\">"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>";
  return s.str();
}

}  // namespace

std::string xml_escape(const std::string& in) {
  std::string out;
  out.reserve(in.size());
  for (char c : in) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string svg_line_chart(const LineChart& chart) {
  const int width = 680, height = 360;
  const double left = 64, right = 190, top = 36, bottom = 52;
  const double pw = width - left - right, ph = height - top - bottom;

  double x_lo = 0.0, x_hi = 1.0;
  if (!chart.x_ticks.empty()) {
    x_lo = *std::min_element(chart.x_ticks.begin(), chart.x_ticks.end());
    x_hi = *std::max_element(chart.x_ticks.begin(), chart.x_ticks.end());
  }
  const double pad = x_hi > x_lo ? 0.1 * (x_hi - x_lo) : 0.5;
  x_lo -= pad;
  x_hi += pad;
  const double y_lo = chart.y_min, y_hi = chart.y_max > chart.y_min ? chart.y_max : chart.y_min + 1.0;
  auto X = [&](double x) { return left + (x - x_lo) / (x_hi - x_lo) * pw; };
  auto Y = [&](double y) { return top + ph - (std::clamp(y, y_lo, y_hi) - y_lo) / (y_hi - y_lo) * ph; };

  std::ostringstream s;
  s << svg_open(width, height, chart.title);
  s << text(left + pw / 2, 20, chart.title, "middle", 14, " font-weight=\"bold\"");
  // Grid and y ticks.
  for (int i = 0; i <= chart.y_tick_count; ++i) {
    const double v = y_lo + (y_hi - y_lo) * i / chart.y_tick_count;
    s << "<line x1=\"" << num(left) << "\" y1=\"" << num(Y(v)) << "\" x2=\"" << num(left + pw) << "\" y2=\"" << num(Y(v))
      << "\" stroke=\"#e0e0e0\"/>";
    s << text(left - 6, Y(v) + 4, tick_label(v), "end", 11);
  }
  for (double x : chart.x_ticks) {
    s << "<line x1=\"" << num(X(x)) << "\" y1=\"" << num(top + ph) << "\" x2=\"" << num(X(x)) << "\" y2=\"" << num(top + ph + 5)
      << "\" stroke=\"#333\"/>";
    s << text(X(x), top + ph + 18, tick_label(x), "middle", 11);
  }
  s << "<rect x=\"" << num(left) << "\" y=\"" << num(top) << "\" width=\"" << num(pw) << "\" height=\"" << num(ph)
    << "\" fill=\"none\" stroke=\"#333\"/>";
  s << text(left + pw / 2, height - 10, chart.x_label, "middle", 12);
  s << text(16, top + ph / 2, chart.y_label, "middle", 12, " transform=\"rotate(-90 16 " + num(top + ph / 2) + ")\"");

  int legend_row = 0;
  for (const auto& series : chart.series) {
    auto pts = series.points;
    std::sort(pts.begin(), pts.end());
    const std::string dash = series.dashed ? " stroke-dasharray=\"5,4\"" : "";
    if (pts.size() > 1) {
      s << "<polyline fill=\"none\" stroke=\"" << series.color << "\" stroke-width=\"2\"" << dash << " points=\"";
      for (const auto& [x, y] : pts) s << num(X(x)) << "," << num(Y(y)) << " ";
      s << "\"/>";
    }
    for (const auto& [x, y] : pts) {
      s << "<circle cx=\"" << num(X(x)) << "\" cy=\"" << num(Y(y)) << "\" r=\"" << (series.dashed ? 2.5 : 3.5) << "\" fill=\""
        << (series.dashed ? "white" : series.color) << "\" stroke=\"" << series.color << "\"><title>"
        << xml_escape(series.name) << ": " << tick_label(x) << ", " << tick_label(y) << "</title></circle>";
    }
    if (series.in_legend) {
      const double ly = top + 8 + 18 * legend_row++;
      const double lx = left + pw + 14;
      s << "<line x1=\"" << num(lx) << "\" y1=\"" << num(ly) << "\" x2=\"" << num(lx + 22) << "\" y2=\"" << num(ly)
        << "\" stroke=\"" << series.color << "\" stroke-width=\"2\"" << dash << "/>";
      s << text(lx + 28, ly + 4, series.name, "start", 11);
    }
  }
  if (!chart.legend_note.empty()) s << text(left + pw + 14, top + 8 + 18 * legend_row + 6, chart.legend_note, "start", 10, " fill=\"#555\"");
  s << "</svg>";
  return s.str();
}

std::string svg_histograms(const std::string& title, const std::string& x_label, const std::vector<HistogramPanel>& panels,
                           int bins, double x_max) {
  bins = std::max(bins, 1);
  if (!(x_max > 0.0)) x_max = 1.0;
  // Round the axis up to a whole number of 1/2/2.5/5 x 10^k steps, so the ticks read well.
  const double raw_step = x_max / 4.0;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw_step)));
  double step = 10.0 * magnitude;
  for (double m : {1.0, 2.0, 2.5, 5.0})
    if (m * magnitude >= raw_step - 1e-12) {
      step = m * magnitude;
      break;
    }
  const int ticks = std::max(1, static_cast<int>(std::ceil(x_max / step - 1e-9)));
  x_max = ticks * step;
  const int cols = static_cast<int>(std::min<std::size_t>(4, std::max<std::size_t>(panels.size(), 1)));
  const int rows = static_cast<int>((panels.size() + static_cast<std::size_t>(cols) - 1) / static_cast<std::size_t>(cols));
  const int cw = 240, chh = 160, head = 34;
  const int width = cols * cw, height = head + std::max(rows, 1) * chh;
  const double ml = 36, mr = 12, mt = 24, mb = 34;

  std::ostringstream s;
  s << svg_open(width, height, title);
  s << text(width / 2.0, 20, title, "middle", 14, " font-weight=\"bold\"");
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const auto& panel = panels[p];
    const double ox = static_cast<double>(static_cast<int>(p) % cols) * cw;
    const double oy = head + static_cast<double>(static_cast<int>(p) / cols) * chh;
    const double pw = cw - ml - mr, ph = chh - mt - mb;
    std::vector<int> count(static_cast<std::size_t>(bins), 0);
    for (double v : panel.values) {
      if (!std::isfinite(v)) continue;
      int b = static_cast<int>(std::floor(v / x_max * bins));
      b = std::clamp(b, 0, bins - 1);
      ++count[static_cast<std::size_t>(b)];
    }
    const int peak = std::max(1, *std::max_element(count.begin(), count.end()));
    s << text(ox + ml + pw / 2, oy + 16, panel.name + " (n = " + std::to_string(panel.values.size()) + ")", "middle", 12);
    for (int b = 0; b < bins; ++b) {
      const int c = count[static_cast<std::size_t>(b)];
      if (c == 0) continue;
      const double bw = pw / bins;
      const double h = ph * c / peak;
      s << "<rect x=\"" << num(ox + ml + b * bw + 0.5) << "\" y=\"" << num(oy + mt + ph - h) << "\" width=\"" << num(std::max(bw - 1.0, 0.5))
        << "\" height=\"" << num(h) << "\" fill=\"" << panel.color << "\"><title>" << tick_label(x_max * b / bins) << "-"
        << tick_label(x_max * (b + 1) / bins) << " s: " << c << "</title></rect>";
    }
    s << "<rect x=\"" << num(ox + ml) << "\" y=\"" << num(oy + mt) << "\" width=\"" << num(pw) << "\" height=\"" << num(ph)
      << "\" fill=\"none\" stroke=\"#333\"/>";
    s << text(ox + ml - 4, oy + mt + 4, std::to_string(peak), "end", 10);
    s << text(ox + ml - 4, oy + mt + ph, "0", "end", 10);
    for (int t = 0; t <= ticks; ++t) s << text(ox + ml + pw * t / ticks, oy + mt + ph + 13, tick_label(step * t), "middle", 10);
    s << text(ox + ml + pw / 2, oy + mt + ph + 27, x_label, "middle", 10);
  }
  s << "</svg>";
  return s.str();
}

}  // namespace ddpnav
