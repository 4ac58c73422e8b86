// The sweep file: JSON lines, a header line (configuration, its hash, version, sweep options) and
// one line per episode. Reading, the parts of a line that must be reproducible, and merging shards.
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ddpnav {

/// A sweep file that cannot be read, or files that must not be combined; what() names the file (and line).
class SweepFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bumped when the line layout changes incompatibly.
inline constexpr int kSweepFileFormat = 1;

/// Fields of an episode line that depend on the machine and the moment (wall-clock), not on the key:
/// "timing" (added by the sweep) and the planner's wall-clock statistics from the episode runner.
const std::vector<std::string>& volatile_episode_fields();

/// The episode line without its volatile fields: what must be equal for equal keys whatever
/// --jobs, sharding or host.
nlohmann::json reproducible_part(const nlohmann::json& episode);

/// One complete line of a sweep file, parsed.
struct SweepLine {
  int number = 0;        // 1-based line number in the file
  nlohmann::json json;
  std::string type;      // the "type" member when it is a string, else ""
};

/// The JSON-lines loop every reader of a sweep file shares (read_sweep_file, a resume): calls
/// `on_line` for each complete non-empty line of `content` in order. A line that is not JSON
/// throws SweepFileError "PATH:N: not a JSON line" + `not_json_note` + the parser's message.
/// Returns true when `content` ends in a line without a newline (which is not parsed).
bool for_each_sweep_line(const std::string& content, const std::string& path, const std::string& not_json_note,
                         const std::function<void(SweepLine&)>& on_line);

/// The "key" of an episode line; throws SweepFileError naming PATH:N when it has none.
std::string episode_key(const SweepLine& line, const std::string& path);

struct SweepFile {
  std::string path;
  nlohmann::json header;                 // {"type":"header", ...}
  std::vector<nlohmann::json> episodes;  // {"type":"episode", ...}, in file order
  bool trailing_partial_line = false;    // the last line had no newline (a sweep still running or killed)
};

/// Reads a whole sweep file. A last line without a newline is ignored (flagged); any complete line
/// that is not JSON, a first line that is not a header, or an episode without a key is an error
/// naming the file and line.
SweepFile read_sweep_file(const std::string& path);

struct MergeSummary {
  std::size_t files = 0;
  std::size_t episodes = 0;    // distinct keys written
  std::size_t duplicates = 0;  // lines dropped because another file already had the key (same result)
};

/// Merges sweep files of one configuration (equal config_hash) into `output_path`: one header (the
/// first file's, its shard set to 1/1 and "merged_from" listing the inputs), then every distinct
/// episode key once, sorted by key. The same key with different reproducible results is an error
/// (it would mean the runs were not deterministic). The output is written to a temporary file and
/// renamed, so it may be one of the inputs.
MergeSummary merge_sweep_files(const std::vector<std::string>& inputs, const std::string& output_path);

}  // namespace ddpnav
