// What the ROS shell adds to a control cycle (the budget: 0.1 ms): converting the scan and
// odometry in and the command out, and the RViz messages when someone watches. The planner's own
// cycle is measured by benchmarks/ (ddpnav_benchmarks).
#include <benchmark/benchmark.h>

#include "conversions.hpp"

namespace ddpnav::ros1 {
namespace {

sensor_msgs::LaserScan jackal_scan() {
  sensor_msgs::LaserScan s;
  s.angle_min = -2.35619f;
  s.angle_increment = 4.71238f / 719.0f;
  s.range_min = 0.1f;
  s.range_max = 30.0f;
  s.ranges.resize(720);
  for (std::size_t i = 0; i < s.ranges.size(); ++i) s.ranges[i] = 1.0f + 0.01f * static_cast<float>(i % 300);
  return s;
}

/// Scan + odometry in, Twist out: the per-cycle overhead of the node (720 beams, as BARN's laser).
void BM_CycleConversions(benchmark::State& state) {
  const sensor_msgs::LaserScan scan_msg = jackal_scan();
  nav_msgs::Odometry odom_msg;
  odom_msg.pose.pose.orientation = quaternion_of(1.2);
  LaserScan scan;
  Odometry odom;
  const VelocityCommand command{1.0, 0.5};
  geometry_msgs::Twist twist;
  for (auto _ : state) {
    from_ros(scan_msg, {0.055, 0.0, 0.0}, scan);
    from_ros(odom_msg, odom);
    to_ros(command, twist);
    benchmark::DoNotOptimize(scan.ranges.data());
    benchmark::DoNotOptimize(odom);
    benchmark::DoNotOptimize(twist);
  }
}
BENCHMARK(BM_CycleConversions);

/// The RViz extras, paid only while someone subscribes: 30 rollouts of 40 poses and a 150-point path.
void BM_VisualisationConversions(benchmark::State& state) {
  std::vector<TrajectorySample> rollouts(30);
  for (auto& r : rollouts) r.poses.resize(40);
  PlanDiagnostics d;
  d.rollouts = &rollouts;
  d.chosen.resize(40);
  const std::vector<Vec2> path(150);
  nav_msgs::Path path_msg;
  visualization_msgs::MarkerArray markers;
  const std::string frame = "odom";
  for (auto _ : state) {
    path_to_ros(path, frame, 12.5, path_msg);
    rollouts_to_ros(d, frame, 12.5, 30, markers);
    benchmark::DoNotOptimize(markers.markers.data());
  }
}
BENCHMARK(BM_VisualisationConversions);

}  // namespace
}  // namespace ddpnav::ros1
