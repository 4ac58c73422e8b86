// Pictures of worlds and episodes: the public entry points and the PNG / SVG surfaces. What goes
// where is render_layout.cpp's, the painting render_draw.cpp's.
#include "render/renderer.hpp"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>

#include "render/render_layout.hpp"

namespace ddpnav {
namespace {

using render_detail::FullLayout;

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
  const FullLayout full = render_detail::make_layout(world, result, options);
  const RenderLayout& L = full.layout;
  if (fmt == Format::png) {
    std::unique_ptr<cairo_surface_t, SurfaceDeleter> surface(
        cairo_image_surface_create(CAIRO_FORMAT_RGB24, L.width, L.height));
    if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS)
      fail("PNG", path, cairo_surface_status(surface.get()));
    {
      std::unique_ptr<cairo_t, ContextDeleter> cr(cairo_create(surface.get()));
      render_detail::draw(cr.get(), full, world, result, options);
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
    render_detail::draw(cr.get(), full, world, result, options);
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
  return render_detail::make_layout(world, result, options).layout;
}

void render_episode(const World& world, const EpisodeResult& result, const RenderOptions& options,
                    const std::string& path) {
  render(world, &result, options, path);
}

RenderOptions harness_render_options(const SimulationConfig& simulation) {
  RenderOptions o;
  o.body = simulation.body_geometry.body().envelope();  // drawn as its envelope; the harness tests the parts
  o.goal_radius = simulation.goal_tolerance;
  return o;
}

void render_world(const World& world, const RenderOptions& options, const std::string& path) {
  render(world, nullptr, options, path);
}

}  // namespace ddpnav
