// Progress of a sweep on stderr: a bar redrawn in place on a terminal, plain periodic lines
// otherwise (logs, CI, Slurm). Episodes done / total, success so far, and the time left.
#pragma once

#include <chrono>
#include <cstddef>
#include <functional>
#include <ostream>
#include <string>

namespace ddpnav {

enum class ProgressMode {
  automatic,  // bar when the stream is a terminal (isatty(stderr)), lines otherwise
  bar,
  lines,
  none,
  off = none,  // the same: no output
};

/// "1h02m", "3m12s", "45s".
std::string format_duration(double seconds);

/// Not thread-safe: the sweep calls it under its write mutex.
class Progress {
 public:
  using Clock = std::function<double()>;  // seconds, monotonic

  /// `total` episodes in this run's shard, of which `already_done` (with `already_success`
  /// successes) were found in the output file. `stream_is_terminal` decides `automatic`.
  Progress(std::size_t total, std::size_t already_done, std::size_t already_success, ProgressMode mode,
           std::ostream& out, bool stream_is_terminal, double line_interval_s = 10.0, Clock clock = {});

  void episode_done(bool success);
  /// The last redraw (and newline after a bar). Safe to call twice.
  void finish();

  /// The status text without decoration, e.g. "12/40 (30.0%)  success 83.3%  elapsed 6s  left ~14s".
  std::string status_text() const;
  /// Estimated seconds left from this run's rate; negative when unknown (nothing finished yet).
  double seconds_left() const;

  std::size_t done() const { return done_; }
  std::size_t successes() const { return success_; }
  ProgressMode mode() const { return mode_; }

 private:
  void draw(bool force);

  std::size_t total_, done_, success_, done_at_start_;
  ProgressMode mode_;
  std::ostream& out_;
  double line_interval_s_;
  Clock clock_;
  double start_, last_draw_;
  bool finished_ = false;
};

/// isatty(STDERR_FILENO).
bool stderr_is_terminal();

}  // namespace ddpnav
