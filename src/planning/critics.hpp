// Cost terms as small separate critics (Nav2 style: name, weight, power; prepare once per cycle, then
// score every sample of a batch), and the cost function that sums them and keeps per-term costs.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "config/config.hpp"
#include "geometry/geometry.hpp"
#include "model/fidelity_schedule.hpp"
#include "msgs/messages.hpp"
#include "perception/costmap.hpp"
#include "planning/rollout.hpp"

namespace ddpnav {

/// The part of the global path near the robot, resampled at a fixed spacing into preallocated
/// storage: what the path critic measures distances to.
class LocalPath {
 public:
  explicit LocalPath(int max_points = 256, double spacing = 0.1);
  /// Keeps the path from its point nearest to `robot` onward, up to `length` metres of arc. An
  /// empty or null path leaves the local path empty. Allocation-free.
  void update(const std::vector<Vec2>* path, Vec2 robot, double length);
  int size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const Eigen::ArrayXf& xs() const { return x_; }
  const Eigen::ArrayXf& ys() const { return y_; }
  /// Arc length from the first point to point i (m).
  const Eigen::ArrayXf& arc() const { return s_; }
  /// The point at arc length s (clamped to the path); empty path: (0, 0).
  Vec2 point_at(double s) const;
  /// For each of n points (px, py), the arc length of its projection on the path (nearest segment;
  /// the first of equally near ones) into arc; best receives the squared distance to it. Built for
  /// AVX2 (x86-64-v3) it runs 8 points at a time over the segment table that update() prepares,
  /// with the same float operations, FMAs and order as project_scalar (equal to the bit; the
  /// remainder of n mod 8 points goes through project_scalar).
  void project(const float* px, const float* py, int n, float* arc, float* best) const;
  /// The scalar path of project(), always compiled (tests compare the two).
  void project_scalar(const float* px, const float* py, int n, float* arc, float* best) const;
  /// Whether project() has a vector path in this build.
  static bool has_vector_projection();
  /// Arc length of the whole local path (m).
  double length() const { return size_ > 0 ? s_[size_ - 1] : 0.0; }
  double spacing() const { return spacing_; }

 private:
  /// Fills the segment table from x_, y_, s_ (the end of every update()).
  void prepare_segments();

  int size_ = 0;
  double spacing_;
  Eigen::ArrayXf x_, y_, s_;
  // The segments of non-zero length, for project()'s vector path: start, direction, 1 / length^2,
  // arc length at the start and length of arc, as project_scalar computes them per segment.
  int segments_ = 0;
  Eigen::ArrayXf seg_ax_, seg_ay_, seg_abx_, seg_aby_, seg_inv_, seg_s0_, seg_len_;
};

/// What every critic may read in one cycle.
struct CostContext {
  const RolloutBatch* batch = nullptr;
  const FidelitySchedule* schedule = nullptr;
  RolloutStart start;
  Vec2 local_goal;
  Vec2 global_goal;
  const LocalPath* path = nullptr;
  const RollingCostmap* costmap = nullptr;  // only for the costmap critic
  VelocityCommand previous_command;
  double max_linear_velocity = 1.0;   // m/s, the planner's limit this run
  double max_angular_velocity = 1.0;  // rad/s
  /// Arc length along `path` of each sample's final position projected on it; filled by
  /// CostFunction::evaluate when a critic asks for it (needs_end_projection), else null.
  const Eigen::ArrayXf* end_arc = nullptr;
};

class Critic {
 public:
  Critic(std::string name, double weight, double power) : name_(std::move(name)), weight_(weight), power_(power) {}
  virtual ~Critic() = default;
  const std::string& name() const { return name_; }
  double weight() const { return weight_; }
  double power() const { return power_; }

  /// Sizes per-sample scratch storage (called by CostFunction::allocate, never per cycle).
  virtual void allocate(int /*capacity*/) {}
  /// Once per cycle, before scoring (e.g. to precompute what depends only on the request).
  virtual void prepare(const CostContext&) {}
  /// Writes the raw (unweighted, >= 0) cost of each of the batch's samples into raw[0..samples).
  virtual void score(const CostContext& ctx, Eigen::Ref<Eigen::ArrayXf> raw) = 0;
  /// True when score() reads CostContext::end_arc (computed once per cycle for all critics).
  virtual bool needs_end_projection() const { return false; }

 private:
  std::string name_;
  double weight_;
  double power_;
};

/// The critic names make_critics accepts, in evaluation order.
const std::vector<std::string>& critic_names();

/// Builds the critics listed in a planner's `critics` section: each entry `NAME: {weight, power,
/// ...critic options}`. Unknown names, or a critic not in `allowed` (when non-empty), are a ConfigError.
std::vector<std::unique_ptr<Critic>> make_critics(const ConfigNode& critics_section,
                                                  const std::vector<std::string>& allowed = {});

/// Sums weight * raw^power over the critics. Invalid samples get +infinity in total() (their terms
/// stay finite, for inspection). Preallocated; evaluate() does not allocate.
class CostFunction {
 public:
  explicit CostFunction(std::vector<std::unique_ptr<Critic>> critics);
  void allocate(int capacity);
  void evaluate(const CostContext& ctx);

  int size() const { return static_cast<int>(critics_.size()); }
  const Critic& critic(int i) const { return *critics_[static_cast<std::size_t>(i)]; }
  /// Weighted cost of critic i for sample s (this cycle).
  float term(int i, int s) const { return terms_(s, i); }
  const Eigen::ArrayXf& total() const { return total_; }
  /// Fills out with (name, weighted cost) of every critic for sample s, reusing out's storage.
  void terms_of(int s, std::vector<std::pair<std::string, double>>& out) const;

 private:
  std::vector<std::unique_ptr<Critic>> critics_;
  Eigen::ArrayXXf terms_;  // capacity x critics
  Eigen::ArrayXf raw_;
  Eigen::ArrayXf total_;
  Eigen::ArrayXf end_arc_, end_best_;  // the shared end projection and its scratch
};

}  // namespace ddpnav
