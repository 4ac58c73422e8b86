// Layout and legend: validation of the options, the drawn world box, the world -> pixel map and
// the legend's columns (text measured with cairo on a scratch surface, so that the drawing in
// render_draw.cpp places everything from the same numbers).
#include "render/render_layout.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace ddpnav::render_detail {
namespace {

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
  check_range("goal_radius", o.goal_radius, 0.0, 100.0, true);
}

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

bool speeds_from_commands(const EpisodeResult& r, const RenderOptions& o) {
  return o.speed_source == SpeedSource::commands && r.commands.size() + 1 >= r.trajectory.size() &&
         !r.commands.empty();
}

double colour_scale_max(const std::vector<double>& speeds, const RenderOptions& o) {
  if (o.speed_scale_max > 0.0) return o.speed_scale_max;
  double top = 0.0;
  for (double v : speeds) top = std::max(top, v);
  // 1 % slack: differentiated positions overshoot a speed limit slightly, and 2.01 m/s should not
  // stretch the scale to 2.5.
  return std::max(0.5, std::ceil(0.99 * top / 0.5) * 0.5);
}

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
    for (std::size_t i = 0; i < world.cylinders.size(); ++i) walls += is_wall(world, i, o) ? 1 : 0;
    info.rows.push_back(text_row(format("%zu cylinders (%zu obstacles)", world.cylinders.size(),
                                        world.cylinders.size() - walls)));
    if (world.path_length > 0.0)
      info.rows.push_back(text_row(format("reference path %.2f m    OT %.2f s", world.path_length, world.optimal_time)));
  }
  cols.push_back(std::move(info));

  Column key;
  bool any_wall = false, any_obstacle = false;
  for (std::size_t i = 0; i < world.cylinders.size(); ++i) (is_wall(world, i, o) ? any_wall : any_obstacle) = true;
  if (any_obstacle) key.rows.push_back(key_row(Swatch::obstacle, "obstacle"));
  if (any_wall) key.rows.push_back(key_row(Swatch::wall, "wall"));
  if (o.draw_reference_path && world.reference_path.size() >= 2)
    key.rows.push_back(key_row(Swatch::reference_path, "reference path"));
  if (o.global_path.size() >= 2) key.rows.push_back(key_row(Swatch::global_path, "global path"));
  key.rows.push_back(key_row(Swatch::start, "start"));
  key.rows.push_back(key_row(Swatch::goal, format("goal, %g m success circle", o.goal_radius)));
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

double grid_step(double ppm) {
  static constexpr std::array<double, 10> steps{0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100};
  for (double s : steps)
    if (s * ppm >= 40.0) return s;
  return steps.back();
}

}  // namespace

std::string format(const char* fmt, ...) {
  char buf[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, args);
  va_end(args);
  return buf;
}

bool finite(Vec2 p) { return std::isfinite(p.x) && std::isfinite(p.y); }

bool finite_pose(const Pose2& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.yaw); }

bool is_wall(const World& world, std::size_t i, const RenderOptions& o) {
  return o.grey_walls && i < world.cylinder_kinds.size() && world.cylinder_kinds[i] != CylinderKind::obstacle;
}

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

// A scale-bar length (m) that is a round number and draws 50..150 px long.
double scale_bar_length(double ppm) {
  static constexpr std::array<double, 13> steps{0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100};
  for (double s : steps)
    if (s * ppm >= 50.0) return s;
  return steps.back();
}

void set_font(cairo_t* cr, double size, bool bold) {
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

namespace {

// Everything drawn in the map, in world coordinates (the goal with its success circle, bodies
// with their circumscribed radius).
Bounds content_bounds(const World& world, const EpisodeResult* result, const RenderOptions& o) {
  Bounds b;
  for (const Circle& c : world.cylinders) b.add(c.center, c.radius);
  b.add(world.start.position(), o.body.circumscribed_radius());
  b.add(world.goal, o.goal_radius);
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
  if (result) {
    for (const Pose2& p : result->trajectory) b.add(p.position());
    b.add(end_pose(*result).position(), o.body.circumscribed_radius());
  }
  return b;
}

// Flows the legend columns left to right, wrapping to a new line when the canvas is too narrow.
void flow_legend(FullLayout& full, double canvas_width) {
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
}

}  // namespace

FullLayout make_layout(const World& world, const EpisodeResult* result, const RenderOptions& o) {
  validate(o);
  FullLayout full;
  RenderLayout& L = full.layout;
  L.pixels_per_metre = o.pixels_per_metre;

  Bounds b = content_bounds(world, result, o);
  if (result) {
    const std::vector<double> speeds = segment_speeds(*result, o);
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

  flow_legend(full, canvas_width);

  L.map_left = full.axis_left + std::max(0.0, std::floor((canvas_width - block_width) / 2.0));
  L.map_top = o.draw_grid ? kPad + 10.0 : kPad;  // room for the vertical axis name
  L.legend_top = L.map_top + L.map_height + axis_bottom + 4.0;
  L.width = static_cast<int>(canvas_width);
  L.height = static_cast<int>(std::ceil(L.legend_top + full.legend_height + kPad));
  if (L.height > kMaxCanvasPixels)
    throw std::invalid_argument(format("render: the picture would be %d px high; lower pixels_per_metre", L.height));
  return full;
}

}  // namespace ddpnav::render_detail
