#include "perception/scan_processing.hpp"

#include <cmath>
#include <numbers>
#include <string>

namespace ddpnav {
namespace {

[[noreturn]] void fail(const std::string& field, const std::string& problem) {
  throw ScanError("LaserScan." + field + ": " + problem);
}

std::string num(double v) { return std::to_string(v); }

}  // namespace

void validate_scan_fields(const LaserScan& scan) {
  if (scan.ranges.empty()) fail("ranges", "empty (a scan needs at least one beam)");
  if (!std::isfinite(scan.angle_min)) fail("angle_min", "not finite (" + num(scan.angle_min) + ")");
  if (!std::isfinite(scan.angle_increment) || scan.angle_increment <= 0.0)
    fail("angle_increment", "must be finite and > 0, got " + num(scan.angle_increment));
  // More than one turn of beams means the count and the angle fields disagree.
  const double span = scan.angle_increment * static_cast<double>(scan.ranges.size() - 1);
  if (span > 2.0 * std::numbers::pi + 1e-6)
    fail("angle_increment", num(scan.angle_increment) + " rad x " + std::to_string(scan.ranges.size()) +
                                " beams spans " + num(span) + " rad, more than one turn");
  if (!std::isfinite(scan.range_min) || scan.range_min < 0.0)
    fail("range_min", "must be finite and >= 0, got " + num(scan.range_min));
  if (!std::isfinite(scan.range_max) || scan.range_max <= scan.range_min)
    fail("range_max", "must be finite and > range_min (" + num(scan.range_min) + "), got " + num(scan.range_max));
  if (!std::isfinite(scan.mount.x) || !std::isfinite(scan.mount.y) || !std::isfinite(scan.mount.yaw))
    fail("mount", "the sensor pose must be finite");
}

ScanStatistics scan_to_points(const LaserScan& scan, const Pose2& base_pose, double max_range, std::vector<Vec2>& points) {
  validate_scan_fields(scan);
  points.clear();
  ScanStatistics stats;
  stats.beams = static_cast<int>(scan.ranges.size());
  const Pose2 laser = base_pose.compose(scan.mount);
  // Beam directions in the output frame by rotation recurrence, re-seeded from std::cos/sin every
  // 32 beams so that the drift stays at rounding level while most beams cost two multiply-adds.
  const double ci = std::cos(scan.angle_increment), si = std::sin(scan.angle_increment);
  double c = 0.0, s = 0.0;
  const std::size_t n = scan.ranges.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (i % 32 == 0) {
      const double a = laser.yaw + scan.angle(i);
      c = std::cos(a);
      s = std::sin(a);
    } else {
      const double c_next = c * ci - s * si;
      s = s * ci + c * si;
      c = c_next;
    }
    const double r = scan.ranges[i];
    if (std::isnan(r)) {
      ++stats.dropped_nan;
    } else if (r < 0.0) {
      ++stats.dropped_negative;
    } else if (r >= scan.range_max) {  // includes +inf: nothing was hit out to range_max
      ++stats.no_return;
    } else if (r < scan.range_min) {
      ++stats.dropped_below_min;
    } else if (r > max_range) {
      ++stats.beyond_cutoff;
    } else {
      points.push_back({laser.x + r * c, laser.y + r * s});
      ++stats.valid;
    }
  }
  return stats;
}

}  // namespace ddpnav
