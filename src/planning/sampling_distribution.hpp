// Where every sampling planner draws its control sequences from, behind one interface (in the
// spirit of MPPI-Generic's sampling distributions): MPPI's perturbations of a mean sequence, whose
// per-step noise is Gaussian, normal x log-normal (Log-MPPI) or either of them Ornstein-Uhlenbeck
// correlated in time; DWA's deterministic (v, w) grid over the dynamic window; and the DDP system's
// nominal commands with per-step Gaussian jitter, drawn from a stack of nominal-command sources: the
// dynamic window, then optionally two segments (turn, then straighten). A distribution fills the control rows of a batch; the planner rolls them
// out. Same seed, same samples; nothing allocates after allocate().
#pragma once

#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "model/fidelity_schedule.hpp"
#include "model/motion_model.hpp"
#include "msgs/messages.hpp"
#include "planning/ddp_system_config.hpp"
#include "planning/sampling.hpp"

namespace ddpnav {

/// What one cycle samples around, and the box every sampled control stays in.
struct SamplingRequest {
  const FidelitySchedule* schedule = nullptr;
  double v_min = 0.0, v_max = 0.0;  // m/s
  double w_max = 0.0;               // rad/s, symmetric
  // Around a mean sequence (perturbations): schedule->steps() values each.
  const float* mean_v = nullptr;
  const float* mean_w = nullptr;
  // Around the measured state (the dynamic window).
  double v = 0.0, w = 0.0;
  VelocityCommand previous;               // the last command sent
  double max_lateral_acceleration = 0.0;  // m/s^2: |w| <= a / |v| when > 0 (0 = off)
};

class SamplingDistribution {
 public:
  virtual ~SamplingDistribution() = default;
  /// Sizes scratch storage for up to `capacity` samples of `steps` steps (never per cycle).
  virtual void allocate(int capacity, int steps) = 0;
  /// Fills the control rows [0, k) of batch (v_cmd and w_cmd, every step) from `rng` and returns k:
  /// n for the random distributions, the grid's size (at most n) for a deterministic grid.
  virtual int sample(const SamplingRequest& request, NormalSampler& rng, MotionBatch& batch, int n) = 0;
};

/// A box of (v, w) around the measured velocity: the dynamic window of Fox et al. 1997.
struct VelocityWindow {
  double v_lo = 0.0, v_hi = 0.0, w_lo = 0.0, w_hi = 0.0;
  /// The window slides with the measured velocity and is cut by the request's box, so a robot
  /// faster than the box gets a window squeezed to the box's top (the DDP system).
  static VelocityWindow clipped_to_box(const SamplingRequest& r, double half_linear, double half_angular);
  /// The window around the measured velocity clamped into the box first, so a robot faster than
  /// the box still gets a full-width window below the box's top (DWA).
  static VelocityWindow around_clamped_velocity(const SamplingRequest& r, double half_linear, double half_angular);
};

/// Log-normal factor parameters of the NLN noise (log-MPPI_ros `Normal2LogN(0, mean(std))`, with the
/// corrected log-normal variance): the factor is exp(mu + sigma z), z ~ N(0, 1).
struct LogNormalFactor {
  double mu = 0.0;
  double sigma = 0.0;
  /// From the mean of the normal stds v: mu = exp(v / 2), sigma = sqrt(exp(v) (exp(v) - 1)), i.e.
  /// the mean and standard deviation of a log-normal whose underlying normal has variance v.
  static LogNormalFactor from_normal_std(double linear_std, double angular_std);
  /// Standard deviation of the product std * N(0,1) * factor: std * exp(mu + sigma^2).
  double effective_std(double normal_std) const;
};

/// Unit-scale noise of one step for a column of samples; the distribution scales it.
class StepNoise {
 public:
  virtual ~StepNoise() = default;
  virtual void allocate(int /*capacity*/) {}
  /// Fills v[0..n) and w[0..n) with the noise of step t (t = 0 starts a new batch).
  virtual void draw(NormalSampler& rng, const FidelitySchedule& schedule, int t, float* v, float* w, int n) = 0;
};

/// White standard normal noise (Williams et al. 2016).
class GaussianNoise final : public StepNoise {
 public:
  void draw(NormalSampler& rng, const FidelitySchedule& schedule, int t, float* v, float* w, int n) override;
};

/// Normal x log-normal noise (Mohamed et al. 2022): z exp(mu + sigma z'), heavier tailed.
class NormalLogNormalNoise final : public StepNoise {
 public:
  explicit NormalLogNormalNoise(LogNormalFactor factor) : factor_(factor) {}
  void allocate(int capacity) override { scratch_.setZero(capacity); }
  void draw(NormalSampler& rng, const FidelitySchedule& schedule, int t, float* v, float* w, int n) override;

