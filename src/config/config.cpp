#include "config/config.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <mutex>
#include <fstream>
#include <sstream>

namespace ddpnav {

std::string one_line(const std::string& text, std::size_t max_chars) {
  std::string out;
  for (char c : text) {
    if (out.size() >= max_chars) return out + "...";
    out += (c == '\n' || c == '\r' || c == '\t') ? ' ' : c;
  }
  return out;
}

namespace {

std::string range_text(double min, double max) {
  std::ostringstream s;
  s.precision(12);  // 1048576 prints whole, not as 1.04858e+06
  s << "[" << min << ", " << max << "]";
  return s.str();
}

void collect_scalar_paths(const YAML::Node& node, const std::string& prefix, std::vector<std::string>& out) {
  if (node.IsMap()) {
    for (const auto& kv : node) {
      const std::string key = kv.first.Scalar();
      collect_scalar_paths(kv.second, prefix.empty() ? key : prefix + "." + key, out);
    }
  } else {
    out.push_back(prefix);
  }
}

// yaml-cpp accepts complex keys ({[a]: 1}) and keeps the first of two equal keys, silently dropping
// the second; both are user errors here, since a config key is a name and must say one thing.
void check_keys(const YAML::Node& node, const std::string& origin, const std::string& prefix) {
  if (node.IsSequence()) {
    for (const auto& item : node) check_keys(item, origin, prefix);
    return;
  }
  if (!node.IsMap()) return;
  std::set<std::string> seen;
  for (const auto& kv : node) {
    if (!kv.first.IsScalar())
      throw ConfigError(origin + ": a key" + (prefix.empty() ? "" : " under '" + prefix + "'") +
                        " is not a plain name (complex YAML keys are not allowed)");
    const std::string key = kv.first.Scalar();
    const std::string path = prefix.empty() ? key : prefix + "." + key;
    if (!seen.insert(key).second) throw ConfigError(origin + ": key '" + path + "' appears twice");
    check_keys(kv.second, origin, path);
  }
}

YAML::Node parse_root(const std::string& yaml, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin + ": invalid YAML: " + one_line(e.what()));
  }
  if (!root.IsMap()) throw ConfigError(origin + ": expected a mapping of keys at the top level");
  check_keys(root, origin, "");
  return root;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

ConfigNode::ConfigNode(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

namespace {

std::string read_whole_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw ConfigError(path + ": configuration file not found");
  if (!std::filesystem::is_regular_file(path, ec)) throw ConfigError(path + ": not a regular file");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) throw ConfigError(path + ": cannot read the configuration file");
  return text.str();
}

}  // namespace

ConfigNode ConfigNode::load_file(const std::string& path) {
  return ConfigNode(parse_root(read_whole_file(path), path), path);
}

ConfigNode ConfigNode::load_string(const std::string& yaml, const std::string& origin) {
  return ConfigNode(parse_root(yaml, origin), origin);
}

void ConfigNode::fail(const std::string& key, const std::string& problem) const {
  throw ConfigError(file_ + ": key '" + qualified(key) + "': " + problem);
}

bool ConfigNode::has(const std::string& key) const { return node_.IsMap() && node_[key].IsDefined(); }

YAML::Node ConfigNode::value(const std::string& key) const {
  if (!node_.IsMap()) fail(key, "parent is not a mapping");
  YAML::Node v = node_[key];
  if (!v.IsDefined()) fail(key, "missing");
  read_keys_->insert(qualified(key));
  return v;
}

ConfigNode ConfigNode::child(const std::string& key) const {
  YAML::Node v = value(key);
  if (!v.IsMap()) fail(key, "expected a mapping");
  ConfigNode c(v, file_, qualified(key));
  c.read_keys_ = read_keys_;
  return c;
}

double ConfigNode::get_double(const std::string& key, double min, double max) const {
  YAML::Node v = value(key);
  double d;
  try {
    if (!v.IsScalar()) fail(key, "expected a number");
    d = v.as<double>();
  } catch (const YAML::Exception&) {
    fail(key, "expected a number, got '" + v.Scalar() + "'");
  }
  if (!std::isfinite(d) || d < min || d > max)
    fail(key, "value " + v.Scalar() + " outside the allowed range " + range_text(min, max));
  return d;
}

int ConfigNode::get_int(const std::string& key, int min, int max) const {
  YAML::Node v = value(key);
  long long i;
  try {
    if (!v.IsScalar()) fail(key, "expected an integer");
    i = v.as<long long>();
  } catch (const YAML::Exception&) {
    fail(key, "expected an integer, got '" + v.Scalar() + "'");
  }
  if (i < min || i > max) fail(key, "value " + v.Scalar() + " outside the allowed range " + range_text(min, max));
  return static_cast<int>(i);
}

