#include "render/renderer.hpp"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace ddpnav {
namespace {

// Image surfaces beyond this are slow to fill and heavy to view; cairo's own limit is 32767.
constexpr double kMaxCanvasPixels = 16384.0;
constexpr double kPad = 10.0;           // px around the canvas
constexpr double kLegendInner = 10.0;   // px inside the legend box
constexpr double kLegendGap = 28.0;     // px between legend columns
constexpr double kSwatchWidth = 34.0;   // px of a key's symbol
constexpr double kSuccessRadius = 1.0;  // m: the harness's success circle around the goal
constexpr int kSpeedLevels = 48;        // colour steps along the trajectory (merges equal-colour runs)

enum class Format { png, svg };

Format format_for(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::string lower = ext;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == ".png") return Format::png;
  if (lower == ".svg") return Format::svg;
  throw std::invalid_argument("render: unsupported file extension " +
                              (ext.empty() ? std::string("(none)") : "'" + ext + "'") + " in '" + path +
                              "' (use .png or .svg)");
}

void check_range(const char* name, double value, double lo, double hi, bool lo_open = false) {
  const bool ok = std::isfinite(value) && (lo_open ? value > lo : value >= lo) && value <= hi;
  if (!ok) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "render: RenderOptions.%s = %g is outside %s%g, %g]", name, value,
                  lo_open ? "(" : "[", lo, hi);
    throw std::invalid_argument(buf);
  }
}

void validate(const RenderOptions& o) {
  check_range("pixels_per_metre", o.pixels_per_metre, 1.0, 1000.0);
  check_range("control_period", o.control_period, 0.0, 10.0, true);
  check_range("speed_scale_max", o.speed_scale_max, 0.0, 1000.0);
  check_range("margin", o.margin, 0.0, 100.0);
  check_range("body.length", o.body.length, 0.0, 100.0, true);
  check_range("body.width", o.body.width, 0.0, 100.0, true);
}

std::string format(const char* fmt, ...) {
  char buf[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, args);
  va_end(args);
  return buf;
}

bool finite(Vec2 p) { return std::isfinite(p.x) && std::isfinite(p.y); }

struct Bounds {
  double min_x = std::numeric_limits<double>::infinity();
  double max_x = -std::numeric_limits<double>::infinity();
  double min_y = std::numeric_limits<double>::infinity();
  double max_y = -std::numeric_limits<double>::infinity();
  void add(Vec2 p, double r = 0.0) {
    if (!finite(p) || !std::isfinite(r)) return;
    min_x = std::min(min_x, p.x - r);
    max_x = std::max(max_x, p.x + r);
    min_y = std::min(min_y, p.y - r);
    max_y = std::max(max_y, p.y + r);
  }
  bool empty() const { return !(min_x <= max_x && min_y <= max_y); }
};

// BARN frame (barn/README.md): grid column 0 starts at y = 5.175, so everything before it is the
// containment box; rows 0 and 29 (x = -4.425, -0.075) are the solid side walls.
bool is_barn_wall(const Circle& c) {
  return c.center.y < 5.1 || std::abs(c.center.x + 4.425) < 1e-3 || std::abs(c.center.x + 0.075) < 1e-3;
}

bool is_wall(const Circle& c, const RenderOptions& o) { return o.grey_barn_walls && is_barn_wall(c); }

std::vector<Vec2> global_path_in_world(const RenderOptions& o) {
  std::vector<Vec2> out;
  out.reserve(o.global_path.size());
  for (const Vec2& p : o.global_path) out.push_back(o.odom_in_world.transform(p));
  return out;
}

Pose2 pose_in_world(const RenderOptions& o, const Pose2& p) { return o.odom_in_world.compose(p); }

Pose2 end_pose(const EpisodeResult& r) {
  const Pose2& f = r.final_pose;
  const bool unset = f.x == 0.0 && f.y == 0.0 && f.yaw == 0.0;
  return (unset && !r.trajectory.empty()) ? r.trajectory.back() : f;
}

bool speeds_from_commands(const EpisodeResult& r, const RenderOptions& o) {
  return o.speed_source == SpeedSource::commands && r.commands.size() + 1 >= r.trajectory.size() &&
         !r.commands.empty();
}

// Speed on each trajectory segment i -> i+1 (m/s).
std::vector<double> segment_speeds(const EpisodeResult& r, const RenderOptions& o) {
  std::vector<double> speeds;
  if (r.trajectory.size() < 2) return speeds;
  speeds.resize(r.trajectory.size() - 1);
  const bool commands = speeds_from_commands(r, o);
  for (std::size_t i = 0; i + 1 < r.trajectory.size(); ++i) {
    const double v = commands ? std::abs(r.commands[i].linear)
                              : distance(r.trajectory[i].position(), r.trajectory[i + 1].position()) / o.control_period;
    speeds[i] = std::isfinite(v) ? v : 0.0;
  }
  return speeds;
}

double colour_scale_max(const std::vector<double>& speeds, const RenderOptions& o) {
  if (o.speed_scale_max > 0.0) return o.speed_scale_max;
  double top = 0.0;
  for (double v : speeds) top = std::max(top, v);
  // 1 % slack: differentiated positions overshoot a speed limit slightly, and 2.01 m/s should not
  // stretch the scale to 2.5.
  return std::max(0.5, std::ceil(0.99 * top / 0.5) * 0.5);
}

// ---------------------------------------------------------------------------------------------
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

Row text_row(std::string text, double size = 12.0, bool bold = false, Rgb colour = {0.12, 0.12, 0.12}) {
  Row r;
  r.text = std::move(text);
  r.font_size = size;
  r.bold = bold;
  r.colour = colour;
  return r;
}

