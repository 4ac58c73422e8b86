// One source for every parameter (issue 14): the range written in a shipped YAML file's comment
// ("key: value   # unit, [lo, hi]") is the range the code enforces. For every such key a value just
// outside each end must be rejected, with an error that names the key and prints the same range.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "bench/episode_job.hpp"
#include "config/config.hpp"

namespace ddpnav {
namespace {

struct CommentRange {
  std::string stem, key, lo_text, hi_text;
  double lo = 0, hi = 0;
  int line = 0;
  bool or_zero = false;  // "0 or [lo, hi]": 0 is allowed too (the code checks [0, hi], then the gap)
};

bool parse_bound(const std::string& text, double& out) {
  if (text == "pi" || text == "-pi") {
    out = text[0] == '-' ? -M_PI : M_PI;
    return true;
  }
  std::size_t used = 0;
  try {
    out = std::stod(text, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == text.size();
}

/// The documented ranges of one file, with each key's dotted path taken from the indentation.
std::vector<CommentRange> ranges_in(const std::filesystem::path& file, const std::string& stem) {
  static const std::regex line_re(R"(^( *)([A-Za-z_][A-Za-z_0-9]*):\s*([^#\s][^#]*?)?\s*(#.*)?$)");
  static const std::regex range_re(R"(\[\s*(-?[0-9.eE+-]+|-?pi)\s*,\s*(-?[0-9.eE+-]+|-?pi)\s*\])");
  std::vector<CommentRange> out;
  std::vector<std::pair<std::size_t, std::string>> parents;  // (indent, key)
  std::ifstream in(file);
  int number = 0;
  for (std::string line; std::getline(in, line);) {
    ++number;
    std::smatch m;
    if (!std::regex_match(line, m, line_re)) continue;
    const std::size_t indent = m[1].length();
    while (!parents.empty() && parents.back().first >= indent) parents.pop_back();
    std::string path;
    for (const auto& p : parents) path += p.second + ".";
    path += m[2].str();
    if (!m[3].matched) {  // a section
      parents.emplace_back(indent, m[2].str());
      continue;
    }
    // The key's range is the comment's last bracket ("paper code |w| in [0.5, 1]; [0.05, 10]").
    const std::string comment = m[4].str();
    std::smatch r;
    for (auto it = std::sregex_iterator(comment.begin(), comment.end(), range_re); it != std::sregex_iterator(); ++it)
      r = *it;
    if (r.empty()) continue;
    CommentRange c{stem, path, r[1].str(), r[2].str()};
    c.line = number;
    c.or_zero = comment.find("0 or [") != std::string::npos;
    if (parse_bound(c.lo_text, c.lo) && parse_bound(c.hi_text, c.hi)) out.push_back(c);
  }
  return out;
}

std::string number_text(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

bool close(double a, double b) { return std::abs(a - b) <= 1e-6 * std::max(1.0, std::abs(b)); }

/// The error for `key` set to `value`, or "" when the configuration is accepted.
std::string error_for(const CommentRange& c, double value) {
  ConfigStore store;
  // A plant profile is validated when it is the one selected.
  if (c.stem.starts_with("plants/")) store.add_override("plant.profile=" + c.stem.substr(7));
  store.add_override(c.stem + "." + c.key + "=" + number_text(value));
  try {
    validate_configuration(store);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigRanges, CommentsMatchTheCode) {
  // Every shipped file: the top-level ones and the plant profiles (plants/NAME.yaml).
  std::vector<CommentRange> all;
  std::set<std::string> files;
  for (const std::string sub : {"", "plants/"})
    for (const auto& entry : std::filesystem::directory_iterator(ConfigStore::default_directory() + "/" + sub))
      if (entry.path().extension() == ".yaml") {
        const std::string stem = sub + entry.path().stem().string();
        for (const auto& c : ranges_in(entry.path(), stem)) all.push_back(c), files.insert(stem);
      }
  ASSERT_GT(all.size(), 280u) << "the shipped files document ranges in their comments";
  for (const char* stem : {"ddp", "dwa", "mppi", "log_mppi", "navigation", "robot", "plant", "lidar", "plants/gazebo",
                           "plants/field", "plants/ideal", "plants/ode"})
    EXPECT_TRUE(files.count(stem)) << stem << ".yaml documents no range";
  static const std::regex printed_re(R"(range \[([^,\]]+), ([^\]]+)\])");
  for (const auto& c : all) {
    const bool integral = std::floor(c.lo) == c.lo && std::floor(c.hi) == c.hi;
    const double below = integral ? c.lo - 1.0 : c.lo - 1e-6 * std::abs(c.lo) - 1e-9;
    const double above = integral ? c.hi + 1.0 : c.hi + 1e-6 * std::abs(c.hi) + 1e-9;
    const std::string where = c.stem + ".yaml:" + std::to_string(c.line) + " " + c.key + " [" + c.lo_text + ", " + c.hi_text + "]";
    for (const double v : {below, above}) {
      const std::string what = error_for(c, v);
      if (what.empty()) {
        ADD_FAILURE() << where << ": " << v << " is accepted";
        continue;
      }
      EXPECT_NE(what.find("'" + c.key + "'"), std::string::npos) << where << ": " << v << " is rejected for another key: " << what;
      if (c.or_zero && v == below) continue;  // rejected by the gap check, which prints no range
      std::smatch m;
      double lo = 0, hi = 0;
      if (!std::regex_search(what, m, printed_re) || !parse_bound(m[1].str(), lo) || !parse_bound(m[2].str(), hi)) {
        ADD_FAILURE() << where << ": " << v << " is rejected for another reason: " << what;
        continue;
      }
      EXPECT_TRUE(close(lo, c.or_zero ? 0.0 : c.lo) && close(hi, c.hi)) << where << ": the code enforces " << m[0].str();
    }
  }
}

}  // namespace
}  // namespace ddpnav
