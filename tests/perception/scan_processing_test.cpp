#include "perception/scan_processing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace ddpnav {
namespace {

LaserScan jackal_scan(float fill) {
  LaserScan s;
  s.angle_min = -2.35619449;
  s.angle_increment = 2.0 * 2.35619449 / 719.0;
  s.range_min = 0.1;
  s.range_max = 30.0;
  s.ranges.assign(720, fill);
  s.mount = {0.055, 0.0, 0.0};
  return s;
}

std::string error_of(const LaserScan& s) {
  try {
    validate_scan_fields(s);
  } catch (const ScanError& e) {
    return e.what();
  }
  return "";
}

TEST(ScanValidation, NamesTheBadField) {
  LaserScan s = jackal_scan(1.0f);
  EXPECT_EQ(error_of(s), "");
  s.ranges.clear();
  EXPECT_NE(error_of(s).find("ranges"), std::string::npos);
  s = jackal_scan(1.0f);
  s.angle_increment = 0.0;
  EXPECT_NE(error_of(s).find("angle_increment"), std::string::npos);
  s.angle_increment = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(error_of(s).find("angle_increment"), std::string::npos);
  s.angle_increment = 0.1;  // 720 beams x 0.1 rad = 72 rad: more than one turn
  EXPECT_NE(error_of(s).find("angle_increment"), std::string::npos);
  s = jackal_scan(1.0f);
  s.range_min = -1.0;
  EXPECT_NE(error_of(s).find("range_min"), std::string::npos);
  s = jackal_scan(1.0f);
  s.range_max = 0.05;
  EXPECT_NE(error_of(s).find("range_max"), std::string::npos);
  s.range_max = std::numeric_limits<double>::infinity();
  EXPECT_NE(error_of(s).find("range_max"), std::string::npos);
  s = jackal_scan(1.0f);
  s.angle_min = std::nan("");
  EXPECT_NE(error_of(s).find("angle_min"), std::string::npos);
  std::vector<Vec2> pts;
  EXPECT_THROW(scan_to_points(s, {}, 10.0, pts), ScanError);
}

TEST(ScanToPoints, DropsAndCountsInvalidReadings) {
  LaserScan s = jackal_scan(2.0f);
  s.ranges[0] = std::numeric_limits<float>::quiet_NaN();
  s.ranges[1] = -1.0f;
  s.ranges[2] = -std::numeric_limits<float>::infinity();
  s.ranges[3] = 0.05f;  // below range_min
  s.ranges[4] = std::numeric_limits<float>::infinity();
  s.ranges[5] = 30.0f;  // at range_max: no return
  s.ranges[6] = 12.0f;  // beyond the 10 m cut-off
  std::vector<Vec2> pts;
  const ScanStatistics st = scan_to_points(s, {}, 10.0, pts);
  EXPECT_EQ(st.beams, 720);
  EXPECT_EQ(st.dropped_nan, 1);
  EXPECT_EQ(st.dropped_negative, 2);
  EXPECT_EQ(st.dropped_below_min, 1);
  EXPECT_EQ(st.no_return, 2);
  EXPECT_EQ(st.beyond_cutoff, 1);
  EXPECT_EQ(st.valid, 713);
  EXPECT_EQ(pts.size(), 713u);
}

TEST(ScanToPoints, TransformsByMountAndBasePose) {
  LaserScan s = jackal_scan(std::numeric_limits<float>::infinity());
  // Beam 0 at angle_min, the middle beams near 0: set one beam exactly at angle 0 by shifting.
  s.angle_min = -0.5;
  s.angle_increment = 0.25;
  s.ranges.assign(5, std::numeric_limits<float>::infinity());  // angles -0.5 .. 0.5
  s.ranges[2] = 2.0f;                                            // straight ahead of the laser
  s.ranges[4] = 1.0f;                                            // at +0.5 rad
  const Pose2 base{1.0, 2.0, std::numbers::pi / 2};
  std::vector<Vec2> pts;
  const auto st = scan_to_points(s, base, 10.0, pts);
  ASSERT_EQ(st.valid, 2);
  // Laser at base + R(90 deg) (0.055, 0) = (1, 2.055), facing +y.
  EXPECT_NEAR(pts[0].x, 1.0, 1e-6);
  EXPECT_NEAR(pts[0].y, 2.055 + 2.0, 1e-6);
  EXPECT_NEAR(pts[1].x, 1.0 - std::sin(0.5), 1e-6);
  EXPECT_NEAR(pts[1].y, 2.055 + std::cos(0.5), 1e-6);
}

TEST(ScanToPoints, RecurrenceMatchesDirectTrigonometry) {
  LaserScan s = jackal_scan(3.0f);
  for (std::size_t i = 0; i < s.ranges.size(); ++i) s.ranges[i] = 1.0f + 0.01f * static_cast<float>(i % 50);
  const Pose2 base{-2.25, 3.0, 1.57};
  std::vector<Vec2> pts;
  scan_to_points(s, base, 30.0, pts);
  ASSERT_EQ(pts.size(), 720u);
  const Pose2 laser = base.compose(s.mount);
  for (std::size_t i = 0; i < 720; ++i) {
    const double a = laser.yaw + s.angle(i), r = s.ranges[i];
    EXPECT_NEAR(pts[i].x, laser.x + r * std::cos(a), 1e-12);
    EXPECT_NEAR(pts[i].y, laser.y + r * std::sin(a), 1e-12);
  }
}

}  // namespace
}  // namespace ddpnav
