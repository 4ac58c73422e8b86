#include "bench/progress.hpp"

#include <cmath>
#include <cstdio>

#include <unistd.h>

namespace ddpnav {
namespace {

constexpr int kBarWidth = 28;
constexpr double kBarRedrawInterval = 0.2;  // s: fast enough to feel live, slow enough to cost nothing

double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string percent(std::size_t part, std::size_t whole) {
  if (whole == 0) return "-";  // nothing to take a share of yet
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f%%", 100.0 * static_cast<double>(part) / static_cast<double>(whole));
  return buf;
}

}  // namespace

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long long s = std::llround(seconds);
  char buf[48];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%lldh%02lldm", s / 3600, (s % 3600) / 60);
  else if (s >= 60) std::snprintf(buf, sizeof buf, "%lldm%02llds", s / 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%llds", s);
  return buf;
}

bool stderr_is_terminal() { return ::isatty(STDERR_FILENO) == 1; }

Progress::Progress(std::size_t total, std::size_t already_done, std::size_t already_success, ProgressMode mode,
                   std::ostream& out, bool stream_is_terminal, double line_interval_s, Clock clock)
    : total_(total),
      done_(already_done),
      success_(already_success),
      done_at_start_(already_done),
      mode_(mode == ProgressMode::automatic ? (stream_is_terminal ? ProgressMode::bar : ProgressMode::lines) : mode),
      out_(out),
      line_interval_s_(line_interval_s),
      clock_(clock ? std::move(clock) : Clock(steady_seconds)),
      start_(clock_()),
      last_draw_(start_) {
  if (mode_ == ProgressMode::bar) draw(true);
}

double Progress::seconds_left() const {
  const std::size_t ran = done_ - done_at_start_;
  if (done_ >= total_) return 0.0;
  if (ran == 0) return -1.0;
  const double elapsed = clock_() - start_;
  return elapsed / static_cast<double>(ran) * static_cast<double>(total_ - done_);
}

std::string Progress::status_text() const {
  const double left = seconds_left();
  std::string s = std::to_string(done_) + "/" + std::to_string(total_);
  s += " (" + percent(done_, total_) + ")  success " + percent(success_, done_);
  s += "  elapsed " + format_duration(clock_() - start_);
  s += "  left ";
  if (left < 0) {
    s += '?';
  } else {
    s += '~';
    s += format_duration(left);
  }
  return s;
}

void Progress::episode_done(bool success) {
  ++done_;
  if (success) ++success_;
  draw(false);
}

void Progress::draw(bool force) {
  if (mode_ == ProgressMode::none || finished_) return;
  const double now = clock_();
  if (mode_ == ProgressMode::bar) {
    if (!force && now - last_draw_ < kBarRedrawInterval && done_ < total_) return;
    const std::size_t filled = total_ ? done_ * kBarWidth / total_ : kBarWidth;
    std::string bar(filled, '#');
    bar.resize(kBarWidth, '.');
    // \r returns to the line start, \033[K clears what a longer previous text left behind.
    out_ << "\r\033[K[" << bar << "] " << status_text() << std::flush;
  } else {
    if (!force && now - last_draw_ < line_interval_s_) return;
    out_ << "bench: " << status_text() << '\n' << std::flush;
  }
  last_draw_ = now;
}

void Progress::finish() {
  if (finished_ || mode_ == ProgressMode::none) {
    finished_ = true;
    return;
  }
  draw(true);
  if (mode_ == ProgressMode::bar) out_ << '\n' << std::flush;
  finished_ = true;
}

}  // namespace ddpnav
