#include "sim/world.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>

#include "config/config.hpp"
#include "sim/generator.hpp"
#include "sim/world_files.hpp"

namespace ddpnav {

namespace fs = std::filesystem;

namespace barn {
std::vector<Circle> containment_cylinders() {
  // The world writer's loops: a back wall of 30 cylinders along y = 0.075 (x = -0.075 ... -4.425)
  // and two side walls of 33 along x = -0.075 and x = -4.425 (y = 0.225 ... 5.025). Coordinates
  // are computed from integers so that every world gets bit-identical values.
  std::vector<Circle> out;
  out.reserve(96);
  for (int i = 0; i < 30; ++i) out.push_back({{-0.075 - cell_size * i, 0.075}, cylinder_radius});
  for (int j = 0; j < 33; ++j) {
    const double y = 0.225 + cell_size * j;
    out.push_back({{-0.075, y}, cylinder_radius});
    out.push_back({{-4.425, y}, cylinder_radius});
  }
  return out;
}
}  // namespace barn

double harness_path_length(Vec2 start, const std::vector<Vec2>& path, Vec2 goal) {
  if (path.empty()) return distance(start, goal);
  double length = distance(start, path.front()) + distance(path.back(), goal);
  for (std::size_t i = 1; i < path.size(); ++i) length += distance(path[i - 1], path[i]);
  return length;
}

void set_reference_path(World& world, const std::vector<GridCell>& cells) {
  world.reference_cells = cells;
  world.reference_path.clear();
  world.reference_path.reserve(cells.size());
  for (const GridCell& c : cells) world.reference_path.push_back(barn::harness_position(c.row, c.col));
  world.path_length = harness_path_length(world.start.position(), world.reference_path, world.goal);
  world.optimal_time = world.path_length / barn::harness_speed;
}

void check_world(const World& world) {
  const auto finite = [](double v) { return std::isfinite(v); };
  const auto within_extent = [](double v) { return std::abs(v) <= kMaxWorldCoordinate; };
  if (!finite(world.start.x) || !finite(world.start.y) || !finite(world.start.yaw) || !finite(world.goal.x) ||
      !finite(world.goal.y))
    throw WorldError(world.name + ": start or goal is not finite");
  if (!within_extent(world.start.x) || !within_extent(world.start.y) || !within_extent(world.goal.x) ||
      !within_extent(world.goal.y))
    throw WorldError(world.name + ": start or goal lies outside +-" + std::to_string(static_cast<int>(kMaxWorldCoordinate)) + " m");
  if (!world.cylinder_kinds.empty() && world.cylinder_kinds.size() != world.cylinders.size())
    throw WorldError(world.name + ": cylinder_kinds does not match the number of cylinders");
  for (std::size_t i = 0; i < world.cylinders.size(); ++i) {
    const Circle& c = world.cylinders[i];
    if (!finite(c.center.x) || !finite(c.center.y) || !finite(c.radius) || c.radius <= 0.0)
      throw WorldError(world.name + ": cylinder " + std::to_string(i) + " has a non-finite position or a radius <= 0");
    if (!within_extent(c.center.x) || !within_extent(c.center.y) || c.radius > kMaxWorldCoordinate) {
      std::ostringstream s;
      s << world.name << ": cylinder " << i << " at (" << c.center.x << ", " << c.center.y << "), radius " << c.radius
        << " lies outside the allowed extent: coordinates and radius within +-" << kMaxWorldCoordinate << " m";
      throw WorldError(s.str());
    }
    if (distance(c.center, world.start.position()) <= c.radius) {
      std::ostringstream s;
      s << world.name << ": the start (" << world.start.x << ", " << world.start.y << ") lies inside cylinder " << i
        << " at (" << c.center.x << ", " << c.center.y << "), radius " << c.radius;
      throw WorldError(s.str());
    }
  }
}

World make_world_from_cylinders(std::vector<Circle> cylinders, std::string name, std::vector<Vec2> reference_path) {
  World w;
  w.name = std::move(name);
  w.cylinders = std::move(cylinders);
  w.reference_path = std::move(reference_path);
  w.path_length = harness_path_length(w.start.position(), w.reference_path, w.goal);
  w.optimal_time = w.path_length / barn::harness_speed;
  check_world(w);
  return w;
}

World make_containment_only_world() {
  World w = make_world_from_cylinders(barn::containment_cylinders(), "containment-only");
  w.cylinder_kinds.assign(w.cylinders.size(), CylinderKind::containment);
  return w;
}

namespace detail {

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t b = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > b) out.push_back(line.substr(b, i - b));
  }
  return out;
}

