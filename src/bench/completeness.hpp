// How complete the files of one sweep are: the planned episodes are rebuilt from the sweep options
// every header records, so a report on partial results (shards still running, an array task that
// failed) can say which episodes and which shards are missing.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <set>
#include <string>
#include <vector>

namespace ddpnav {

/// One shard K/N (N as the files were written) that is not complete.
struct ShardGap {
  int index = 1, count = 1;
  std::size_t planned = 0, present = 0;
  bool file_seen = false;  // some file's header names this shard (itself, or in "merged_shards")
};

struct Completeness {
  bool known = false;           // the planned episodes could be rebuilt from the headers
  std::string unknown_reason;   // why not, when !known
  std::size_t planned = 0;      // distinct planned keys (the union over the headers' sweeps)
  std::size_t present = 0;      // planned keys the files hold
  std::size_t unplanned = 0;    // keys the files hold that no header's sweep plans
  std::vector<std::string> missing;  // planned keys absent, in the sweep's order
  std::vector<ShardGap> gaps;   // incomplete shards, for each shard count N > 1 the headers name
  bool complete() const { return known && missing.empty(); }
};

/// `headers` are the header lines of files of one configuration, `present` the episode keys they
/// hold. Each header's "sweep" (worlds, planners, speeds, trials, seed, missing_worlds) is planned
/// again (barn:N needs no BARN copy here; directories and files must still be readable, otherwise
/// the result is !known with the reason).
Completeness sweep_completeness(const std::vector<nlohmann::json>& headers, const std::set<std::string>& present);

/// One paragraph for a report: "All 48 planned episodes are present." or what is missing (counts,
/// incomplete shards, the first `max_keys` missing keys).
std::string completeness_text(const Completeness& c, std::size_t max_keys = 10);

/// One line for a log: "complete: 48 of 48 planned episodes" or "incomplete: 40 of 48 planned
/// episodes, 8 missing (shard 3/4: no file, 8 of 12 missing)".
std::string completeness_line(const Completeness& c);

}  // namespace ddpnav
