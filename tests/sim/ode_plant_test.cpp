// The ODE Jackal against the kinematics of ../shared/notes/jackal-physics.md: command limits, the
// diff_drive_controller's effective track, traction-limited acceleration and sliding in fast turns.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "sim/cylinder_index.hpp"
#include "sim/ode_plant.hpp"
#include "sim/plant.hpp"
#include "sim/simulation_config.hpp"
#include "sim/world.hpp"
#include "../shipped_config.hpp"

namespace ddpnav {
namespace {

constexpr double dt = 0.005;  // the episode's physics step (the plant sub-steps at 1 ms)

OdeJackalPlant make_plant(const std::vector<Circle>& cylinders = {}) {
  return OdeJackalPlant(test::shipped_simulation("ode").ode, test::shipped_drive_limits(), cylinders);
}

void run(OdeJackalPlant& p, double seconds) {
  const int n = static_cast<int>(std::lround(seconds / dt));
  for (int i = 0; i < n; ++i) p.step(dt);
}

TEST(OdeJackal, StandsStillAtRest) {
  OdeJackalPlant p = make_plant();
  p.reset({1.0, 2.0, 0.5});
  run(p, 1.0);
  EXPECT_NEAR(p.state().pose.x, 1.0, 1e-3);
  EXPECT_NEAR(p.state().pose.y, 2.0, 1e-3);
  EXPECT_NEAR(p.state().pose.yaw, 0.5, 1e-3);
  EXPECT_NEAR(p.state().linear_velocity, 0.0, 1e-3);
}

TEST(OdeJackal, StraightLineFollowsTheCommandWithinTractionLimits) {
  OdeJackalPlant p = make_plant();
  p.reset({0, 0, 0});
  p.set_target({1.0, 0.0});
  p.step(dt);
  // The controller's speed limiter: 20 m/s^2, i.e. 0.02 m/s per 1 ms update.
  EXPECT_NEAR(p.controller_output().linear, 0.1, 1e-9);
  run(p, 0.045);
  EXPECT_NEAR(p.controller_output().linear, 1.0, 1e-9);
  // Traction: mu g = 4.9 m/s^2 (x sqrt 2 on the pyramid's diagonal) is below the 20 m/s^2 limit,
  // so the body lags the wheels at first.
  EXPECT_LT(p.state().linear_velocity, 0.05 * 4.9 * std::sqrt(2.0) + 0.02);
  run(p, 1.5);
  EXPECT_NEAR(p.state().linear_velocity, 1.0, 0.01);
  EXPECT_NEAR(p.state().pose.yaw, 0.0, 0.01);
  EXPECT_NEAR(p.state().pose.y, 0.0, 0.01);
  // Wheel surface speed = command once the wheels grip.
  EXPECT_NEAR(0.5 * (p.left_wheel_rate() + p.right_wheel_rate()) * 0.098, 1.0, 0.01);
  // Command limits: 2 m/s at most.
  p.set_target({5.0, 0.0});
  run(p, 1.0);
  EXPECT_NEAR(p.controller_output().linear, 2.0, 1e-12);
  EXPECT_NEAR(p.state().linear_velocity, 2.0, 0.03);
}

TEST(OdeJackal, InPlaceTurnMatchesTheEffectiveTrack) {
  // Wheels at +-w ws / 2 with ws = 1.5 x 0.37559; an ideal Coulomb skid-steer with equal loads
  // turns at 2 u T / (T^2 + L^2), 1.009 w (note section 5). The friction pyramid changes it a little.
  for (double yaw0 : {0.0, 0.3}) {
    OdeJackalPlant p = make_plant();
    p.reset({0, 0, yaw0});
    p.set_target({0.0, 1.0});
    run(p, 0.3);
    double rate = 0.0;
    const int n = 40;
    for (int i = 0; i < n; ++i) {
      p.step(dt);
      rate += p.state().angular_velocity / n;
    }
    const double ws = 1.5 * 0.37559;
    EXPECT_NEAR(0.5 * (p.right_wheel_rate() - p.left_wheel_rate()) * 0.098, 0.5 * ws, 0.01);
    EXPECT_NEAR(rate, 1.0, 0.1) << "yaw0 " << yaw0;
    // The base's COM sits 1.5 cm ahead of base_link, so the centre wanders a few cm.
    EXPECT_NEAR(p.state().pose.x, 0.0, 0.06);
    EXPECT_NEAR(p.state().pose.y, 0.0, 0.06);
    std::printf("in-place turn from yaw %.1f: yaw rate %.4f for 1 rad/s commanded\n", yaw0, rate);
  }
  OdeJackalPlant q = make_plant();
  q.reset({0, 0, 0});
  q.set_target({0.0, 9.0});
  run(q, 0.5);
  EXPECT_NEAR(q.controller_output().angular, 4.0, 1e-12);  // the 4 rad/s limit
}

TEST(OdeJackal, FastTurnSlidesOutwardAndOdometryDrifts) {
  OdeJackalPlant p = make_plant();
  p.reset({0, 0, 0});
  p.set_target({2.0, 0.0});
  run(p, 1.5);
  p.set_target({2.0, 2.0});  // 4 m/s^2 of centripetal demand near the 4.9 m/s^2 friction limit
  double lateral = 0.0, rate = 0.0;
  const int n = 100;
  run(p, 0.3);
  for (int i = 0; i < n; ++i) {
    p.step(dt);
    lateral += p.state().lateral_velocity / n;
    rate += p.state().angular_velocity / n;
  }
  std::printf("2 m/s, 2 rad/s: lateral %.3f m/s, yaw rate %.3f rad/s, odometry off by %.3f m\n", lateral, rate,
              std::hypot(p.odometry().pose.x - p.state().pose.x, p.odometry().pose.y - p.state().pose.y));
  EXPECT_LT(lateral, -0.05);  // outward (to the right in a left turn)
  EXPECT_GT(rate, 0.5);
  // The EKF integrates wheel speed along the IMU yaw, which misses the slide.
  const Pose2 odom = p.odometry().pose, truth = p.state().pose;
  EXPECT_GT(std::hypot(odom.x - truth.x, odom.y - truth.y), 0.03);
  EXPECT_NEAR(odom.yaw, truth.yaw, 1e-12);
}

TEST(OdeJackal, TheFittedGazeboProfileAlsoSlidesOutwardInAFastTurn) {
  ConfigStore store;
  store.add_override("plant.profile=gazebo");
  const SimulationConfig config = SimulationConfig::from_config(store);
  ASSERT_EQ(config.plant_model, SimulationConfig::PlantModelKind::fast);
  Plant fast(config.plant, 1);
  OdeJackalPlant ode = make_plant();
  const auto turn = [](PlantModel& p) {
    p.reset({0, 0, 0});
    p.set_target({2.0, 0.0});
    for (int i = 0; i < 300; ++i) p.step(dt);
    p.set_target({2.0, 2.0});
    for (int i = 0; i < 60; ++i) p.step(dt);
    double lateral = 0.0;
    for (int i = 0; i < 100; ++i) {
      p.step(dt);
      lateral += p.state().lateral_velocity / 100;
    }
    return lateral;
  };
  const double lateral_fast = turn(fast), lateral_ode = turn(ode);
  std::printf("2 m/s, 2 rad/s: mean lateral velocity ode %.3f, gazebo %.3f m/s\n", lateral_ode, lateral_fast);
  EXPECT_LT(lateral_fast, -0.05);
  EXPECT_LT(lateral_ode, -0.05);
  EXPECT_NEAR(lateral_fast, lateral_ode, 0.5 * std::abs(lateral_ode));
}

TEST(OdeJackal, ContactWithACylinderIsACollision) {
  const std::vector<Circle> cylinders{{{1.0, 5.0}, 0.075}, {{1.0, 0.0}, 0.075}};
  OdeJackalPlant p = make_plant(cylinders);
  const CylinderIndex index(cylinders);
  p.reset({0, 0, 0});
  p.set_target({0.5, 0.0});
  int which = -1;
  int steps = 0;
  while (!p.collided(index, test::shipped_simulation("ode").body_geometry.body(), &which) && steps < 1000) {
    p.step(dt);
    ++steps;
  }
  ASSERT_LT(steps, 1000);
  EXPECT_EQ(which, 1);
  // First touch: the chassis box's front face (0.21 ahead of base_link) reaches x = 1 - 0.075
  // (the cylinder stands between the front wheels).
  EXPECT_NEAR(p.state().pose.x, 1.0 - 0.075 - 0.21, 0.005);
}

TEST(OdeJackal, SameCommandsSameResult) {
  const auto drive = [] {
    OdeJackalPlant p = make_plant({{{3.0, 3.0}, 0.075}});
    p.reset({0.1, 0.2, 0.3});
    for (int i = 0; i < 400; ++i) {
      if (i % 10 == 0) p.set_target({1.5 * std::sin(0.01 * i), 3.0 * std::cos(0.013 * i)});
      p.step(dt);
    }
    return p.state();
  };
  const PlantState a = drive(), b = drive();
  EXPECT_EQ(a.pose.x, b.pose.x);
  EXPECT_EQ(a.pose.y, b.pose.y);
  EXPECT_EQ(a.pose.yaw, b.pose.yaw);
}

// One footprint: the body the harness checks and the pictures draw (plant.yaml collision_body) is
// the ODE Jackal's geom envelope, to the millimetre.
TEST(OdeJackal, ItsGeomEnvelopeIsTheHarnessCollisionBody) {
  const SimulationConfig ode = test::shipped_simulation("ode");
  const RectangleFootprint envelope = ode_jackal_envelope(ode.ode);
  const RectangleFootprint harness = ode.body_geometry.body().envelope();
  EXPECT_NEAR(envelope.length, harness.length, 1e-3);
  EXPECT_NEAR(envelope.width, harness.width, 1e-3);
  EXPECT_EQ(harness.length, test::shipped_simulation("gazebo").body_geometry.body().envelope().length);
}

TEST(OdeJackal, RejectsWorldsAndConfigsItCannotTake) {
  EXPECT_THROW(make_plant({{{1.0, 1.0}, 0.0}}), WorldError);
  EXPECT_THROW(make_plant({{{NAN, 1.0}, 0.1}}), WorldError);
  OdeJackalConfig c = test::shipped_simulation("ode").ode;
  c.step = 0.5;
  EXPECT_THROW(OdeJackalPlant(c, test::shipped_drive_limits(), {}), std::invalid_argument);
}

}  // namespace
}  // namespace ddpnav