bool parse_double(std::string_view s, double& out) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(out);
}

bool parse_int(std::string_view s, int& out) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

int index_from_filename(const std::string& file, const std::string& prefix, const std::string& extension) {
  const std::string stem = fs::path(file).filename().string();
  if (stem.size() > prefix.size() + extension.size() && stem.compare(0, prefix.size(), prefix) == 0 &&
      stem.compare(stem.size() - extension.size(), extension.size(), extension) == 0) {
    int n = -1;
    if (parse_int(std::string_view(stem).substr(prefix.size(), stem.size() - prefix.size() - extension.size()), n) &&
        n >= 0)
      return n;
  }
  throw WorldError(file + ": cannot take the world index from the file name (expected " + prefix + "N" + extension +
                   ", which names its path file)");
}

std::vector<std::string> read_lines(const std::string& file) {
  if (!fs::is_regular_file(file)) throw WorldError(file + ": file not found");
  std::ifstream in(file);
  if (!in) throw WorldError(file + ": cannot open for reading");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(std::move(line));
  return lines;
}

bool is_blank_or_comment(std::string_view line) {
  for (char ch : line) {
    if (ch == '#') return true;
    if (ch != ' ' && ch != '\t' && ch != '\r') return false;
  }
  return true;
}

CylinderKind kind_from_position(Vec2 c) {
  if (c.y < 5.1) return CylinderKind::containment;
  const double row = (c.x + 4.425) / barn::cell_size;
  const bool border = std::abs(row) < 1e-3 || std::abs(row - (barn::grid_rows - 1)) < 1e-3;
  return border ? CylinderKind::border : CylinderKind::obstacle;
}

}  // namespace detail

namespace {

std::vector<GridCell> read_text_path(const std::string& file) {
  const std::vector<std::string> lines = detail::read_lines(file);
  std::vector<GridCell> cells;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (detail::is_blank_or_comment(lines[i])) continue;
    const auto where = [&] { return file + ":" + std::to_string(i + 1) + ": "; };
    const auto f = detail::split_fields(lines[i]);
    GridCell c;
    double xh = 0, yh = 0;
    if (f.size() < 4 || !detail::parse_int(f[0], c.row) || !detail::parse_int(f[1], c.col) ||
        !detail::parse_double(f[2], xh) || !detail::parse_double(f[3], yh))
      throw WorldError(where() + "expected 'row col x_harness y_harness x_geom y_geom', got '" + one_line(lines[i]) + "'");
    if (c.row < 0 || c.row >= barn::grid_rows || c.col < 0 || c.col >= barn::grid_cols)
      throw WorldError(where() + "cell (" + std::to_string(c.row) + ", " + std::to_string(c.col) +
                       ") is outside the 30 x 30 grid");
    const Vec2 h = barn::harness_position(c.row, c.col);
    if (std::abs(h.x - xh) > 1e-6 || std::abs(h.y - yh) > 1e-6)
      throw WorldError(where() + "x_harness, y_harness do not match 0.15 row - 4.575, 0.15 col + 5.075");
    cells.push_back(c);
  }
  if (cells.empty()) throw WorldError(file + ": the path has no points");
  return cells;
}

}  // namespace