 private:
  LogNormalFactor factor_;
  Eigen::ArrayXf scratch_;
};

/// Another noise made Ornstein-Uhlenbeck correlated in time: e_t = a e_{t-1} + sqrt(1 - a^2) z_t
/// with a = exp(-dt_t / tau), which keeps the per-step spread and gives the same correlation per
/// second under any schedule.
class OuCorrelatedNoise final : public StepNoise {
 public:
  OuCorrelatedNoise(std::unique_ptr<StepNoise> inner, double correlation_time);
  void allocate(int capacity) override;
  void draw(NormalSampler& rng, const FidelitySchedule& schedule, int t, float* v, float* w, int n) override;

 private:
  std::unique_ptr<StepNoise> inner_;
  double tau_;
  Eigen::ArrayXf state_v_, state_w_;
};

/// MPPI: control = mean + std x noise per step, clamped into the box; sample 0 is the mean itself
/// and, with include_stop, the last sample is a full stop (braking is always on the menu).
class MeanPerturbation final : public SamplingDistribution {
 public:
  MeanPerturbation(std::unique_ptr<StepNoise> noise, double linear_std, double angular_std, bool include_stop);
  void allocate(int capacity, int steps) override;
  int sample(const SamplingRequest& request, NormalSampler& rng, MotionBatch& batch, int n) override;

 private:
  std::unique_ptr<StepNoise> noise_;
  double linear_std_, angular_std_;
  bool include_stop_;
};

/// DWA: a deterministic grid of constant commands over the dynamic window, linear_samples speeds
/// by angular_samples turn rates (endpoints included), plus w = 0 at every speed when the window
/// straddles it but the grid misses it (straight driving matters most in corridors). Draws nothing
/// from the generator; sample() returns the grid's size.
class DynamicWindowGrid final : public SamplingDistribution {
 public:
  DynamicWindowGrid(int linear_samples, int angular_samples, double window_linear, double window_angular);
  /// The largest grid: every speed with one extra turn rate.
  int capacity() const { return linear_samples_ * (angular_samples_ + 1); }
  void allocate(int /*capacity*/, int /*steps*/) override {}
  int sample(const SamplingRequest& request, NormalSampler& rng, MotionBatch& batch, int n) override;

 private:
  int linear_samples_, angular_samples_;
  double window_linear_, window_angular_;
};

/// One sample's nominal command over the horizon: a speed and a turn rate that may change once.
struct NominalCommand {
  double v = 0.0, w = 0.0;  // m/s, rad/s
  double w_bound = 0.0;     // rad/s: this sample's |w| limit (the lateral acceleration at v)
  double w_second = 0.0;    // rad/s: the turn rate from t_switch on
  double v_second = 0.0;    // m/s: the speed from t_switch on
  double t_switch = std::numeric_limits<double>::infinity();  // s: never, unless a component splits the horizon
  bool fixed = false;  // a warm-start sample: sent as drawn, with no jitter and no switch
  double turn_rate_at(double time) const { return time >= t_switch ? w_second : w; }
  double speed_at(double time) const { return time >= t_switch ? v_second : v; }
};

/// Where NominalJitterSampling takes each sample's nominal command from. Drawn one sample at a time
/// so that stacked sources interleave their draws per sample (one seed, one sequence of samples,
/// whichever sources are stacked).
class NominalCommandSource {
 public:
  virtual ~NominalCommandSource() = default;
  /// Once a cycle, before the draws (e.g. to place the window).
  virtual void begin(const SamplingRequest& /*request*/) {}
  virtual NominalCommand draw(const SamplingRequest& request, NormalSampler& rng, int s) = 0;
};

/// The dynamic window around the measured velocity (half-widths window_linear / window_angular),
/// clipped to the box: (v, w) uniform over it, then |w| bounded by max_lateral_acceleration / |v|.
/// With warm_start, sample 0 repeats the previous command and sample 1 drives straight at the
/// window's top speed (both fixed).
class DynamicWindowNominal final : public NominalCommandSource {
 public:
  explicit DynamicWindowNominal(const DdpSamplingParameters& params) : params_(params) {}
  void begin(const SamplingRequest& request) override;
  NominalCommand draw(const SamplingRequest& request, NormalSampler& rng, int s) override;
  const VelocityWindow& window() const { return window_; }

