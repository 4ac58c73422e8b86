#include "sim/calibration.hpp"

#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <stdexcept>

#include "sim/random.hpp"

namespace ddpnav {
namespace {

/// A sequence from a function of time, sampled at the control rate.
CommandSequence sampled(std::string name, std::string kind, double duration, double rate,
                        const std::function<VelocityCommand(double)>& f) {
  CommandSequence s{std::move(name), std::move(kind), {}};
  const int n = static_cast<int>(std::lround(duration * rate));
  for (int k = 0; k < n; ++k) s.commands.push_back(f(k / rate));
  return s;
}

/// Step to `on` at t0, back to zero at t1.
double pulse(double t, double t0, double t1, double on) { return t >= t0 && t < t1 ? on : 0.0; }

/// Linear frequency sweep f0 -> f1 over `duration`: sin of the integrated phase.
double chirp(double t, double f0, double f1, double duration) {
  return std::sin(2.0 * std::numbers::pi * (f0 * t + 0.5 * (f1 - f0) / duration * t * t));
}

void add_steps(std::vector<CommandSequence>& out, double rate) {
  for (double v : {0.5, 1.0, 2.0})
    out.push_back(sampled("step-v-" + std::to_string(v).substr(0, 3), "step", 6.0, rate,
                          [v](double t) { return VelocityCommand{pulse(t, 0.5, 4.0, v), 0.0}; }));
  for (double w : {1.0, 2.0, 4.0})
    out.push_back(sampled("step-w-" + std::to_string(w).substr(0, 3) + "-in-place", "step", 5.0, rate,
                          [w](double t) { return VelocityCommand{0.0, pulse(t, 0.5, 3.5, w)}; }));
  // Named copies, not structured bindings: clang 14 cannot capture a structured binding in a lambda.
  for (const auto& speed_turn : {std::pair{1.0, 1.5}, std::pair{2.0, 2.0}, std::pair{2.0, -1.0}, std::pair{1.5, 4.0}}) {
    const double v = speed_turn.first, w = speed_turn.second;
    out.push_back(sampled("step-w-" + std::to_string(w).substr(0, 4) + "-at-" + std::to_string(v).substr(0, 3), "step", 6.0,
                          rate, [v, w](double t) { return VelocityCommand{t >= 0.5 ? v : 0.0, pulse(t, 2.5, 4.5, w)}; }));
  }
}

void add_ramps(std::vector<CommandSequence>& out, double rate) {
  out.push_back(sampled("ramp-v", "ramp", 9.0, rate, [](double t) {
    return VelocityCommand{std::clamp(std::min(t / 3.0, (9.0 - t) / 3.0), 0.0, 1.0) * 2.0, 0.0};
  }));
  out.push_back(sampled("ramp-w-in-place", "ramp", 8.0, rate,
                        [](double t) { return VelocityCommand{0.0, -4.0 + t}; }));
  out.push_back(sampled("ramp-w-at-1.5", "ramp", 7.0, rate, [](double t) {
    return VelocityCommand{std::min(1.5, t), std::clamp((t - 1.5) * 0.6, 0.0, 3.0)};
  }));
}

void add_chirps(std::vector<CommandSequence>& out, double rate) {
  for (const auto& speed_amplitude : {std::pair{0.0, 2.0}, std::pair{1.0, 2.0}, std::pair{2.0, 1.5}}) {
    const double v = speed_amplitude.first, a = speed_amplitude.second;
    out.push_back(sampled("chirp-w-at-" + std::to_string(v).substr(0, 3), "chirp", 10.0, rate, [v, a](double t) {
      return VelocityCommand{std::min(v, 2.0 * t), a * chirp(t, 0.1, 2.0, 10.0)};
    }));
  }
  out.push_back(sampled("chirp-v", "chirp", 10.0, rate, [](double t) {
    return VelocityCommand{1.0 + 0.8 * chirp(t, 0.1, 2.0, 10.0), 0.5};
  }));
}

void add_random(std::vector<CommandSequence>& out, double rate, std::uint64_t seed) {
  for (int i = 0; i < 4; ++i) {
    RandomStream rng(seed, 100 + static_cast<std::uint64_t>(i));
    CommandSequence s{"random-" + std::to_string(i), "random", {}};
    const int n = static_cast<int>(std::lround(10.0 * rate));
    VelocityCommand hold;
    int left = 0;
    for (int k = 0; k < n; ++k) {
      if (left-- <= 0) {
        // Mostly forward, as a navigating robot drives; now and then a short reverse.
        hold = {-0.5 + 2.5 * rng.uniform(), -4.0 + 8.0 * rng.uniform()};
        left = static_cast<int>(std::lround((0.3 + 1.2 * rng.uniform()) * rate));
      }
      s.commands.push_back(hold);
    }
    out.push_back(std::move(s));
  }
}

/// Commands as a navigating planner sends them, the regime the fit must hold in during episodes:
/// cruise at the speed limit with a turn rate that changes every cycle (an Ornstein-Uhlenbeck
/// process, 1.25 rad/s stationary spread, 0.5 s correlation), bounded so that the lateral
/// acceleration stays under 3 m/s^2 as the planners' limits keep it, and now and then (0.4 a
/// second) a hard stop of 0.3-1 s while still turning (every sample blocked), then a 0.5 s ramp
/// back up. Held out of the fit: `validation_sequences`.
void add_drive(std::vector<CommandSequence>& out, double rate, std::uint64_t seed) {
  constexpr double kCorrelationTime = 0.5, kSpread = 1.25, kLateralAcceleration = 3.0, kStopsPerSecond = 0.4;
  const std::array<double, 4> speeds{2.0, 2.0, 1.5, 1.0};
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    RandomStream rng(seed, 200 + static_cast<std::uint64_t>(i));
    const double v_max = speeds[i];
    CommandSequence s{"drive-" + std::to_string(i) + "-at-" + std::to_string(v_max).substr(0, 3), "drive", {}};
    const int n = static_cast<int>(std::lround(12.0 * rate));
    const double decay = std::exp(-1.0 / (kCorrelationTime * rate));
    const double kick = kSpread * std::sqrt(1.0 - decay * decay);
    double v = 0.0, w = 0.0;
    int stop_left = 0;
    for (int k = 0; k < n; ++k) {
      if (stop_left == 0 && k > rate && rng.uniform() < kStopsPerSecond / rate)
        stop_left = static_cast<int>(std::lround((0.3 + 0.7 * rng.uniform()) * rate));
      if (stop_left > 0) {
        --stop_left;
        v = 0.0;
      } else {
        v = std::min(v_max, v + 2.0 * v_max / rate);
      }
      w = decay * w + kick * rng.gaussian();
      const double w_limit = std::min(2.5, kLateralAcceleration / std::max(v, 1.2));
      s.commands.push_back({v, std::clamp(w, -w_limit, w_limit)});
    }
    out.push_back(std::move(s));
  }
}

struct Errors {
  double dx, dy, dyaw, dv, dvy, dw;
  // The position error in the reference's own frame: along its heading (+: the fast plant is
  // ahead) and across it, signed by the reference's turn (+: the fast plant is further outside
  // the turn). Their means show a bias (e.g. a longer stop, a wider slide) that RMS alone hides.
  double along, outward;
};

Errors state_errors(const PlantState& a, const PlantState& b) {
  const double dx = a.pose.x - b.pose.x, dy = a.pose.y - b.pose.y;
  const double c = std::cos(b.pose.yaw), s = std::sin(b.pose.yaw);
  const double left = -s * dx + c * dy;
  const double turn = b.angular_velocity > 0.05 ? 1.0 : (b.angular_velocity < -0.05 ? -1.0 : 0.0);
  return {dx, dy, wrap_angle(a.pose.yaw - b.pose.yaw), a.linear_velocity - b.linear_velocity,
          a.lateral_velocity - b.lateral_velocity, a.angular_velocity - b.angular_velocity, c * dx + s * dy, -turn * left};
}

/// Calls f(kind, errors) for every window and horizon of every sequence.
template <typename F>
void for_each_error(const PlantConfig& fast, const std::vector<CommandSequence>& sequences,
                    const std::vector<RecordedRun>& reference, const CalibrationOptions& o, F&& f) {
  if (sequences.size() != reference.size()) throw std::invalid_argument("calibration: one recorded run per sequence");
  const int substeps = static_cast<int>(std::lround(o.physics_rate / o.control_rate));
  const double dt = 1.0 / o.physics_rate;
  const int window = static_cast<int>(std::lround(o.window * o.control_rate));
  const int stride = std::max(1, static_cast<int>(std::lround(o.window_stride * o.control_rate)));
  std::vector<int> horizon_ticks;
  for (double h : o.horizons) horizon_ticks.push_back(static_cast<int>(std::lround(h * o.control_rate)));
  Plant plant(fast, 1);
  for (std::size_t i = 0; i < sequences.size(); ++i) {
    const auto& commands = sequences[i].commands;
    const auto& states = reference[i].states;
    for (int s = 0; s + window <= static_cast<int>(commands.size()); s += stride) {
      plant.reset_moving(states[static_cast<std::size_t>(s)]);
      for (int k = 1; k <= window; ++k) {
        plant.set_target(commands[static_cast<std::size_t>(s + k - 1)]);
        for (int j = 0; j < substeps; ++j) plant.step(dt);
        if (std::find(horizon_ticks.begin(), horizon_ticks.end(), k) == horizon_ticks.end()) continue;
        f(sequences[i].kind, state_errors(plant.state(), states[static_cast<std::size_t>(s + k)]));
      }
    }
  }
}

/// The fit moves an unbounded u per parameter, mapped smoothly into its allowed range by a logistic
/// function: the bounds always hold and the gradient never vanishes at them, as a clamp's would.
PlantConfig with_parameters(PlantConfig c, const std::vector<FitParameter>& params, const Eigen::VectorXd& x) {
  for (std::size_t i = 0; i < params.size(); ++i) {
    const double u = x[static_cast<Eigen::Index>(i)];
    c.*(params[i].field) = params[i].min + (params[i].max - params[i].min) / (1.0 + std::exp(-u));
  }
  return c;
}

double unbounded(double value, const FitParameter& p) {
  const double f = std::clamp((value - p.min) / (p.max - p.min), 1e-4, 1.0 - 1e-4);
  return std::log(f / (1.0 - f));
}

struct FitFunctor {
  using Scalar = double;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;

