#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "sim/plant.hpp"
#include "sim/simulation_config.hpp"
#include "../shipped_config.hpp"

namespace ddpnav {
namespace {

constexpr double dt = 0.005;

void run(Plant& p, double seconds) {
  const int n = static_cast<int>(std::lround(seconds / dt));
  for (int i = 0; i < n; ++i) p.step(dt);
}

TEST(Plant, IdealReachesTargetsUnderAccelerationLimits) {
  Plant p(test::ideal_plant(), 1);
  p.reset({0, 0, 0});
  p.set_target({2.0, 0.0});
  run(p, 0.05);
  EXPECT_NEAR(p.state().linear_velocity, 1.0, 1e-12);  // 20 m/s^2 for 0.05 s
  run(p, 0.05);
  EXPECT_NEAR(p.state().linear_velocity, 2.0, 1e-12);
  EXPECT_NEAR(p.state().pose.x, 0.1, 1e-12);  // 0.5 a t^2 exactly
  run(p, 1.0);
  EXPECT_NEAR(p.state().pose.x, 2.1, 1e-9);
  EXPECT_NEAR(p.state().pose.y, 0.0, 1e-12);
  // Angular: 25 rad/s^2 up to 4 rad/s in 0.16 s.
  Plant q(test::ideal_plant(), 1);
  q.reset({0, 0, 0});
  q.set_target({0.0, 9.0});  // clamped to 4
  run(q, 0.08);
  EXPECT_NEAR(q.state().angular_velocity, 2.0, 1e-9);
  run(q, 0.5);
  EXPECT_NEAR(q.state().angular_velocity, 4.0, 1e-12);
  EXPECT_NEAR(q.state().pose.x, 0.0, 1e-12);  // turning in place
}

TEST(Plant, LimitsClampCommandsAndNonFiniteCommandsStop) {
  Plant p(test::ideal_plant(), 1);
  p.reset({0, 0, 0});
  EXPECT_TRUE(p.set_target({-7.0, 0.0}));
  run(p, 1.0);
  EXPECT_NEAR(p.state().linear_velocity, -2.0, 1e-12);
  EXPECT_FALSE(p.set_target({NAN, 1.0}));
  run(p, 0.2);
  EXPECT_NEAR(p.state().linear_velocity, 0.0, 1e-12);
  EXPECT_FALSE(p.set_target({1.0, INFINITY}));
  run(p, 0.2);
  EXPECT_TRUE(std::isfinite(p.state().pose.x));
  EXPECT_NEAR(p.state().angular_velocity, 0.0, 1e-12);
}

TEST(Plant, FirstOrderLag) {
  PlantConfig c = test::ideal_plant();
  c.velocity_time_constant = 0.1;
  c.max_linear_acceleration = 1000.0;
  Plant p(c, 1);
  p.reset({0, 0, 0});
  p.set_target({1.0, 0.0});
  run(p, 0.1);
  EXPECT_NEAR(p.state().linear_velocity, 1.0 - std::exp(-1.0), 1e-9);
  run(p, 0.2);
  EXPECT_NEAR(p.state().linear_velocity, 1.0 - std::exp(-3.0), 1e-9);
}

TEST(Plant, LagIsStillAccelerationLimited) {
  PlantConfig c = test::ideal_plant();
  c.velocity_time_constant = 0.01;  // would want 100 m/s^2 at the first step
  Plant p(c, 1);
  p.reset({0, 0, 0});
  p.set_target({2.0, 0.0});
  p.step(dt);
  EXPECT_NEAR(p.state().linear_velocity, 20.0 * dt, 1e-12);
}

TEST(Plant, TurningSlip) {
  PlantConfig c = test::ideal_plant();
  c.yaw_rate_efficiency = 0.9;
  Plant p(c, 1);
  p.reset({0, 0, 0});
  p.set_target({0.0, 1.0});
  run(p, 1.0);
  // w ramps at 25 rad/s^2 for 0.04 s: integral of w over 1 s = 1 - 0.02.
  EXPECT_NEAR(p.state().pose.yaw, 0.9 * 0.98, 1e-9);

  // Sideways slide: body velocity (v, -k v w) turns at w, so the steady circle has radius
  // sqrt(1 + k^2 w^2) v / w instead of v / w.
  for (double k : {0.0, 0.2}) {
    PlantConfig s = test::ideal_plant();
    s.lateral_slip_coefficient = k;
    Plant q(s, 1);
    q.reset({0, 0, 0});
    q.set_target({1.0, 1.0});
    run(q, 2.0);
    EXPECT_NEAR(q.state().lateral_velocity, -k, 1e-9);  // outward (to the right) in a left turn
    // Centre and radius from one full revolution (2 pi s), sampled every step.
    const int n = static_cast<int>(std::lround(2 * std::numbers::pi / dt));
    std::vector<Vec2> pts;
    for (int i = 0; i < n; ++i) {
      q.step(dt);
      pts.push_back(q.state().pose.position());
    }
    Vec2 centre;
    for (const Vec2& v : pts) centre += v * (1.0 / n);
    double radius = 0;
    for (const Vec2& v : pts) radius += distance(v, centre) / n;
    EXPECT_NEAR(radius, std::sqrt(1.0 + k * k), 2e-3) << "k = " << k;
  }
}

TEST(Plant, VelocityNoiseStatisticsAndNoDriftAtRest) {
  PlantConfig c = test::ideal_plant();
  c.linear_velocity_noise = 0.05;
  c.noise_correlation_time = 0.05;
  Plant p(c, 123);
  p.reset({0, 0, 0});
  p.set_target({1.0, 0.0});
  run(p, 0.5);
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    p.step(dt);
    const double e = p.state().linear_velocity - 1.0;
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(sd, 0.05, 0.005);
  EXPECT_LT(std::abs(mean), 0.005);
  // At rest the relative noise moves nothing.
  Plant q(c, 5);
  q.reset({1, 2, 0.3});
  run(q, 5.0);
  EXPECT_EQ(q.state().pose.x, 1.0);
  EXPECT_EQ(q.state().pose.y, 2.0);
}

TEST(Plant, SameSeedSameMotionDifferentSeedDifferentMotion) {
  const PlantConfig c = test::shipped_simulation("field").plant;  // noise on
  Plant a(c, 77), b(c, 77), other(c, 78);
  for (Plant* p : {&a, &b, &other}) {
    p->reset({0, 0, 0});
    p->set_target({1.5, 0.7});
    run(*p, 3.0);
  }
  EXPECT_EQ(a.state().pose.x, b.state().pose.x);
  EXPECT_EQ(a.state().pose.yaw, b.state().pose.yaw);
  EXPECT_NE(a.state().pose.x, other.state().pose.x);
}

TEST(Plant, InvalidConfigIsRejected) {
  PlantConfig c = test::ideal_plant();
  c.max_linear_velocity = NAN;
  EXPECT_THROW(Plant(c, 1), std::invalid_argument);
  c = test::ideal_plant();
  c.velocity_time_constant = -1;
  EXPECT_THROW(Plant(c, 1), std::invalid_argument);
}

}  // namespace
}  // namespace ddpnav
