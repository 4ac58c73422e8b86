#include "planning/critics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace ddpnav {

// ---------------------------------------------------------------------------------------------
// LocalPath

LocalPath::LocalPath(int max_points, double spacing) : spacing_(spacing) {
  if (max_points < 2 || !(spacing > 0.0)) throw std::invalid_argument("LocalPath: need max_points >= 2 and spacing > 0");
  x_.setZero(max_points);
  y_.setZero(max_points);
  s_.setZero(max_points);
  for (auto* a : {&seg_ax_, &seg_ay_, &seg_abx_, &seg_aby_, &seg_inv_, &seg_s0_, &seg_len_}) a->setZero(max_points);
}

void LocalPath::update(const std::vector<Vec2>* path, Vec2 robot, double length) {
  size_ = 0;
  segments_ = 0;
  if (path == nullptr || path->empty()) return;
  const auto& p = *path;
  std::size_t nearest = 0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double d = (p[i] - robot).squared_norm();
    if (d < best) {
      best = d;
      nearest = i;
    }
  }
  const int cap = static_cast<int>(x_.size());
  auto push = [&](Vec2 q) {
    x_[size_] = static_cast<float>(q.x);
    y_[size_] = static_cast<float>(q.y);
    s_[size_] = size_ == 0 ? 0.0f : s_[size_ - 1] + static_cast<float>(std::hypot(q.x - x_[size_ - 1], q.y - y_[size_ - 1]));
    ++size_;
  };
  push(p[nearest]);
  // Walk the polyline, emitting a point every `spacing` metres of arc, then the final vertex.
  double travelled = 0.0, next_emit = spacing_;
  for (std::size_t i = nearest; i + 1 < p.size(); ++i) {
    const Vec2 a = p[i], b = p[i + 1];
    const double seg = distance(a, b);
    // The tolerance keeps points that land on a vertex or on `length` despite rounding.
    while (next_emit <= travelled + seg + 1e-9 && next_emit <= length + 1e-9 && size_ < cap) {
      push(a + (b - a) * std::min(1.0, (next_emit - travelled) / seg));
      next_emit += spacing_;
    }
    travelled += seg;
    if (travelled >= length || size_ >= cap) {
      prepare_segments();
      return;
    }
  }
  const Vec2 last{x_[size_ - 1], y_[size_ - 1]};
  if (size_ < cap && distance(last, p.back()) > 1e-3) push(p.back());
  prepare_segments();
}

void LocalPath::prepare_segments() {
  segments_ = 0;
  for (int j = 0; j + 1 < size_; ++j) {
    const float ax = x_[j], ay = y_[j];
    const float abx = x_[j + 1] - ax, aby = y_[j + 1] - ay;
    const float len2 = abx * abx + aby * aby;
    if (len2 <= 0.0f) continue;  // as project_scalar: NaN lengths stay in
    seg_ax_[segments_] = ax;
    seg_ay_[segments_] = ay;
    seg_abx_[segments_] = abx;
    seg_aby_[segments_] = aby;
    seg_inv_[segments_] = 1.0f / len2;
    seg_s0_[segments_] = s_[j];
    seg_len_[segments_] = s_[j + 1] - s_[j];
    ++segments_;
  }
}

Vec2 LocalPath::point_at(double s) const {
  if (size_ == 0) return {};
  if (s <= 0.0) return {x_[0], y_[0]};
  // Points are spacing_ apart except the last: start from the index that spacing predicts.
  int j = std::clamp(static_cast<int>(s / spacing_), 0, size_ - 1);
  while (j > 0 && s_[j] > s) --j;
  while (j + 1 < size_ && s_[j + 1] < s) ++j;
  if (j + 1 >= size_) return {x_[size_ - 1], y_[size_ - 1]};
  const double s0 = s_[j], s1 = s_[j + 1];
  const double u = s1 > s0 ? std::clamp((s - s0) / (s1 - s0), 0.0, 1.0) : 0.0;
  return {x_[j] + u * (x_[j + 1] - x_[j]), y_[j] + u * (y_[j + 1] - y_[j])};
}

