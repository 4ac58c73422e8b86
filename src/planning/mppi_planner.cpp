#include "planning/mppi_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "planning/selection.hpp"

namespace ddpnav {
namespace {

const std::vector<std::string>& mppi_critics() {
  static const std::vector<std::string> names{"goal", "progress", "obstacle", "path", "path_angle", "heading", "angular_velocity", "smoothness", "speed", "costmap"};
  return names;
}

// Log-MPPI sees obstacles through the costmap only: no distance-field obstacle term.
const std::vector<std::string>& log_mppi_critics() {
  static const std::vector<std::string> names{"goal", "progress", "path", "path_angle", "heading", "angular_velocity", "smoothness", "speed", "costmap"};
  return names;
}

MppiSampling read_sampling(const ConfigNode& yaml) { return MppiSampling::from_config(yaml.child("sampling")); }

// Gaussian or normal x log-normal per-step noise, Ornstein-Uhlenbeck correlated when tau > 0.
std::unique_ptr<SamplingDistribution> make_distribution(const MppiSampling& s) {
  std::unique_ptr<StepNoise> noise;
  if (s.noise == NoiseKind::normal_log_normal)
    noise = std::make_unique<NormalLogNormalNoise>(LogNormalFactor::from_normal_std(s.linear_std, s.angular_std));
  else
    noise = std::make_unique<GaussianNoise>();
  if (s.noise_correlation_time > 0.0) noise = std::make_unique<OuCorrelatedNoise>(std::move(noise), s.noise_correlation_time);
  return std::make_unique<MeanPerturbation>(std::move(noise), s.linear_std, s.angular_std, s.include_stop_sample);
}

}  // namespace

const ParamTable<MppiSampling>& mppi_sampling_params() {
  static const ParamTable<MppiSampling> table = {
      {"samples", &MppiSampling::samples, 2, 100000},
      {"linear_std", &MppiSampling::linear_std, 0.0, 10.0},
      {"angular_std", &MppiSampling::angular_std, 0.0, 20.0},
      {"temperature", &MppiSampling::temperature, 1e-6, 1e6},
      {"noise_correlation_time", &MppiSampling::noise_correlation_time, 0.0, 100.0},
      {"best_n", &MppiSampling::best_n, 1, 100000},
      {"rank_weighting", &MppiSampling::rank_weighting},
      {"include_stop_sample", &MppiSampling::include_stop_sample}};
  return table;
}

MppiSampling MppiSampling::from_config(const ConfigNode& section) {
  MppiSampling s = read_params(section, mppi_sampling_params());
  s.noise = section.get_string("noise", {"gaussian", "normal_log_normal"}) == "gaussian" ? NoiseKind::gaussian
                                                                                          : NoiseKind::normal_log_normal;
  s.averaging = section.get_string("averaging", {"all", "best_n"}) == "all" ? Averaging::all : Averaging::best_n;
  return s;
}

MppiPlanner::MppiPlanner(std::string name, const ConfigNode& yaml, const std::string& variant,
                         const PlannerOptions& options, bool log_mppi)
    : SamplingPlanner(std::move(name), yaml, variant, options,
                      log_mppi ? CollisionSource::costmap : CollisionSource::distance_field,
                      log_mppi ? log_mppi_critics() : mppi_critics(), read_sampling(yaml).samples,
                      make_distribution(read_sampling(yaml))),
      sampling_(read_sampling(yaml)) {
  const int K = engine_.steps();
  mean_v_.setZero(K);
  mean_w_.setZero(K);
  shifted_v_.setZero(K);
  shifted_w_.setZero(K);
  weights_.setZero(sampling_.samples);
  order_.resize(static_cast<std::size_t>(sampling_.samples));
  best_weight_.setZero(sampling_.samples);
  mean_batch_.allocate(1, K);
}

void MppiPlanner::reset() {
  SamplingPlanner::reset();
  initialised_ = false;
  mean_v_.setZero();
  mean_w_.setZero();
}

void MppiPlanner::warm_start(double elapsed) {
  if (!initialised_) {
    // First cycle: continue what the robot is doing now.
    mean_v_.setConstant(static_cast<float>(std::clamp(start_.v, limits_.min_linear_velocity, limits_.max_linear_velocity)));
    mean_w_.setConstant(static_cast<float>(std::clamp(start_.w, -limits_.max_angular_velocity, limits_.max_angular_velocity)));
    initialised_ = true;
    return;
  }
  // Shift by the control period in time, not by one step: under a decremental schedule the steps
  // have different lengths. Each new step takes the old control in force at its start + elapsed.
  const auto& sched = schedule();
  const int K = sched.steps();
  int old = 0;
  for (int t = 0; t < K; ++t) {
    const double tau = sched.step(t).start_time + elapsed;
    while (old + 1 < K && sched.step(old).end_time() <= tau) ++old;
    shifted_v_[t] = mean_v_[old];
    shifted_w_[t] = mean_w_[old];
  }
  mean_v_ = shifted_v_;
  mean_w_ = shifted_w_;
}

bool MppiPlanner::update_mean() {
  const int n = batch_.samples();
  const auto& total = costs_.total();
  auto w = weights_.head(n);
  w.setZero();
  float s_min = std::numeric_limits<float>::infinity();
  for (int s = 0; s < n; ++s) s_min = std::min(s_min, total[s]);
  if (!std::isfinite(s_min)) return false;
  const float inv_lambda = static_cast<float>(1.0 / sampling_.temperature);
  if (sampling_.averaging == Averaging::all) {
    for (int s = 0; s < n; ++s) w[s] = std::isfinite(total[s]) ? std::exp(-(total[s] - s_min) * inv_lambda) : 0.0f;
  } else {
    // The N lowest-cost valid samples (the paper's "best N collision-free").
    int valid = 0;
    for (int s = 0; s < n; ++s)
      if (std::isfinite(total[s])) order_[static_cast<std::size_t>(valid++)] = s;
    const int N = select_best_n(total.data(), order_.data(), valid, sampling_.best_n,
                                static_cast<float>(sampling_.temperature), sampling_.rank_weighting, best_weight_.data());
    for (int k = 0; k < N; ++k) w[order_[static_cast<std::size_t>(k)]] = best_weight_[k];
  }
  const float sum = w.sum();
  if (!(sum > 0.0f)) return false;
  w /= sum;
  for (int t = 0; t < batch_.steps(); ++t) {
    mean_v_[t] = (batch_.v_cmd.col(t).head(n) * w).sum();
    mean_w_[t] = (batch_.w_cmd.col(t).head(n) * w).sum();
  }
  return true;
}

VelocityCommand MppiPlanner::plan(const PlanningRequest& request, PlanDiagnostics& diagnostics) {
  if (!begin_cycle(request, diagnostics)) return stop(diagnostics);
  const double elapsed = std::isfinite(request.time_step) && request.time_step > 0.0 ? request.time_step : 0.0;
  warm_start(elapsed);
  SamplingRequest sampling = sampling_request();
  sampling.mean_v = mean_v_.data();
  sampling.mean_w = mean_w_.data();
  const int n = draw_controls(sampling, sampling_.samples);
  evaluate(request, n);
  const int best = best_sample();
  fill_diagnostics(best, diagnostics);
  if (best < 0 || !update_mean()) {
    initialised_ = false;  // start over from the measured velocity next cycle
    return stop(diagnostics);
  }

  // An average of collision-free sequences can itself collide (two ways around one obstacle): roll
  // the mean out and, if it fails, send the best sample instead.
  mean_batch_.set_samples(1);
  mean_batch_.v_cmd.row(0) = mean_v_.transpose();
  mean_batch_.w_cmd.row(0) = mean_w_.transpose();
  engine_.propagate(start_, mean_batch_);
  if (source_ == CollisionSource::distance_field)
    engine_.check_collisions(checker_, *request.distance_field, start_, mean_batch_);
  else
    check_costmap(request, mean_batch_);
  if (!mean_batch_.valid(0)) {
    mean_v_ = batch_.v_cmd.row(best).transpose();
    mean_w_ = batch_.w_cmd.row(best).transpose();
    poses_of(batch_, best, start_, diagnostics.chosen);
  } else {
    poses_of(mean_batch_, 0, start_, diagnostics.chosen);
  }
  return finish({mean_v_[0], mean_w_[0]});
}

}  // namespace ddpnav
