// The original BARN Challenge form: a Gazebo SDF world (tinyxml2) and its NPY reference path.

#include <tinyxml2.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "config/config.hpp"
#include "sim/world.hpp"
#include "sim/world_files.hpp"

namespace ddpnav {

namespace fs = std::filesystem;

namespace {

/// The Python dict literal of an NPY header, e.g. {'descr': '<i8', 'fortran_order': False, 'shape': (43, 2), }.
struct NpyHeader {
  std::string descr;
  bool fortran_order = true;
  bool has_descr = false, has_order = false, has_shape = false;
  std::vector<std::size_t> shape;
};

class NpyHeaderParser {
 public:
  NpyHeaderParser(std::string_view text, const std::string& file) : s_(text), file_(file) {}

  NpyHeader parse() {
    NpyHeader h;
    skip();
    expect('{');
    while (true) {
      skip();
      if (peek() == '}') break;
      const std::string key = quoted();
      skip();
      expect(':');
      skip();
      if (key == "descr") {
        h.descr = quoted();
        h.has_descr = true;
      } else if (key == "fortran_order") {
        h.fortran_order = boolean();
        h.has_order = true;
      } else if (key == "shape") {
        h.shape = tuple();
        h.has_shape = true;
      } else {
        fail("unknown header key '" + key + "'");
      }
      skip();
      if (peek() == ',') {
        ++i_;
        continue;
      }
      skip();
      if (peek() != '}') fail("expected ',' or '}'");
    }
    if (!h.has_descr || !h.has_order || !h.has_shape) fail("the header lacks descr, fortran_order or shape");
    return h;
  }

 private:
  char peek() const { return i_ < s_.size() ? s_[i_] : '\0'; }
  void skip() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t')) ++i_;
  }
  void expect(char c) {
    if (peek() != c) fail(std::string("expected '") + c + "'");
    ++i_;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw WorldError(file_ + ": malformed NPY header (" + what + " at offset " + std::to_string(i_) + ")");
  }
  std::string quoted() {
    const char q = peek();
    if (q != '\'' && q != '"') fail("expected a quoted string");
    ++i_;
    const std::size_t b = i_;
    while (i_ < s_.size() && s_[i_] != q) ++i_;
    if (i_ >= s_.size()) fail("unterminated string");
    return std::string(s_.substr(b, i_++ - b));
  }
  bool boolean() {
    if (s_.substr(i_, 4) == "True") return i_ += 4, true;
    if (s_.substr(i_, 5) == "False") return i_ += 5, false;
    fail("expected True or False");
  }
  std::vector<std::size_t> tuple() {
    std::vector<std::size_t> out;
    expect('(');
    while (true) {
      skip();
      if (peek() == ')') break;
      std::size_t v = 0;
      const std::size_t b = i_;
      while (i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '9') v = v * 10 + static_cast<std::size_t>(s_[i_++] - '0');
      if (i_ == b || i_ - b > 12) fail("expected a dimension");
      out.push_back(v);
      skip();
      if (peek() == ',') ++i_;
      else if (peek() != ')') fail("expected ',' or ')'");
    }
    ++i_;
    return out;
  }

  std::string_view s_;
  const std::string& file_;
  std::size_t i_ = 0;
};

bool parse_pose(const tinyxml2::XMLElement* e, Pose2& pose) {
  if (!e || !e->GetText()) return false;
  const auto f = detail::split_fields(e->GetText());
  double v[6] = {0, 0, 0, 0, 0, 0};
  if (f.size() != 6) return false;
  for (int i = 0; i < 6; ++i)
    if (!detail::parse_double(f[static_cast<std::size_t>(i)], v[i])) return false;
  pose = {v[0], v[1], v[5]};
  return true;
}

bool parse_number(const tinyxml2::XMLElement* e, double& out) {
  if (!e || !e->GetText()) return false;
  const auto f = detail::split_fields(e->GetText());
  return f.size() == 1 && detail::parse_double(f[0], out);
}

const tinyxml2::XMLElement* child_path(const tinyxml2::XMLElement* e, std::initializer_list<const char*> names) {
  for (const char* n : names) {
    if (!e) return nullptr;
    e = e->FirstChildElement(n);
  }
  return e;
}

}  // namespace

