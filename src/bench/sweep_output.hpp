// The sweep's output file, for run_sweep: opened for append and locked against a second writer,
// a partial last line cut off, the header checked against this run's configuration (or written),
// and the keys it already holds.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <map>
#include <memory>
#include <ostream>
#include <set>
#include <string>

#include "bench/sweep.hpp"

namespace ddpnav {

/// The output file, opened for append and locked. Every line goes out in one write(2): a kill
/// leaves at most the last line incomplete, and resume truncates that away.
class SweepWriter {
 public:
  /// Throws SweepFileError when the file cannot be opened or another process holds its lock.
  explicit SweepWriter(const std::string& path);
  ~SweepWriter();
  SweepWriter(const SweepWriter&) = delete;
  SweepWriter& operator=(const SweepWriter&) = delete;

  /// The whole content (read under the lock).
  std::string read_all() const;
  void truncate(std::size_t size);
  /// Appends one line. A full disk (ENOSPC) or a file-size limit (EFBIG) can take part of it and
  /// refuse the rest; the file is then cut back to where the line began, since a line written
  /// later (once space is free again) would be glued to the fragment, leaving a damaged line in
  /// the middle of the file that no resume may append to. Throws SweepFileError.
  void write_line(const std::string& line);

 private:
  std::string path_;
  int fd_ = -1;
};

/// What the existing file already holds (after dropping a partial last line).
struct ExistingFile {
  nlohmann::json header;                // null for a new (or empty) file
  std::set<std::string> keys;
  std::map<std::string, bool> success;  // key -> success, for the progress count
};

struct SweepOutput {
  std::unique_ptr<SweepWriter> writer;
  ExistingFile existing;
  std::size_t truncated_bytes = 0;  // the partial last line cut off
};

/// Opens options.out_path (creating its directory), cuts off a partial last line and reads what is
/// there. A file of another configuration is refused (SweepFileError, one line; options.verbose
/// lists every difference on `err` first); one started with other sweep options gets a warning on
/// `err`. A new file gets its header: configuration, hash and the `sweep` record.
SweepOutput open_or_resume(const SweepOptions& options, const nlohmann::json& configuration, const std::string& hash,
                           const nlohmann::json& sweep, std::ostream& err);

}  // namespace ddpnav
