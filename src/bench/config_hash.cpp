#include "bench/config_hash.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>

#include "sim/simulation_config.hpp"

namespace ddpnav {
namespace {

bool is_decimal_integer(const std::string& s) {
  std::size_t i = (!s.empty() && (s[0] == '-' || s[0] == '+')) ? 1 : 0;
  if (i >= s.size()) return false;
  return std::all_of(s.begin() + static_cast<std::ptrdiff_t>(i), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

// YAML 1.2 core float syntax, without .inf/.nan (JSON cannot hold them; they stay text).
bool is_decimal_float(const std::string& s) {
  if (s.empty()) return false;
  bool digit = false;
  for (unsigned char c : s) {
    if (std::isdigit(c)) digit = true;
    else if (c != '-' && c != '+' && c != '.' && c != 'e' && c != 'E') return false;
  }
  return digit;
}

nlohmann::json scalar_to_json(const YAML::Node& node) {
  const std::string& s = node.Scalar();
  if (node.Tag() == "!") return s;  // quoted in the file: the author meant text
  if (s == "~" || s == "null" || s == "Null" || s == "NULL") return nullptr;
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  if (is_decimal_integer(s)) {
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    if (errno == 0 && end && *end == '\0') return v;
  }
  if (is_decimal_float(s)) {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end && *end == '\0' && std::isfinite(v)) return v;
  }
  return s;
}

void flatten_into(const nlohmann::json& j, const std::string& prefix,
                  std::vector<std::pair<std::string, nlohmann::json>>& out) {
  if (j.is_object() && !j.empty()) {
    for (auto it = j.begin(); it != j.end(); ++it) flatten_into(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
  } else {
    out.emplace_back(prefix, j);
  }
}

}  // namespace

std::uint64_t fnv1a64(std::string_view text, std::uint64_t basis) {
  std::uint64_t h = basis;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string hex64(std::uint64_t value) {
  static const char* digits = "0123456789abcdef";
  std::string s(16, '0');
  for (int i = 15; i >= 0; --i) {
    s[static_cast<std::size_t>(i)] = digits[value & 0xf];
    value >>= 4;
  }
  return s;
}

nlohmann::json yaml_to_json(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Map: {
      nlohmann::json obj = nlohmann::json::object();
      for (const auto& kv : node) obj[kv.first.Scalar()] = yaml_to_json(kv.second);
      return obj;
    }
    case YAML::NodeType::Sequence: {
      nlohmann::json arr = nlohmann::json::array();
      for (const auto& item : node) arr.push_back(yaml_to_json(item));
      return arr;
    }
    case YAML::NodeType::Scalar:
      return scalar_to_json(node);
    default:
      return nullptr;
  }
}

nlohmann::json configuration_json(const ConfigStore& store) {
  nlohmann::json config = nlohmann::json::object();
  for (const auto& stem : store.stems())  // the top-level files; plants/ enters as plant_profile below
    if (stem.find('/') == std::string::npos) config[stem] = yaml_to_json(store.get(stem).yaml());
  // The plant profile plant.yaml names lives in plants/ (or anywhere, as a file): record its
  // content too, so that two sweeps on different plants never share a hash.
  if (config.contains("plant") && config["plant"].contains("profile")) {
    const std::string profile = store.get("plant").get_string("profile");
    config["plant_profile"] = {{"name", profile},
                               {"content", yaml_to_json(load_plant_profile(store, profile, "plant.yaml: key 'profile'").yaml())}};
  }
  return config;
}

std::string configuration_hash(const nlohmann::json& config, const std::string& program_version) {
  // nlohmann::json objects are key-sorted maps, so dump() is canonical.
  const nlohmann::json canonical = {{"config", config}, {"version", program_version}};
  return hex64(fnv1a64(canonical.dump()));
}

std::vector<std::pair<std::string, nlohmann::json>> flatten_json(const nlohmann::json& object) {
  std::vector<std::pair<std::string, nlohmann::json>> out;
  flatten_into(object, "", out);
  return out;
}

std::vector<std::string> configuration_differences(const nlohmann::json& a, const nlohmann::json& b, std::size_t limit) {
  std::map<std::string, nlohmann::json> fa, fb;
  for (auto& [k, v] : flatten_json(a)) fa[k] = v;
  for (auto& [k, v] : flatten_json(b)) fb[k] = v;
  std::vector<std::string> out;
  auto emit = [&](const std::string& line) {
    if (out.size() < limit) out.push_back(line);
  };
  for (const auto& [k, v] : fa) {
    auto it = fb.find(k);
    if (it == fb.end()) emit(k + ": " + v.dump() + " -> (absent)");
    else if (it->second != v) emit(k + ": " + v.dump() + " -> " + it->second.dump());
  }
  for (const auto& [k, v] : fb)
    if (!fa.count(k)) emit(k + ": (absent) -> " + v.dump());
  return out;
}

}  // namespace ddpnav
