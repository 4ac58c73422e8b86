// Sensor-level fixtures for navigation tests: cylinder worlds (BARN text files parsed here, since
// navigation tests never include the simulator) and a 720-beam scan made by ray-circle intersection.
#pragma once

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "geometry/geometry.hpp"
#include "msgs/messages.hpp"
#include "../barn_data.hpp"

namespace ddpnav::testing {

inline std::vector<Circle> load_barn_cylinders(int index) {
  std::ifstream in(test::barn_data_dir() + "/worlds/world_" + std::to_string(index) + ".txt");
  std::vector<Circle> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    Circle c;
    s >> c.center.x >> c.center.y >> c.radius;
    if (s) out.push_back(c);
  }
  return out;
}

/// The dataset's reference path of a BARN world (x_geom, y_geom columns).
inline std::vector<Vec2> load_barn_path(int index) {
  std::ifstream in(test::barn_data_dir() + "/paths/path_" + std::to_string(index) + ".txt");
  std::vector<Vec2> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    double row, col, xh, yh, xg, yg;
    s >> row >> col >> xh >> yh >> xg >> yg;
    if (s) out.push_back({xg, yg});
  }
  return out;
}

/// A Hokuyo UST-10 as on the Jackal: 720 beams over 270 degrees, 0.1 .. 30 m, 0.055 m ahead.
inline LaserScan make_jackal_scan() {
  LaserScan s;
  s.angle_min = -2.35619449;
  s.angle_increment = 2.0 * 2.35619449 / 719.0;
  s.range_min = 0.1;
  s.range_max = 30.0;
  s.mount = {0.055, 0.0, 0.0};
  s.ranges.assign(720, std::numeric_limits<float>::infinity());
  return s;
}

/// Fills scan.ranges in place (no allocation) for the robot at `base` among `cylinders`.
inline void render_scan(const std::vector<Circle>& cylinders, const Pose2& base, LaserScan& scan) {
  const Pose2 laser = base.compose(scan.mount);
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double a = laser.yaw + scan.angle(i);
    const Vec2 d{std::cos(a), std::sin(a)};
    double best = std::numeric_limits<double>::infinity();
    for (const Circle& c : cylinders) {
      const Vec2 m = laser.position() - c.center;
      const double b = m.dot(d), q = m.squared_norm() - c.radius * c.radius, disc = b * b - q;
      if (disc < 0.0) continue;
      const double t = -b - std::sqrt(disc);
      if (t > 0.0 && t < best) best = t;
    }
    scan.ranges[i] = best < scan.range_max ? static_cast<float>(best) : std::numeric_limits<float>::infinity();
  }
}

/// Exact unicycle motion over one control period.
inline void drive(Odometry& odom, const VelocityCommand& c, double dt) {
  Pose2& p = odom.pose;
  if (std::abs(c.angular) < 1e-9) {
    p.x += c.linear * std::cos(p.yaw) * dt;
    p.y += c.linear * std::sin(p.yaw) * dt;
  } else {
    const double r = c.linear / c.angular, yaw2 = p.yaw + c.angular * dt;
    p.x += r * (std::sin(yaw2) - std::sin(p.yaw));
    p.y -= r * (std::cos(yaw2) - std::cos(p.yaw));
    p.yaw = wrap_angle(yaw2);
  }
  odom.linear_velocity = c.linear;
  odom.angular_velocity = c.angular;
  odom.stamp += dt;
}

}  // namespace ddpnav::testing
