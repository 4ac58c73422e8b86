// The simulated 2D laser (Hokuyo UST-10 as the BARN Jackal carries it): exact ray casts against the
// cylinders through the CylinderIndex, Gazebo's Gaussian range noise and REP 117 range masking.
#pragma once

#include <vector>

#include "config/config.hpp"
#include "config/param_table.hpp"
#include "msgs/messages.hpp"
#include "sim/cylinder_index.hpp"
#include "sim/random.hpp"

namespace ddpnav {

// No defaults (members are zero until read): lidar.yaml's values, declared once in lidar_params().
struct LidarConfig {
  int beams{};
  double angle_min{};           // rad
  double angle_max{};           // rad
  double range_min{};           // m
  double range_max{};           // m
  double range_noise_stddev{};  // m, Gaussian, per beam
  double rate{};                // Hz
  Pose2 mount;                  // base_link -> laser

  /// Reads lidar.yaml; every value range-checked (ConfigError names the file and key).
  static LidarConfig from_config(const ConfigNode& lidar_yaml);
  /// Throws std::invalid_argument naming the field for values a hand-built config got wrong: the
  /// ranges lidar.yaml is held to (the same declarations), angle_min < angle_max and
  /// range_min < range_max.
  void validate() const;
};

/// lidar.yaml's keys, members and ranges (one declaration; from_config and validate walk it).
const ParamTable<LidarConfig>& lidar_params();

class Lidar {
 public:
  explicit Lidar(const LidarConfig& config);

  /// Sets the scan's fixed fields and sizes `ranges` (the only allocation, done once).
  void prepare(LaserScan& scan) const;

  /// One scan from the base pose. Beams that hit nothing within range_max give +inf and returns
  /// closer than range_min give -inf (REP 117, as Gazebo's ray sensor does); others get Gaussian
  /// noise (from `noise`, may be null for none) clamped to [range_min, range_max]. The ranges are
  /// exact ray-circle distances (CylinderIndex::raycast_fan). Uses scratch buffers of this
  /// object: one Lidar must not scan from two threads at once.
  void scan(const CylinderIndex& index, const Pose2& base, double stamp, RandomStream* noise, LaserScan& out) const;

  const LidarConfig& config() const { return config_; }
  double angle_increment() const { return increment_; }

 private:
  LidarConfig config_;
  double increment_ = 0.0;
  std::vector<double> cos_, sin_;  // beam directions in the sensor frame
  mutable std::vector<double> dir_x_, dir_y_, ranges_;  // per-scan scratch (world frame)
};

}  // namespace ddpnav