Row key_row(Swatch swatch, std::string text) {
  Row r = text_row(std::move(text));
  r.swatch = swatch;
  return r;
}

Rgb status_colour(EpisodeStatus s) {
  switch (s) {
    case EpisodeStatus::success: return {0.10, 0.55, 0.20};
    case EpisodeStatus::collision: return {0.80, 0.08, 0.08};
    case EpisodeStatus::timeout: return {0.85, 0.48, 0.02};
  }
  return {0.1, 0.1, 0.1};
}

const char* status_word(EpisodeStatus s) {
  switch (s) {
    case EpisodeStatus::success: return "SUCCESS";
    case EpisodeStatus::collision: return "COLLISION";
    case EpisodeStatus::timeout: return "TIMEOUT";
  }
  return "UNKNOWN";
}

// A scale-bar length (m) that is a round number and draws 50..150 px long.
double scale_bar_length(double ppm) {
  static constexpr std::array<double, 13> steps{0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100};
  for (double s : steps)
    if (s * ppm >= 50.0) return s;
  return steps.back();
}

std::string rollout_cycles_text(const std::vector<RolloutSnapshot>& rollouts) {
  std::string text = rollouts.size() == 1 ? "rollouts at cycle " : "rollouts at cycles ";
  const std::size_t shown = std::min<std::size_t>(rollouts.size(), 8);
  for (std::size_t i = 0; i < shown; ++i) text += (i ? ", " : "") + std::to_string(rollouts[i].cycle);
  if (shown < rollouts.size()) text += format(" (+%zu more)", rollouts.size() - shown);
  return text;
}

std::vector<Column> build_legend(const World& world, const EpisodeResult* result, const RenderOptions& o,
                                 double speed_max) {
  std::vector<Column> cols;
  Column info;
  const std::string title = !o.title.empty() ? o.title : (!world.name.empty() ? world.name : std::string("world"));
  info.rows.push_back(text_row(title, 15.0, true));
  if (!o.title.empty() && !world.name.empty()) info.rows.push_back(text_row("world " + world.name));
  if (result) {
    Row status = text_row(status_word(result->status), 15.0, true, status_colour(result->status));
    info.rows.push_back(status);
    info.rows.push_back(text_row(format("time %.2f s    OT %.2f s    score %.3f", result->time,
                                        result->optimal_time, result->score)));
    info.rows.push_back(text_row(format("%d cycles    %.2f m driven    %.2f s simulated", result->cycles,
                                        result->distance_travelled, result->sim_time)));
    if (result->plan_ms_max > 0.0)
      info.rows.push_back(text_row(format("planning %.2f ms median, %.2f ms max", result->plan_ms_median,
                                          result->plan_ms_max)));
  } else {
    std::size_t walls = 0;
    for (const Circle& c : world.cylinders) walls += is_wall(c, o) ? 1 : 0;
    info.rows.push_back(text_row(format("%zu cylinders (%zu obstacles)", world.cylinders.size(),
                                        world.cylinders.size() - walls)));
    if (world.path_length > 0.0)
      info.rows.push_back(text_row(format("reference path %.2f m    OT %.2f s", world.path_length, world.optimal_time)));
  }
  cols.push_back(std::move(info));

  Column key;
  bool any_wall = false, any_obstacle = false;
  for (const Circle& c : world.cylinders) (is_wall(c, o) ? any_wall : any_obstacle) = true;
  if (any_obstacle) key.rows.push_back(key_row(Swatch::obstacle, "obstacle"));
  if (any_wall) key.rows.push_back(key_row(Swatch::wall, "wall"));
  if (o.draw_reference_path && world.reference_path.size() >= 2)
    key.rows.push_back(key_row(Swatch::reference_path, "reference path"));
  if (o.global_path.size() >= 2) key.rows.push_back(key_row(Swatch::global_path, "global path"));
  key.rows.push_back(key_row(Swatch::start, "start"));
  key.rows.push_back(key_row(Swatch::goal, "goal, 1 m success circle"));
  if (result) {
    const bool hit = result->status == EpisodeStatus::collision;
    key.rows.push_back(key_row(hit ? Swatch::collision_body : Swatch::body, hit ? "robot at collision" : "robot at end"));
  }
  cols.push_back(std::move(key));

  if (!o.rollouts.empty()) {
    Column roll;
    roll.rows.push_back(text_row(rollout_cycles_text(o.rollouts)));
    roll.rows.push_back(key_row(Swatch::valid_sample, "collision-free sample"));
    roll.rows.push_back(key_row(Swatch::invalid_sample, "colliding sample"));
    roll.rows.push_back(key_row(Swatch::chosen, "chosen (commanded)"));
    roll.rows.push_back(key_row(Swatch::local_goal, "local goal"));
    cols.push_back(std::move(roll));
  }

  Column scales;
  if (result && result->trajectory.size() >= 2) {
    scales.rows.push_back(text_row(speeds_from_commands(*result, o) ? "commanded speed (m/s)" : "speed (m/s)"));
    Row bar;
    bar.swatch = Swatch::colour_bar;
    bar.text = format("%g", speed_max);
    scales.rows.push_back(bar);
  }
  Row scale;
  scale.swatch = Swatch::scale_bar;
  scale.text = format("%g m", scale_bar_length(o.pixels_per_metre));
  scales.rows.push_back(scale);
  cols.push_back(std::move(scales));
  return cols;
}

