#include "model/actuator_dynamics.hpp"

#include <algorithm>
#include <cmath>

#include "model/actuation_latency.hpp"

namespace ddpnav {
namespace {

// Bounds every estimate must fall in before it replaces the prior (physical for a wheeled base at
// a 10-100 Hz control rate; our choice).
constexpr double kGainMin = 0.3, kGainMax = 3.0;
constexpr double kSlopeMin = -1.0, kSlopeMax = 2.0;
constexpr double kPoleMax = 0.98;   // a <= 0.98: a lag under ~50 periods
constexpr double kPoleMin = -0.2;   // a slightly negative pole is noise around "no lag"
constexpr double kForgetting = 0.99;
constexpr double kInitialCovariance = 10.0;
// Sanity limits on inputs: a value beyond these is a sensor glitch, not a velocity.
constexpr double kMaxSpeed = 10.0, kMaxYawRate = 20.0;
// Excitation: a forgetting-weighted sum of squared command changes below this cannot tell the
// delays apart (an estimate from a constant command is a guess).
constexpr double kMinCommandChange = 0.05;
constexpr double kMinYawExcitation = 2.0;  // sum of u_w^2 (rad/s)^2 over the forgetting window

bool finite(double x) { return std::isfinite(x); }

double time_constant_of(double pole, double period) {
  if (pole <= 1e-6) return 0.0;
  return std::clamp(-period / std::log(pole), 0.0, 2.0);
}

}  // namespace

double ActuatorDynamics::yaw_gain_at(double v) const {
  return std::clamp(yaw_rate_gain + yaw_rate_gain_per_speed * std::abs(v), kGainMin, kGainMax);
}

const ParamTable<ModelScheduleConfig>& model_schedule_params() {
  using C = ModelScheduleConfig;
  static const ParamTable<C> table = {
      {"model", &C::rich, 0.0, 0.0, {"kinematic", "rich"}, "rich"},
      {"rich_horizon", &C::rich_horizon, 0.0, 60.0},
      {"identification", &C::identify, 0.0, 0.0, {"off", "online"}, "online"},
      {"yaw_rate_gain", +[](C& c) -> double& { return c.prior.yaw_rate_gain; }, kGainMin, kGainMax},
      {"yaw_rate_gain_per_speed", +[](C& c) -> double& { return c.prior.yaw_rate_gain_per_speed; }, kSlopeMin, kSlopeMax},
      {"yaw_time_constant", +[](C& c) -> double& { return c.prior.yaw_time_constant; }, 0.0, 2.0},
      {"max_lateral_acceleration", +[](C& c) -> double& { return c.prior.max_lateral_acceleration; }, 0.0, 100.0},
      {"min_samples", &C::min_samples, 10, 1000},
  };
  return table;
}

ModelScheduleConfig ModelScheduleConfig::from_config(const ConfigNode& yaml) {
  const ActuationLatency latency = ActuationLatency::from_config(yaml.child("latency"));
  ModelScheduleConfig c;
  if (yaml.has("dynamics")) {
    c = read_params(yaml.child("dynamics"), model_schedule_params());
  } else {  // the kinematic model, no identification (the identifier still needs a valid prior)
    c.prior = ActuatorDynamics::kinematic();
    c.min_samples = 1000;  // unused: identification is off
  }
  c.prior.delay = latency.delay;
  c.prior.velocity_time_constant = latency.velocity_time_constant;
  return c;
}

void ModelScheduleConfig::validate() const {
  check_params(model_schedule_params(), *this, "ModelScheduleConfig");
  check_params(actuation_latency_params(), ActuationLatency{prior.delay, prior.velocity_time_constant},
               "ModelScheduleConfig: latency");
}

template <int N>
void ActuatorIdentifier::Rls<N>::reset(const std::array<double, N>& initial) {
  p.fill(0.0);
  for (int i = 0; i < N; ++i) p[static_cast<std::size_t>(i * N + i)] = kInitialCovariance;
  theta = initial;
  error2 = 0.0;
}

template <int N>
bool ActuatorIdentifier::Rls<N>::update(const std::array<double, N>& phi, double y, double lambda) {
  std::array<double, N> pphi{};
  double predicted = 0.0, denom = lambda;
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) pphi[i] += p[static_cast<std::size_t>(i * N + j)] * phi[j];
    predicted += theta[i] * phi[i];
    denom += phi[i] * pphi[i];
  }
  const double e = y - predicted;
  error2 = 0.95 * error2 + 0.05 * e * e;
  if (!finite(denom) || denom <= 1e-12) return false;
  for (int i = 0; i < N; ++i) theta[i] += pphi[i] / denom * e;
  // P = (P - P phi phi' P / denom) / lambda (P stays symmetric).
  double trace = 0.0;
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) {
      double& pij = p[static_cast<std::size_t>(i * N + j)];
      pij = (pij - pphi[i] * pphi[j] / denom) / lambda;
    }
    trace += p[static_cast<std::size_t>(i * N + i)];
  }
  // Diverged (or wound up without excitation): start this filter again from its prior.
  bool ok = finite(trace) && trace < 1e6;
  for (int i = 0; i < N; ++i) ok = ok && finite(theta[i]) && std::abs(theta[i]) < 1e3;
  return ok && finite(error2);
}

