#include "model/motion_model.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "model/fidelity_schedule.hpp"

#include "../shipped_planner_config.hpp"

namespace ddpnav {
namespace {

VelocityLimits jackal() { return test::shipped_velocity_limits(); }

TEST(DiffDriveModel, StraightLineAtConstantSpeed) {
  const DiffDriveModel model(jackal());
  MotionState s;
  s.v = 1.5;
  for (int i = 0; i < 40; ++i) model.step(s, {1.5, 0.0}, 0.05, true);
  EXPECT_NEAR(s.x, 3.0, 1e-12);
  EXPECT_NEAR(s.y, 0.0, 1e-12);
  EXPECT_NEAR(s.yaw, 0.0, 1e-12);
}

TEST(DiffDriveModel, AccelerationFromRestIsSemiImplicit) {
  VelocityLimits l = jackal();
  l.max_linear_acceleration = 1.0;
  const DiffDriveModel model(l);
  MotionState s;
  // v_k = 0.01 k, and the position uses the updated speed: x = sum_k 0.01 k * 0.01 = 0.505 m.
  for (int i = 0; i < 100; ++i) model.step(s, {1.0, 0.0}, 0.01, true);
  EXPECT_NEAR(s.v, 1.0, 1e-12);
  EXPECT_NEAR(s.x, 0.505, 1e-12);
}

TEST(DiffDriveModel, AccelerationLimitsAreRespected) {
  const DiffDriveModel model(jackal());
  MotionState s;
  const auto sched = FidelitySchedule::decremental(2.0, 20, 1.7, 16);
  double v_prev = s.v, w_prev = s.w;
  for (int t = 0; t < sched.steps(); ++t) {
    const double dt = sched.step(t).interval;
    const MotionControl u = t % 2 ? MotionControl{2.0, 3.0} : MotionControl{-0.5, -3.0};
    model.step(s, u, dt, true);
    EXPECT_LE(std::abs(s.v - v_prev), 20.0 * dt + 1e-12);
    EXPECT_LE(std::abs(s.w - w_prev), 25.0 * dt + 1e-12);
    v_prev = s.v;
    w_prev = s.w;
  }
}

TEST(DiffDriveModel, PointMassStepAppliesTargetAtOnceAndClamps) {
  const DiffDriveModel model(jackal());
  MotionState s;
  model.step(s, {5.0, -9.0}, 0.1, false);
  EXPECT_DOUBLE_EQ(s.v, 2.0);
  EXPECT_DOUBLE_EQ(s.w, -3.0);
  const MotionControl c = model.clamp({-4.0, 4.0});
  EXPECT_DOUBLE_EQ(c.v, -0.5);
  EXPECT_DOUBLE_EQ(c.w_or_steering, 3.0);
}

TEST(DiffDriveModel, ConstantTurnTracesCircleOfRadiusVOverW) {
  const DiffDriveModel model(jackal());
  const double v = 1.0, w = 0.5;
  const int n = 6000;  // dt chosen so that n steps turn exactly once: the centroid is the centre
  const double dt = 2.0 * std::numbers::pi / (w * n);
  MotionState s;
  s.v = v;
  s.w = w;
  // Semi-implicit Euler draws a regular polygon with chord v dt turning by w dt per step: its
  // vertices lie on a circle of radius v dt / (2 sin(w dt / 2)) = v / w to 1e-7 here.
  double cx = 0.0, cy = 0.0;
  std::vector<Vec2> pts;
  for (int i = 0; i < n; ++i) {
    model.step(s, {v, w}, dt, true);
    pts.push_back({s.x, s.y});
    cx += s.x / n;
    cy += s.y / n;
  }
  const double r_discrete = v * dt / (2.0 * std::sin(w * dt / 2.0));
  for (const Vec2& p : pts) EXPECT_NEAR(distance(p, {cx, cy}), r_discrete, 1e-9);
  EXPECT_NEAR(r_discrete, v / w, 1e-6);
}

TEST(BicycleModel, TurningRadiusIsWheelbaseOverTanSteering) {
  BicycleLimits l;
  l.wheelbase = 0.33;
  const BicycleModel model(l);
  const double v = 1.0, delta = 0.3, dt = 0.001;
  MotionState s;
  s.v = v;
  s.steering = delta;
  const double radius = l.wheelbase / std::tan(delta);
  const double w = v / radius;
  const int n = static_cast<int>(std::round(2.0 * std::numbers::pi / (w * dt)));
  std::vector<Vec2> pts;
  double cx = 0.0, cy = 0.0;
  for (int i = 0; i < n; ++i) {
    model.step(s, {v, delta}, dt, true);
    pts.push_back({s.x, s.y});
    cx += s.x / n;
    cy += s.y / n;
  }
  EXPECT_NEAR(s.w, w, 1e-12);
  for (const Vec2& p : pts) EXPECT_NEAR(distance(p, {cx, cy}), radius, 1e-4);
}

TEST(BicycleModel, SteeringRateAndAccelerationLimits) {
  BicycleLimits l;
  l.max_steering_rate = 2.0;
  l.max_acceleration = 3.0;
  const BicycleModel model(l);
  MotionState s;
  model.step(s, {2.0, 0.5}, 0.1, true);
  EXPECT_NEAR(s.steering, 0.2, 1e-12);
  EXPECT_NEAR(s.v, 0.3, 1e-12);
  model.step(s, {2.0, 0.5}, 0.1, true);
  EXPECT_NEAR(s.steering, 0.4, 1e-12);
  model.step(s, {2.0, 0.9}, 0.1, true);
  EXPECT_NEAR(s.steering, 0.5, 1e-12);  // clamped at max_steering_angle
  model.step(s, {2.0, 0.9}, 0.1, false);
  EXPECT_DOUBLE_EQ(s.v, 2.0);
}

}  // namespace
// wrap_angle's in-range shortcut against the formula it short-cuts, bit for bit.
TEST(Geometry, WrapAngleEqualsTheFmodFormula) {
  const auto reference = [](double a) {
    constexpr double two_pi = 2.0 * std::numbers::pi;
    a = std::fmod(a + std::numbers::pi, two_pi);
    if (a < 0.0) a += two_pi;
    return a - std::numbers::pi;
  };
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> near(-4.0, 4.0), far(-1e4, 1e4);
  std::vector<double> inputs{0.0, -0.0, std::numbers::pi, -std::numbers::pi, std::nextafter(std::numbers::pi, 0.0),
                             std::nextafter(-std::numbers::pi, 0.0), std::nextafter(std::numbers::pi, 4.0),
                             std::nextafter(-std::numbers::pi, -4.0), 2.0 * std::numbers::pi, 1e-300, -1e-300,
                             std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                             std::numeric_limits<double>::quiet_NaN(), 1e300, -1e300};
  for (int i = 0; i < 200000; ++i) inputs.push_back(i % 4 == 3 ? far(rng) : near(rng));
  for (const double a : inputs) {
    const double got = wrap_angle(a), want = reference(a);
    if (std::isnan(want)) {
      EXPECT_TRUE(std::isnan(got)) << a;
      continue;
    }
    ASSERT_EQ(std::bit_cast<std::uint64_t>(got), std::bit_cast<std::uint64_t>(want)) << a;
  }
}

}  // namespace ddpnav
