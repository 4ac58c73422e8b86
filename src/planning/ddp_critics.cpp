#include "planning/ddp_critics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ddpnav {

double ClosestApproachCritic::score(const DdpCriticContext& c, int s, int end) const {
  const RolloutBatch& b = *c.batch;
  double best = std::numeric_limits<double>::max();
  for (int t = 0; t < end; ++t) {
    const double dx = c.goal.x - b.x(s, t), dy = c.goal.y - b.y(s, t);
    best = std::min(best, dx * dx + dy * dy);
  }
  return std::sqrt(best);
}

double ObstacleProximityCritic::score(const DdpCriticContext& c, int s, int end) const {
  const RolloutBatch& b = *c.batch;
  const double inv_influence = 1.0 / c.costs.obstacle_influence;
  const double truncated_step_cost = 1.0 / c.costs.obstacle_floor - inv_influence;
  double cost = truncated_step_cost * (b.steps() - end);
  for (int t = 0; t < end; ++t) {
    const double clearance = std::max(static_cast<double>(b.clearance(s, t)), c.costs.obstacle_floor);
    if (clearance < c.costs.obstacle_influence) cost += 1.0 / clearance - inv_influence;
  }
  return cost;
}

double PathDistanceCritic::score(const DdpCriticContext& c, int s, int /*end*/) const {
  if (!c.path_valid) return 0.0;
  const DdpPathMeasure& m = c.path[s];
  if (m.count == 0) return 0.0;
  double sum = 0.0;
  for (int i = 0; i < m.count; ++i) sum += m.distance[static_cast<std::size_t>(i)];
  return sum / m.count;
}

double PathProgressCritic::score(const DdpCriticContext& c, int s, int /*end*/) const {
  if (!c.path_valid || c.path[s].count == 0) return 0.0;
  return -c.path[s].end_arc;
}

double CommandChangeCritic::score(const DdpCriticContext& c, int s, int /*end*/) const {
  const double dv = (c.nominal_v[s] - c.previous_command.linear) / c.linear_scale;
  const double dw = (c.nominal_w[s] - c.previous_command.angular) / c.angular_scale;
  return dv * dv + dw * dw;
}

double GoalHeadingCritic::score(const DdpCriticContext& c, int s, int end) const {
  const RolloutBatch& b = *c.batch;
  const double skip2 = c.costs.heading_min_distance * c.costs.heading_min_distance;
  const int begin = std::min(c.heading_begin, end - 1);
  double sum = 0.0;
  for (int t = begin; t < end; ++t) {
    const double dx = c.goal.x - b.x(s, t), dy = c.goal.y - b.y(s, t);
    const double d2 = dx * dx + dy * dy;
    if (d2 < skip2) continue;
    const double d = std::sqrt(d2);
    sum += 0.5 * (1.0 - (b.cos_yaw(s, t) * dx + b.sin_yaw(s, t) * dy) / d);
  }
  return sum / std::max(1, end - begin);
}

double AngularEffortCritic::score(const DdpCriticContext& c, int s, int end) const {
  const RolloutBatch& b = *c.batch;
  double sum = 0.0;
  for (int t = 0; t < end; ++t) sum += std::abs(b.w(s, t)) * c.intervals[t];
  return sum / c.horizon;
}

double travelled_length(const RolloutBatch& b, const double* intervals, int s, int end) {
  double length = 0.0;
  for (int t = 0; t < end; ++t) length += std::abs(b.v(s, t)) * intervals[t];
  return length;
}

DdpCostFunction::DdpCostFunction(int capacity) {
  if (capacity < 1) throw std::invalid_argument("DdpCostFunction: capacity must be >= 1");
  // DdpCostTerm order: the order of the weights, the normalisation floors and the diagnostics.
  critics_.push_back(std::make_unique<ClosestApproachCritic>());
  critics_.push_back(std::make_unique<ObstacleProximityCritic>());
  critics_.push_back(std::make_unique<PathDistanceCritic>());
  critics_.push_back(std::make_unique<PathProgressCritic>());
  critics_.push_back(std::make_unique<CommandChangeCritic>());
  critics_.push_back(std::make_unique<GoalHeadingCritic>());
  critics_.push_back(std::make_unique<AngularEffortCritic>());
  for (int i = 0; i < size(); ++i)
    if (static_cast<int>(critic(i).term()) != i) throw std::logic_error("DdpCostFunction: critics out of term order");
  raw_.assign(static_cast<std::size_t>(capacity), DdpCostVector{});
  total_.assign(static_cast<std::size_t>(capacity), 0.0);
}

void DdpCostFunction::score(const DdpCriticContext& c, int s, int end) {
  DdpCostVector& raw = raw_[static_cast<std::size_t>(s)];
  for (int i = 0; i < size(); ++i) raw[static_cast<std::size_t>(i)] = critics_[static_cast<std::size_t>(i)]->score(c, s, end);
}

void DdpCostFunction::normalise(const std::vector<int>& samples, const DdpCostVector& weights,
                                const DdpCostVector& range_floor) {
  DdpCostVector hi;
  lo_.fill(std::numeric_limits<double>::max());
  hi.fill(std::numeric_limits<double>::lowest());
  for (int s : samples)
    for (std::size_t i = 0; i < lo_.size(); ++i) {
      lo_[i] = std::min(lo_[i], raw_[static_cast<std::size_t>(s)][i]);
      hi[i] = std::max(hi[i], raw_[static_cast<std::size_t>(s)][i]);
    }
  weight_ = weights;
  for (std::size_t i = 0; i < lo_.size(); ++i) range_[i] = std::max(hi[i] - lo_[i], range_floor[i]);
  for (int s : samples) {
    double j = 0.0;
    for (int i = 0; i < size(); ++i) j += term(s, i);
    total_[static_cast<std::size_t>(s)] = j;
  }
}

double DdpCostFunction::term(int s, int i) const {
  const auto k = static_cast<std::size_t>(i);
  return range_[k] > 0.0 ? weight_[k] * (raw_[static_cast<std::size_t>(s)][k] - lo_[k]) / range_[k] : 0.0;
}

}  // namespace ddpnav
