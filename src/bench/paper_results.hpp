// The paper's published numbers (Lu et al., "Decremental Dynamics Planning for Robot Navigation",
// Tables I, II and V, measured in Gazebo), shown beside ours in reports as "paper (Gazebo)".
#pragma once

#include <optional>
#include <string>

namespace ddpnav {

/// One cell group of the paper's tables. Percentages in %, time in s; absent values are nullopt
/// (Table II prints "/" for Log-MPPI, which failed every hard world).
struct PaperFigures {
  std::optional<double> success_pct;
  std::optional<double> avg_time_s;
  std::optional<double> score;
  std::optional<double> collision_pct;
  std::optional<double> timeout_pct;
};

/// The paper's label for a planner name ("mppi-ddp" -> "MPPI-DDP", "ddp" -> "DDP system"); the
/// name itself when the paper does not have it.
std::string paper_planner_label(const std::string& planner);

/// Table I: 300 BARN worlds x 3 runs, max speed 1.0 / 1.5 / 2.0 m/s.
std::optional<PaperFigures> paper_table1(const std::string& planner, double max_speed);
/// Table II: the 25 hardest BARN worlds at 1.5 m/s (success, time, score).
std::optional<PaperFigures> paper_table2(const std::string& planner);
/// Table V: the DDP system at 1.5 m/s with the integration-interval exponent p in {1.2, 1.4, 1.7, 2.0}.
std::optional<PaperFigures> paper_table5(double exponent);

}  // namespace ddpnav