bool ConfigNode::get_bool(const std::string& key) const {
  YAML::Node v = value(key);
  try {
    return v.as<bool>();
  } catch (const YAML::Exception&) {
    fail(key, "expected true or false, got '" + (v.IsScalar() ? v.Scalar() : std::string("a non-scalar")) + "'");
  }
}

std::string ConfigNode::get_string(const std::string& key, const std::vector<std::string>& allowed) const {
  YAML::Node v = value(key);
  if (!v.IsScalar()) fail(key, "expected a string");
  std::string s = v.Scalar();
  if (!allowed.empty()) {
    bool ok = false;
    std::string list;
    for (const auto& a : allowed) {
      ok = ok || a == s;
      list += (list.empty() ? "" : ", ") + a;
    }
    if (!ok) fail(key, "value '" + s + "' not one of {" + list + "}");
  }
  return s;
}

std::vector<double> ConfigNode::get_double_list(const std::string& key, double min, double max) const {
  YAML::Node v = value(key);
  if (!v.IsSequence()) fail(key, "expected a list of numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    double d;
    try {
      d = v[i].as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "element " + std::to_string(i) + " is not a number");
    }
    if (!std::isfinite(d) || d < min || d > max)
      fail(key, "element " + std::to_string(i) + " = " + v[i].Scalar() + " outside the allowed range " +
                    range_text(min, max));
    out.push_back(d);
  }
  return out;
}

// An optional key that is absent is still a known key: reject_unused_keys can suggest it for a typo.
double ConfigNode::get_double_or(const std::string& key, double fallback, double min, double max) const {
  read_keys_->insert(qualified(key));
  return has(key) ? get_double(key, min, max) : fallback;
}
int ConfigNode::get_int_or(const std::string& key, int fallback, int min, int max) const {
  read_keys_->insert(qualified(key));
  return has(key) ? get_int(key, min, max) : fallback;
}
bool ConfigNode::get_bool_or(const std::string& key, bool fallback) const {
  read_keys_->insert(qualified(key));
  return has(key) ? get_bool(key) : fallback;
}

void ConfigNode::override_value(const std::string& dotted_key, const std::string& text) {
  YAML::Node current;
  current.reset(node_);
  std::string remaining = dotted_key;
  while (true) {
    const auto dot = remaining.find('.');
    const std::string part = remaining.substr(0, dot);
    if (!current.IsMap() || !current[part].IsDefined())
      throw ConfigError(file_ + ": cannot override '" + dotted_key + "': no key '" + part + "' in this file");
    if (dot == std::string::npos) {
      if (current[part].IsMap()) throw ConfigError(file_ + ": cannot override '" + dotted_key + "': it is a section");
      YAML::Node value;
      try {
        value = YAML::Load(text);
      } catch (const YAML::Exception& e) {
        throw ConfigError(file_ + ": cannot override '" + dotted_key + "': value '" + one_line(text) +
                          "' is not valid YAML (" + one_line(e.msg) + ")");
      }
      check_keys(value, file_ + " (override of '" + dotted_key + "')", dotted_key);
      current[part] = value;
      return;
    }
    current.reset(current[part]);  // reset(), not operator=, which would overwrite the parent's value
    remaining = remaining.substr(dot + 1);
  }
}

std::vector<std::string> ConfigNode::unused_keys() const {
  std::vector<std::string> all, unused;
  collect_scalar_paths(node_, path_, all);
  for (const auto& k : all)
    if (!read_keys_->count(k)) unused.push_back(k);
  return unused;
}

void ConfigNode::reject_unused_keys(const std::vector<std::string>& ignored_prefixes) const {
  std::vector<std::string> unknown;
  for (const auto& key : unused_keys()) {
    bool ignored = false;
    for (const auto& p : ignored_prefixes) ignored = ignored || key.rfind(p, 0) == 0;
    if (!ignored) unknown.push_back(key);
  }
  if (unknown.empty()) return;
  // The nearest key that was read is the likely intended one (a typo or a misplaced section).
  const std::string& key = unknown.front();
  std::string best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (const auto& known : *read_keys_) {
    const std::size_t d = edit_distance(key, known);
    if (d < best_distance) best_distance = d, best = known;
  }
  std::string msg = file_ + ": unknown key '" + one_line(key) + "'";
  if (!best.empty() && best_distance <= std::max<std::size_t>(3, key.size() / 3)) msg += " (did you mean '" + best + "'?)";
  if (unknown.size() > 1) msg += " and " + std::to_string(unknown.size() - 1) + " more unknown key(s)";
  throw ConfigError(msg);
}

