// The shipped planners, one line each: the name the registry, the command line and sweep files use,
// the YAML file and schedule section it is built from, the paper's display name, and the colour
// reports draw it in. The registry, the sweep's planner check, the report's order, labels and
// colours, and the command line's help all read this table (issue 14: each fact in one place).
#pragma once

#include <array>
#include <string>
#include <string_view>

namespace ddpnav {

struct PlannerInfo {
  std::string_view name;     // "mppi-ddp"
  std::string_view config;   // its YAML file's stem in config/ ("mppi")
  std::string_view variant;  // its schedule section ("baseline" | "ddp"); empty for the DDP system
  std::string_view label;    // the paper's name ("MPPI-DDP")
  std::string_view colour;   // plot colour (#rrggbb): a baseline light, its DDP variant dark
};

/// In the paper's table order (Tables I and II), which reports follow.
inline constexpr std::array<PlannerInfo, 7> kPlannerCatalog{{
    {"dwa", "dwa", "baseline", "DWA", "#6baed6"},
    {"dwa-ddp", "dwa", "ddp", "DWA-DDP", "#08519c"},
    {"mppi", "mppi", "baseline", "MPPI", "#fc9272"},
    {"mppi-ddp", "mppi", "ddp", "MPPI-DDP", "#cb181d"},
    {"log-mppi", "log_mppi", "baseline", "Log-MPPI", "#74c476"},
    {"log-mppi-ddp", "log_mppi", "ddp", "Log-MPPI-DDP", "#006d2c"},
    {"ddp", "ddp", "", "DDP system", "#6a3d9a"},  // the standalone DDP navigation system
}};

/// The catalog line of a planner name; nullptr for a name not shipped.
constexpr const PlannerInfo* find_planner_info(std::string_view name) {
  for (const auto& p : kPlannerCatalog)
    if (p.name == name) return &p;
  return nullptr;
}

/// "dwa, dwa-ddp, ..., ddp": the names for help texts and error messages.
inline std::string planner_list_text() {
  std::string text;
  for (const auto& p : kPlannerCatalog) text.append(text.empty() ? "" : ", ").append(p.name);
  return text;
}

}  // namespace ddpnav
