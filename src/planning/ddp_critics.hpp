// The DDP system's cost terms as critics with their own names (the Nav2 pattern: each critic scores
// the rollouts from shared cycle data), and the cost function that runs them, normalises each term
// min-max over the valid samples and sums the weighted terms. Raw costs are in double, one sample at
// a time: a sample is scored only over the steps before its first (late) collision.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "geometry/geometry.hpp"
#include "msgs/messages.hpp"
#include "planning/ddp_system_config.hpp"
#include "planning/rollout.hpp"

namespace ddpnav {

/// How a sample sits against the local path, measured once per sample before the critics run (one
/// projection serves both the path and the progress critics).
struct DdpPathMeasure {
  static constexpr int kMaxCheckpoints = 4;
  std::array<double, kMaxCheckpoints> distance{};  // m from the path at each checkpoint reached
  int count = 0;                                   // checkpoints measured
  double end_arc = 0.0;                            // arc length (m) of the last measured state's projection
};

/// What the critics read in one sampling pass.
struct DdpCriticContext {
  const RolloutBatch* batch = nullptr;
  const double* intervals = nullptr;  // per step (s)
  double horizon = 0.0;               // s
  Vec2 goal;
  VelocityCommand previous_command;
  double linear_scale = 1.0;          // m/s: smoothness divides the v change by this
  double angular_scale = 1.0;         // rad/s: and the w change by this
  const double* nominal_v = nullptr;  // per sample: the nominal (noise-free) command of its sequence
  const double* nominal_w = nullptr;
  int heading_begin = 0;              // first step of the heading term's window (the last quarter)
  bool path_valid = false;
  const DdpPathMeasure* path = nullptr;  // per sample, when path_valid
  DdpCostParameters costs;
};

class DdpCritic {
 public:
  explicit DdpCritic(DdpCostTerm term) : term_(term) {}
  virtual ~DdpCritic() = default;
  DdpCostTerm term() const { return term_; }
  /// The weight key in ddp.yaml and the name in diagnostics.
  const char* name() const { return ddp_cost_term_name(term_); }
  /// Raw (unnormalised) cost of sample s scored over its first `end` steps (1 <= end <= steps).
  virtual double score(const DdpCriticContext& c, int s, int end) const = 0;
  /// score() of samples s[k] over end[k] steps for k < 4 into out[k]; critics with AVX2 lanes
  /// override it with the bits of score() (tests DdpCritics.*Lanes*).
  virtual void score4(const DdpCriticContext& c, const int* s, const int* end, double* out) const;

 private:
  DdpCostTerm term_;
};

/// "goal": the closest approach (m) to the goal over the scored steps, not the end distance, so that
/// a rollout that drives through a near goal is not beaten by one that stops on it.
class ClosestApproachCritic final : public DdpCritic {
 public:
  ClosestApproachCritic() : DdpCritic(DdpCostTerm::goal) {}
  double score(const DdpCriticContext& c, int s, int end) const override;
  void score4(const DdpCriticContext& c, const int* s, const int* end, double* out) const override;
};

/// "obstacle": sum over the scored steps of 1/c - 1/influence for body clearances c under the
/// influence distance (c floored at obstacle_floor); each step cut off by a late collision costs
/// costs.truncated_step_cost (the fraction resolved for the run's max speed) x touching (1/floor - 1/influence).
class ObstacleProximityCritic final : public DdpCritic {
 public:
  ObstacleProximityCritic() : DdpCritic(DdpCostTerm::obstacle) {}
  double score(const DdpCriticContext& c, int s, int end) const override;
  void score4(const DdpCriticContext& c, const int* s, const int* end, double* out) const override;
};

/// "path": mean distance (m) to the local path at the checkpoints (quarters of the horizon) reached.
class PathDistanceCritic final : public DdpCritic {
 public:
  PathDistanceCritic() : DdpCritic(DdpCostTerm::path) {}
  double score(const DdpCriticContext& c, int s, int end) const override;
};

/// "progress": minus the arc length (m) along the local path reached by the last scored state.
class PathProgressCritic final : public DdpCritic {
 public:
  PathProgressCritic() : DdpCritic(DdpCostTerm::progress) {}
  double score(const DdpCriticContext& c, int s, int end) const override;
};

/// "smoothness": squared change of the sample's nominal command from the previous command, each
/// axis divided by its scale.
class CommandChangeCritic final : public DdpCritic {
 public:
  CommandChangeCritic() : DdpCritic(DdpCostTerm::smoothness) {}
  double score(const DdpCriticContext& c, int s, int end) const override;
};

/// "heading": mean of (1 - cos(bearing error to the goal)) / 2 over the last quarter of the scored
/// steps (the paper's terminal heading term, free of atan2); poses nearer the goal than
/// heading_min_distance add nothing (the bearing flips there) but still count in the mean.
class GoalHeadingCritic final : public DdpCritic {
 public:
  GoalHeadingCritic() : DdpCritic(DdpCostTerm::heading) {}
  double score(const DdpCriticContext& c, int s, int end) const override;
  void score4(const DdpCriticContext& c, const int* s, const int* end, double* out) const override;
};

/// "angular": time integral of |w| over the scored steps divided by the horizon (rad/s on average).
class AngularEffortCritic final : public DdpCritic {
 public:
  AngularEffortCritic() : DdpCritic(DdpCostTerm::angular) {}
  double score(const DdpCriticContext& c, int s, int end) const override;
  void score4(const DdpCriticContext& c, const int* s, const int* end, double* out) const override;
};

/// Distance (m) the sample travels over its first `end` steps: rollouts that travel less than a
/// mode's min_length are not scored at all.
double travelled_length(const RolloutBatch& batch, const double* intervals, int s, int end);

/// The seven critics in DdpCostTerm order, their raw costs per sample, the min-max normalisation and
/// the weighted total. Sized once; evaluate() and normalise() do not allocate.
class DdpCostFunction {
 public:
  explicit DdpCostFunction(int capacity);
  int size() const { return static_cast<int>(critics_.size()); }
  const DdpCritic& critic(int i) const { return *critics_[static_cast<std::size_t>(i)]; }

  /// Raw costs of sample s over its first `end` steps.
  void score(const DdpCriticContext& c, int s, int end);
  /// score() of samples s[k] over end[k] steps for k < 4, the same bits (critics' score4).
  void score4(const DdpCriticContext& c, const int* s, const int* end);
  /// Whether the critics' score4 runs in AVX2 lanes in this build (else score() four times).
  static bool has_vector_lanes();
  /// Per term: lo and range (max(hi - lo, floor)) over `samples`; then each listed sample's total.
  void normalise(const std::vector<int>& samples, const DdpCostVector& weights, const DdpCostVector& range_floor);
  double raw(int s, int i) const { return raw_[static_cast<std::size_t>(s)][static_cast<std::size_t>(i)]; }
  /// Weighted normalised term i of sample s (after normalise()).
  double term(int s, int i) const;
  double total(int s) const { return total_[static_cast<std::size_t>(s)]; }
  const std::vector<double>& totals() const { return total_; }

 private:
  std::vector<std::unique_ptr<DdpCritic>> critics_;
  std::vector<DdpCostVector> raw_;
  std::vector<double> total_;
  DdpCostVector lo_{}, range_{}, weight_{};
};

}  // namespace ddpnav
