#include "bench/paper_results.hpp"

#include <array>
#include <cmath>
#include <map>

#include "planning/planner_catalog.hpp"

namespace ddpnav {
namespace {

// Transcribed from the paper's LaTeX source (tables tab:DDP, tab:hard, tab:ab); also SPEC.md section 5.
struct Table1Row {
  const char* planner;
  std::array<double, 3> success, time, score, collision, timeout;  // at 1.0, 1.5, 2.0 m/s
};
constexpr Table1Row kTable1[] = {
    {"dwa", {90.75, 81.83, 62.73}, {10.00, 7.14, 5.89}, {0.454, 0.409, 0.313}, {9.25, 18.17, 37.27}, {0.00, 0.00, 0.00}},
    {"dwa-ddp", {92.42, 83.61, 68.56}, {10.13, 7.57, 6.66}, {0.462, 0.418, 0.343}, {7.58, 16.39, 31.44}, {0.00, 0.00, 0.00}},
    {"mppi", {86.06, 82.72, 71.01}, {10.98, 7.64, 6.10}, {0.430, 0.414, 0.355}, {13.82, 17.28, 28.99}, {0.12, 0.00, 0.00}},
    {"mppi-ddp", {89.13, 86.18, 79.26}, {11.33, 8.37, 7.12}, {0.446, 0.431, 0.396}, {10.76, 13.71, 20.74}, {0.11, 0.11, 0.00}},
    {"log-mppi", {40.58, 27.65, 20.85}, {13.80, 8.84, 6.93}, {0.203, 0.138, 0.104}, {52.40, 71.68, 72.58}, {7.02, 0.67, 6.57}},
    {"log-mppi-ddp", {50.61, 44.59, 40.47}, {12.72, 8.39, 6.49}, {0.253, 0.223, 0.202}, {43.37, 54.52, 54.29}, {6.02, 0.89, 5.24}},
    {"ddp", {93.98, 94.75, 86.06}, {12.97, 10.81, 10.75}, {0.463, 0.478, 0.429}, {2.01, 2.90, 1.67}, {4.01, 2.35, 12.27}},
};

int speed_column(double v) {
  for (int i = 0; i < 3; ++i)
    if (std::abs(v - (1.0 + 0.5 * i)) < 1e-6) return i;
  return -1;
}

}  // namespace

std::string paper_planner_label(const std::string& planner) {
  const PlannerInfo* info = find_planner_info(planner);
  return info ? std::string(info->label) : planner;
}

std::optional<PaperFigures> paper_table1(const std::string& planner, double max_speed) {
  const int c = speed_column(max_speed);
  if (c < 0) return std::nullopt;
  for (const auto& row : kTable1) {
    if (planner != row.planner) continue;
    const auto i = static_cast<std::size_t>(c);
    return PaperFigures{row.success[i], row.time[i], row.score[i], row.collision[i], row.timeout[i]};
  }
  return std::nullopt;
}

std::optional<PaperFigures> paper_table2(const std::string& planner) {
  static const std::map<std::string, PaperFigures> table = {
      {"dwa", {36.67, 7.60, 0.183, std::nullopt, std::nullopt}},
      {"dwa-ddp", {38.33, 8.75, 0.192, std::nullopt, std::nullopt}},
      {"mppi", {26.67, 8.96, 0.133, std::nullopt, std::nullopt}},
      {"mppi-ddp", {40.00, 10.70, 0.200, std::nullopt, std::nullopt}},
      // "/" in the paper: it failed in all 25 worlds, so no time; success and score are 0.
      {"log-mppi", {0.0, std::nullopt, 0.0, std::nullopt, std::nullopt}},
      {"log-mppi-ddp", {3.33, 8.78, 0.020, std::nullopt, std::nullopt}},
      {"ddp", {45.67, 11.21, 0.301, std::nullopt, std::nullopt}},
  };
  auto it = table.find(planner);
  if (it == table.end()) return std::nullopt;
  return it->second;
}

std::optional<PaperFigures> paper_table5(double exponent) {
  struct Row {
    double p, success, time, score;
  };
  constexpr Row rows[] = {{1.2, 98.30, 7.52, 0.481}, {1.4, 98.32, 7.37, 0.484}, {1.7, 97.31, 9.24, 0.478}, {2.0, 98.65, 8.11, 0.481}};
  for (const auto& r : rows)
    if (std::abs(exponent - r.p) < 1e-9) return PaperFigures{r.success, r.time, r.score, std::nullopt, std::nullopt};
  return std::nullopt;
}

}  // namespace ddpnav
