// The contract of a loaded world, shared by the world-file targets: what every loader promises
// the simulator (finite values within kMaxWorldCoordinate, a consistent reference path) and the
// cylinder index built from it.
#pragma once

#include <cmath>

#include "fuzz_support.hpp"
#include "sim/cylinder_index.hpp"
#include "sim/world.hpp"

namespace ddpnav::fuzz {

inline void check_world_contract(const World& w) {
  const auto finite_in_extent = [](double v) { return std::isfinite(v) && std::abs(v) <= kMaxWorldCoordinate; };
  require(!w.cylinders.empty(), "a world without cylinders was accepted");
  require(w.cylinder_kinds.empty() || w.cylinder_kinds.size() == w.cylinders.size(), "cylinder kinds do not match");
  for (const Circle& c : w.cylinders)
    require(finite_in_extent(c.center.x) && finite_in_extent(c.center.y) && c.radius > 0.0 &&
                c.radius <= kMaxWorldCoordinate,
            "a cylinder outside the documented extent was accepted");
  require(finite_in_extent(w.start.x) && finite_in_extent(w.start.y) && std::isfinite(w.start.yaw) &&
              finite_in_extent(w.goal.x) && finite_in_extent(w.goal.y),
          "a start or goal outside the extent was accepted");
  for (const Vec2& p : w.reference_path) require(std::isfinite(p.x) && std::isfinite(p.y), "a non-finite path point");
  require(std::isfinite(w.path_length) && w.path_length >= 0.0, "a non-finite path length");
  require(std::isfinite(w.optimal_time) && w.optimal_time >= 0.0, "a non-finite optimal time");
  // The simulator's lidar and collision queries start here; a world the loader accepts must index.
  const CylinderIndex index(w.cylinders);
  (void)index;
}

}  // namespace ddpnav::fuzz
