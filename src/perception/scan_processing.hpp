// Turns a raw laser scan into obstacle points, after validating it: invalid readings (NaN, negative,
// below range_min) are dropped and counted; malformed scans (beam count vs angle fields) are errors.
#pragma once

#include <stdexcept>
#include <vector>

#include "geometry/geometry.hpp"
#include "msgs/messages.hpp"

namespace ddpnav {

class ScanError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ScanStatistics {
  int beams = 0;
  int valid = 0;            // returns that became obstacle points
  int no_return = 0;        // +inf or >= range_max: free space out to range_max, not an obstacle
  int dropped_nan = 0;
  int dropped_negative = 0;  // negative or -inf
  int dropped_below_min = 0; // 0 <= r < range_min
  int beyond_cutoff = 0;     // valid but farther than the caller's max_range cut-off
};

/// Throws ScanError naming the field when the scan's geometry is unusable: empty ranges, a
/// non-finite or non-positive angle_increment, range_min/range_max non-finite or out of order.
void validate_scan_fields(const LaserScan& scan);

/// Converts the valid returns of `scan` into points in the frame of `base_pose` (normally the
/// odometry frame), using scan.mount. Returns beyond `max_range` are skipped (counted).
/// `points` is cleared and refilled (no allocation once its capacity suffices).
ScanStatistics scan_to_points(const LaserScan& scan, const Pose2& base_pose, double max_range, std::vector<Vec2>& points);

}  // namespace ddpnav