void set_font(cairo_t* cr, double size, bool bold) {
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

double text_width(cairo_t* cr, const std::string& text, double size, bool bold) {
  set_font(cr, size, bold);
  cairo_text_extents_t ext;
  cairo_text_extents(cr, text.c_str(), &ext);
  return ext.x_advance;
}

void measure(cairo_t* cr, std::vector<Column>& cols, double ppm) {
  for (Column& col : cols) {
    col.width = col.height = 0.0;
    for (Row& r : col.rows) {
      switch (r.swatch) {
        case Swatch::none:
          r.width = text_width(cr, r.text, r.font_size, r.bold);
          r.height = std::ceil(r.font_size * 1.5);
          break;
        case Swatch::colour_bar:
          r.width = 190.0;
          r.height = 34.0;
          break;
        case Swatch::scale_bar:
          r.width = scale_bar_length(ppm) * ppm + 8.0 + text_width(cr, r.text, 12.0, false);
          r.height = 24.0;
          break;
        default:
          r.width = kSwatchWidth + 8.0 + text_width(cr, r.text, 12.0, false);
          r.height = 19.0;
          break;
      }
      col.width = std::max(col.width, r.width);
      col.height += r.height;
    }
  }
}

struct FullLayout {
  RenderLayout layout;
  std::vector<Column> legend;
  double legend_width = 0.0, legend_height = 0.0;
  double tick_step = 1.0;  // m between grid lines
  double axis_left = 0.0;
};

double grid_step(double ppm) {
  static constexpr std::array<double, 10> steps{0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100};
  for (double s : steps)
    if (s * ppm >= 40.0) return s;
  return steps.back();
}

FullLayout make_layout(const World& world, const EpisodeResult* result, const RenderOptions& o) {
  validate(o);
  FullLayout full;
  RenderLayout& L = full.layout;
  L.pixels_per_metre = o.pixels_per_metre;

  Bounds b;
  for (const Circle& c : world.cylinders) b.add(c.center, c.radius);
  b.add(world.start.position(), o.body.circumscribed_radius());
  b.add(world.goal, kSuccessRadius);
  if (o.draw_reference_path)
    for (const Vec2& p : world.reference_path) b.add(p);
  for (const Vec2& p : global_path_in_world(o)) b.add(p);
  for (const RolloutSnapshot& s : o.rollouts) {
    b.add(pose_in_world(o, s.pose).position(), o.body.circumscribed_radius());
    b.add(o.odom_in_world.transform(s.local_goal));
    for (const Pose2& p : s.chosen) b.add(pose_in_world(o, p).position());
    for (const TrajectorySample& t : s.samples)
      for (const Pose2& p : t.poses) b.add(pose_in_world(o, p).position());
  }
  std::vector<double> speeds;
  if (result) {
    for (const Pose2& p : result->trajectory) b.add(p.position());
    b.add(end_pose(*result).position(), o.body.circumscribed_radius());
    speeds = segment_speeds(*result, o);
    L.speed_scale_max = speeds.empty() ? 0.0 : colour_scale_max(speeds, o);
  }
  if (b.empty()) b.add({0.0, 0.0}, 1.0);  // only non-finite input: draw an empty 2 m square
  L.world_min_x = b.min_x - o.margin;
  L.world_max_x = b.max_x + o.margin;
  L.world_min_y = b.min_y - o.margin;
  L.world_max_y = b.max_y + o.margin;
  const double ext_x = L.world_max_x - L.world_min_x, ext_y = L.world_max_y - L.world_min_y;
  L.rotated = o.long_axis_horizontal && ext_y > ext_x;
  const double s = o.pixels_per_metre;
  L.map_width = (L.rotated ? ext_y : ext_x) * s;
  L.map_height = (L.rotated ? ext_x : ext_y) * s;

  full.tick_step = grid_step(s);
  full.axis_left = o.draw_grid ? 44.0 : kPad;
  const double axis_bottom = o.draw_grid ? 26.0 : kPad;
  if (L.map_width > kMaxCanvasPixels || L.map_height > kMaxCanvasPixels)
    throw std::invalid_argument(format("render: the picture would be %.3g x %.3g px (%.3g x %.3g m at "
                                       "pixels_per_metre = %g); the limit is %.0f px, lower pixels_per_metre",
                                       L.map_width, L.map_height, L.rotated ? ext_y : ext_x,
                                       L.rotated ? ext_x : ext_y, s, kMaxCanvasPixels));

  full.legend = build_legend(world, result, o, L.speed_scale_max);
  {
    cairo_surface_t* scratch = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 1, 1);
    cairo_t* cr = cairo_create(scratch);
    measure(cr, full.legend, s);
    cairo_destroy(cr);
    cairo_surface_destroy(scratch);
  }
  double widest = 0.0;
  for (const Column& c : full.legend) widest = std::max(widest, c.width);
  const double block_width = full.axis_left + L.map_width + 2.0 * kPad;
  const double canvas_width = std::ceil(std::max(block_width, widest + 2.0 * (kPad + kLegendInner)));

  // Flow the legend columns left to right, wrapping to a new line when the canvas is too narrow.
  const double available = canvas_width - 2.0 * (kPad + kLegendInner);
  double x = 0.0, y = 0.0, line_height = 0.0, used_width = 0.0;
  for (Column& c : full.legend) {
    if (x > 0.0 && x + c.width > available) {
      y += line_height + 12.0;
      x = line_height = 0.0;
    }
    c.x = x;
    c.y = y;
    x += c.width + kLegendGap;
    used_width = std::max(used_width, x - kLegendGap);
    line_height = std::max(line_height, c.height);
  }
  full.legend_width = used_width + 2.0 * kLegendInner;
  full.legend_height = y + line_height + 2.0 * kLegendInner;

  L.map_left = full.axis_left + std::max(0.0, std::floor((canvas_width - block_width) / 2.0));
  L.map_top = o.draw_grid ? kPad + 10.0 : kPad;  // room for the vertical axis name
  L.legend_top = L.map_top + L.map_height + axis_bottom + 4.0;
  L.width = static_cast<int>(canvas_width);
  L.height = static_cast<int>(std::ceil(L.legend_top + full.legend_height + kPad));
  if (L.height > kMaxCanvasPixels)
    throw std::invalid_argument(format("render: the picture would be %d px high; lower pixels_per_metre", L.height));
  return full;
}

