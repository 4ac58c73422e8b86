#include "sim/lidar.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace ddpnav {

const ParamTable<LidarConfig>& lidar_params() {
  using C = LidarConfig;
  constexpr double pi = std::numbers::pi;
  static const ParamTable<C> table = {
      {"rate", &C::rate, 1.0, 1000.0},
      {"beams", &C::beams, 2, 100000},
      {"angle_min", &C::angle_min, -pi, pi},
      {"angle_max", &C::angle_max, -pi, pi},
      {"range_min", &C::range_min, 0.0, 10.0},
      {"range_max", &C::range_max, 0.1, 1000.0},
      {"range_noise_stddev", &C::range_noise_stddev, 0.0, 1.0},
      {"mount.x", +[](C& c) -> double& { return c.mount.x; }, -2.0, 2.0},
      {"mount.y", +[](C& c) -> double& { return c.mount.y; }, -2.0, 2.0},
      {"mount.yaw", +[](C& c) -> double& { return c.mount.yaw; }, -pi, pi},
  };
  return table;
}

LidarConfig LidarConfig::from_config(const ConfigNode& y) {
  const LidarConfig c = read_params(y, lidar_params());
  if (c.angle_max <= c.angle_min)
    throw ConfigError(y.file() + ": key 'angle_max' must be greater than 'angle_min'");
  if (c.range_max <= c.range_min)
    throw ConfigError(y.file() + ": key 'range_max' must be greater than 'range_min'");
  return c;
}

void LidarConfig::validate() const {
  check_params(lidar_params(), *this, "LidarConfig");
  if (!(angle_max > angle_min)) throw std::invalid_argument("LidarConfig: need angle_min < angle_max");
  if (!(range_max > range_min)) throw std::invalid_argument("LidarConfig: need range_min < range_max");
}

Lidar::Lidar(const LidarConfig& config) : config_(config) {
  config_.validate();
  increment_ = (config_.angle_max - config_.angle_min) / (config_.beams - 1);
  cos_.resize(static_cast<std::size_t>(config_.beams));
  sin_.resize(static_cast<std::size_t>(config_.beams));
  for (int i = 0; i < config_.beams; ++i) {
    const double a = config_.angle_min + increment_ * i;
    cos_[static_cast<std::size_t>(i)] = std::cos(a);
    sin_[static_cast<std::size_t>(i)] = std::sin(a);
  }
  dir_x_.resize(cos_.size());
  dir_y_.resize(cos_.size());
  ranges_.resize(cos_.size());
}

void Lidar::prepare(LaserScan& scan) const {
  scan.angle_min = config_.angle_min;
  scan.angle_increment = increment_;
  scan.range_min = config_.range_min;
  scan.range_max = config_.range_max;
  scan.mount = config_.mount;
  scan.ranges.resize(static_cast<std::size_t>(config_.beams));
}

void Lidar::scan(const CylinderIndex& index, const Pose2& base, double stamp, RandomStream* noise, LaserScan& out) const {
  if (out.ranges.size() != cos_.size()) prepare(out);
  out.stamp = stamp;
  const Pose2 sensor = base.compose(config_.mount);
  const Vec2 origin = sensor.position();
  const double c = std::cos(sensor.yaw), s = std::sin(sensor.yaw);
  const double sigma = noise ? config_.range_noise_stddev : 0.0;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < cos_.size(); ++i) {
    dir_x_[i] = c * cos_[i] - s * sin_[i];
    dir_y_[i] = s * cos_[i] + c * sin_[i];
  }
  index.raycast_fan(origin, sensor.yaw + config_.angle_min, increment_, dir_x_, dir_y_, config_.range_max, ranges_);
  for (std::size_t i = 0; i < cos_.size(); ++i) {
    double r = ranges_[i];
    if (r >= config_.range_max) {
      out.ranges[i] = kInf;
    } else if (r <= config_.range_min) {
      out.ranges[i] = -kInf;
    } else {
      if (sigma > 0.0) r = std::clamp(r + sigma * noise->gaussian(), config_.range_min, config_.range_max);
      out.ranges[i] = static_cast<float>(r);
    }
  }
}

}  // namespace ddpnav