#if defined(__AVX2__)
namespace {
/// a * b rounded on its own: GCC contracts a product and a following subtraction of intrinsics into
/// one FMA (-ffp-contract=fast), which project_scalar's compiled code does not do for dx - u abx.
inline __m256 unfused_mul(__m256 a, __m256 b) {
  __m256 p = _mm256_mul_ps(a, b);
  asm("" : "+x"(p));
  return p;
}
}  // namespace
#endif

bool LocalPath::has_vector_projection() {
#if defined(__AVX2__)
  return true;
#else
  return false;
#endif
}

// Points outer (8 in registers), segments inner: each point still meets the segments in path
// order, and every lane does project_scalar's operations in its order. That loop as written does
// not vectorise (GCC keeps its clamps and selects as branches under -ftrapping-math), and it was
// 10 % of MPPI at Nav2's size (docs/PERFORMANCE.md).
void LocalPath::project(const float* px, const float* py, int n, float* arc, float* best) const {
  int i = 0;
#if defined(__AVX2__)
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
  for (; i + 8 <= n; i += 8) {
    const __m256 x = _mm256_loadu_ps(px + i), y = _mm256_loadu_ps(py + i);
    __m256 b = _mm256_set1_ps(std::numeric_limits<float>::max()), a = zero;
    for (int j = 0; j < segments_; ++j) {
      const __m256 abx = _mm256_set1_ps(seg_abx_[j]), aby = _mm256_set1_ps(seg_aby_[j]);
      const __m256 dx = _mm256_sub_ps(x, _mm256_set1_ps(seg_ax_[j])), dy = _mm256_sub_ps(y, _mm256_set1_ps(seg_ay_[j]));
      __m256 u = _mm256_mul_ps(_mm256_fmadd_ps(dx, abx, unfused_mul(dy, aby)), _mm256_set1_ps(seg_inv_[j]));
      // max(0, u) then min(1, u) in this operand order keep a NaN u, as the scalar clamp does.
      u = _mm256_min_ps(one, _mm256_max_ps(zero, u));
      const __m256 ex = _mm256_sub_ps(dx, unfused_mul(u, abx)), ey = _mm256_sub_ps(dy, unfused_mul(u, aby));
      const __m256 d2 = _mm256_fmadd_ps(ex, ex, unfused_mul(ey, ey));
      const __m256 closer = _mm256_cmp_ps(d2, b, _CMP_LT_OQ);
      b = _mm256_blendv_ps(b, d2, closer);
      a = _mm256_blendv_ps(a, _mm256_fmadd_ps(u, _mm256_set1_ps(seg_len_[j]), _mm256_set1_ps(seg_s0_[j])), closer);
    }
    _mm256_storeu_ps(best + i, b);
    _mm256_storeu_ps(arc + i, a);
  }
#endif
  project_scalar(px + i, py + i, n - i, arc + i, best + i);
}