// ---------------------------------------------------------------------------------------------
// Drawing.

void colour(cairo_t* cr, Rgb c, double alpha = 1.0) { cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha); }

void move_line(cairo_t* cr, const RenderLayout& L, const std::vector<Vec2>& pts) {
  bool pen_down = false;
  for (const Vec2& p : pts) {
    if (!finite(p)) {
      pen_down = false;
      continue;
    }
    const Vec2 q = L.to_pixel(p);
    if (pen_down) cairo_line_to(cr, q.x, q.y);
    else cairo_move_to(cr, q.x, q.y);
    pen_down = true;
  }
}

void pose_line(cairo_t* cr, const RenderLayout& L, const RenderOptions& o, const std::vector<Pose2>& poses) {
  bool pen_down = false;
  for (const Pose2& p : poses) {
    const Vec2 w = pose_in_world(o, p).position();
    if (!finite(w)) {
      pen_down = false;
      continue;
    }
    const Vec2 q = L.to_pixel(w);
    if (pen_down) cairo_line_to(cr, q.x, q.y);
    else cairo_move_to(cr, q.x, q.y);
    pen_down = true;
  }
}

void footprint_path(cairo_t* cr, const RenderLayout& L, const Pose2& pose, const RectangleFootprint& f) {
  const std::array<Vec2, 4> corners{Vec2{f.half_length(), f.half_width()}, Vec2{-f.half_length(), f.half_width()},
                                    Vec2{-f.half_length(), -f.half_width()}, Vec2{f.half_length(), -f.half_width()}};
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const Vec2 q = L.to_pixel(pose.transform(corners[i]));
    if (i == 0) cairo_move_to(cr, q.x, q.y);
    else cairo_line_to(cr, q.x, q.y);
  }
  cairo_close_path(cr);
}

// The heading tick from the body centre to the front edge.
void heading_path(cairo_t* cr, const RenderLayout& L, const Pose2& pose, const RectangleFootprint& f) {
  const Vec2 a = L.to_pixel(pose.position());
  const Vec2 b = L.to_pixel(pose.transform({f.half_length(), 0.0}));
  cairo_move_to(cr, a.x, a.y);
  cairo_line_to(cr, b.x, b.y);
}

bool finite_pose(const Pose2& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.yaw); }

void draw_grid(cairo_t* cr, const FullLayout& full) {
  const RenderLayout& L = full.layout;
  const double step = full.tick_step;
  cairo_save(cr);
  cairo_set_line_width(cr, 1.0);
  set_font(cr, 10.0, false);
  // Along the horizontal screen axis (world y when rotated, world x otherwise), then the vertical one.
  const double h_min = L.rotated ? L.world_min_y : L.world_min_x, h_max = L.rotated ? L.world_max_y : L.world_max_x;
  const double v_min = L.rotated ? L.world_min_x : L.world_min_y, v_max = L.rotated ? L.world_max_x : L.world_max_y;
  const double bottom = L.map_top + L.map_height, right = L.map_left + L.map_width;
  for (double w = std::ceil(h_min / step) * step; w <= h_max + 1e-9; w += step) {
    const double px = std::round(L.map_left + (w - h_min) * L.pixels_per_metre) + 0.5;
    colour(cr, {0.88, 0.88, 0.90});
    cairo_move_to(cr, px, L.map_top);
    cairo_line_to(cr, px, bottom);
    cairo_stroke(cr);
    const std::string label = format("%g", std::abs(w) < 1e-9 ? 0.0 : w);
    cairo_text_extents_t ext;
    cairo_text_extents(cr, label.c_str(), &ext);
    colour(cr, {0.35, 0.35, 0.38});
    cairo_move_to(cr, px - ext.x_advance / 2.0, bottom + 13.0);
    cairo_show_text(cr, label.c_str());
  }
  for (double w = std::ceil(v_min / step) * step; w <= v_max + 1e-9; w += step) {
    // Rotated: screen down is +x; otherwise screen down is -y.
    const double offset = L.rotated ? (w - v_min) : (v_max - w);
    const double py = std::round(L.map_top + offset * L.pixels_per_metre) + 0.5;
    colour(cr, {0.88, 0.88, 0.90});
    cairo_move_to(cr, L.map_left, py);
    cairo_line_to(cr, right, py);
    cairo_stroke(cr);
    const std::string label = format("%g", std::abs(w) < 1e-9 ? 0.0 : w);
    cairo_text_extents_t ext;
    cairo_text_extents(cr, label.c_str(), &ext);
    colour(cr, {0.35, 0.35, 0.38});
    cairo_move_to(cr, L.map_left - 5.0 - ext.x_advance, py + 3.5);
    cairo_show_text(cr, label.c_str());
  }
  // Axis names: which world axis runs which way.
  colour(cr, {0.35, 0.35, 0.38});
  const char* h_name = L.rotated ? "y (m) \xE2\x86\x92" : "x (m) \xE2\x86\x92";
  const char* v_name = L.rotated ? "\xE2\x86\x93 x (m)" : "\xE2\x86\x91 y (m)";
  cairo_text_extents_t ext;
  cairo_text_extents(cr, h_name, &ext);
  cairo_move_to(cr, right - ext.x_advance, bottom + 24.0);
  cairo_show_text(cr, h_name);
  cairo_move_to(cr, L.map_left - full.axis_left + 2.0, L.map_top - 4.0);
  cairo_show_text(cr, v_name);
  // Map frame.
  colour(cr, {0.70, 0.70, 0.72});
  cairo_rectangle(cr, L.map_left + 0.5, L.map_top + 0.5, L.map_width - 1.0, L.map_height - 1.0);
  cairo_stroke(cr);
  cairo_restore(cr);
}

