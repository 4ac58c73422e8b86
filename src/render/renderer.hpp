// Pictures of worlds and episodes (PNG or SVG through cairo, chosen by the file extension): obstacles,
// start and goal, reference path, the driven trajectory coloured by speed, rollouts and the outcome.
#pragma once

#include <string>
#include <vector>

#include "geometry/geometry.hpp"
#include "planning/planner.hpp"
#include "sim/episode.hpp"
#include "sim/simulation_config.hpp"
#include "sim/world.hpp"

namespace ddpnav {

/// What a planner considered at one control cycle. Everything here is in the odometry frame (the
/// planner's frame); RenderOptions::odom_in_world places it in the world.
struct RolloutSnapshot {
  int cycle = 0;
  Pose2 pose;                             // robot pose when the cycle planned
  std::vector<TrajectorySample> samples;  // candidates (valid ones in blue, invalid in light red)
  std::vector<Pose2> chosen;              // predicted trajectory of the command sent (bold)
  Vec2 local_goal;
};

/// Where the driven speed comes from: the poses (what the robot did) or the commands (what it was told).
enum class SpeedSource { positions, commands };

struct RenderOptions {
  std::string title;                  // first legend line (planner, speed, world...); empty: world name
  double pixels_per_metre = 60;       // [1, 1000]
  bool draw_reference_path = true;
  /// The drawn robot body and the goal's success circle: the harness's (SimulationConfig's
  /// collision_body and goal_tolerance, from plant.yaml), set by harness_render_options; no
  /// defaults, so a picture cannot show another robot or rule than the episode ran with.
  RectangleFootprint body{};
  double goal_radius = 0.0;           // m, (0, 100]
  std::vector<RolloutSnapshot> rollouts;
  std::vector<Vec2> global_path;      // the planner's global path (odometry frame), dashed orange
  /// Pose of the odometry frame in the world. The BARN harness's odom starts at the spawn pose with
  /// world-aligned axes, so a simulator doing the same passes {start.x, start.y, 0}.
  Pose2 odom_in_world{};
  SpeedSource speed_source = SpeedSource::positions;
  double control_period = 0.05;       // s between trajectory poses, for differentiating positions (0, 10]
  double speed_scale_max = 0.0;       // m/s at the top of the colour scale; 0: the top speed driven, rounded up
  /// Rotate the picture so the world's long axis runs left to right (BARN: +y to the right, -x up,
  /// which keeps the view right-handed: a left turn still looks like a left turn).
  bool long_axis_horizontal = true;
  double margin = 0.3;                // m of world drawn around the content [0, 100]
  bool draw_grid = true;              // 1 m grid with labelled axes
  /// Draw the cylinders the world marks containment or border (World::cylinder_kinds: BARN and
  /// generated worlds) grey, so the obstacles stand out; worlds without kinds have no walls.
  bool grey_walls = true;
};

/// Options that draw the body and success circle an episode under `simulation` has.
RenderOptions harness_render_options(const SimulationConfig& simulation);

/// Colours, 0..1 per channel, exposed so that tests and callers can tell what a pixel shows.
struct Rgb {
  double r = 0.0, g = 0.0, b = 0.0;
};
namespace render_colours {
inline constexpr Rgb background{1.0, 1.0, 1.0};
inline constexpr Rgb obstacle{0.16, 0.20, 0.26};
inline constexpr Rgb wall{0.64, 0.64, 0.66};
inline constexpr Rgb goal{0.10, 0.60, 0.25};
inline constexpr Rgb start{0.12, 0.12, 0.12};
inline constexpr Rgb collision_body{0.86, 0.08, 0.08};
inline constexpr Rgb body{0.35, 0.35, 0.38};
inline constexpr Rgb chosen{0.04, 0.22, 0.52};
inline constexpr Rgb valid_sample{0.22, 0.52, 0.80};
inline constexpr Rgb invalid_sample{0.96, 0.48, 0.48};
inline constexpr Rgb local_goal{0.80, 0.10, 0.70};
inline constexpr Rgb reference_path{0.50, 0.40, 0.70};
inline constexpr Rgb global_path{0.95, 0.55, 0.10};
}  // namespace render_colours

/// The speed colour scale (plasma-like: deep blue for slow, orange for fast) at t in [0, 1].
Rgb speed_colour(double t);

/// Where things land in the picture: canvas size and the world -> pixel map. Computed from the same
/// inputs as the drawing, so a test can find the pixel that shows a given world point.
struct RenderLayout {
  int width = 0;   // canvas (px)
  int height = 0;
  bool rotated = false;  // true: +y to the right, -x up
  double pixels_per_metre = 60;
  double world_min_x = 0, world_max_x = 0, world_min_y = 0, world_max_y = 0;  // drawn world box (m)
  double map_left = 0, map_top = 0, map_width = 0, map_height = 0;            // map box (px)
  double legend_top = 0;
  double speed_scale_max = 0;  // m/s at the top of the colour scale (0 when no trajectory)

  /// Pixel coordinates (continuous; pixel (i, j) covers [i, i+1) x [j, j+1)) of a world point.
  Vec2 to_pixel(Vec2 world) const;
};

/// The layout render_episode (result non-null) or render_world (result null) uses.
/// Throws std::invalid_argument for an option out of range or a picture too large to draw.
RenderLayout compute_render_layout(const World& world, const EpisodeResult* result, const RenderOptions& options);

/// Draws the world and what happened in an episode to `path` (.png or .svg). Throws
/// std::invalid_argument for another extension or bad options, std::runtime_error naming the path
/// when it cannot be written.
void render_episode(const World& world, const EpisodeResult& result, const RenderOptions& options,
                    const std::string& path);

/// Draws the world alone (cylinders, start, goal, reference path, options' global path and rollouts).
void render_world(const World& world, const RenderOptions& options, const std::string& path);

/// Throws std::invalid_argument unless `path` has a picture extension (.png, .svg) and can be
/// written: the CLI checks before an episode runs rather than failing after it.
void check_render_path(const std::string& path);

}  // namespace ddpnav
