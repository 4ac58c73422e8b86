// One declaration per parameter (the idea of OMPL's declareParams / GenericParam, in our own form):
// a table entry holds the YAML key, the struct member it fills and the allowed range, and reading a
// section is walking its table. The structs filled this way carry no default values, so nothing in
// the code can drift from the shipped YAML files; tests and tools take their values from those files.
#pragma once

#include <string>
#include <variant>
#include <vector>

#include "config/config.hpp"

namespace ddpnav {

template <class S>
struct Param {
  /// Numbers are read as doubles or ints in [min, max]; a bool ignores the range.
  using Member = std::variant<double S::*, int S::*, bool S::*>;
  std::string key;
  Member member;
  double min = 0.0;
  double max = 0.0;
};

template <class S>
using ParamTable = std::vector<Param<S>>;

/// Reads every key of `table` from `section` into `out` (each key required and range-checked; a
/// bad value throws ConfigError naming the file, key and range).
template <class S>
void read_params(const ConfigNode& section, const ParamTable<S>& table, S& out) {
  for (const Param<S>& p : table) {
    if (const auto* d = std::get_if<double S::*>(&p.member)) {
      out.*(*d) = section.get_double(p.key, p.min, p.max);
    } else if (const auto* i = std::get_if<int S::*>(&p.member)) {
      out.*(*i) = section.get_int(p.key, static_cast<int>(p.min), static_cast<int>(p.max));
    } else {
      out.*std::get<bool S::*>(p.member) = section.get_bool(p.key);
    }
  }
}

/// A struct value-initialised (every member zero) and filled from `section`.
template <class S>
S read_params(const ConfigNode& section, const ParamTable<S>& table) {
  S out{};
  read_params(section, table, out);
  return out;
}

}  // namespace ddpnav