void draw_cylinders(cairo_t* cr, const RenderLayout& L, const World& world, const RenderOptions& o) {
  for (int pass = 0; pass < 2; ++pass) {
    const bool walls = pass == 0;
    bool any = false;
    for (const Circle& c : world.cylinders) {
      if (is_wall(c, o) != walls || !finite(c.center) || !(c.radius > 0.0)) continue;
      const Vec2 q = L.to_pixel(c.center);
      cairo_new_sub_path(cr);
      cairo_arc(cr, q.x, q.y, c.radius * L.pixels_per_metre, 0.0, 2.0 * std::numbers::pi);
      any = true;
    }
    if (!any) continue;
    colour(cr, walls ? render_colours::wall : render_colours::obstacle);
    cairo_fill(cr);
  }
}

void draw_goal(cairo_t* cr, const RenderLayout& L, const World& world, bool centre_only) {
  if (!finite(world.goal)) return;
  const Vec2 g = L.to_pixel(world.goal);
  cairo_new_path(cr);
  if (!centre_only) {
    cairo_arc(cr, g.x, g.y, kSuccessRadius * L.pixels_per_metre, 0.0, 2.0 * std::numbers::pi);
    colour(cr, render_colours::goal, 0.08);
    cairo_fill_preserve(cr);
    const double dash[] = {6.0, 4.0};
    cairo_set_dash(cr, dash, 2, 0.0);
    cairo_set_line_width(cr, 1.5);
    colour(cr, render_colours::goal, 0.85);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0.0);
    return;
  }
  cairo_arc(cr, g.x, g.y, 6.0, 0.0, 2.0 * std::numbers::pi);
  colour(cr, render_colours::goal);
  cairo_fill_preserve(cr);
  cairo_set_line_width(cr, 1.5);
  colour(cr, {1, 1, 1});
  cairo_stroke(cr);
}

void draw_start(cairo_t* cr, const RenderLayout& L, const World& world, const RenderOptions& o) {
  if (!finite_pose(world.start)) return;
  footprint_path(cr, L, world.start, o.body);
  const double dash[] = {4.0, 3.0};
  cairo_set_dash(cr, dash, 2, 0.0);
  cairo_set_line_width(cr, 1.5);
  colour(cr, render_colours::start);
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0.0);
  // An arrow along the start heading, twice the body length.
  const Vec2 a = L.to_pixel(world.start.position());
  const Vec2 tip = L.to_pixel(world.start.transform({o.body.length, 0.0}));
  const Vec2 d = tip - a;
  const double n = d.norm();
  if (n < 1e-6) return;
  const Vec2 u = d * (1.0 / n), side{-u.y, u.x};
  cairo_move_to(cr, a.x, a.y);
  cairo_line_to(cr, tip.x, tip.y);
  cairo_set_line_width(cr, 2.0);
  cairo_stroke(cr);
  const Vec2 b1 = tip - u * 8.0 + side * 4.5, b2 = tip - u * 8.0 - side * 4.5;
  cairo_move_to(cr, tip.x + u.x * 2.0, tip.y + u.y * 2.0);
  cairo_line_to(cr, b1.x, b1.y);
  cairo_line_to(cr, b2.x, b2.y);
  cairo_close_path(cr);
  cairo_fill(cr);
}

void draw_paths(cairo_t* cr, const RenderLayout& L, const World& world, const RenderOptions& o) {
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  if (o.draw_reference_path && world.reference_path.size() >= 2) {
    move_line(cr, L, world.reference_path);
    const double dash[] = {7.0, 4.0};
    cairo_set_dash(cr, dash, 2, 0.0);
    cairo_set_line_width(cr, 1.6);
    colour(cr, render_colours::reference_path, 0.9);
    cairo_stroke(cr);
  }
  if (o.global_path.size() >= 2) {
    move_line(cr, L, global_path_in_world(o));
    const double dash[] = {3.0, 3.0};
    cairo_set_dash(cr, dash, 2, 0.0);
    cairo_set_line_width(cr, 1.8);
    colour(cr, render_colours::global_path, 0.9);
    cairo_stroke(cr);
  }
  cairo_set_dash(cr, nullptr, 0, 0.0);
}

void draw_trajectory(cairo_t* cr, const RenderLayout& L, const EpisodeResult& r, const RenderOptions& o) {
  const std::vector<double> speeds = segment_speeds(r, o);
  if (speeds.empty()) return;
  cairo_set_line_width(cr, 3.0);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  const auto level = [&](std::size_t i) {
    const double t = std::clamp(speeds[i] / L.speed_scale_max, 0.0, 1.0);
    return static_cast<int>(std::lround(t * (kSpeedLevels - 1)));
  };
  // One stroke per run of equal colour: fewer SVG elements and clean joins inside a run.
  std::size_t i = 0;
  while (i < speeds.size()) {
    const int lv = level(i);
    std::size_t j = i;
    while (j + 1 < speeds.size() && level(j + 1) == lv) ++j;
    bool pen_down = false;
    for (std::size_t k = i; k <= j + 1; ++k) {
      const Vec2 w = r.trajectory[k].position();
      if (!finite(w)) {
        pen_down = false;
        continue;
      }
      const Vec2 q = L.to_pixel(w);
      if (pen_down) cairo_line_to(cr, q.x, q.y);
      else cairo_move_to(cr, q.x, q.y);
      pen_down = true;
    }
    colour(cr, speed_colour(static_cast<double>(lv) / (kSpeedLevels - 1)));
    cairo_stroke(cr);
    i = j + 1;
  }
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
}