World load_text_world(const std::string& world_file) {
  const std::vector<std::string> lines = detail::read_lines(world_file);
  World w;
  w.name = world_file;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (detail::is_blank_or_comment(lines[i])) continue;
    const auto where = [&] { return world_file + ":" + std::to_string(i + 1) + ": "; };
    const auto f = detail::split_fields(lines[i]);
    Circle c;
    int row = 0, col = 0;
    if (f.size() != 6 || !detail::parse_double(f[0], c.center.x) || !detail::parse_double(f[1], c.center.y) ||
        !detail::parse_double(f[2], c.radius) || f[3].size() != 1 || !detail::parse_int(f[4], row) ||
        !detail::parse_int(f[5], col))
      throw WorldError(where() + "expected 'x y radius kind row col', got '" + one_line(lines[i]) + "'");
    if (c.radius <= 0.0) throw WorldError(where() + "radius must be > 0, got " + one_line(std::string(f[2])));
    const char k = f[3][0];
    if (k != 'C' && k != 'B' && k != 'O')
      throw WorldError(where() + "kind must be C, B or O, got '" + one_line(std::string(f[3])) + "'");
    if (row < -1 || row >= barn::grid_rows || col < -1 || col >= barn::grid_cols)
      throw WorldError(where() + "row/col must be -1 (containment) or within the 30 x 30 grid");
    w.cylinders.push_back(c);
    w.cylinder_kinds.push_back(static_cast<CylinderKind>(k));
  }
  if (w.cylinders.empty()) throw WorldError(world_file + ": no cylinders in the file");

  const int index = detail::index_from_filename(world_file, "world_", ".txt");
  const fs::path path_file =
      fs::path(world_file).parent_path().parent_path() / "paths" / ("path_" + std::to_string(index) + ".txt");
  if (!fs::is_regular_file(path_file))
    throw WorldError(world_file + ": its reference path " + path_file.string() + " was not found (../paths from the worlds folder)");
  set_reference_path(w, read_text_path(path_file.string()));
  check_world(w);
  return w;
}

namespace {

bool has_suffix(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

World load_barn_index(const std::string& spec, const std::string& number, const std::string& barn_dir) {
  int index = -1;
  if (!detail::parse_int(number, index) || index < 0)
    throw WorldError(spec + ": expected barn:N with N a non-negative world index");
  if (barn_dir.empty())
    throw WorldError(spec + ": a BARN world needs the BARN directory (--barn-dir): the BARN Challenge checkout or its "
                            "plain-text copy");
  if (!fs::is_directory(barn_dir)) throw WorldError(spec + ": BARN directory " + barn_dir + " not found");
  const std::string n = std::to_string(index);
  const fs::path dir(barn_dir);
  const fs::path text = dir / "worlds" / ("world_" + n + ".txt");
  const std::vector<fs::path> gazebo = {
      dir / ("world_" + n + ".world"),
      dir / "jackal_helper" / "worlds" / "BARN" / ("world_" + n + ".world"),
      dir / "worlds" / "BARN" / ("world_" + n + ".world"),
      dir / "gazebo" / ("world_" + n + ".world"),
  };
  World w;
  std::string looked = text.string();
  if (fs::is_regular_file(text)) {
    w = load_text_world(text.string());
  } else {
    bool found = false;
    for (const fs::path& g : gazebo) {
      looked += ", " + g.string();
      if (fs::is_regular_file(g)) {
        w = load_gazebo_world(g.string());
        found = true;
        break;
      }
    }
    if (!found) throw WorldError(spec + ": no world " + n + " in " + barn_dir + " (looked for " + looked + ")");
  }
  w.name = "barn:" + n;
  return w;
}

}  // namespace

World load_world(const std::string& spec, const std::string& barn_dir) {
  if (spec.rfind("barn:", 0) == 0) return load_barn_index(spec, spec.substr(5), barn_dir);
  if (spec.rfind("gen:", 0) == 0) {
    const std::string s = spec.substr(4);
    std::uint64_t seed = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), seed);
    if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
      throw WorldError(spec + ": expected gen:SEED with SEED a non-negative integer");
    return generate_world(seed);
  }
  if (has_suffix(spec, ".txt")) return load_text_world(spec);
  if (has_suffix(spec, ".world")) return load_gazebo_world(spec);
  throw WorldError("'" + spec + "': not a world (expected barn:N, gen:SEED, a .txt text world or a .world Gazebo file)");
}

}  // namespace ddpnav
