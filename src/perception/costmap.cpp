#include "perception/costmap.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "perception/feature_transform.hpp"

namespace ddpnav {

const ParamTable<CostmapConfig>& costmap_params() {
  using C = CostmapConfig;
  static const ParamTable<C> table = {
      {"resolution", &C::resolution, 0.005, 1.0},
      {"half_extent", &C::half_extent, 0.5, 50.0},
      {"inscribed_radius", &C::inscribed_radius, 0.0, 5.0},
      {"inflation_radius", &C::inflation_radius, 0.0, 10.0},
      {"cost_scaling", &C::cost_scaling, 0.0, 1000.0},
      // Optional: points reserved up front (a Jackal scan has 720); more still fit, with an allocation.
      {"point_capacity", &C::point_capacity, 16, 1 << 20, {}, {}, true, 4096},
  };
  return table;
}

CostmapConfig CostmapConfig::from_config(const ConfigNode& section) {
  const CostmapConfig c = read_params(section, costmap_params());
  if (c.inflation_radius < c.inscribed_radius)
    throw ConfigError(section.file() + ": key '" + section.qualified("inflation_radius") +
                      "': must be >= inscribed_radius");
  return c;
}

RollingCostmap::RollingCostmap(const CostmapConfig& config) : config_(config) {
  if (!(config.resolution > 0.0) || !std::isfinite(config.resolution) || !(config.half_extent >= config.resolution) ||
      !std::isfinite(config.half_extent) || !(config.inscribed_radius >= 0.0) ||
      !(config.inflation_radius >= config.inscribed_radius) || !std::isfinite(config.inflation_radius) ||
      !(config.cost_scaling >= 0.0))
    throw std::invalid_argument(
        "RollingCostmap: need resolution > 0, half_extent >= resolution, 0 <= inscribed_radius <= inflation_radius");
  size_ = static_cast<int>(std::ceil(2.0 * config.half_extent / config.resolution - 1e-9));
  if (size_ > 8192) throw std::invalid_argument("RollingCostmap: grid too large");
  inv_resolution_ = 1.0 / config.resolution;
  const std::size_t cells = static_cast<std::size_t>(size_) * static_cast<std::size_t>(size_);
  cells_.assign(cells, kFree);
  distance_scratch_.assign(cells, 0.0f);
  nearest_.assign(cells, -1);
  points_.reserve(static_cast<std::size_t>(std::max(config.point_capacity, 16)));
  local_.reserve(points_.capacity());
  origin_ = {-config.half_extent, -config.half_extent};
  tiles_.resize(detail::GridFrame{size_, size_, config.resolution, origin_});
}

void RollingCostmap::update(const std::vector<Vec2>& points, Vec2 center) {
  const double h = config_.resolution;
  const double half = 0.5 * size_ * h;
  origin_ = {std::floor((center.x - half) / h) * h, std::floor((center.y - half) / h) * h};
  const detail::GridFrame g{size_, size_, h, origin_};
  detail::clear_features(g, nearest_, distance_scratch_);
  std::fill(cells_.begin(), cells_.end(), kFree);
  points_.clear();
  local_.clear();
  const double reach = config_.inflation_radius;
  const double x0 = origin_.x - reach, x1 = origin_.x + size_ * h + reach;
  const double y0 = origin_.y - reach, y1 = origin_.y + size_ * h + reach;
  for (const Vec2& p : points) {
    if (!(p.x >= x0 && p.x <= x1 && p.y >= y0 && p.y <= y1)) continue;  // also drops NaN
    int ix, iy;
    g.cell_of(p, ix, iy);
    if (g.inside(ix, iy)) cells_[g.index(ix, iy)] = kLethal;
    points_.push_back(p);
    local_.push_back({static_cast<float>(p.x - origin_.x), static_cast<float>(p.y - origin_.y)});
    detail::seed_feature_block(g, ix, iy, p, static_cast<std::int32_t>(points_.size() - 1), 1, nearest_,
                               distance_scratch_);
  }
  if (points_.empty()) return;
  // Beyond inflation_radius a cell is free whichever point is nearest: propagate only within it
  // (plus the slack of DistanceField: a chain's cells are no farther than its target, give or
  // take the seed block).
  tiles_.mark(g, local_.data(), local_.size(), config_.inflation_radius + 3.0 * h);
  detail::propagate_features(g, local_.data(), nearest_, distance_scratch_, &tiles_);
  const double inscribed2 = config_.inscribed_radius * config_.inscribed_radius;
  const double inflation2 = config_.inflation_radius * config_.inflation_radius;
  for (std::size_t c = 0; c < cells_.size(); ++c) {
    if (cells_[c] == kLethal) continue;
    const double d2 = distance_scratch_[c];
    if (d2 <= inscribed2) {
      cells_[c] = kInscribed;
    } else if (d2 < inflation2) {
      const double d = std::sqrt(d2);
      cells_[c] = static_cast<std::uint8_t>((kInscribed - 1) * std::exp(-config_.cost_scaling * (d - config_.inscribed_radius)));
    }
  }
}

double RollingCostmap::cost_reach(std::uint8_t threshold) const {
  const double half_diagonal = 0.5 * std::sqrt(2.0) * config_.resolution;
  if (threshold == kFree) return std::numeric_limits<double>::infinity();  // every cell
  if (threshold >= kLethal) return 2.0 * half_diagonal;
  double centre_distance = config_.inscribed_radius;  // INSCRIBED and above
  if (threshold < kInscribed) {
    // (kInscribed - 1) exp(-s (d - inscribed)) >= threshold (the cast truncates, so >= holds as is).
    centre_distance = config_.inflation_radius;
    if (config_.cost_scaling > 0.0)
      centre_distance = std::min(centre_distance, config_.inscribed_radius + std::log((kInscribed - 1.0) / threshold) / config_.cost_scaling);
  }
  return std::max(2.0 * half_diagonal, centre_distance + half_diagonal);
}

}  // namespace ddpnav
