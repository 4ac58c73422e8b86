// The fixed scene the planner benchmarks time plan() on: BARN world 0, a simulated 720-beam scan at
// poses along its reference path inside the obstacle field, and the distance field and costmap
// built from each scan (outside the timing).
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "model/robot_spec.hpp"
#include "msgs/messages.hpp"
#include "perception/costmap.hpp"
#include "perception/distance_field.hpp"
#include "perception/scan_processing.hpp"
#include "planning/planner.hpp"
#include "sim/cylinder_index.hpp"
#include "sim/lidar.hpp"
#include "sim/world.hpp"

namespace ddpnav::benchmarks {

// The shipped configuration (config/): the structs carry no defaults.
inline RobotSpec shipped_robot() { return RobotSpec::from_config(ConfigStore().get("robot")); }
inline LidarConfig shipped_lidar() { return LidarConfig::from_config(ConfigStore().get("lidar")); }
inline ConfigNode shipped_navigation(const std::string& section) { return ConfigStore().get("navigation").child(section); }

/// Perception products at poses along world 0's reference path inside the obstacle field.
struct Scene {
  struct Cycle {
    Odometry odometry;
    std::vector<Vec2> points;
    std::unique_ptr<DistanceField> field =
        std::make_unique<DistanceField>(DistanceFieldConfig::from_config(shipped_navigation("distance_field")));
    std::unique_ptr<RollingCostmap> costmap =
        std::make_unique<RollingCostmap>(CostmapConfig::from_config(shipped_navigation("costmap")));
    Vec2 local_goal;
  };
  std::vector<Cycle> cycles;
  std::vector<Vec2> path;

  explicit Scene(double speed) {
    const World world = load_world("barn:0", DDPNAV_BARN_DIR);
    const CylinderIndex index(world.cylinders);
    const Lidar lidar{shipped_lidar()};
    LaserScan scan;
    lidar.prepare(scan);
    path.push_back(world.start.position());
    for (const Vec2& p : world.reference_path) path.push_back(p + Vec2{0.15, 0.10});  // harness -> lattice frame
    path.push_back(world.goal);
    for (std::size_t i = 1; i + 3 < path.size(); ++i) {
      if (path[i].y < 5.5 || path[i].y > 9.5 || i % 3 != 0) continue;
      Cycle c;
      const Vec2 d = path[i + 3] - path[i];
      c.odometry.pose = {path[i].x, path[i].y, std::atan2(d.y, d.x)};
      c.odometry.linear_velocity = speed;
      lidar.scan(index, c.odometry.pose, 0.0, nullptr, scan);
      scan_to_points(scan, c.odometry.pose, 6.0, c.points);
      c.field->build(c.points, c.odometry.pose.position());
      c.costmap->update(c.points, c.odometry.pose.position());
      c.local_goal = path[std::min(path.size() - 1, i + static_cast<std::size_t>((2.0 * speed + 1.0) / 0.15))];
      cycles.push_back(std::move(c));
    }
  }
  PlanningRequest request(std::size_t i) const {
    const Cycle& c = cycles[i % cycles.size()];
    PlanningRequest r;
    r.odometry = &c.odometry;
    r.distance_field = c.field.get();
    r.costmap = c.costmap.get();
    r.obstacle_points = &c.points;
    r.local_goal = c.local_goal;
    r.global_goal = path.back();
    r.global_path = &path;
    return r;
  }
};

}  // namespace ddpnav::benchmarks