void LocalPath::project_scalar(const float* px, const float* py, int n, float* arc, float* best) const {
  for (int s = 0; s < n; ++s) {
    best[s] = std::numeric_limits<float>::max();
    arc[s] = 0.0f;
  }
  for (int j = 0; j + 1 < size_; ++j) {
    const float ax = x_[j], ay = y_[j];
    const float abx = x_[j + 1] - ax, aby = y_[j + 1] - ay;
    const float len2 = abx * abx + aby * aby;
    if (len2 <= 0.0f) continue;
    const float inv = 1.0f / len2, s0 = s_[j], len = s_[j + 1] - s_[j];
    // GCC compiles this loop to scalar code with branches; the FMAs it forms (dot, d2, arc) are
    // the ones project()'s vector path writes out.
    for (int s = 0; s < n; ++s) {
      const float dx = px[s] - ax, dy = py[s] - ay;
      float u = (dx * abx + dy * aby) * inv;
      u = u < 0.0f ? 0.0f : (u > 1.0f ? 1.0f : u);
      const float ex = dx - u * abx, ey = dy - u * aby;
      const float d2 = ex * ex + ey * ey;
      const bool closer = d2 < best[s];
      best[s] = closer ? d2 : best[s];
      arc[s] = closer ? s0 + u * len : arc[s];
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Critics

namespace {

using Raw = Eigen::Ref<Eigen::ArrayXf>;

// Time weights of the steps (interval / horizon): averages over a rollout weigh each step by the
// time it covers, so a term means the same under uniform and decremental schedules.
double time_weight(const CostContext& c, int t) { return c.schedule->step(t).interval / c.schedule->horizon(); }

/// Distance from the end of the rollout to the local goal (m).
class GoalCritic final : public Critic {
 public:
  using Critic::Critic;
  void score(const CostContext& c, Raw raw) override {
    const auto& b = *c.batch;
    const int n = b.samples(), last = b.steps() - 1;
    const float gx = static_cast<float>(c.local_goal.x), gy = static_cast<float>(c.local_goal.y);
    raw = ((b.x.col(last).head(n) - gx).square() + (b.y.col(last).head(n) - gy).square()).sqrt();
  }
};

/// Closeness to obstacles: ((d - c_min) / d)+ with c_min the smallest conservative body clearance
/// along the rollout and d the influence distance, so 0 beyond d and 1 at contact.
class ObstacleCritic final : public Critic {
 public:
  ObstacleCritic(std::string name, double weight, double power, double influence)
      : Critic(std::move(name), weight, power), influence_(static_cast<float>(influence)) {}
  void score(const CostContext& c, Raw raw) override {
    const int n = c.batch->samples();
    raw = ((influence_ - c.batch->min_clearance.head(n)) / influence_).max(0.0f);
  }

 private:
  float influence_;
};

/// Mean distance (m) from the rollout to the local path, sampled at a few times along the horizon.
class PathCritic final : public Critic {
 public:
  PathCritic(std::string name, double weight, double power, int evaluation_points)
      : Critic(std::move(name), weight, power), evaluation_points_(evaluation_points) {}
  void allocate(int capacity) override {
    best_.setZero(capacity);
    steps_.reserve(static_cast<std::size_t>(evaluation_points_));
  }
  void prepare(const CostContext& c) override {
    // The steps whose end times are nearest to horizon * j / m, j = 1..m (distinct).
    steps_.clear();
    const double T = c.schedule->horizon();
    for (int j = 1; j <= evaluation_points_; ++j) {
      const double target = T * j / evaluation_points_;
      int best = 0;
      double err = std::numeric_limits<double>::infinity();
      for (int t = 0; t < c.schedule->steps(); ++t) {
        const double e = std::abs(c.schedule->step(t).end_time() - target);
        if (e < err) {
          err = e;
          best = t;
        }
      }
      if (steps_.empty() || steps_.back() != best) steps_.push_back(best);
    }
  }
  void score(const CostContext& c, Raw raw) override {
    raw.setZero();
    const LocalPath* path = c.path;
    if (path == nullptr || path->empty() || steps_.empty()) return;
    const auto& b = *c.batch;
    const int n = b.samples();
    auto best = best_.head(n);
    for (int t : steps_) {
      const auto px = b.x.col(t).head(n);
      const auto py = b.y.col(t).head(n);
      const float x0 = path->xs()[0], y0 = path->ys()[0];
      best = (px - x0).square() + (py - y0).square();
      for (int j = 0; j + 1 < path->size(); ++j) {
        const float ax = path->xs()[j], ay = path->ys()[j];
        const float abx = path->xs()[j + 1] - ax, aby = path->ys()[j + 1] - ay;
        const float len2 = abx * abx + aby * aby;
        if (len2 <= 0.0f) continue;
        const auto u = (((px - ax) * abx + (py - ay) * aby) / len2).max(0.0f).min(1.0f);
        best = best.min((px - ax - u * abx).square() + (py - ay - u * aby).square());
      }
      raw += best.sqrt();
    }
    raw /= static_cast<float>(steps_.size());
  }

 private:
  int evaluation_points_;
  std::vector<int> steps_;
  Eigen::ArrayXf best_;
};

/// Progress along the local path: the arc length (m) left between the projection of the rollout's
/// end onto the local path and the path's end. Unlike the straight-line goal distance it rewards
/// going around an obstacle the way the global path does, which keeps short-horizon planners out of
/// the local minimum in front of it. No path: 0.
class ProgressCritic final : public Critic {
 public:
  using Critic::Critic;
  bool needs_end_projection() const override { return true; }
  void score(const CostContext& c, Raw raw) override {
    raw.setZero();
    const LocalPath* path = c.path;
    if (path == nullptr || path->size() < 2 || c.end_arc == nullptr) return;
    raw = static_cast<float>(path->length()) - c.end_arc->head(c.batch->samples());
  }
};

/// Heading error at the end of the rollout to the bearing of the local path point `lookahead`
/// metres (of arc) beyond the end's projection on the path, over pi (0 .. 1). It turns the robot
/// toward a path that leaves sideways or behind it (where the local goal, further on, may lie
/// straight ahead), like Nav2's PathAngleCritic. No path: 0.
class PathAngleCritic final : public Critic {
 public:
  PathAngleCritic(std::string name, double weight, double power, double lookahead)
      : Critic(std::move(name), weight, power), lookahead_(lookahead) {}
  bool needs_end_projection() const override { return true; }
  void score(const CostContext& c, Raw raw) override {
    raw.setZero();
    const LocalPath* path = c.path;
    if (path == nullptr || path->size() < 2 || c.end_arc == nullptr) return;
    const auto& arc = *c.end_arc;
    const auto& b = *c.batch;
    const int n = b.samples(), last = b.steps() - 1;
    for (int s = 0; s < n; ++s) {
      const Vec2 target = path->point_at(arc[s] + lookahead_);
      const double dx = target.x - b.x(s, last), dy = target.y - b.y(s, last);
      if (dx * dx + dy * dy < 1e-6) continue;
      raw[s] = static_cast<float>(std::abs(wrap_angle(std::atan2(dy, dx) - b.yaw(s, last))) / std::numbers::pi);
    }
  }

 private:
  double lookahead_;
};

/// Heading error at the end of the rollout to the bearing of the local goal, over pi (0 .. 1).
/// Within `min_distance` of the goal the bearing is meaningless and the term is 0.
class HeadingCritic final : public Critic {
 public:
  HeadingCritic(std::string name, double weight, double power, double min_distance)
      : Critic(std::move(name), weight, power), min_distance_(min_distance) {}
  void score(const CostContext& c, Raw raw) override {
    const auto& b = *c.batch;
    const int n = b.samples(), last = b.steps() - 1;
    for (int s = 0; s < n; ++s) {
      const double dx = c.local_goal.x - b.x(s, last), dy = c.local_goal.y - b.y(s, last);
      if (dx * dx + dy * dy < min_distance_ * min_distance_) {
        raw[s] = 0.0f;
        continue;
      }
      raw[s] = static_cast<float>(std::abs(wrap_angle(std::atan2(dy, dx) - b.yaw(s, last))) / std::numbers::pi);
    }
  }

 private:
  double min_distance_;
};

/// Time-averaged (w / w_max)^2 over the rollout. The paper's code computes this and never adds it.
class AngularVelocityCritic final : public Critic {
 public:
  using Critic::Critic;
  void score(const CostContext& c, Raw raw) override {
    const auto& b = *c.batch;
    const int n = b.samples();
    const float inv = static_cast<float>(1.0 / (c.max_angular_velocity * c.max_angular_velocity));
    raw.setZero();
    for (int t = 0; t < b.steps(); ++t) raw += b.w.col(t).head(n).square() * static_cast<float>(time_weight(c, t) * inv);
  }
};

/// Change of the first command from the previous one, and optionally within the sequence, each
/// normalised by the limits: ((dv / v_max)^2 + (dw / w_max)^2).
class SmoothnessCritic final : public Critic {
 public:
  SmoothnessCritic(std::string name, double weight, double power, double sequence_scale)
      : Critic(std::move(name), weight, power), sequence_scale_(static_cast<float>(sequence_scale)) {}
  void score(const CostContext& c, Raw raw) override {
    const auto& b = *c.batch;
    const int n = b.samples();
    const float iv = static_cast<float>(1.0 / c.max_linear_velocity), iw = static_cast<float>(1.0 / c.max_angular_velocity);
    const float pv = static_cast<float>(c.previous_command.linear), pw = static_cast<float>(c.previous_command.angular);
    raw = ((b.v_cmd.col(0).head(n) - pv) * iv).square() + ((b.w_cmd.col(0).head(n) - pw) * iw).square();
    if (sequence_scale_ > 0.0f && b.steps() > 1) {
      const float k = sequence_scale_ / static_cast<float>(b.steps() - 1);
      for (int t = 1; t < b.steps(); ++t)
        raw += k * (((b.v_cmd.col(t).head(n) - b.v_cmd.col(t - 1).head(n)) * iv).square() +
                    ((b.w_cmd.col(t).head(n) - b.w_cmd.col(t - 1).head(n)) * iw).square());
    }
  }

 private:
  float sequence_scale_;
};

/// Shortfall of the time-averaged speed from the limit: (1 - mean v / v_max)+.
class SpeedCritic final : public Critic {
 public:
  using Critic::Critic;
  void score(const CostContext& c, Raw raw) override {
    const auto& b = *c.batch;
    const int n = b.samples();
    raw.setConstant(1.0f);
    const float inv = static_cast<float>(1.0 / c.max_linear_velocity);
    for (int t = 0; t < b.steps(); ++t) raw -= b.v.col(t).head(n) * static_cast<float>(time_weight(c, t) * inv);
    raw = raw.max(0.0f);
  }
};

/// Time-averaged inflation cost of the costmap cell under the centre, over 253 (0 .. 1): the soft
/// obstacle term for planners that look at the costmap instead of the distance field.
class CostmapCritic final : public Critic {
 public:
  using Critic::Critic;
  void score(const CostContext& c, Raw raw) override {
    if (c.costmap == nullptr) throw std::invalid_argument("costmap critic: the planning request has no costmap");
    const auto& b = *c.batch;
    const int n = b.samples();
    for (int s = 0; s < n; ++s) {
      double acc = 0.0;
      for (int t = 0; t < b.steps(); ++t)
        acc += time_weight(c, t) * std::min<double>(c.costmap->cost({b.x(s, t), b.y(s, t)}), RollingCostmap::kInscribed);
      raw[s] = static_cast<float>(acc / RollingCostmap::kInscribed);
    }
  }
};

}  // namespace

const std::vector<std::string>& critic_names() {
  static const std::vector<std::string> names{"goal",  "progress",         "obstacle",   "path",  "path_angle", "heading",
                                              "angular_velocity", "smoothness", "speed", "costmap"};
  return names;
}

std::vector<std::unique_ptr<Critic>> make_critics(const ConfigNode& section, const std::vector<std::string>& allowed) {
  const auto& known = critic_names();
  for (const auto& kv : section.yaml()) {
    const std::string key = kv.first.as<std::string>();
    std::string list;
    for (const auto& k : (allowed.empty() ? known : allowed)) list += (list.empty() ? "" : ", ") + k;
    const bool is_known = std::find(known.begin(), known.end(), key) != known.end();
    const bool is_allowed = allowed.empty() || std::find(allowed.begin(), allowed.end(), key) != allowed.end();
    if (!is_known || !is_allowed)
      throw ConfigError(section.file() + ": key '" + section.qualified(key) + "': not a critic of this planner (one of {" +
                        list + "})");
  }
  std::vector<std::unique_ptr<Critic>> out;
  for (const auto& name : known) {
    if (!section.has(name)) continue;
    const ConfigNode c = section.child(name);
    const double weight = c.get_double("weight", 0.0, 1.0e6);
    const double power = c.get_double_or("power", 1.0, 0.5, 4.0);
    if (name == "goal") {
      out.push_back(std::make_unique<GoalCritic>(name, weight, power));
    } else if (name == "progress") {
      out.push_back(std::make_unique<ProgressCritic>(name, weight, power));
    } else if (name == "obstacle") {
      out.push_back(std::make_unique<ObstacleCritic>(name, weight, power, c.get_double("influence_distance", 0.01, 5.0)));
    } else if (name == "path") {
      out.push_back(std::make_unique<PathCritic>(name, weight, power, c.get_int("evaluation_points", 1, 100)));
    } else if (name == "path_angle") {
      out.push_back(std::make_unique<PathAngleCritic>(name, weight, power, c.get_double("lookahead", 0.0, 10.0)));
    } else if (name == "heading") {
      out.push_back(std::make_unique<HeadingCritic>(name, weight, power, c.get_double("min_distance", 0.0, 5.0)));
    } else if (name == "angular_velocity") {
      out.push_back(std::make_unique<AngularVelocityCritic>(name, weight, power));
    } else if (name == "smoothness") {
      out.push_back(std::make_unique<SmoothnessCritic>(name, weight, power, c.get_double("sequence_scale", 0.0, 100.0)));
    } else if (name == "speed") {
      out.push_back(std::make_unique<SpeedCritic>(name, weight, power));
    } else if (name == "costmap") {
      out.push_back(std::make_unique<CostmapCritic>(name, weight, power));
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// CostFunction

CostFunction::CostFunction(std::vector<std::unique_ptr<Critic>> critics) : critics_(std::move(critics)) {}

void CostFunction::allocate(int capacity) {
  terms_.setZero(capacity, std::max(1, size()));
  raw_.setZero(capacity);
  total_.setZero(capacity);
  end_arc_.setZero(capacity);
  end_best_.setZero(capacity);
  for (auto& c : critics_) c->allocate(capacity);
}

void CostFunction::evaluate(const CostContext& context) {
  const auto& b = *context.batch;
  const int n = b.samples();
  if (n > total_.size()) throw std::invalid_argument("CostFunction: batch larger than the allocated capacity");
  CostContext ctx = context;
  ctx.end_arc = nullptr;
  bool project = false;
  for (const auto& c : critics_) project = project || (c->weight() != 0.0 && c->needs_end_projection());
  if (project && ctx.path != nullptr && ctx.path->size() >= 2) {
    const int last = b.steps() - 1;
    ctx.path->project(&b.x(0, last), &b.y(0, last), n, end_arc_.data(), end_best_.data());
    ctx.end_arc = &end_arc_;
  }
  auto total = total_.head(n);
  total.setZero();
  for (int i = 0; i < size(); ++i) {
    Critic& c = *critics_[static_cast<std::size_t>(i)];
    auto term = terms_.col(i).head(n);
    if (c.weight() == 0.0) {
      term.setZero();
      continue;
    }
    c.prepare(ctx);
    auto raw = raw_.head(n);
    c.score(ctx, raw);
    raw = raw.max(0.0f);
    if (c.power() == 1.0)
      term = raw * static_cast<float>(c.weight());
    else if (c.power() == 2.0)
      term = raw.square() * static_cast<float>(c.weight());
    else
      term = raw.pow(static_cast<float>(c.power())) * static_cast<float>(c.weight());
    total += term;
  }
  for (int s = 0; s < n; ++s)
    if (!b.valid(s) || !std::isfinite(total[s])) total[s] = std::numeric_limits<float>::infinity();
}

void CostFunction::terms_of(int s, std::vector<std::pair<std::string, double>>& out) const {
  if (out.size() != critics_.size()) out.resize(critics_.size());
  for (int i = 0; i < size(); ++i) {
    auto& e = out[static_cast<std::size_t>(i)];
    e.first = critics_[static_cast<std::size_t>(i)]->name();  // same length each cycle: reuses storage
    e.second = terms_(s, i);
  }
}

}  // namespace ddpnav
