// The simulated 2D laser (Hokuyo UST-10 as the BARN Jackal carries it): exact ray casts against the
// cylinders through the CylinderIndex, Gazebo's Gaussian range noise and REP 117 range masking.
#pragma once

#include <vector>

#include "config/config.hpp"
#include "msgs/messages.hpp"
#include "sim/cylinder_index.hpp"
#include "sim/random.hpp"

namespace ddpnav {

struct LidarConfig {
  int beams = 720;
  double angle_min = -2.35619;  // rad
  double angle_max = 2.35619;   // rad
  double range_min = 0.1;       // m
  double range_max = 30.0;      // m
  double range_noise_stddev = 0.001;  // m, Gaussian, per beam
  double rate = 50.0;           // Hz
  Pose2 mount{0.055, 0.0, 0.0}; // base_link -> laser

  /// Reads lidar.yaml; every value range-checked (ConfigError names the file and key).
  static LidarConfig from_config(const ConfigNode& lidar_yaml);
  /// Throws std::invalid_argument naming the field for values a hand-built config got wrong.
  void validate() const;
};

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