  const PlantConfig* start;
  const std::vector<FitParameter>* params;
  const std::vector<CommandSequence>* sequences;
  const std::vector<RecordedRun>* reference;
  const CalibrationOptions* options;
  int n_inputs = 0, n_values = 0;

  int inputs() const { return n_inputs; }
  int values() const { return n_values; }
  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& f) const {
    const std::vector<double> r =
        calibration_residuals(with_parameters(*start, *params, x), *sequences, *reference, *options);
    f = Eigen::Map<const Eigen::VectorXd>(r.data(), static_cast<Eigen::Index>(r.size()));
    return 0;
  }
};

double rms(const std::vector<double>& r) {
  double s = 0.0;
  for (double v : r) s += v * v;
  return r.empty() ? 0.0 : std::sqrt(s / static_cast<double>(r.size()));
}

}  // namespace

std::vector<CommandSequence> calibration_sequences(double control_rate, std::uint64_t seed) {
  std::vector<CommandSequence> out;
  add_steps(out, control_rate);
  add_ramps(out, control_rate);
  add_chirps(out, control_rate);
  add_random(out, control_rate, seed);
  return out;
}

std::vector<CommandSequence> validation_sequences(double control_rate, std::uint64_t seed) {
  std::vector<CommandSequence> out;
  add_drive(out, control_rate, seed);
  return out;
}

