// The renderer's insides, shared by its two halves: render_layout.cpp (what goes where: bounds,
// the world -> pixel map, the legend's rows and their measured sizes) and render_draw.cpp (the
// cairo drawing of each layer from that layout). renderer.cpp holds the public entry points and
// the PNG / SVG surfaces. Not part of the public API.
#pragma once

#include <cairo.h>

#include <string>
#include <vector>

#include "render/renderer.hpp"

namespace ddpnav::render_detail {

// Image surfaces beyond this are slow to fill and heavy to view; cairo's own limit is 32767.
inline constexpr double kMaxCanvasPixels = 16384.0;
inline constexpr double kPad = 10.0;           // px around the canvas
inline constexpr double kLegendInner = 10.0;   // px inside the legend box
inline constexpr double kLegendGap = 28.0;     // px between legend columns
inline constexpr double kSwatchWidth = 34.0;   // px of a key's symbol
inline constexpr int kSpeedLevels = 48;        // colour steps along the trajectory (merges equal-colour runs)

// Legend model: columns of rows, measured once for the layout and drawn from the same numbers.
enum class Swatch {
  none, obstacle, wall, reference_path, global_path, start, goal, body, collision_body,
  valid_sample, invalid_sample, chosen, local_goal, colour_bar, scale_bar
};

struct Row {
  std::string text;
  double font_size = 12.0;
  bool bold = false;
  Rgb colour{0.12, 0.12, 0.12};
  Swatch swatch = Swatch::none;
  double width = 0.0;   // measured
  double height = 0.0;  // measured
};

struct Column {
  std::vector<Row> rows;
  double width = 0.0, height = 0.0, x = 0.0, y = 0.0;
};

struct FullLayout {
  RenderLayout layout;
  std::vector<Column> legend;
  double legend_width = 0.0, legend_height = 0.0;
  double tick_step = 1.0;  // m between grid lines
  double axis_left = 0.0;
};

/// snprintf into a std::string (messages and labels are short).
std::string format(const char* fmt, ...);
bool finite(Vec2 p);
bool finite_pose(const Pose2& p);
/// Cylinder i is drawn as a wall (grey) when the options ask for walls and the world marks it
/// containment or border (World::cylinder_kinds): the BARN frame is the world loaders'
/// knowledge, not the renderer's.
bool is_wall(const World& world, std::size_t i, const RenderOptions& o);
std::vector<Vec2> global_path_in_world(const RenderOptions& o);
Pose2 pose_in_world(const RenderOptions& o, const Pose2& p);
/// The final pose, or the last trajectory pose when the result has none.
Pose2 end_pose(const EpisodeResult& r);
/// Speed on each trajectory segment i -> i+1 (m/s).
std::vector<double> segment_speeds(const EpisodeResult& r, const RenderOptions& o);
/// A scale-bar length (m) that is a round number and draws 50..150 px long.
double scale_bar_length(double ppm);
void set_font(cairo_t* cr, double size, bool bold);

/// Validates the options and lays out the map and legend (render_layout.cpp).
FullLayout make_layout(const World& world, const EpisodeResult* result, const RenderOptions& o);
/// Paints the whole picture on `cr` (render_draw.cpp).
void draw(cairo_t* cr, const FullLayout& full, const World& world, const EpisodeResult* result, const RenderOptions& o);

}  // namespace ddpnav::render_detail