 private:
  DdpSamplingParameters params_;
  VelocityWindow window_;
};

/// Two-segment samples: switch_fraction of another source's samples (not the fixed ones) change to a
/// second turn rate at a time uniform in [switch_time_min, switch_time_max]; straighten_fraction of
/// those go straight, the others turn at a rate uniform in +-w_bound. "Turn, then go straight
/// through the gap", which one arc cannot express. slow_fraction of the switching samples also slow
/// at the switch to a speed uniform in [v_min, v]: "fast now, slower at the clutter ahead", without
/// which a fast sample's open-loop arc runs into what the robot would slow for, so that over a
/// horizon of 2 s in clutter only slow samples survive and the robot sags below its top speed.
class TwoSegmentNominal final : public NominalCommandSource {
 public:
  TwoSegmentNominal(std::unique_ptr<NominalCommandSource> first, const DdpSamplingParameters& params);
  void begin(const SamplingRequest& request) override { first_->begin(request); }
  NominalCommand draw(const SamplingRequest& request, NormalSampler& rng, int s) override;

 private:
  std::unique_ptr<NominalCommandSource> first_;
  DdpSamplingParameters params_;
};

/// The DDP system's source: the dynamic window, in two segments when switch_fraction > 0.
std::unique_ptr<NominalCommandSource> make_ddp_nominal_source(const DdpSamplingParameters& params);

/// Per sample a nominal command from `source`, with per-step Gaussian jitter (linear_std,
/// angular_std: v clamped into the box, w into the sample's bound); fixed samples are sent as
/// drawn. Keeps each sample's nominal command and its time-weighted mean over the first
/// command_horizon seconds (step 0 always counts), which the DDP system's selection averages.
class NominalJitterSampling final : public SamplingDistribution {
 public:
  NominalJitterSampling(std::unique_ptr<NominalCommandSource> source, double linear_std, double angular_std,
                        double command_horizon);
  void allocate(int capacity, int steps) override;
  int sample(const SamplingRequest& request, NormalSampler& rng, MotionBatch& batch, int n) override;

  const std::vector<double>& nominal_v() const { return nominal_v_; }
  const std::vector<double>& nominal_w() const { return nominal_w_; }
  const std::vector<double>& command_v() const { return command_v_; }
  const std::vector<double>& command_w() const { return command_w_; }
  /// Off: every sample's controls one at a time (fill_sample), the path portable builds take and
  /// the tests compare the AVX2 lanes with (on by default; the same bits either way).
  void set_vector_lanes(bool on) { vector_lanes_ = on; }
  static bool has_vector_lanes();

 private:
  void fill_sample(const SamplingRequest& r, const NominalCommand& nominal, int s, MotionBatch& batch);
  /// fill_sample for samples s .. s + 3 at once, one per double lane (AVX2 builds only).
  void fill_four(const SamplingRequest& r, int s, MotionBatch& batch);

  std::unique_ptr<NominalCommandSource> source_;
  double linear_std_, angular_std_, command_horizon_;
  int steps_ = 0;
  std::vector<float> noise_;
  std::vector<double> nominal_v_, nominal_w_, command_v_, command_w_;
  std::vector<NominalCommand> nominals_;  // this cycle's draws, one per sample
  bool vector_lanes_ = true;
};

}  // namespace ddpnav
