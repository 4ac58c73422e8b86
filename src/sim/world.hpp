// A navigation world: cylinders, start, goal, reference path and the harness's optimal time.
// Loaded from BARN text files, original Gazebo SDF + .npy, or generated (gen:SEED).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "geometry/geometry.hpp"

namespace ddpnav {

class WorldError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct World {
  std::string name;              // "barn:0", "gen:42", or the file path
  std::vector<Circle> cylinders; // all collision cylinders (containment, border, obstacles)
  Pose2 start{-2.25, 3.0, 1.57};
  Vec2 goal{-2.25, 13.0};
  std::vector<Vec2> reference_path;  // harness frame (x = 0.15 row - 4.575, y = 0.15 col + 5.075)
  double path_length = 0.0;      // start -> path -> goal, harness transform (m)
  double optimal_time = 0.0;     // path_length / 2 m/s (s)
};

/// Resolves a world name: a file path (.txt or .world), "barn:N" (needs barn_dir: a BARN Challenge
/// checkout or the plain-text folder), or "gen:SEED". Throws WorldError naming the file and problem.
World load_world(const std::string& spec, const std::string& barn_dir = "");

}  // namespace ddpnav