void draw_marker_cross(cairo_t* cr, Vec2 q, double size) {
  cairo_move_to(cr, q.x - size, q.y - size);
  cairo_line_to(cr, q.x + size, q.y + size);
  cairo_move_to(cr, q.x - size, q.y + size);
  cairo_line_to(cr, q.x + size, q.y - size);
}

void draw_rollouts(cairo_t* cr, const RenderLayout& L, const RenderOptions& o) {
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  for (const RolloutSnapshot& s : o.rollouts) {
    // Invalid first, so the collision-free candidates read on top; one stroke per class keeps the
    // SVG small and stops overlapping translucent lines from piling up into solid colour.
    for (int pass = 0; pass < 2; ++pass) {
      const bool valid = pass == 1;
      bool any = false;
      for (const TrajectorySample& t : s.samples) {
        if (t.valid != valid || t.poses.size() < 2) continue;
        pose_line(cr, L, o, t.poses);
        any = true;
      }
      if (!any) continue;
      cairo_set_line_width(cr, 0.9);
      colour(cr, valid ? render_colours::valid_sample : render_colours::invalid_sample, valid ? 0.55 : 0.7);
      cairo_stroke(cr);
    }
    if (s.chosen.size() >= 2) {
      pose_line(cr, L, o, s.chosen);
      cairo_set_line_width(cr, 2.6);
      colour(cr, render_colours::chosen);
      cairo_stroke(cr);
    }
    const Pose2 at = pose_in_world(o, s.pose);
    if (finite_pose(at)) {
      footprint_path(cr, L, at, o.body);
      heading_path(cr, L, at, o.body);
      cairo_set_line_width(cr, 1.0);
      colour(cr, render_colours::chosen, 0.8);
      cairo_stroke(cr);
      const std::string label = format("%d", s.cycle);
      set_font(cr, 10.0, false);
      const Vec2 q = L.to_pixel(at.position());
      const double off = o.body.circumscribed_radius() * L.pixels_per_metre + 3.0;
      cairo_move_to(cr, q.x + off * 0.7, q.y - off * 0.7);
      cairo_show_text(cr, label.c_str());
    }
    const Vec2 goal = o.odom_in_world.transform(s.local_goal);
    if (finite(goal)) {
      const Vec2 q = L.to_pixel(goal);
      cairo_new_path(cr);
      cairo_new_sub_path(cr);
      cairo_arc(cr, q.x, q.y, 6.0, 0.0, 2.0 * std::numbers::pi);
      draw_marker_cross(cr, q, 4.0);
      cairo_set_line_width(cr, 1.8);
      colour(cr, render_colours::local_goal);
      cairo_stroke(cr);
    }
  }
}

void draw_end_body(cairo_t* cr, const RenderLayout& L, const World& world, const EpisodeResult& r,
                   const RenderOptions& o) {
  const Pose2 end = end_pose(r);
  if (!finite_pose(end)) return;
  const bool hit = r.status == EpisodeStatus::collision;
  if (hit) {
    // Ring the cylinders the body touches: the reason the episode ended. The tolerance covers a
    // final pose logged a physics step before or after the contact (0.1 m is 50 ms at 2 m/s).
    cairo_set_line_width(cr, 2.0);
    colour(cr, render_colours::collision_body);
    for (const Circle& c : world.cylinders) {
      if (!finite(c.center) || distance_to_rectangle(c.center, end, o.body) > c.radius + 0.1) continue;
      const Vec2 q = L.to_pixel(c.center);
      cairo_new_sub_path(cr);
      cairo_arc(cr, q.x, q.y, c.radius * L.pixels_per_metre + 3.5, 0.0, 2.0 * std::numbers::pi);
    }
    cairo_stroke(cr);
  }
  footprint_path(cr, L, end, o.body);
  if (hit) colour(cr, render_colours::collision_body);
  else colour(cr, render_colours::body, 0.35);
  cairo_fill_preserve(cr);
  cairo_set_line_width(cr, 1.5);
  colour(cr, hit ? Rgb{0.45, 0.0, 0.0} : render_colours::body);
  cairo_stroke(cr);
  heading_path(cr, L, end, o.body);
  cairo_set_line_width(cr, 1.5);
  colour(cr, hit ? Rgb{1, 1, 1} : render_colours::body);
  cairo_stroke(cr);
}

