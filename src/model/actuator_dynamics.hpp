// The decremental *model* schedule (issue 11): the early part of every rollout uses a richer model
// of the robot than the far part. Near steps see what the base really does with a command (it acts
// after the actuation delay, the velocities follow it with a lag, the yaw rate a skid-steer base
// reaches differs from the command and grows with speed, and the path cannot bend tighter than
// friction allows); far steps stay the kinematic unicycle, as in the paper. The rich model's
// parameters come from the planner's YAML (`dynamics` section) or from online identification on
// the command / odometry history (ActuatorIdentifier), which falls back to the YAML values while it
// has too little data or its estimate is out of bounds.
#pragma once

#include <algorithm>
#include <array>

#include "config/config.hpp"
#include "config/param_table.hpp"

namespace ddpnav {

/// What the rich model says about the base. No defaults (members are zero until set): the prior
/// comes from a planner file (ModelScheduleConfig), estimates from the identifier; kinematic() is
/// the unicycle.
struct ActuatorDynamics {
  double delay{};                     // s: a command acts this long after it is sent
  double velocity_time_constant{};    // s: first-order lag of the forward speed
  double yaw_time_constant{};         // s: first-order lag of the yaw rate
  double yaw_rate_gain{};             // reached yaw rate / commanded, at standstill
  double yaw_rate_gain_per_speed{};   // 1/(m/s): the gain's growth with |v|
  double max_lateral_acceleration{};  // m/s^2: |v w| of the path is capped here; 0 = no cap

  /// The kinematic model: no delay or lag, the commanded yaw rate (gain 1), no friction cap.
  static ActuatorDynamics kinematic() { return {0.0, 0.0, 0.0, 1.0, 0.0, 0.0}; }
  /// The yaw-rate gain at forward speed v, clamped into the identifier's bounds [0.3, 3].
  double yaw_gain_at(double v) const;
};

/// A planner's `dynamics` section: which model the near steps use, for how long, and where its
/// parameters come from. No defaults (members are zero until read): declared once in
/// model_schedule_params() (and the `latency` keys in actuation_latency_params()).
struct ModelScheduleConfig {
  bool rich{};             // model: kinematic | rich
  double rich_horizon{};   // s: steps starting before this use the rich model
  bool identify{};         // identification: off | online
  ActuatorDynamics prior;  // the YAML values (delay and velocity lag come from `latency`)
  int min_samples{};       // identification: cycles of history before an estimate is trusted

  /// Reads a planner file's `dynamics` section (model, rich_horizon [0, 60], identification,
  /// yaw_rate_gain [0.3, 3], yaw_rate_gain_per_speed [-1, 2], yaw_time_constant [0, 2],
  /// max_lateral_acceleration [0, 100], min_samples [10, 1000]) and its `latency` section (delay
  /// [0, 1], velocity_time_constant [0, 2]). Without a `dynamics` section: the kinematic model,
  /// no identification.
  static ModelScheduleConfig from_config(const ConfigNode& planner_yaml);
  /// Throws std::invalid_argument naming the first value of a hand-built config outside the range
  /// a planner file is held to (the same declarations).
  void validate() const;
};

/// The `dynamics` keys, members and ranges (one declaration; from_config and validate walk it).
const ParamTable<ModelScheduleConfig>& model_schedule_params();

/// Online identification of the delay, the velocity lag and the yaw-rate gain from what the
/// planner sent and what odometry reported, one sample per control cycle. For each candidate
/// delay of 0 .. kMaxDelayCycles periods it runs recursive least squares (exponential forgetting)
/// on y_k = a y_(k-1) + b u_(k-1-d) for the speed, and on
/// w_k = a w_(k-1) + (b0 + b1 |v_(k-1)|) u_(k-1-d) for the yaw rate; the delay with the smallest
/// recent prediction error wins. Estimates outside physical bounds, non-finite ones, or too little
/// excitation leave the prior in place. Fixed-size storage: nothing allocates after construction.
class ActuatorIdentifier {
 public:
  static constexpr int kMaxDelayCycles = 3;
  static constexpr int kHistory = 8;  // commands remembered (>= kMaxDelayCycles + 2)

  /// Throws std::invalid_argument for a config outside its declared ranges (validate()).
  explicit ActuatorIdentifier(const ModelScheduleConfig& config);

  /// Forgets everything (a new episode).
  void reset();
  /// One cycle: the odometry velocities now, the command sent the cycle before, the period (s).
  /// Non-finite or absurd inputs are skipped (and break the history: the next sample only restarts it).
  void observe(double v_measured, double w_measured, double v_command, double w_command, double period);
  /// The dynamics to use now: identified values where trusted, the prior elsewhere. Always finite
  /// and inside the documented bounds.
  ActuatorDynamics estimate() const;
  /// The command sent `age` cycles before the newest one observed (0 = the newest; zero before any,
  /// and beyond kHistory - 1 the oldest kept).
  double command_linear(int age) const { return v_cmd_[static_cast<std::size_t>(std::clamp(age, 0, kHistory - 1))]; }
  double command_angular(int age) const { return w_cmd_[static_cast<std::size_t>(std::clamp(age, 0, kHistory - 1))]; }
  /// Cycles of usable data so far, and whether the yaw-rate estimate is in use.
  int samples() const { return samples_; }
  bool identified() const;

 private:
  template <int N>
  struct Rls {
    std::array<double, N * N> p{};
    std::array<double, N> theta{};
    double error2 = 0.0;  // exponentially weighted squared a-priori error
    void reset(const std::array<double, N>& initial);
    /// False when the filter has diverged (non-finite or wound-up covariance).
    bool update(const std::array<double, N>& phi, double y, double forgetting);
  };
  struct Candidate {
    Rls<2> speed;
    Rls<3> yaw;
  };

  int best_delay() const;
  void reset_candidates();
  void reset_candidate(Candidate& c) const;

  ModelScheduleConfig config_;
  std::array<Candidate, kMaxDelayCycles + 1> candidates_;
  std::array<double, kHistory> v_cmd_{}, w_cmd_{};  // ring: index 0 = the newest command
  int history_ = 0;        // valid commands in the ring
  double v_prev_ = 0.0, w_prev_ = 0.0;
  bool have_prev_ = false;
  int samples_ = 0;
  double period_ = 0.05;
  double yaw_excitation_ = 0.0;  // forgetting-weighted sum of u_w^2
  double command_change_ = 0.0;  // forgetting-weighted sum of squared command changes
};

}  // namespace ddpnav
