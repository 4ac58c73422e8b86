#include "model/motion_model.hpp"

#include <algorithm>
#include <cmath>

namespace ddpnav {
namespace {

// First-order tracking under a rate limit: move toward the target by at most max_step.
inline double approach(double current, double target, double max_step) {
  return current + std::clamp(target - current, -max_step, max_step);
}

// The end of every column step: cos/sin of the new heading (column t of b.yaw), then the position
// along it at the new speed (semi-implicit Euler, heading first).
template <class PX, class PY>
void advance_position(MotionBatch& b, int t, int n, float dt, const PX& x_prev, const PY& y_prev) {
  auto yaw = b.yaw.col(t).head(n);
  auto v = b.v.col(t).head(n);
  auto c = b.cos_yaw.col(t).head(n);
  auto s = b.sin_yaw.col(t).head(n);
  c = yaw.cos();
  s = yaw.sin();
  b.x.col(t).head(n) = x_prev + v * c * dt;
  b.y.col(t).head(n) = y_prev + v * s * dt;
}

// One step of DiffDriveModel::step for a whole column; the previous state comes in as expressions
// so that step 0 can read the scalar start state without a copy.
template <class PV, class PW, class PYaw, class PX, class PY>
void diff_drive_column(MotionBatch& b, int t, int n, float dt, bool full, const VelocityLimits& lim, const PV& v_prev,
                       const PW& w_prev, const PYaw& yaw_prev, const PX& x_prev, const PY& y_prev) {
  const float v_lo = static_cast<float>(lim.min_linear_velocity), v_hi = static_cast<float>(lim.max_linear_velocity);
  const float w_hi = static_cast<float>(lim.max_angular_velocity);
  auto v_target = b.v_cmd.col(t).head(n).max(v_lo).min(v_hi);
  auto w_target = b.w_cmd.col(t).head(n).max(-w_hi).min(w_hi);
  auto v = b.v.col(t).head(n);
  auto w = b.w.col(t).head(n);
  if (full) {
    const float dv = static_cast<float>(lim.max_linear_acceleration) * dt;
    const float dw = static_cast<float>(lim.max_angular_acceleration) * dt;
    v = v_prev + (v_target - v_prev).max(-dv).min(dv);
    w = w_prev + (w_target - w_prev).max(-dw).min(dw);
  } else {
    v = v_target;
    w = w_target;
  }
  auto yaw = b.yaw.col(t).head(n);
  yaw = yaw_prev + w * dt;
  advance_position(b, t, n, dt, x_prev, y_prev);
}

// The rich model's step for a column (see DiffDriveModel::set_rich_dynamics); b.w holds the yaw
// rate the base reaches, the heading turns at that rate capped by the friction limit on |v w|.
template <class PV, class PW, class PYaw, class PX, class PY>
void rich_column(MotionBatch& b, int t, int n, float dt, const VelocityLimits& lim, const ActuatorDynamics& d,
                 const PV& v_prev, const PW& w_prev, const PYaw& yaw_prev, const PX& x_prev, const PY& y_prev) {
  const float v_lo = static_cast<float>(lim.min_linear_velocity), v_hi = static_cast<float>(lim.max_linear_velocity);
  const float w_hi = static_cast<float>(lim.max_angular_velocity);
  const auto lag = [dt](double tau) { return tau > 0.0 ? static_cast<float>(-std::expm1(-dt / tau)) : 1.0f; };
  const float gv = lag(d.velocity_time_constant), gw = lag(d.yaw_time_constant);
  const float dv = static_cast<float>(lim.max_linear_acceleration) * dt;
  const float dw = static_cast<float>(lim.max_angular_acceleration) * dt;
  const float g0 = static_cast<float>(d.yaw_rate_gain), g1 = static_cast<float>(d.yaw_rate_gain_per_speed);
  auto v_target = b.v_cmd.col(t).head(n).max(v_lo).min(v_hi);
  auto w_target = b.w_cmd.col(t).head(n).max(-w_hi).min(w_hi);
  auto v = b.v.col(t).head(n);
  auto w = b.w.col(t).head(n);
  const auto gain = (g0 + g1 * v_prev.abs()).max(0.3f).min(3.0f);
  w = w_prev + ((gain * w_target - w_prev) * gw).max(-dw).min(dw);
  v = v_prev + ((v_target - v_prev) * gv).max(-dv).min(dv);
  auto yaw = b.yaw.col(t).head(n);
  if (d.max_lateral_acceleration > 0.0) {
    const auto cap = static_cast<float>(d.max_lateral_acceleration) / v.abs().max(0.05f);
    yaw = yaw_prev + w.max(-cap).min(cap) * dt;
  } else {
    yaw = yaw_prev + w * dt;
  }
  advance_position(b, t, n, dt, x_prev, y_prev);
}

}  // namespace

void DiffDriveModel::set_rich_dynamics(const ActuatorDynamics& dynamics, double rich_horizon) {
  rich_ = dynamics;
  rich_horizon_ = std::isfinite(rich_horizon) ? std::max(0.0, rich_horizon) : 0.0;
}

void MotionModel::propagate(const MotionState& start, const FidelitySchedule& schedule, MotionBatch& b,
                            int samples) const {
  const int steps = schedule.steps();
  for (int s = 0; s < samples; ++s) {
    MotionState st = start;
    for (int t = 0; t < steps; ++t) {
      const StepFidelity& f = schedule.step(t);
      step(st, {b.v_cmd(s, t), b.w_cmd(s, t)}, f.interval, f.full_dynamics);
      b.x(s, t) = static_cast<float>(st.x);
      b.y(s, t) = static_cast<float>(st.y);
      b.yaw(s, t) = static_cast<float>(st.yaw);
      b.v(s, t) = static_cast<float>(st.v);
      b.w(s, t) = static_cast<float>(st.w);
    }
  }
  for (int t = 0; t < steps; ++t) {
    b.cos_yaw.col(t).head(samples) = b.yaw.col(t).head(samples).cos();
    b.sin_yaw.col(t).head(samples) = b.yaw.col(t).head(samples).sin();
  }
}

void DiffDriveModel::propagate(const MotionState& start, const FidelitySchedule& schedule, MotionBatch& b,
                               int n) const {
  if (n == 0) return;
  using Col = Eigen::ArrayXf;
  for (int t = 0; t < schedule.steps(); ++t) {
    const StepFidelity& f = schedule.step(t);
    const auto dt = static_cast<float>(f.interval);
    const bool rich = f.start_time < rich_horizon_;
    if (t == 0) {
      const auto v0 = Col::Constant(n, static_cast<float>(start.v)), w0 = Col::Constant(n, static_cast<float>(start.w));
      const auto yaw0 = Col::Constant(n, static_cast<float>(start.yaw));
      const auto x0 = Col::Constant(n, static_cast<float>(start.x)), y0 = Col::Constant(n, static_cast<float>(start.y));
      if (rich)
        rich_column(b, t, n, dt, limits_, rich_, v0, w0, yaw0, x0, y0);
      else
        diff_drive_column(b, t, n, dt, f.full_dynamics, limits_, v0, w0, yaw0, x0, y0);
    } else if (rich) {
      rich_column(b, t, n, dt, limits_, rich_, b.v.col(t - 1).head(n), b.w.col(t - 1).head(n),
                  b.yaw.col(t - 1).head(n), b.x.col(t - 1).head(n), b.y.col(t - 1).head(n));
    } else {
      diff_drive_column(b, t, n, dt, f.full_dynamics, limits_, b.v.col(t - 1).head(n), b.w.col(t - 1).head(n),
                        b.yaw.col(t - 1).head(n), b.x.col(t - 1).head(n), b.y.col(t - 1).head(n));
    }
  }
}

MotionControl DiffDriveModel::clamp(const MotionControl& u) const {
  return {std::clamp(u.v, limits_.min_linear_velocity, limits_.max_linear_velocity),
          std::clamp(u.w_or_steering, -limits_.max_angular_velocity, limits_.max_angular_velocity)};
}

void DiffDriveModel::step(MotionState& s, const MotionControl& u, double dt, bool full_dynamics) const {
  const MotionControl target = clamp(u);
  if (full_dynamics) {
    s.v = approach(s.v, target.v, limits_.max_linear_acceleration * dt);
    s.w = approach(s.w, target.w_or_steering, limits_.max_angular_acceleration * dt);
  } else {
    s.v = target.v;
    s.w = target.w_or_steering;
  }
  // Semi-implicit Euler with the heading first, as the paper's rollouts do; yaw is left unwrapped
  // (consumers compare headings through wrap_angle), which keeps the step free of fmod.
  s.yaw += s.w * dt;
  s.x += s.v * std::cos(s.yaw) * dt;
  s.y += s.v * std::sin(s.yaw) * dt;
}

MotionControl BicycleModel::clamp(const MotionControl& u) const {
  return {std::clamp(u.v, limits_.min_speed, limits_.max_speed),
          std::clamp(u.w_or_steering, -limits_.max_steering_angle, limits_.max_steering_angle)};
}

void BicycleModel::step(MotionState& s, const MotionControl& u, double dt, bool full_dynamics) const {
  const MotionControl target = clamp(u);
  if (full_dynamics) {
    s.v = approach(s.v, target.v, limits_.max_acceleration * dt);
    s.steering = approach(s.steering, target.w_or_steering, limits_.max_steering_rate * dt);
  } else {
    s.v = target.v;
    s.steering = target.w_or_steering;
  }
  s.w = s.v * std::tan(s.steering) / limits_.wheelbase;
  s.yaw += s.w * dt;
  s.x += s.v * std::cos(s.yaw) * dt;
  s.y += s.v * std::sin(s.yaw) * dt;
}

}  // namespace ddpnav
