// One declaration per parameter (the idea of OMPL's declareParams / GenericParam, in our own form):
// a table entry holds the YAML key, the struct member it fills and the allowed range, and reading a
// section is walking its table; so is checking a hand-built struct (check_params), so the range a
// file is held to and the one code is held to cannot differ. The structs filled this way carry no
// default values (members are zero until read), so nothing in the code can drift from the shipped
// YAML files; tests and tools take their values from those files or set them explicitly.
#pragma once

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "config/config.hpp"

namespace ddpnav {

template <class S>
struct Param {
  /// A number (double or int, read within [min, max]), a flag, or a double reached through an
  /// accessor (a member of a member, e.g. collision_body.length).
  using Member = std::variant<double S::*, int S::*, bool S::*, double& (*)(S&)>;
  /// The key below the section; a dotted key ("slip.yaw_rate_efficiency") reads from a child
  /// mapping, so one table can cover a struct filled from several sections.
  std::string key;
  Member member;
  double min = 0.0;
  double max = 0.0;
  /// For a bool member: the words the key may hold (e.g. {"world", "heading"}) and the one that
  /// means true; no words: the key is true or false.
  std::vector<std::string> words = {};
  std::string true_word = {};
  /// An optional key: absent, the member takes `fallback` (the declaration is still the one place).
  bool optional = false;
  double fallback = 0.0;
};

template <class S>
using ParamTable = std::vector<Param<S>>;

namespace param_detail {

// Recursion rather than a loop that reassigns a ConfigNode: assigning a YAML::Node writes into the
// node it refers to (yaml-cpp's value semantics), which would overwrite the parsed file.
template <class S>
void read_one(const ConfigNode& node, const Param<S>& p, const std::string& key, S& out) {
  if (const std::size_t dot = key.find('.'); dot != std::string::npos) {
    read_one(node.child(key.substr(0, dot)), p, key.substr(dot + 1), out);
    return;
  }
  if (const auto* d = std::get_if<double S::*>(&p.member)) {
    out.*(*d) = p.optional ? node.get_double_or(key, p.fallback, p.min, p.max) : node.get_double(key, p.min, p.max);
  } else if (const auto* i = std::get_if<int S::*>(&p.member)) {
    const int lo = static_cast<int>(p.min), hi = static_cast<int>(p.max);
    out.*(*i) = p.optional ? node.get_int_or(key, static_cast<int>(p.fallback), lo, hi) : node.get_int(key, lo, hi);
  } else if (const auto* b = std::get_if<bool S::*>(&p.member)) {
    out.*(*b) = p.words.empty() ? node.get_bool(key) : node.get_string(key, p.words) == p.true_word;
  } else {
    std::get<double& (*)(S&)>(p.member)(out) = node.get_double(key, p.min, p.max);
  }
}

}  // namespace param_detail

/// Reads every key of `table` from `section` into `out` (each key required unless declared
/// optional, and range-checked; a bad value throws ConfigError naming the file, key and range).
template <class S>
void read_params(const ConfigNode& section, const ParamTable<S>& table, S& out) {
  for (const Param<S>& p : table) param_detail::read_one(section, p, p.key, out);
}

/// A struct value-initialised (every member zero) and filled from `section`.
template <class S>
S read_params(const ConfigNode& section, const ParamTable<S>& table) {
  S out{};
  read_params(section, table, out);
  return out;
}

/// Checks a struct built in code against the same declarations: throws std::invalid_argument
/// "WHAT: KEY = VALUE outside [MIN, MAX]" for the first number that is not finite or out of range.
template <class S>
void check_params(const ParamTable<S>& table, const S& value, const std::string& what) {
  S& v = const_cast<S&>(value);  // the accessors take S&; nothing is written
  for (const Param<S>& p : table) {
    double x = 0.0;
    if (const auto* d = std::get_if<double S::*>(&p.member)) x = v.*(*d);
    else if (const auto* i = std::get_if<int S::*>(&p.member)) x = v.*(*i);
    else if (const auto* f = std::get_if<double& (*)(S&)>(&p.member)) x = (*f)(v);
    else continue;  // flags have no range
    if (!std::isfinite(x) || x < p.min || x > p.max) {
      char buf[160];
      std::snprintf(buf, sizeof buf, " = %.9g outside [%.9g, %.9g]", x, p.min, p.max);
      throw std::invalid_argument(what + ": " + p.key + buf);
    }
  }
}

}  // namespace ddpnav
