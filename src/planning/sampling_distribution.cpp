#include "planning/sampling_distribution.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#define DDPNAV_JITTER_LANES 1
#endif

namespace ddpnav {

LogNormalFactor LogNormalFactor::from_normal_std(double linear_std, double angular_std) {
  const double v = 0.5 * (linear_std + angular_std);
  LogNormalFactor f;
  f.mu = std::exp(0.5 * v);
  f.sigma = std::sqrt(std::exp(v) * (std::exp(v) - 1.0));
  return f;
}

double LogNormalFactor::effective_std(double normal_std) const { return normal_std * std::exp(mu + sigma * sigma); }

// ---------------------------------------------------------------------------------------------
// Step noise

void GaussianNoise::draw(NormalSampler& rng, const FidelitySchedule&, int, float* v, float* w, int n) {
  rng.fill_normal(v, static_cast<std::size_t>(n));
  rng.fill_normal(w, static_cast<std::size_t>(n));
}

void NormalLogNormalNoise::draw(NormalSampler& rng, const FidelitySchedule&, int, float* v, float* w, int n) {
  const float mu = static_cast<float>(factor_.mu), sigma = static_cast<float>(factor_.sigma);
  Eigen::Map<Eigen::ArrayXf> vs(v, n), ws(w, n);
  auto ln = scratch_.head(n);
  rng.fill_normal(v, static_cast<std::size_t>(n));
  rng.fill_normal(w, static_cast<std::size_t>(n));
  rng.fill_normal(ln.data(), static_cast<std::size_t>(n));
  vs *= (mu + sigma * ln).exp();
  rng.fill_normal(ln.data(), static_cast<std::size_t>(n));
  ws *= (mu + sigma * ln).exp();
}

OuCorrelatedNoise::OuCorrelatedNoise(std::unique_ptr<StepNoise> inner, double correlation_time)
    : inner_(std::move(inner)), tau_(correlation_time) {
  if (inner_ == nullptr || !(tau_ > 0.0)) throw std::invalid_argument("OuCorrelatedNoise: needs a noise and tau > 0");
}

void OuCorrelatedNoise::allocate(int capacity) {
  inner_->allocate(capacity);
  state_v_.setZero(capacity);
  state_w_.setZero(capacity);
}

void OuCorrelatedNoise::draw(NormalSampler& rng, const FidelitySchedule& schedule, int t, float* v, float* w, int n) {
  inner_->draw(rng, schedule, t, v, w, n);
  // a = 0 at step 0: each batch starts from an independent draw.
  const float a = t == 0 ? 0.0f : static_cast<float>(std::exp(-schedule.step(t).interval / tau_));
  const float b = std::sqrt(1.0f - a * a);
  Eigen::Map<Eigen::ArrayXf> vs(v, n), ws(w, n);
  auto ev = state_v_.head(n);
  auto ew = state_w_.head(n);
  ev = a * ev + b * vs;
  ew = a * ew + b * ws;
  vs = ev;
  ws = ew;
}

// ---------------------------------------------------------------------------------------------
// MPPI: perturbations of a mean sequence

MeanPerturbation::MeanPerturbation(std::unique_ptr<StepNoise> noise, double linear_std, double angular_std,
                                   bool include_stop)
    : noise_(std::move(noise)), linear_std_(linear_std), angular_std_(angular_std), include_stop_(include_stop) {
  if (noise_ == nullptr) throw std::invalid_argument("MeanPerturbation: needs a noise");
}

void MeanPerturbation::allocate(int capacity, int /*steps*/) { noise_->allocate(capacity); }

int MeanPerturbation::sample(const SamplingRequest& r, NormalSampler& rng, MotionBatch& batch, int n) {
  const float v_lo = static_cast<float>(r.v_min), v_hi = static_cast<float>(r.v_max);
  const float w_hi = static_cast<float>(r.w_max);
  for (int t = 0; t < r.schedule->steps(); ++t) {
    auto vc = batch.v_cmd.col(t).head(n);
    auto wc = batch.w_cmd.col(t).head(n);
    noise_->draw(rng, *r.schedule, t, vc.data(), wc.data(), n);
    vc = (r.mean_v[t] + static_cast<float>(linear_std_) * vc).max(v_lo).min(v_hi);
    wc = (r.mean_w[t] + static_cast<float>(angular_std_) * wc).max(-w_hi).min(w_hi);
    vc[0] = std::clamp(r.mean_v[t], v_lo, v_hi);
    wc[0] = std::clamp(r.mean_w[t], -w_hi, w_hi);
    if (include_stop_ && n > 1) {
      vc[n - 1] = std::clamp(0.0f, v_lo, v_hi);
      wc[n - 1] = 0.0f;
    }
  }
  return n;
}

// ---------------------------------------------------------------------------------------------
// The dynamic window

VelocityWindow VelocityWindow::clipped_to_box(const SamplingRequest& r, double half_linear, double half_angular) {
  return {std::clamp(r.v - half_linear, r.v_min, r.v_max), std::clamp(r.v + half_linear, r.v_min, r.v_max),
          std::clamp(r.w - half_angular, -r.w_max, r.w_max), std::clamp(r.w + half_angular, -r.w_max, r.w_max)};
}

VelocityWindow VelocityWindow::around_clamped_velocity(const SamplingRequest& r, double half_linear, double half_angular) {
  const double v0 = std::clamp(r.v, r.v_min, r.v_max);
  const double w0 = std::clamp(r.w, -r.w_max, r.w_max);
  return {std::max(v0 - half_linear, r.v_min), std::min(v0 + half_linear, r.v_max), std::max(w0 - half_angular, -r.w_max),
          std::min(w0 + half_angular, r.w_max)};
}

// ---------------------------------------------------------------------------------------------
// DWA: the (v, w) grid

namespace {
// n evenly spaced values over [lo, hi], endpoints included (one value: the middle).
double grid_value(double lo, double hi, int i, int n) { return n == 1 ? 0.5 * (lo + hi) : lo + (hi - lo) * i / (n - 1); }
}  // namespace

DynamicWindowGrid::DynamicWindowGrid(int linear_samples, int angular_samples, double window_linear, double window_angular)
    : linear_samples_(linear_samples),
      angular_samples_(angular_samples),
      window_linear_(window_linear),
      window_angular_(window_angular) {
  if (linear_samples_ < 1 || angular_samples_ < 1) throw std::invalid_argument("DynamicWindowGrid: needs >= 1 point per axis");
}

int DynamicWindowGrid::sample(const SamplingRequest& r, NormalSampler& /*rng*/, MotionBatch& batch, int n) {
  const VelocityWindow win = VelocityWindow::around_clamped_velocity(r, window_linear_, window_angular_);
  const int nw = angular_samples_;
  bool add_straight = win.w_lo < 0.0 && win.w_hi > 0.0;
  for (int j = 0; j < nw && add_straight; ++j) add_straight = std::abs(grid_value(win.w_lo, win.w_hi, j, nw)) > 1e-9;
  const int columns = nw + (add_straight ? 1 : 0);
  const int count = linear_samples_ * columns;
  if (count > n) throw std::invalid_argument("DynamicWindowGrid: the batch holds fewer rows than the grid");
  auto v_col = batch.v_cmd.col(0);
  auto w_col = batch.w_cmd.col(0);
  int s = 0;
  for (int i = 0; i < linear_samples_; ++i) {
    const double v = grid_value(win.v_lo, win.v_hi, i, linear_samples_);
    for (int j = 0; j < columns; ++j, ++s) {
      v_col[s] = static_cast<float>(v);
      w_col[s] = static_cast<float>(j < nw ? grid_value(win.w_lo, win.w_hi, j, nw) : 0.0);
    }
  }
  // Constant commands: every step repeats the first.
  for (int t = 1; t < r.schedule->steps(); ++t) {
    batch.v_cmd.col(t).head(count) = v_col.head(count);
    batch.w_cmd.col(t).head(count) = w_col.head(count);
  }
  return count;
}

// ---------------------------------------------------------------------------------------------
// The DDP system: nominal commands from the dynamic window, two segments, per-step jitter

void DynamicWindowNominal::begin(const SamplingRequest& r) {
  window_ = VelocityWindow::clipped_to_box(r, params_.window_linear, params_.window_angular);
}

NominalCommand DynamicWindowNominal::draw(const SamplingRequest& r, NormalSampler& rng, int s) {
  const VelocityWindow& win = window_;
  NominalCommand m;
  if (params_.warm_start && s == 0) {
    m.v = std::clamp(r.previous.linear, win.v_lo, win.v_hi);
    m.w = std::clamp(r.previous.angular, win.w_lo, win.w_hi);
    m.fixed = true;
  } else if (params_.warm_start && s == 1) {
    m.v = win.v_hi;
    m.w = std::clamp(0.0, win.w_lo, win.w_hi);
    m.fixed = true;
  } else {
    m.v = win.v_lo + (win.v_hi - win.v_lo) * rng.uniform();
    m.w = win.w_lo + (win.w_hi - win.w_lo) * rng.uniform();
  }
  const double a_lat = r.max_lateral_acceleration;
  m.w_bound = a_lat > 0.0 ? std::min(r.w_max, a_lat / std::max(std::abs(m.v), 1e-3)) : r.w_max;
  m.w = std::clamp(m.w, -m.w_bound, m.w_bound);
  m.w_second = m.w;
  m.v_second = m.v;
  return m;
}

TwoSegmentNominal::TwoSegmentNominal(std::unique_ptr<NominalCommandSource> first, const DdpSamplingParameters& params)
    : first_(std::move(first)), params_(params) {
  if (first_ == nullptr) throw std::invalid_argument("TwoSegmentNominal: needs a first segment's source");
}

NominalCommand TwoSegmentNominal::draw(const SamplingRequest& r, NormalSampler& rng, int s) {
  NominalCommand m = first_->draw(r, rng, s);
  if (m.fixed || !(params_.switch_fraction > 0.0) || !(rng.uniform() < params_.switch_fraction)) return m;
  m.t_switch = params_.switch_time_min + (params_.switch_time_max - params_.switch_time_min) * rng.uniform();
  m.w_second = rng.uniform() < params_.straighten_fraction ? 0.0 : m.w_bound * (2.0 * rng.uniform() - 1.0);
  m.v_second = m.v;
  // Drawn only when enabled, so that slow_fraction 0 keeps every seed's samples as they were.
  if (params_.slow_fraction > 0.0 && rng.uniform() < params_.slow_fraction) {
    const double v_floor = std::min(std::max(r.v_min, 0.0), m.v);
    m.v_second = v_floor + (m.v - v_floor) * rng.uniform();
  }
  return m;
}

std::unique_ptr<NominalCommandSource> make_ddp_nominal_source(const DdpSamplingParameters& params) {
  std::unique_ptr<NominalCommandSource> source = std::make_unique<DynamicWindowNominal>(params);
  if (params.switch_fraction > 0.0) source = std::make_unique<TwoSegmentNominal>(std::move(source), params);
  return source;
}

NominalJitterSampling::NominalJitterSampling(std::unique_ptr<NominalCommandSource> source, double linear_std,
                                             double angular_std, double command_horizon)
    : source_(std::move(source)), linear_std_(linear_std), angular_std_(angular_std), command_horizon_(command_horizon) {
  if (source_ == nullptr) throw std::invalid_argument("NominalJitterSampling: needs a nominal command source");
}

void NominalJitterSampling::allocate(int capacity, int steps) {
  steps_ = steps;
  noise_.assign(static_cast<std::size_t>(capacity) * static_cast<std::size_t>(steps) * 2, 0.0f);
  for (auto* v : {&nominal_v_, &nominal_w_, &command_v_, &command_w_}) v->assign(static_cast<std::size_t>(capacity), 0.0);
  nominals_.assign(static_cast<std::size_t>(capacity), NominalCommand{});
}

void NominalJitterSampling::fill_sample(const SamplingRequest& r, const NominalCommand& m, int s, MotionBatch& batch) {
  const float* nz = noise_.data() + static_cast<std::size_t>(s) * static_cast<std::size_t>(steps_) * 2;
  double sum_v = 0.0, sum_w = 0.0, sum_t = 0.0;
  for (int t = 0; t < steps_; ++t) {
    const StepFidelity& step = r.schedule->step(t);
    const double w_nominal = m.turn_rate_at(step.start_time);
    const double v_nominal = m.speed_at(step.start_time);
    double vt = v_nominal, wt = w_nominal;
    if (!m.fixed) {
      vt = std::clamp(v_nominal + linear_std_ * nz[2 * t], r.v_min, r.v_max);
      wt = std::clamp(w_nominal + angular_std_ * nz[2 * t + 1], -m.w_bound, m.w_bound);
    }
    batch.v_cmd(s, t) = static_cast<float>(vt);
    batch.w_cmd(s, t) = static_cast<float>(wt);
    // The command is the time-weighted mean over the command window (the whole horizon in the
    // paper's code); step 0 always counts.
    if (t == 0 || step.start_time < command_horizon_ - 1e-9) {
      sum_v += vt * step.interval;
      sum_w += wt * step.interval;
      sum_t += step.interval;
    }
  }
  command_v_[static_cast<std::size_t>(s)] = sum_v / sum_t;
  command_w_[static_cast<std::size_t>(s)] = sum_w / sum_t;
}

bool NominalJitterSampling::has_vector_lanes() {
#if defined(DDPNAV_JITTER_LANES)
  return true;
#else
  return false;
#endif
}

#if defined(DDPNAV_JITTER_LANES)
// Each lane does fill_sample's operations in its order, as GCC compiles them there: the jitter
// nominal + std * noise as one FMA, the clamp as max(lo, x) then min(hi, .) (the same maxsd /
// minsd operand order, so a NaN goes through alike), the window sums as FMAs. Four samples'
// controls at one step are four adjacent floats of the column-major batch, so the stores that
// went one sample at a time down a column (16 % of the scalar loop's time) become one store.
void NominalJitterSampling::fill_four(const SamplingRequest& r, int s, MotionBatch& batch) {
  const NominalCommand* m = nominals_.data() + s;
  const auto lanes = [m](auto field) { return _mm256_setr_pd(field(m[0]), field(m[1]), field(m[2]), field(m[3])); };
  const __m256d v_first = lanes([](const NominalCommand& c) { return c.v; });
  const __m256d w_first = lanes([](const NominalCommand& c) { return c.w; });
  const __m256d v_second = lanes([](const NominalCommand& c) { return c.v_second; });
  const __m256d w_second = lanes([](const NominalCommand& c) { return c.w_second; });
  const __m256d t_switch = lanes([](const NominalCommand& c) { return c.t_switch; });
  const __m256d w_hi = lanes([](const NominalCommand& c) { return c.w_bound; });
  const __m256d w_lo = lanes([](const NominalCommand& c) { return -c.w_bound; });
  const __m256d fixed = lanes([](const NominalCommand& c) { return c.fixed ? -1.0 : 0.0; });  // sign bit: blendv's mask
  const __m256d v_lo = _mm256_set1_pd(r.v_min), v_hi = _mm256_set1_pd(r.v_max);
  const __m256d linear_std = _mm256_set1_pd(linear_std_), angular_std = _mm256_set1_pd(angular_std_);
  const std::size_t stride = static_cast<std::size_t>(steps_) * 2;
  const float* nz = noise_.data() + static_cast<std::size_t>(s) * stride;
  __m256d sum_v = _mm256_setzero_pd(), sum_w = _mm256_setzero_pd();
  double sum_t = 0.0;
  for (int t = 0; t < steps_; ++t) {
    const StepFidelity& step = r.schedule->step(t);
    const __m256d second = _mm256_cmp_pd(_mm256_set1_pd(step.start_time), t_switch, _CMP_GE_OQ);
    const __m256d v_nominal = _mm256_blendv_pd(v_first, v_second, second);
    const __m256d w_nominal = _mm256_blendv_pd(w_first, w_second, second);
    const std::size_t k = 2 * static_cast<std::size_t>(t);
    const __m256d nz_v = _mm256_cvtps_pd(_mm_setr_ps(nz[k], nz[stride + k], nz[2 * stride + k], nz[3 * stride + k]));
    const __m256d nz_w =
        _mm256_cvtps_pd(_mm_setr_ps(nz[k + 1], nz[stride + k + 1], nz[2 * stride + k + 1], nz[3 * stride + k + 1]));
    __m256d vt = _mm256_min_pd(v_hi, _mm256_max_pd(v_lo, _mm256_fmadd_pd(nz_v, linear_std, v_nominal)));
    __m256d wt = _mm256_min_pd(w_hi, _mm256_max_pd(w_lo, _mm256_fmadd_pd(nz_w, angular_std, w_nominal)));
    vt = _mm256_blendv_pd(vt, v_nominal, fixed);
    wt = _mm256_blendv_pd(wt, w_nominal, fixed);
    _mm_storeu_ps(&batch.v_cmd(s, t), _mm256_cvtpd_ps(vt));
    _mm_storeu_ps(&batch.w_cmd(s, t), _mm256_cvtpd_ps(wt));
    if (t == 0 || step.start_time < command_horizon_ - 1e-9) {
      const __m256d interval = _mm256_set1_pd(step.interval);
      sum_v = _mm256_fmadd_pd(vt, interval, sum_v);
      sum_w = _mm256_fmadd_pd(wt, interval, sum_w);
      sum_t += step.interval;
    }
  }
  const __m256d total = _mm256_set1_pd(sum_t);
  _mm256_storeu_pd(command_v_.data() + s, _mm256_div_pd(sum_v, total));
  _mm256_storeu_pd(command_w_.data() + s, _mm256_div_pd(sum_w, total));
}
#else
void NominalJitterSampling::fill_four(const SamplingRequest& r, int s, MotionBatch& batch) {
  for (int k = 0; k < 4; ++k) fill_sample(r, nominals_[static_cast<std::size_t>(s + k)], s + k, batch);
}
#endif

int NominalJitterSampling::sample(const SamplingRequest& r, NormalSampler& rng, MotionBatch& batch, int n) {
  if (r.schedule->steps() != steps_) throw std::invalid_argument("NominalJitterSampling: schedule and allocation differ");
  source_->begin(r);
  // All jitter first, then the nominal commands sample by sample: the order the draws have always
  // had, so that a seed keeps its samples. Filling the controls draws nothing, so it runs after
  // all the draws, four samples at a time.
  rng.fill_normal(noise_.data(), static_cast<std::size_t>(n) * static_cast<std::size_t>(steps_) * 2);
  for (int s = 0; s < n; ++s) {
    const NominalCommand m = source_->draw(r, rng, s);
    nominal_v_[static_cast<std::size_t>(s)] = m.v;
    nominal_w_[static_cast<std::size_t>(s)] = m.w;
    nominals_[static_cast<std::size_t>(s)] = m;
  }
  int s = 0;
  if (vector_lanes_ && has_vector_lanes())
    for (; s + 4 <= n; s += 4) fill_four(r, s, batch);
  for (; s < n; ++s) fill_sample(r, nominals_[static_cast<std::size_t>(s)], s, batch);
  return n;
}

}  // namespace ddpnav