RecordedRun record_run(PlantModel& plant, const CommandSequence& sequence, double control_rate, double physics_rate) {
  const int substeps = static_cast<int>(std::lround(physics_rate / control_rate));
  RecordedRun run;
  plant.reset(Pose2{});
  run.states.push_back(plant.state());
  for (const VelocityCommand& c : sequence.commands) {
    plant.set_target(c);
    for (int j = 0; j < substeps; ++j) plant.step(1.0 / physics_rate);
    run.states.push_back(plant.state());
  }
  return run;
}

std::vector<FitParameter> fit_parameters(const PlantConfig& start) {
  if (start.skid_friction > 0.0)
    return {
        {"tracking.velocity_time_constant", &PlantConfig::velocity_time_constant, 0.0, 0.5},
        {"skid.friction", &PlantConfig::skid_friction, 0.1, 2.0},
        {"skid.slip_velocity", &PlantConfig::skid_slip_velocity, 0.005, 0.5},
        {"skid.yaw_inertia_ratio", &PlantConfig::skid_yaw_inertia_ratio, 0.005, 0.2},
        {"skid.contact_track", &PlantConfig::skid_contact_track, 0.2, 0.8},
        {"skid.contact_wheelbase", &PlantConfig::skid_contact_wheelbase, 0.05, 0.6},
    };
  return {
      {"tracking.velocity_time_constant", &PlantConfig::velocity_time_constant, 0.0, 0.5},
      {"slip.yaw_rate_efficiency", &PlantConfig::yaw_rate_efficiency, 0.5, 1.5},
      {"slip.yaw_rate_gain_at_speed", &PlantConfig::yaw_rate_gain_at_speed, 0.3, 3.0},
      {"slip.yaw_rate_speed_scale", &PlantConfig::yaw_rate_speed_scale, 0.05, 5.0},
      {"slip.lateral_slip_coefficient", &PlantConfig::lateral_slip_coefficient, 0.0, 0.2},
      {"slip.max_lateral_acceleration", &PlantConfig::max_lateral_acceleration, 0.5, 20.0},
      {"slip.lateral_slip_velocity", &PlantConfig::lateral_slip_velocity, 0.005, 1.0},
  };
}