void draw_swatch(cairo_t* cr, Swatch s, double x, double y_mid) {
  const double x1 = x + kSwatchWidth;
  const auto line = [&](Rgb c, double width, double alpha, const double* dash, int ndash) {
    cairo_move_to(cr, x + 2.0, y_mid);
    cairo_line_to(cr, x1 - 2.0, y_mid);
    cairo_set_dash(cr, dash, ndash, 0.0);
    cairo_set_line_width(cr, width);
    colour(cr, c, alpha);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0.0);
  };
  const double xm = x + kSwatchWidth / 2.0;
  cairo_new_path(cr);  // show_text leaves a current point; an arc would join it with a line
  switch (s) {
    case Swatch::obstacle:
    case Swatch::wall:
      cairo_arc(cr, xm, y_mid, 5.0, 0.0, 2.0 * std::numbers::pi);
      colour(cr, s == Swatch::wall ? render_colours::wall : render_colours::obstacle);
      cairo_fill(cr);
      break;
    case Swatch::reference_path: {
      const double dash[] = {7.0, 4.0};
      line(render_colours::reference_path, 1.6, 0.9, dash, 2);
      break;
    }
    case Swatch::global_path: {
      const double dash[] = {3.0, 3.0};
      line(render_colours::global_path, 1.8, 0.9, dash, 2);
      break;
    }
    case Swatch::start: {
      const double dash[] = {4.0, 3.0};
      cairo_set_dash(cr, dash, 2, 0.0);
      cairo_rectangle(cr, xm - 7.0, y_mid - 6.0, 14.0, 12.0);
      cairo_set_line_width(cr, 1.5);
      colour(cr, render_colours::start);
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0.0);
      break;
    }
    case Swatch::goal:
      cairo_arc(cr, xm, y_mid, 7.5, 0.0, 2.0 * std::numbers::pi);
      colour(cr, render_colours::goal, 0.85);
      cairo_set_line_width(cr, 1.2);
      cairo_stroke(cr);
      cairo_arc(cr, xm, y_mid, 4.0, 0.0, 2.0 * std::numbers::pi);
      colour(cr, render_colours::goal);
      cairo_fill(cr);
      break;
    case Swatch::body:
    case Swatch::collision_body:
      cairo_rectangle(cr, xm - 8.0, y_mid - 6.5, 16.0, 13.0);
      if (s == Swatch::collision_body) colour(cr, render_colours::collision_body);
      else colour(cr, render_colours::body, 0.35);
      cairo_fill_preserve(cr);
      cairo_set_line_width(cr, 1.5);
      colour(cr, s == Swatch::collision_body ? Rgb{0.45, 0.0, 0.0} : render_colours::body);
      cairo_stroke(cr);
      break;
    case Swatch::valid_sample: line(render_colours::valid_sample, 1.2, 0.8, nullptr, 0); break;
    case Swatch::invalid_sample: line(render_colours::invalid_sample, 1.2, 0.9, nullptr, 0); break;
    case Swatch::chosen: line(render_colours::chosen, 2.6, 1.0, nullptr, 0); break;
    case Swatch::local_goal:
      cairo_new_sub_path(cr);
      cairo_arc(cr, xm, y_mid, 6.0, 0.0, 2.0 * std::numbers::pi);
      draw_marker_cross(cr, {xm, y_mid}, 4.0);
      cairo_set_line_width(cr, 1.8);
      colour(cr, render_colours::local_goal);
      cairo_stroke(cr);
      break;
    default: break;
  }
}

void draw_colour_bar(cairo_t* cr, double x, double y, double top_speed) {
  constexpr double w = 180.0, h = 11.0;
  cairo_pattern_t* grad = cairo_pattern_create_linear(x, 0.0, x + w, 0.0);
  for (int i = 0; i <= 16; ++i) {
    const double t = i / 16.0;
    const Rgb c = speed_colour(t);
    cairo_pattern_add_color_stop_rgb(grad, t, c.r, c.g, c.b);
  }
  cairo_rectangle(cr, x, y + 2.0, w, h);
  cairo_set_source(cr, grad);
  cairo_fill(cr);
  cairo_pattern_destroy(grad);
  set_font(cr, 10.0, false);
  colour(cr, {0.25, 0.25, 0.28});
  cairo_set_line_width(cr, 1.0);
  // Round tick values (0.1, 0.25, 0.5, 1, ... m/s apart), at most six of them.
  static constexpr std::array<double, 8> steps{0.1, 0.25, 0.5, 1, 2, 5, 10, 20};
  double step = steps.back();
  for (double s : steps)
    if (top_speed / s <= 5.0 + 1e-9) {
      step = s;
      break;
    }
  for (int i = 0; i * step <= top_speed + 1e-9; ++i) {
    const double v = i * step;
    const double px = std::round(x + w * v / top_speed) + 0.5;
    cairo_move_to(cr, px, y + 2.0 + h);
    cairo_line_to(cr, px, y + 5.0 + h);
    cairo_stroke(cr);
    const std::string label = format("%g", v);
    cairo_text_extents_t ext;
    cairo_text_extents(cr, label.c_str(), &ext);
    cairo_move_to(cr, px - ext.x_advance / 2.0, y + h + 16.0);
    cairo_show_text(cr, label.c_str());
  }
}

void draw_scale_bar(cairo_t* cr, double x, double y_mid, double ppm, const std::string& label) {
  const double len = scale_bar_length(ppm) * ppm;
  colour(cr, {0.12, 0.12, 0.12});
  cairo_set_line_width(cr, 2.0);
  cairo_move_to(cr, x, y_mid - 4.0);
  cairo_line_to(cr, x, y_mid + 1.0);
  cairo_line_to(cr, x + len, y_mid + 1.0);
  cairo_line_to(cr, x + len, y_mid - 4.0);
  cairo_stroke(cr);
  set_font(cr, 12.0, false);
  cairo_move_to(cr, x + len + 8.0, y_mid + 4.0);
  cairo_show_text(cr, label.c_str());
}

void draw_legend(cairo_t* cr, const FullLayout& full) {
  const RenderLayout& L = full.layout;
  const double left = kPad, top = L.legend_top;
  cairo_rectangle(cr, left + 0.5, top + 0.5, full.legend_width, full.legend_height);
  colour(cr, {0.965, 0.965, 0.97});
  cairo_fill_preserve(cr);
  colour(cr, {0.78, 0.78, 0.80});
  cairo_set_line_width(cr, 1.0);
  cairo_stroke(cr);
  for (const Column& col : full.legend) {
    double y = top + kLegendInner + col.y;
    const double x = left + kLegendInner + col.x;
    for (const Row& r : col.rows) {
      const double mid = y + r.height / 2.0;
      switch (r.swatch) {
        case Swatch::none:
          set_font(cr, r.font_size, r.bold);
          colour(cr, r.colour);
          cairo_move_to(cr, x, y + r.font_size * 1.1);
          cairo_show_text(cr, r.text.c_str());
          break;
        case Swatch::colour_bar: draw_colour_bar(cr, x, y, L.speed_scale_max); break;
        case Swatch::scale_bar: draw_scale_bar(cr, x, mid, L.pixels_per_metre, r.text); break;
        default:
          draw_swatch(cr, r.swatch, x, mid);
          set_font(cr, 12.0, false);
          colour(cr, r.colour);
          cairo_move_to(cr, x + kSwatchWidth + 8.0, mid + 4.0);
          cairo_show_text(cr, r.text.c_str());
          break;
      }
      y += r.height;
    }
  }
}