NpyInt64Array read_npy_int64(const std::string& path) {
  if (!fs::is_regular_file(path)) throw WorldError(path + ": file not found");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw WorldError(path + ": cannot open for reading");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < 10 || std::memcmp(bytes.data(), "\x93NUMPY", 6) != 0)
    throw WorldError(path + ": not an NPY file (bad magic)");
  const auto u8 = [&](std::size_t i) { return static_cast<std::uint8_t>(bytes[i]); };
  const int major = u8(6), minor = u8(7);
  std::size_t header_len = 0, header_start = 0;
  if (major == 1) {
    header_len = u8(8) | (std::size_t(u8(9)) << 8);
    header_start = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) throw WorldError(path + ": truncated NPY header");
    header_len = u8(8) | (std::size_t(u8(9)) << 8) | (std::size_t(u8(10)) << 16) | (std::size_t(u8(11)) << 24);
    header_start = 12;
  } else {
    throw WorldError(path + ": unsupported NPY version " + std::to_string(major) + "." + std::to_string(minor));
  }
  if (minor != 0)
    throw WorldError(path + ": unsupported NPY version " + std::to_string(major) + "." + std::to_string(minor));
  if (header_start + header_len > bytes.size()) throw WorldError(path + ": truncated NPY header");
  std::string_view header(bytes.data() + header_start, header_len);
  while (!header.empty() && (header.back() == '\n' || header.back() == ' ')) header.remove_suffix(1);
  const NpyHeader h = NpyHeaderParser(header, path).parse();
  if (h.descr != "<i8") throw WorldError(path + ": dtype '" + one_line(h.descr) + "', expected '<i8' (little-endian int64)");
  if (h.fortran_order) throw WorldError(path + ": fortran_order is True, expected a C-order array");
  std::size_t count = 1;
  for (std::size_t d : h.shape) {
    if (d != 0 && count > (std::size_t(1) << 40) / d) throw WorldError(path + ": NPY shape too large");
    count *= d;
  }
  const std::size_t data_start = header_start + header_len;
  if (bytes.size() - data_start != count * 8)
    throw WorldError(path + ": data size " + std::to_string(bytes.size() - data_start) + " bytes does not match shape (" +
                     std::to_string(count) + " int64 values)");
  NpyInt64Array out;
  out.shape = h.shape;
  out.values.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    std::uint64_t v = 0;
    for (int b = 7; b >= 0; --b) v = (v << 8) | u8(data_start + 8 * i + static_cast<std::size_t>(b));
    out.values[i] = static_cast<std::int64_t>(v);
  }
  return out;
}

std::vector<GridCell> read_npy_path(const std::string& path) {
  const NpyInt64Array a = read_npy_int64(path);
  if (a.shape.size() != 2 || a.shape[1] != 2 || a.shape[0] == 0) {
    std::string s = "(";
    for (std::size_t i = 0; i < a.shape.size(); ++i) s += (i ? ", " : "") + std::to_string(a.shape[i]);
    throw WorldError(path + ": path shape " + s + "), expected (n, 2) with n >= 1");
  }
  std::vector<GridCell> cells(a.shape[0]);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const std::int64_t r = a.values[2 * i], c = a.values[2 * i + 1];
    if (r < 0 || r >= barn::grid_rows || c < 0 || c >= barn::grid_cols)
      throw WorldError(path + ": point " + std::to_string(i) + " (" + std::to_string(r) + ", " + std::to_string(c) +
                       ") is outside the 30 x 30 grid");
    cells[i] = {static_cast<int>(r), static_cast<int>(c)};
  }
  return cells;
}

