#include "sim/lidar.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace ddpnav {

LidarConfig LidarConfig::from_config(const ConfigNode& y) {
  LidarConfig c;
  c.rate = y.get_double("rate", 1.0, 1000.0);
  c.beams = y.get_int("beams", 2, 100000);
  c.angle_min = y.get_double("angle_min", -std::numbers::pi, std::numbers::pi);
  c.angle_max = y.get_double("angle_max", -std::numbers::pi, std::numbers::pi);
  c.range_min = y.get_double("range_min", 0.0, 10.0);
  c.range_max = y.get_double("range_max", 0.1, 1000.0);
  c.range_noise_stddev = y.get_double("range_noise_stddev", 0.0, 1.0);
  const ConfigNode m = y.child("mount");
  c.mount = {m.get_double("x", -2.0, 2.0), m.get_double("y", -2.0, 2.0), m.get_double("yaw", -std::numbers::pi, std::numbers::pi)};
  if (c.angle_max <= c.angle_min)
    throw ConfigError(y.file() + ": key 'angle_max' must be greater than 'angle_min'");
  if (c.range_max <= c.range_min)
    throw ConfigError(y.file() + ": key 'range_max' must be greater than 'range_min'");
  return c;
}

void LidarConfig::validate() const {
  const auto bad = [](const char* what) { throw std::invalid_argument(std::string("LidarConfig: ") + what); };
  if (beams < 2) bad("beams must be >= 2");
  if (!std::isfinite(angle_min) || !std::isfinite(angle_max) || angle_max <= angle_min) bad("need angle_min < angle_max");
  if (!std::isfinite(range_min) || !std::isfinite(range_max) || range_min < 0.0 || range_max <= range_min)
    bad("need 0 <= range_min < range_max");
  if (!std::isfinite(range_noise_stddev) || range_noise_stddev < 0.0) bad("range_noise_stddev must be >= 0");
  if (!std::isfinite(rate) || rate <= 0.0) bad("rate must be > 0");
  if (!std::isfinite(mount.x) || !std::isfinite(mount.y) || !std::isfinite(mount.yaw)) bad("mount must be finite");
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
