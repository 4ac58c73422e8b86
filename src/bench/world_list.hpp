// Expands the world specs a user types for a sweep (a directory of world files, barn:0-299,
// barn:0,5,7, gen:1-500, single files) into the ordered list of world names the episodes run on.
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ddpnav {

/// A spec that cannot be expanded, or names BARN worlds that are not there; what() says which.
class WorldSpecError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Whether BARN world `index` can be loaded. The default (barn_world_exists) checks the file layouts
/// of the plain-text copy and of a BARN Challenge checkout.
using BarnExistsFn = std::function<bool(int index)>;

/// True when `barn_dir` holds world `index` where load_world looks for barn:N: worlds/world_N.txt,
/// world_N.world, jackal_helper/worlds/BARN/world_N.world, worlds/BARN/world_N.world or gazebo/world_N.world.
bool barn_world_exists(const std::string& barn_dir, int index);

struct WorldListOptions {
  std::string barn_dir;     // used by the default `exists`
  BarnExistsFn exists;      // empty: barn_world_exists(barn_dir, ·)
  /// false (default): a barn index that is absent is an error listing every absent index.
  /// true: absent indices are left out and listed in WorldList::missing, for the caller to report.
  bool skip_missing = false;
};

struct WorldList {
  std::vector<std::string> worlds;   // in spec order, duplicates removed (first occurrence kept)
  std::vector<std::string> missing;  // barn:N names left out (only with skip_missing)
};

/// Expands specs in order. Each spec is one of:
///  - a directory: its *.txt and *.world files, in natural order (world_2 before world_10);
///  - barn:LIST or gen:LIST, LIST = comma-separated N or A-B (inclusive), e.g. barn:0-99,150;
///  - anything else must be an existing file.
/// Throws WorldSpecError naming the spec and the problem.
WorldList expand_world_specs(const std::vector<std::string>& specs, const WorldListOptions& options = {});

/// Parses "0-4,7" into 0,1,2,3,4,7 (in the written order). Throws WorldSpecError naming `context`.
std::vector<std::uint64_t> parse_index_list(const std::string& list, const std::string& context);

/// Compact text of a list of names for messages: barn:3, barn:8, barn:9, barn:10 -> "barn:3,8-10".
std::string compact_world_names(const std::vector<std::string>& names);

}  // namespace ddpnav
