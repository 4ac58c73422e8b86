// MPPI (Williams et al. 2016) and Log-MPPI (Mohamed et al. 2022): a warm-started control sequence is
// perturbed (Gaussian, or normal x log-normal), rolled out, weighted by exp(-(S - S_min) / lambda) and
// averaged. Log-MPPI checks collisions on the rolling costmap with a binary obstacle cost.
#pragma once

#include <memory>
#include <vector>

#include "planning/sampling.hpp"
#include "planning/sampling_distribution.hpp"
#include "config/param_table.hpp"
#include "planning/sampling_planner.hpp"

namespace ddpnav {

enum class NoiseKind { gaussian, normal_log_normal };
enum class Averaging { all, best_n };

struct MppiSampling {
  int samples{};
  double linear_std{};   // m/s: std of the normal factor of the per-step perturbation
  double angular_std{};  // rad/s
  double temperature{};  // lambda, in cost units
  /// Correlation time (s) of the perturbations along a sample: each step's noise is an
  /// Ornstein-Uhlenbeck draw, eps_t = a eps_{t-1} + sqrt(1 - a^2) z_t with a = exp(-dt_t / tau),
  /// which keeps the per-step std and makes it schedule-agnostic. 0 = white noise (Williams 2016).
  double noise_correlation_time{};
  NoiseKind noise{};
  Averaging averaging{};
  int best_n{};
  bool rank_weighting{};      // best_n: multiply by ((N - k) / N)^2 (the paper's code)
  bool include_stop_sample{};  // one sample is the all-zero sequence: braking is always on the menu
  /// Reads mppi.yaml / log_mppi.yaml `sampling` (numbers and flags through mppi_sampling_params()).
  static MppiSampling from_config(const ConfigNode& section);
};

/// The one declaration (key, member, range) of each numeric and boolean `sampling` key; the struct
/// above has no defaults.
const ParamTable<MppiSampling>& mppi_sampling_params();

class MppiPlanner final : public SamplingPlanner {
 public:
  /// `yaml` is mppi.yaml (distance-field footprint checks) or log_mppi.yaml (costmap, NLN noise:
  /// `log_mppi` true); `variant` names the schedule section ("baseline" or "ddp").
  MppiPlanner(std::string name, const ConfigNode& yaml, const std::string& variant, const PlannerOptions& options,
              bool log_mppi);
  VelocityCommand plan(const PlanningRequest& request, PlanDiagnostics& diagnostics) override;
  void reset() override;

  const MppiSampling& sampling() const { return sampling_; }
  /// The current mean control sequence (after the last plan(), before the next shift).
  const Eigen::ArrayXf& mean_linear() const { return mean_v_; }
  const Eigen::ArrayXf& mean_angular() const { return mean_w_; }

 private:
  void warm_start(double elapsed);
  /// Weighted average of the valid samples into mean_v_/mean_w_; false when none is valid.
  bool update_mean();

  MppiSampling sampling_;
  bool initialised_ = false;
  Eigen::ArrayXf mean_v_, mean_w_, shifted_v_, shifted_w_;
  Eigen::ArrayXf weights_;
  std::vector<int> order_;
  Eigen::ArrayXf best_weight_;  // best_n weights, by rank
  RolloutBatch mean_batch_;  // the averaged sequence, rolled out and checked before it is sent
};

}  // namespace ddpnav
