// Validated YAML configuration: every value is read through a range check, and an error names the
// file, the key and the allowed range. One file per concern lives in the config directory.
#pragma once

#include <yaml-cpp/yaml.h>

#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace ddpnav {

/// Thrown for every configuration problem; what() names the file and key.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// `text` on one line (newlines and tabs become spaces), cut to `max_chars` with "..." when longer:
/// error messages quote user input, which may be a 10 MB line.
std::string one_line(const std::string& text, std::size_t max_chars = 80);

/// A view on one mapping inside a YAML file. Reads are range-checked; keys that are read are
/// remembered so that `unused_keys()` can report typos in the file.
class ConfigNode {
 public:
  ConfigNode() = default;
  ConfigNode(YAML::Node node, std::string file, std::string path = "");

  /// Parses a whole file. Throws ConfigError naming the file on a missing file or bad YAML.
  static ConfigNode load_file(const std::string& path);
  /// Parses YAML text (tests, embedded defaults); `origin` stands in for the file name in errors.
  static ConfigNode load_string(const std::string& yaml, const std::string& origin);

  bool has(const std::string& key) const;
  ConfigNode child(const std::string& key) const;

  /// Required numbers within [min, max]. NaN and inf are always rejected.
  double get_double(const std::string& key, double min, double max) const;
  int get_int(const std::string& key, int min, int max) const;
  bool get_bool(const std::string& key) const;
  std::string get_string(const std::string& key, const std::vector<std::string>& allowed = {}) const;
  std::vector<double> get_double_list(const std::string& key, double min, double max) const;

  /// Optional forms: the default is used when the key is absent, but a present value must be valid.
  double get_double_or(const std::string& key, double fallback, double min, double max) const;
  int get_int_or(const std::string& key, int fallback, int min, int max) const;
  bool get_bool_or(const std::string& key, bool fallback) const;

  /// Sets a value at a dotted path below this node ("schedule.exponent"), creating nothing: the key
  /// must already exist, so that an override with a typo fails loudly.
  void override_value(const std::string& dotted_key, const std::string& value);

  /// Dotted paths of scalar keys present in the file but never read.
  std::vector<std::string> unused_keys() const;
  /// Throws ConfigError naming the file and the first unused key (keys starting with one of
  /// `ignored_prefixes` excepted), with the nearest key that was read as a suggestion.
  void reject_unused_keys(const std::vector<std::string>& ignored_prefixes = {}) const;

  const std::string& file() const { return file_; }
  std::string qualified(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  /// The node as YAML text (for recording the configuration of a run).
  std::string dump() const;
  const YAML::Node& yaml() const { return node_; }

 private:
  YAML::Node value(const std::string& key) const;
  [[noreturn]] void fail(const std::string& key, const std::string& problem) const;

  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::shared_ptr<std::set<std::string>> read_keys_ = std::make_shared<std::set<std::string>>();
};

/// The configuration directory: one YAML file per concern (robot.yaml, plant.yaml, ddp.yaml, ...),
/// plus command-line overrides of the form "file.key.sub=value" (e.g. "ddp.schedule.exponent=1.4").
///
/// Every *.yaml file below the directory (plants/ included) is read once, when the store is built,
/// and every later `get` parses that text: a file edited or replaced while a sweep runs cannot reach
/// later episodes, so the configuration hash written in a sweep's header is the configuration every
/// episode used. Stores made by `clone` (one per worker thread) share the text, never re-reading it.
class ConfigStore {
 public:
  /// Reads the directory. Throws ConfigError naming the directory, or a *.yaml entry that is not a
  /// readable regular file.
  explicit ConfigStore(std::string directory = default_directory());

  /// The built-in directory of shipped defaults.
  static std::string default_directory();

  /// Applies "stem.dotted.key=value". Throws ConfigError if the file or key does not exist.
  void add_override(const std::string& assignment);
  /// The parsed file `stem`.yaml with overrides applied (cached). `stem` may name a subdirectory
  /// ("plants/gazebo").
  ConfigNode get(const std::string& stem) const;
  bool exists(const std::string& stem) const;
  /// Every stem present, sorted ("costmap", ..., "plants/gazebo", ...).
  std::vector<std::string> stems() const;
  /// A YAML file given by path outside the directory (a plant profile named as a file): read at
  /// the first call and kept, for this store and its clones, so it too is read only once.
  ConfigNode get_path(const std::string& path) const;
  /// The same files and overrides with nothing parsed yet: parsed nodes (yaml-cpp) and the
  /// read-key bookkeeping are not safe to share between threads, the file text is.
  ConfigStore clone() const;

  const std::string& directory() const { return directory_; }
  const std::vector<std::string>& overrides() const { return overrides_; }

 private:
  struct Files;
  ConfigStore(std::string directory, std::shared_ptr<Files> files);
  std::string path_of(const std::string& stem) const { return directory_ + "/" + stem + ".yaml"; }

  std::string directory_;
  std::shared_ptr<Files> files_;
  std::vector<std::string> overrides_;
  mutable std::map<std::string, ConfigNode> cache_;
};

}  // namespace ddpnav