std::vector<double> calibration_residuals(const PlantConfig& fast, const std::vector<CommandSequence>& sequences,
                                          const std::vector<RecordedRun>& reference, const CalibrationOptions& o) {
  std::vector<double> r;
  for_each_error(fast, sequences, reference, o, [&](const std::string&, const Errors& e) {
    r.insert(r.end(), {e.dx, e.dy, o.yaw_scale * e.dyaw, o.velocity_scale * e.dv, o.velocity_scale * e.dvy,
                       o.velocity_scale * o.yaw_scale * e.dw});
  });
  return r;
}

std::vector<ErrorSummary> calibration_errors(const PlantConfig& fast, const std::vector<CommandSequence>& sequences,
                                             const std::vector<RecordedRun>& reference, const CalibrationOptions& o) {
  std::map<std::string, ErrorSummary> by_kind;
  std::vector<std::string> order;
  ErrorSummary all{"all"};
  const auto add = [](ErrorSummary& s, const Errors& e) {
    s.position_rms += e.dx * e.dx + e.dy * e.dy;
    s.yaw_rms += e.dyaw * e.dyaw;
    s.speed_rms += 0.5 * (e.dv * e.dv + e.dvy * e.dvy);
    s.yaw_rate_rms += e.dw * e.dw;
    s.along_bias += e.along;
    s.outward_bias += e.outward;
    ++s.points;
  };
  for_each_error(fast, sequences, reference, o, [&](const std::string& kind, const Errors& e) {
    auto [it, inserted] = by_kind.try_emplace(kind, ErrorSummary{kind});
    if (inserted) order.push_back(kind);
    add(it->second, e);
    add(all, e);
  });
  std::vector<ErrorSummary> out;
  for (const auto& k : order) out.push_back(by_kind[k]);
  out.push_back(all);
  for (auto& s : out) {
    const double n = std::max(1, s.points);
    s.position_rms = std::sqrt(s.position_rms / n);
    s.yaw_rms = std::sqrt(s.yaw_rms / n);
    s.speed_rms = std::sqrt(s.speed_rms / n);
    s.yaw_rate_rms = std::sqrt(s.yaw_rate_rms / n);
    s.along_bias /= n;
    s.outward_bias /= n;
  }
  return out;
}

FitResult fit_fast_plant(const PlantConfig& start, const std::vector<CommandSequence>& sequences,
                         const std::vector<RecordedRun>& reference, const CalibrationOptions& options) {
  const std::vector<FitParameter> params = fit_parameters(start);
  Eigen::VectorXd x(static_cast<Eigen::Index>(params.size()));
  for (std::size_t i = 0; i < params.size(); ++i) {
    x[static_cast<Eigen::Index>(i)] = unbounded(start.*(params[i].field), params[i]);
  }
  FitResult result;
  const std::vector<double> r0 = calibration_residuals(start, sequences, reference, options);
  result.cost_before = rms(r0);
  FitFunctor functor{&start, &params, &sequences, &reference, &options, static_cast<int>(params.size()),
                     static_cast<int>(r0.size())};
  Eigen::NumericalDiff<FitFunctor, Eigen::Central> diff(functor, 1e-4);
  Eigen::LevenbergMarquardt<Eigen::NumericalDiff<FitFunctor, Eigen::Central>> lm(diff);
  lm.parameters.maxfev = options.max_iterations * static_cast<int>(2 * params.size() + 1);
  lm.parameters.xtol = 1e-8;
  lm.parameters.ftol = 1e-10;
  lm.minimize(x);
  result.iterations = static_cast<int>(lm.iter);
  result.fitted = with_parameters(start, params, x);
  result.cost_after = rms(calibration_residuals(result.fitted, sequences, reference, options));
  return result;
}

}  // namespace ddpnav
