// The planner registry: a factory for each line of the planner catalog (planner_catalog.hpp). The
// baselines and their DDP variants are the same class with a different schedule section; "ddp"
// (the standalone DDP system) is a line of the same table; register_planner() can replace any
// factory (tests, experiments).
#include <mutex>
#include <string>
#include <stdexcept>

#include "planning/ddp_system_planner.hpp"
#include "planning/dwa_planner.hpp"
#include "planning/mppi_planner.hpp"
#include "planning/planner_catalog.hpp"
#include "planning/planner_registry.hpp"

namespace ddpnav {
namespace {

template <class Make>
PlannerFactory family(std::string stem, std::string variant, Make make) {
  return [stem, variant, make](const std::string& name, const ConfigStore& config, const PlannerOptions& options) {
    const ConfigNode yaml = config.get(stem);
    std::unique_ptr<Planner> planner = make(name, yaml, variant.c_str(), options);
    reject_unused_planner_keys(yaml, variant);
    return planner;
  };
}

auto dwa = [](const std::string& name, const ConfigNode& yaml, const char* variant, const PlannerOptions& options) {
  return std::unique_ptr<Planner>(std::make_unique<DwaPlanner>(name, yaml, variant, options));
};
auto mppi = [](const std::string& name, const ConfigNode& yaml, const char* variant, const PlannerOptions& options) {
  return std::unique_ptr<Planner>(std::make_unique<MppiPlanner>(name, yaml, variant, options, false));
};
auto log_mppi = [](const std::string& name, const ConfigNode& yaml, const char* variant, const PlannerOptions& options) {
  return std::unique_ptr<Planner>(std::make_unique<MppiPlanner>(name, yaml, variant, options, true));
};

struct Entry {
  std::string name;
  PlannerFactory factory;  // empty: listed but not built into this binary yet
};

// A catalog line's factory, by its YAML file: the baselines and their DDP variants share a class.
PlannerFactory shipped_factory(const PlannerInfo& info) {
  const std::string stem(info.config), variant(info.variant);
  if (stem == "dwa") return family(stem, variant, dwa);
  if (stem == "mppi") return family(stem, variant, mppi);
  if (stem == "log_mppi") return family(stem, variant, log_mppi);
  if (stem == "ddp")  // the standalone DDP navigation system (ddp.yaml)
    return [](const std::string&, const ConfigStore& config, const PlannerOptions& options) {
      return make_ddp_system_planner(config, options);
    };
  throw std::logic_error("planner catalog: no factory for the config file '" + stem + "'");
}

std::vector<Entry>& table() {
  static std::vector<Entry> entries = [] {
    std::vector<Entry> e;
    for (const auto& info : kPlannerCatalog) e.push_back({std::string(info.name), shipped_factory(info)});
    return e;
  }();
  return entries;
}

std::mutex& table_mutex() {
  static std::mutex m;
  return m;
}

std::string joined_names() {
  std::string list;
  for (const auto& e : table()) list += (list.empty() ? "" : ", ") + e.name;
  return list;
}

}  // namespace

const std::vector<std::string>& planner_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& e : table()) n.push_back(e.name);
    return n;
  }();
  return names;
}

void register_planner(const std::string& name, PlannerFactory factory) {
  std::lock_guard<std::mutex> lock(table_mutex());
  for (auto& e : table()) {
    if (e.name == name) {
      e.factory = std::move(factory);
      return;
    }
  }
  throw std::invalid_argument("register_planner: '" + name + "' is not a planner name (one of " + joined_names() + ")");
}

std::unique_ptr<Planner> make_planner(const std::string& name, const ConfigStore& config, const PlannerOptions& options) {
  PlannerFactory factory;
  {
    std::lock_guard<std::mutex> lock(table_mutex());
    bool found = false;
    for (const auto& e : table()) {
      if (e.name == name) {
        factory = e.factory;
        found = true;
      }
    }
    if (!found) throw std::invalid_argument("unknown planner '" + name + "' (one of " + joined_names() + ")");
  }
  if (!factory) throw std::invalid_argument("planner '" + name + "' is listed but not built yet (no factory registered)");
  return factory(name, config, options);
}

void reject_unused_planner_keys(const ConfigNode& yaml, const std::string& variant) {
  // Each planner reads only its own schedule; the other variant's section is that planner's. Any
  // other unread key (a typo, a misplaced section) is an error naming the nearest key that was read.
  std::vector<std::string> others;
  for (const char* v : {"baseline", "ddp"})
    if (variant != v) others.push_back(std::string("schedule.") + v + ".");
  yaml.reject_unused_keys(others);
}

}  // namespace ddpnav