ActuatorIdentifier::ActuatorIdentifier(const ModelScheduleConfig& config) : config_(config) {
  config_.validate();
  reset();
}

void ActuatorIdentifier::reset_candidate(Candidate& c) const {
  c.speed.reset({0.0, 1.0});
  c.yaw.reset({0.0, config_.prior.yaw_rate_gain, config_.prior.yaw_rate_gain_per_speed});
}

void ActuatorIdentifier::reset_candidates() {
  for (Candidate& c : candidates_) reset_candidate(c);
}

void ActuatorIdentifier::reset() {
  reset_candidates();
  v_cmd_.fill(0.0);
  w_cmd_.fill(0.0);
  history_ = 0;
  have_prev_ = false;
  samples_ = 0;
  yaw_excitation_ = 0.0;
  command_change_ = 0.0;
}

void ActuatorIdentifier::observe(double v, double w, double uv, double uw, double period) {
  const bool command_ok = finite(uv) && finite(uw) && std::abs(uv) < kMaxSpeed && std::abs(uw) < kMaxYawRate;
  const bool odometry_ok = finite(v) && finite(w) && std::abs(v) < kMaxSpeed && std::abs(w) < kMaxYawRate &&
                           finite(period) && period > 1e-4 && period < 1.0;
  if (!command_ok) {
    // The command chain is broken: regressions restart once enough new commands are in.
    history_ = 0;
    have_prev_ = false;
    return;
  }
  if (history_ > 0) command_change_ = kForgetting * command_change_ + (uv - v_cmd_[0]) * (uv - v_cmd_[0]) +
                                      (uw - w_cmd_[0]) * (uw - w_cmd_[0]);
  for (int i = kHistory - 1; i > 0; --i) {
    v_cmd_[i] = v_cmd_[i - 1];
    w_cmd_[i] = w_cmd_[i - 1];
  }
  v_cmd_[0] = uv;
  w_cmd_[0] = uw;
  history_ = std::min(history_ + 1, kHistory);
  yaw_excitation_ = kForgetting * yaw_excitation_ + uw * uw;
  if (!odometry_ok) {
    // A glitch in odometry: skip it; the next good sample only restarts the chain.
    have_prev_ = false;
    return;
  }
  period_ = period;
  if (have_prev_) {
    bool updated = false;
    for (int d = 0; d <= kMaxDelayCycles && d < history_; ++d) {
      Candidate& c = candidates_[static_cast<std::size_t>(d)];
      // Both filters update every cycle (no short-circuit), then a divergence of either resets both.
      const bool speed_ok = c.speed.update({v_prev_, v_cmd_[d]}, v, kForgetting);
      const bool yaw_ok = c.yaw.update({w_prev_, w_cmd_[d], std::abs(v_prev_) * w_cmd_[d]}, w, kForgetting);
      if (!speed_ok || !yaw_ok) reset_candidate(c);  // diverged: this delay's filters start again from the prior
      updated = true;
    }
    if (updated) ++samples_;
  }
  v_prev_ = v;
  w_prev_ = w;
  have_prev_ = true;
}

int ActuatorIdentifier::best_delay() const {
  int best = 0;
  double best_error = -1.0;
  for (int d = 0; d <= kMaxDelayCycles; ++d) {
    const Candidate& c = candidates_[static_cast<std::size_t>(d)];
    const double e = c.speed.error2 + c.yaw.error2;
    if (best_error < 0.0 || e < best_error) {
      best_error = e;
      best = d;
    }
  }
  return best;
}

bool ActuatorIdentifier::identified() const {
  return config_.identify && samples_ >= config_.min_samples && command_change_ >= kMinCommandChange;
}

ActuatorDynamics ActuatorIdentifier::estimate() const {
  ActuatorDynamics out = config_.prior;
  if (!identified()) return out;
  const int d = best_delay();
  const Candidate& c = candidates_[static_cast<std::size_t>(d)];
  out.delay = std::clamp(d * period_, 0.0, 1.0);
  const double a = c.speed.theta[0], b = c.speed.theta[1];
  if (a >= kPoleMin && a <= kPoleMax && std::abs(b / (1.0 - a) - 1.0) < 0.5)
    out.velocity_time_constant = time_constant_of(a, period_);
  if (yaw_excitation_ < kMinYawExcitation) return out;
  const double aw = c.yaw.theta[0];
  if (aw < kPoleMin || aw > kPoleMax) return out;
  const double g0 = c.yaw.theta[1] / (1.0 - aw), g1 = c.yaw.theta[2] / (1.0 - aw);
  const bool gains_ok = g0 >= kGainMin && g0 <= kGainMax && g1 >= kSlopeMin && g1 <= kSlopeMax &&
                        g0 + 2.0 * g1 >= kGainMin && g0 + 2.0 * g1 <= kGainMax;
  if (!gains_ok) return out;
  out.yaw_rate_gain = g0;
  out.yaw_rate_gain_per_speed = g1;
  out.yaw_time_constant = time_constant_of(aw, period_);
  return out;
}

}  // namespace ddpnav
