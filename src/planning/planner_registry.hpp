// The planner registry: builds any of the shipped planners by name from the configuration store
// (the command line, the benchmark harness and the ROS node all pick planners this way).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "planning/planner.hpp"

namespace ddpnav {

/// Names accepted by make_planner, in a stable order.
const std::vector<std::string>& planner_names();
/// Builds a planner by name from the configuration store (one YAML per planner family).
/// Throws ConfigError for a bad configuration and std::invalid_argument for an unknown name.
std::unique_ptr<Planner> make_planner(const std::string& name, const ConfigStore& config, const PlannerOptions& options);

/// Builds one planner; `name` is the registry name it was asked for.
using PlannerFactory =
    std::function<std::unique_ptr<Planner>(const std::string& name, const ConfigStore& config, const PlannerOptions& options)>;
/// Installs the factory for a name of planner_names() (tests, experiments). Throws
/// std::invalid_argument for a name not in the list.
void register_planner(const std::string& name, PlannerFactory factory);

/// Throws ConfigError naming the first key of `yaml` that the planner did not read (with the nearest
/// key that it did), except those under the other variant's `schedule.<baseline|ddp>` section.
void reject_unused_planner_keys(const ConfigNode& yaml, const std::string& variant);

}  // namespace ddpnav
