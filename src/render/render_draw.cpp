// The cairo drawing: each layer of the picture (grid, obstacles, goal, paths, trajectory,
// rollouts, start and end body, legend) painted from the layout render_layout.cpp computed.
#include "render/render_layout.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <numbers>
#include <span>
#include <string>
#include <vector>

namespace ddpnav::render_detail {
namespace {

void colour(cairo_t* cr, Rgb c, double alpha = 1.0) { cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha); }

/// Strokes the current path with `dash` (on, off, ... in pixels; empty = solid), then turns dashing
/// off again so that the next stroke is solid unless it asks otherwise. The colour stays set.
void stroke_dashed(cairo_t* cr, std::initializer_list<double> dash, double width, Rgb c, double alpha = 1.0) {
  cairo_set_dash(cr, dash.begin(), static_cast<int>(dash.size()), 0.0);
  cairo_set_line_width(cr, width);
  colour(cr, c, alpha);
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0.0);
}

// A polyline through the world points `to_world(item)` of `items`, lifting the pen over the
// non-finite ones (a NaN pose breaks the line instead of drawing to the origin).
template <class Items, class ToWorld>
void pen_path(cairo_t* cr, const RenderLayout& L, const Items& items, ToWorld to_world) {
  bool pen_down = false;
  for (const auto& item : items) {
    const Vec2 w = to_world(item);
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

void move_line(cairo_t* cr, const RenderLayout& L, const std::vector<Vec2>& pts) {
  pen_path(cr, L, pts, [](Vec2 p) { return p; });
}

void pose_line(cairo_t* cr, const RenderLayout& L, const RenderOptions& o, const std::vector<Pose2>& poses) {
  pen_path(cr, L, poses, [&](const Pose2& p) { return pose_in_world(o, p).position(); });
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

// One grid line from a to b (px) and its tick label for world coordinate w, drawn where
// `label_at(text width)` says.
template <class LabelAt>
void grid_line(cairo_t* cr, Vec2 a, Vec2 b, double w, LabelAt label_at) {
  colour(cr, {0.88, 0.88, 0.90});
  cairo_move_to(cr, a.x, a.y);
  cairo_line_to(cr, b.x, b.y);
  cairo_stroke(cr);
  const std::string label = format("%g", std::abs(w) < 1e-9 ? 0.0 : w);
  cairo_text_extents_t ext;
  cairo_text_extents(cr, label.c_str(), &ext);
  colour(cr, {0.35, 0.35, 0.38});
  const Vec2 at = label_at(ext.x_advance);
  cairo_move_to(cr, at.x, at.y);
  cairo_show_text(cr, label.c_str());
}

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
    grid_line(cr, {px, L.map_top}, {px, bottom}, w, [&](double text_width) {
      return Vec2{px - text_width / 2.0, bottom + 13.0};
    });
  }
  for (double w = std::ceil(v_min / step) * step; w <= v_max + 1e-9; w += step) {
    // Rotated: screen down is +x; otherwise screen down is -y.
    const double offset = L.rotated ? (w - v_min) : (v_max - w);
    const double py = std::round(L.map_top + offset * L.pixels_per_metre) + 0.5;
    grid_line(cr, {L.map_left, py}, {right, py}, w, [&](double text_width) {
      return Vec2{L.map_left - 5.0 - text_width, py + 3.5};
    });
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
    for (std::size_t i = 0; i < world.cylinders.size(); ++i) {
      const Circle& c = world.cylinders[i];
      if (is_wall(world, i, o) != walls || !finite(c.center) || !(c.radius > 0.0)) continue;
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

void draw_goal(cairo_t* cr, const RenderLayout& L, const World& world, double goal_radius, bool centre_only) {
  if (!finite(world.goal)) return;
  const Vec2 g = L.to_pixel(world.goal);
  cairo_new_path(cr);
  if (!centre_only) {
    cairo_arc(cr, g.x, g.y, goal_radius * L.pixels_per_metre, 0.0, 2.0 * std::numbers::pi);
    colour(cr, render_colours::goal, 0.08);
    cairo_fill_preserve(cr);
    stroke_dashed(cr, {6.0, 4.0}, 1.5, render_colours::goal, 0.85);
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
  stroke_dashed(cr, {4.0, 3.0}, 1.5, render_colours::start);  // the arrow below keeps its colour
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
    stroke_dashed(cr, {7.0, 4.0}, 1.6, render_colours::reference_path, 0.9);
  }
  if (o.global_path.size() >= 2) {
    move_line(cr, L, global_path_in_world(o));
    stroke_dashed(cr, {3.0, 3.0}, 1.8, render_colours::global_path, 0.9);
  }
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
    pen_path(cr, L, std::span(r.trajectory).subspan(i, j - i + 2), [](const Pose2& p) { return p.position(); });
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
  const auto line = [&](Rgb c, double width, double alpha, std::initializer_list<double> dash = {}) {
    cairo_move_to(cr, x + 2.0, y_mid);
    cairo_line_to(cr, x1 - 2.0, y_mid);
    stroke_dashed(cr, dash, width, c, alpha);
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
    case Swatch::reference_path: line(render_colours::reference_path, 1.6, 0.9, {7.0, 4.0}); break;
    case Swatch::global_path: line(render_colours::global_path, 1.8, 0.9, {3.0, 3.0}); break;
    case Swatch::start:
      cairo_rectangle(cr, xm - 7.0, y_mid - 6.0, 14.0, 12.0);
      stroke_dashed(cr, {4.0, 3.0}, 1.5, render_colours::start);
      break;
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
    case Swatch::valid_sample: line(render_colours::valid_sample, 1.2, 0.8); break;
    case Swatch::invalid_sample: line(render_colours::invalid_sample, 1.2, 0.9); break;
    case Swatch::chosen: line(render_colours::chosen, 2.6, 1.0); break;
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

}  // namespace

void draw(cairo_t* cr, const FullLayout& full, const World& world, const EpisodeResult* result,
          const RenderOptions& o) {
  const RenderLayout& L = full.layout;
  colour(cr, render_colours::background);
  cairo_paint(cr);
  if (o.draw_grid) draw_grid(cr, full);
  cairo_save(cr);
  cairo_rectangle(cr, L.map_left, L.map_top, L.map_width, L.map_height);
  cairo_clip(cr);
  draw_goal(cr, L, world, o.goal_radius, false);
  draw_cylinders(cr, L, world, o);
  draw_paths(cr, L, world, o);
  if (result) draw_trajectory(cr, L, *result, o);
  draw_rollouts(cr, L, o);
  draw_start(cr, L, world, o);
  draw_goal(cr, L, world, o.goal_radius, true);
  if (result) draw_end_body(cr, L, world, *result, o);
  cairo_restore(cr);
  draw_legend(cr, full);
}

}  // namespace ddpnav::render_detail