void draw(cairo_t* cr, const FullLayout& full, const World& world, const EpisodeResult* result,
          const RenderOptions& o) {
  const RenderLayout& L = full.layout;
  colour(cr, render_colours::background);
  cairo_paint(cr);
  if (o.draw_grid) draw_grid(cr, full);
  cairo_save(cr);
  cairo_rectangle(cr, L.map_left, L.map_top, L.map_width, L.map_height);
  cairo_clip(cr);
  draw_goal(cr, L, world, false);
  draw_cylinders(cr, L, world, o);
  draw_paths(cr, L, world, o);
  if (result) draw_trajectory(cr, L, *result, o);
  draw_rollouts(cr, L, o);
  draw_start(cr, L, world, o);
  draw_goal(cr, L, world, true);
  if (result) draw_end_body(cr, L, world, *result, o);
  cairo_restore(cr);
  draw_legend(cr, full);
}

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};

void fail(const std::string& what, const std::string& path, cairo_status_t status) {
  throw std::runtime_error("render: cannot write " + what + " '" + path + "': " + cairo_status_to_string(status));
}

void render(const World& world, const EpisodeResult* result, const RenderOptions& options, const std::string& path) {
  const Format fmt = format_for(path);
  const FullLayout full = make_layout(world, result, options);
  const RenderLayout& L = full.layout;
  if (fmt == Format::png) {
    std::unique_ptr<cairo_surface_t, SurfaceDeleter> surface(
        cairo_image_surface_create(CAIRO_FORMAT_RGB24, L.width, L.height));
    if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS)
      fail("PNG", path, cairo_surface_status(surface.get()));
    {
      std::unique_ptr<cairo_t, ContextDeleter> cr(cairo_create(surface.get()));
      draw(cr.get(), full, world, result, options);
      if (cairo_status(cr.get()) != CAIRO_STATUS_SUCCESS) fail("PNG", path, cairo_status(cr.get()));
    }
    const cairo_status_t st = cairo_surface_write_to_png(surface.get(), path.c_str());
    if (st != CAIRO_STATUS_SUCCESS) fail("PNG", path, st);
    return;
  }
  std::unique_ptr<cairo_surface_t, SurfaceDeleter> surface(cairo_svg_surface_create(path.c_str(), L.width, L.height));
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) fail("SVG", path, cairo_surface_status(surface.get()));
  // Pixels, not cairo's default points, so the SVG opens at the PNG's size.
  cairo_svg_surface_set_document_unit(surface.get(), CAIRO_SVG_UNIT_PX);
  {
    std::unique_ptr<cairo_t, ContextDeleter> cr(cairo_create(surface.get()));
    draw(cr.get(), full, world, result, options);
    if (cairo_status(cr.get()) != CAIRO_STATUS_SUCCESS) fail("SVG", path, cairo_status(cr.get()));
  }
  cairo_surface_finish(surface.get());
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) fail("SVG", path, cairo_surface_status(surface.get()));
}

}  // namespace

void check_render_path(const std::string& path) {
  format_for(path);
  // Opening for append creates nothing that was there and changes nothing; a file it created is
  // removed again, so the check leaves no trace.
  const bool existed = std::filesystem::exists(path);
  {
    std::ofstream probe(path, std::ios::app | std::ios::binary);
    if (!probe) throw std::invalid_argument("render: cannot write '" + path + "' (missing directory or no permission)");
  }
  if (!existed) std::filesystem::remove(path);
}

Rgb speed_colour(double t) {
  // matplotlib's plasma, stopped at 0.92 of its range so the fast end stays visible on white.
  static constexpr std::array<Rgb, 9> stops{{{0.050, 0.030, 0.528},
                                             {0.254, 0.014, 0.615},
                                             {0.417, 0.001, 0.658},
                                             {0.562, 0.051, 0.642},
                                             {0.692, 0.165, 0.565},
                                             {0.798, 0.280, 0.470},
                                             {0.881, 0.392, 0.383},
                                             {0.949, 0.517, 0.295},
                                             {0.988, 0.652, 0.211}}};
  if (!std::isfinite(t)) t = 0.0;
  const double u = std::clamp(t, 0.0, 1.0) * static_cast<double>(stops.size() - 1);
  const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(u), stops.size() - 2);
  const double f = u - static_cast<double>(i);
  const Rgb& a = stops[i];
  const Rgb& b = stops[i + 1];
  return {a.r + (b.r - a.r) * f, a.g + (b.g - a.g) * f, a.b + (b.b - a.b) * f};
}

Vec2 RenderLayout::to_pixel(Vec2 w) const {
  if (rotated) return {map_left + (w.y - world_min_y) * pixels_per_metre, map_top + (w.x - world_min_x) * pixels_per_metre};
  return {map_left + (w.x - world_min_x) * pixels_per_metre, map_top + (world_max_y - w.y) * pixels_per_metre};
}

RenderLayout compute_render_layout(const World& world, const EpisodeResult* result, const RenderOptions& options) {
  return make_layout(world, result, options).layout;
}

void render_episode(const World& world, const EpisodeResult& result, const RenderOptions& options,
                    const std::string& path) {
  render(world, &result, options, path);
}

void render_world(const World& world, const RenderOptions& options, const std::string& path) {
  render(world, nullptr, options, path);
}

}  // namespace ddpnav