World load_gazebo_world(const std::string& world_file) {
  if (!fs::is_regular_file(world_file)) throw WorldError(world_file + ": file not found");
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(world_file.c_str()) != tinyxml2::XML_SUCCESS)
    throw WorldError(world_file + ": malformed XML: " + one_line(doc.ErrorStr() ? doc.ErrorStr() : "unknown error", 200));
  const tinyxml2::XMLElement* sdf = doc.FirstChildElement("sdf");
  const tinyxml2::XMLElement* world_e = sdf ? sdf->FirstChildElement("world") : nullptr;
  if (!world_e) throw WorldError(world_file + ": no <sdf><world> element");

  // Models are defined once under <world> and their poses repeated under <state>: each model is
  // taken once, by name, and a state pose (which Gazebo applies on load) wins over the definition.
  struct Model {
    Pose2 pose;
    Vec2 offset;  // cylinder centre in the model frame (link and collision poses)
    double radius;
  };
  std::map<std::string, Model> models;
  std::vector<std::string> order;
  for (const auto* m = world_e->FirstChildElement("model"); m; m = m->NextSiblingElement("model")) {
    const char* name_attr = m->Attribute("name");
    const std::string name = name_attr ? name_attr : "";
    for (const auto* link = m->FirstChildElement("link"); link; link = link->NextSiblingElement("link")) {
      for (const auto* col = link->FirstChildElement("collision"); col; col = col->NextSiblingElement("collision")) {
        const auto* cyl = child_path(col, {"geometry", "cylinder"});
        if (!cyl) continue;
        double radius = 0.0;
        if (!parse_number(cyl->FirstChildElement("radius"), radius) || radius <= 0.0)
          throw WorldError(world_file + ": model '" + one_line(name) + "' (line " + std::to_string(cyl->GetLineNum()) +
                           "): cylinder without a positive <radius>");
        Pose2 model_pose, link_pose, col_pose;
        if (m->FirstChildElement("pose") && !parse_pose(m->FirstChildElement("pose"), model_pose))
          throw WorldError(world_file + ": model '" + one_line(name) + "' (line " + std::to_string(m->GetLineNum()) +
                           "): <pose> is not six numbers");
        if (link->FirstChildElement("pose") && !parse_pose(link->FirstChildElement("pose"), link_pose))
          throw WorldError(world_file + ": model '" + one_line(name) + "': link <pose> is not six numbers");
        if (col->FirstChildElement("pose") && !parse_pose(col->FirstChildElement("pose"), col_pose))
          throw WorldError(world_file + ": model '" + one_line(name) + "': collision <pose> is not six numbers");
        if (name.empty() || models.count(name))
          throw WorldError(world_file + ": model at line " + std::to_string(m->GetLineNum()) +
                           (name.empty() ? " has no name" : " repeats the name '" + one_line(name) + "'") +
                           " (one cylinder per named model expected)");
        models[name] = {model_pose, link_pose.compose(col_pose).position(), radius};
        order.push_back(name);
        break;
      }
      if (models.count(name)) break;
    }
  }
  if (const auto* state = world_e->FirstChildElement("state")) {
    for (const auto* m = state->FirstChildElement("model"); m; m = m->NextSiblingElement("model")) {
      const char* name_attr = m->Attribute("name");
      if (!name_attr) continue;
      auto it = models.find(name_attr);
      if (it == models.end()) continue;
      if (m->FirstChildElement("pose") && !parse_pose(m->FirstChildElement("pose"), it->second.pose))
        throw WorldError(world_file + ": <state> model '" + one_line(name_attr) + "': <pose> is not six numbers");
    }
  }
  if (order.empty()) throw WorldError(world_file + ": no model with a cylinder collision geometry");

  World w;
  w.name = world_file;
  for (const std::string& name : order) {
    const Model& m = models[name];
    const Circle c{m.pose.transform(m.offset), m.radius};
    w.cylinders.push_back(c);
    w.cylinder_kinds.push_back(detail::kind_from_position(c.center));
  }
  const int index = detail::index_from_filename(world_file, "world_", ".world");
  const fs::path npy = fs::path(world_file).parent_path() / "path_files" / ("path_" + std::to_string(index) + ".npy");
  if (!fs::is_regular_file(npy))
    throw WorldError(world_file + ": its reference path " + npy.string() + " was not found (path_files/ beside the world)");
  set_reference_path(w, read_npy_path(npy.string()));
  check_world(w);
  return w;
}

}  // namespace ddpnav
