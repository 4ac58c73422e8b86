#include "model/actuation_latency.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "../shipped_planner_config.hpp"

namespace ddpnav {
namespace {

TEST(ActuationLatency, NoDelayLeavesTheStateAlone) {
  const ActuationLatency latency{0.0, 0.05};
  MotionState s{1.0, 2.0, 0.3, 0.7, -0.2, 0.0};
  latency.predict(s, {2.0, 1.0}, test::shipped_velocity_limits());
  EXPECT_EQ(s.x, 1.0);
  EXPECT_EQ(s.y, 2.0);
  EXPECT_EQ(s.yaw, 0.3);
  EXPECT_EQ(s.v, 0.7);
  EXPECT_EQ(s.w, -0.2);
}

TEST(ActuationLatency, WithoutLagAndLimitsTheCommandActsAtOnce) {
  // Time constant 0 and unbounded acceleration: v and w jump to the command, then 0.05 s of arc.
  const ActuationLatency latency{0.05, 0.0};
  VelocityLimits lim = test::shipped_velocity_limits();
  lim.max_linear_acceleration = 1e9;
  lim.max_angular_acceleration = 1e9;
  MotionState s;
  latency.predict(s, {1.0, 0.0}, lim);
  EXPECT_DOUBLE_EQ(s.v, 1.0);
  EXPECT_NEAR(s.x, 0.05, 1e-12);
  EXPECT_NEAR(s.y, 0.0, 1e-12);
}

TEST(ActuationLatency, FirstOrderLagWhenTheLimitsDoNotBind) {
  // Five 10 ms steps of gain 1 - exp(-0.01 / 0.05): v = 1 - exp(-1) of a small command.
  const ActuationLatency latency{0.05, 0.05};
  MotionState s;
  latency.predict(s, {0.1, 0.0}, test::shipped_velocity_limits());
  EXPECT_NEAR(s.v, 0.1 * (1.0 - std::exp(-1.0)), 1e-12);
}

TEST(ActuationLatency, AccelerationLimitsCapTheChange) {
  // A 2 m/s step: the lag alone would take v to 1.26 m/s in 50 ms, but 20 m/s^2 allows 1.0 m/s
  // (the plant's speed limiter does the same); the turn rate likewise at 25 rad/s^2.
  const ActuationLatency latency{0.05, 0.05};
  const VelocityLimits lim = test::shipped_velocity_limits();  // 20 m/s^2, 25 rad/s^2
  MotionState s;
  latency.predict(s, {2.0, 4.0}, lim);
  EXPECT_LE(s.v, lim.max_linear_acceleration * 0.05 + 1e-12);
  EXPECT_LE(s.w, lim.max_angular_acceleration * 0.05 + 1e-12);
  EXPECT_GT(s.v, 0.9);
  // The same small change is not capped.
  MotionState t;
  latency.predict(t, {0.5, 0.0}, lim);
  EXPECT_NEAR(t.v, 0.5 * (1.0 - std::exp(-1.0)), 1e-12);
}

TEST(ActuationLatency, ReadsItsSectionAndRejectsOutOfRange) {
  const auto l = ActuationLatency::from_config(
      ConfigNode::load_string("delay: 0.1\nvelocity_time_constant: 0.2\n", "latency.yaml"));
  EXPECT_DOUBLE_EQ(l.delay, 0.1);
  EXPECT_DOUBLE_EQ(l.velocity_time_constant, 0.2);
  EXPECT_THROW(ActuationLatency::from_config(ConfigNode::load_string("delay: 2\nvelocity_time_constant: 0\n", "l.yaml")),
               ConfigError);
}

}  // namespace
}  // namespace ddpnav
