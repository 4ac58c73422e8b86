#include "bench/world_list.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <set>

namespace ddpnav {
namespace {

namespace fs = std::filesystem;

// Guards against a typo such as gen:1-10000000000 turning into an endless sweep.
constexpr std::uint64_t kMaxExpandedWorlds = 10'000'000;

std::uint64_t parse_number(const std::string& text, const std::string& context) {
  if (text.empty() || !std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c); }))
    throw WorldSpecError("world spec '" + context + "': '" + text + "' is not a non-negative integer");
  if (text.size() > 19) throw WorldSpecError("world spec '" + context + "': '" + text + "' is too large");
  return std::stoull(text);
}

// Natural order: digit runs compare as numbers, so world_2.txt sorts before world_10.txt.
bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
      std::size_t i2 = i, j2 = j;
      while (i2 < a.size() && std::isdigit(static_cast<unsigned char>(a[i2]))) ++i2;
      while (j2 < b.size() && std::isdigit(static_cast<unsigned char>(b[j2]))) ++j2;
      std::string na = a.substr(i, i2 - i), nb = b.substr(j, j2 - j);
      na.erase(0, std::min(na.find_first_not_of('0'), na.size() - 1));
      nb.erase(0, std::min(nb.find_first_not_of('0'), nb.size() - 1));
      if (na.size() != nb.size()) return na.size() < nb.size();
      if (na != nb) return na < nb;
      i = i2;
      j = j2;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  if ((a.size() - i) != (b.size() - j)) return (a.size() - i) < (b.size() - j);
  return a < b;  // equal under natural order (e.g. leading zeros): fall back to plain order
}

std::vector<std::string> directory_worlds(const std::string& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file()) continue;
    const std::string ext = entry.path().extension().string();
    if (ext == ".txt" || ext == ".world") files.push_back(entry.path().string());
  }
  if (ec) throw WorldSpecError("world spec '" + dir + "': cannot list the directory: " + ec.message());
  if (files.empty()) throw WorldSpecError("world spec '" + dir + "': the directory holds no *.txt or *.world files");
  std::sort(files.begin(), files.end(), natural_less);
  return files;
}

}  // namespace

bool barn_world_exists(const std::string& barn_dir, int index) {
  if (barn_dir.empty() || index < 0) return false;
  const std::string n = std::to_string(index);
  const fs::path root(barn_dir);
  // The same places, in the same order, as load_world's barn:N (src/sim/world.cpp).
  for (const fs::path& p : {root / "worlds" / ("world_" + n + ".txt"), root / ("world_" + n + ".world"),
                            root / "jackal_helper" / "worlds" / "BARN" / ("world_" + n + ".world"),
                            root / "worlds" / "BARN" / ("world_" + n + ".world"), root / "gazebo" / ("world_" + n + ".world")}) {
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return true;
  }
  return false;
}

std::vector<std::uint64_t> parse_index_list(const std::string& list, const std::string& context) {
  std::vector<std::uint64_t> out;
  if (list.empty()) throw WorldSpecError("world spec '" + context + "': no index after the colon (e.g. barn:0-299)");
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = list.find(',', start);
    const std::string item = list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (item.empty()) throw WorldSpecError("world spec '" + context + "': empty item in the list");
    const std::size_t dash = item.find('-');
    if (dash == std::string::npos) {
      out.push_back(parse_number(item, context));
    } else {
      const std::uint64_t a = parse_number(item.substr(0, dash), context);
      const std::uint64_t b = parse_number(item.substr(dash + 1), context);
      if (b < a) throw WorldSpecError("world spec '" + context + "': range " + item + " runs backwards");
      if (b - a >= kMaxExpandedWorlds || out.size() + (b - a + 1) > kMaxExpandedWorlds)
        throw WorldSpecError("world spec '" + context + "': more than " + std::to_string(kMaxExpandedWorlds) +
                             " worlds");
      for (std::uint64_t i = a; i <= b; ++i) out.push_back(i);
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

WorldList expand_world_specs(const std::vector<std::string>& specs, const WorldListOptions& options) {
  if (specs.empty()) throw WorldSpecError("no worlds given (e.g. --worlds barn:0-299, gen:1-500 or a directory)");
  const BarnExistsFn exists =
      options.exists ? options.exists : [dir = options.barn_dir](int i) { return barn_world_exists(dir, i); };
  WorldList result;
  std::set<std::string> seen;
  std::vector<std::string> absent;
  auto add = [&](const std::string& name) {
    if (seen.insert(name).second) result.worlds.push_back(name);
  };
  for (const std::string& spec : specs) {
    std::error_code ec;
    if (spec.rfind("barn:", 0) == 0) {
      for (std::uint64_t i : parse_index_list(spec.substr(5), spec)) {
        if (i > 100000) throw WorldSpecError("world spec '" + spec + "': BARN index " + std::to_string(i) + " is too large");
        const std::string name = "barn:" + std::to_string(i);
        if (exists(static_cast<int>(i))) {
          add(name);
        } else if (std::find(absent.begin(), absent.end(), name) == absent.end()) {
          absent.push_back(name);
        }
      }
    } else if (spec.rfind("gen:", 0) == 0) {
      for (std::uint64_t i : parse_index_list(spec.substr(4), spec)) add("gen:" + std::to_string(i));
    } else if (fs::is_directory(spec, ec)) {
      for (const auto& f : directory_worlds(spec)) add(f);
    } else if (fs::is_regular_file(spec, ec)) {
      add(spec);
    } else {
      throw WorldSpecError("world spec '" + spec + "': not an existing file or directory, nor barn:LIST or gen:LIST");
    }
  }
  if (!absent.empty()) {
    if (!options.skip_missing) {
      throw WorldSpecError(std::to_string(absent.size()) + " BARN world(s) not found in '" + options.barn_dir +
                           "': " + compact_world_names(absent) +
                           " (point --barn-dir at a copy that has them, or list only the worlds you have)");
    }
    result.missing = absent;
  }
  if (result.worlds.empty()) throw WorldSpecError("the world specs expand to no world at all");
  return result;
}

std::string compact_world_names(const std::vector<std::string>& names) {
  // Group "prefix:N" names by prefix and fold consecutive numbers into ranges.
  std::vector<std::string> order;
  std::map<std::string, std::vector<std::uint64_t>> numbers;
  std::vector<std::string> others;
  for (const auto& n : names) {
    const auto colon = n.find(':');
    const std::string tail = colon == std::string::npos ? "" : n.substr(colon + 1);
    if (colon != std::string::npos && !tail.empty() && tail.size() < 19 &&
        std::all_of(tail.begin(), tail.end(), [](unsigned char c) { return std::isdigit(c); })) {
      const std::string prefix = n.substr(0, colon);
      if (!numbers.count(prefix)) order.push_back(prefix);
      numbers[prefix].push_back(std::stoull(tail));
    } else {
      others.push_back(n);
    }
  }
  std::string out;
  auto append = [&](const std::string& s) {
    if (!out.empty()) out += ' ';
    out += s;
  };
  for (const auto& prefix : order) {
    auto v = numbers[prefix];
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    std::string text = prefix + ":";
    for (std::size_t i = 0; i < v.size();) {
      std::size_t j = i;
      while (j + 1 < v.size() && v[j + 1] == v[j] + 1) ++j;
      if (i) text += ',';
      text += std::to_string(v[i]);
      if (j > i) {
        text += '-';
        text += std::to_string(v[j]);
      }
      i = j + 1;
    }
    append(text);
  }
  for (const auto& o : others) append(o);
  return out;
}

}  // namespace ddpnav