std::string ConfigNode::dump() const {
  YAML::Emitter e;
  e << node_;
  return e.c_str();
}

struct ConfigStore::Files {
  std::map<std::string, std::string> text;  // stem -> file content, read at construction
  std::mutex external_mutex;                 // clones on other threads share `external`
  std::map<std::string, std::string> external;
};

ConfigStore::ConfigStore(std::string directory) : directory_(std::move(directory)), files_(std::make_shared<Files>()) {
  std::error_code ec;
  if (!std::filesystem::is_directory(directory_, ec))
    throw ConfigError(directory_ + ": configuration directory not found");
  std::filesystem::recursive_directory_iterator it(directory_, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    const std::filesystem::path& p = it->path();
    if (p.extension() != ".yaml") continue;
    // A directory named x.yaml is an error only once something asks for x (as before).
    std::error_code type_ec;
    if (it->is_directory(type_ec)) {
      it.disable_recursion_pending();
      continue;
    }
    std::string stem = std::filesystem::relative(p, directory_, ec).replace_extension().generic_string();
    if (ec) break;
    files_->text.emplace(std::move(stem), read_whole_file(p.string()));
  }
  if (ec) throw ConfigError(directory_ + ": cannot list the configuration directory: " + ec.message());
}

ConfigStore::ConfigStore(std::string directory, std::shared_ptr<Files> files)
    : directory_(std::move(directory)), files_(std::move(files)) {}

ConfigStore ConfigStore::clone() const {
  ConfigStore copy(directory_, files_);
  copy.overrides_ = overrides_;
  return copy;
}

std::string ConfigStore::default_directory() {
#ifdef DDPNAV_CONFIG_DIR
  return DDPNAV_CONFIG_DIR;
#else
  return "config";
#endif
}

bool ConfigStore::exists(const std::string& stem) const { return files_->text.count(stem) > 0; }

std::vector<std::string> ConfigStore::stems() const {
  std::vector<std::string> out;
  for (const auto& [stem, text] : files_->text) out.push_back(stem);
  return out;  // std::map: already sorted
}

ConfigNode ConfigStore::get_path(const std::string& path) const {
  std::lock_guard<std::mutex> lock(files_->external_mutex);
  auto it = files_->external.find(path);
  if (it == files_->external.end()) it = files_->external.emplace(path, read_whole_file(path)).first;
  return ConfigNode::load_string(it->second, path);
}

void ConfigStore::add_override(const std::string& assignment) {
  const auto eq = assignment.find('=');
  const auto dot = assignment.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq)
    throw ConfigError("--set '" + assignment + "': expected FILE.KEY=VALUE, e.g. ddp.schedule.exponent=1.4");
  const std::string stem = assignment.substr(0, dot);
  if (!exists(stem)) {
    if (!std::filesystem::exists(path_of(stem)))
      throw ConfigError("--set '" + assignment + "': no configuration file " + stem + ".yaml in " + directory_);
    get(stem);  // throws why it was not read (not a regular file, or created since)
  }
  // Validate now so a typo fails before any work starts, on a parse of its own: a node from get()
  // shares its YAML with the cache and with what callers were given (yaml-cpp nodes are references).
  ConfigNode probe = ConfigNode::load_string(files_->text.at(stem), path_of(stem));
  probe.override_value(assignment.substr(dot + 1, eq - dot - 1), assignment.substr(eq + 1));
  overrides_.push_back(assignment);
  cache_.erase(stem);
}

ConfigNode ConfigStore::get(const std::string& stem) const {
  auto it = cache_.find(stem);
  if (it != cache_.end()) return it->second;
  const auto text = files_->text.find(stem);
  if (text == files_->text.end()) {
    read_whole_file(path_of(stem));  // throws the reason: missing, or not a regular file
    throw ConfigError(path_of(stem) + ": created after the configuration directory was read");
  }
  ConfigNode node = ConfigNode::load_string(text->second, path_of(stem));
  for (const auto& o : overrides_) {
    const auto dot = o.find('.');
    const auto eq = o.find('=');
    if (o.substr(0, dot) == stem) node.override_value(o.substr(dot + 1, eq - dot - 1), o.substr(eq + 1));
  }
  cache_.emplace(stem, node);
  return node;
}

}  // namespace ddpnav
