#include "model/fidelity_schedule.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ddpnav {
namespace {

TEST(FidelitySchedule, DecrementalIntervalsSumToHorizon) {
  for (double p : {1.2, 1.4, 1.7, 2.0}) {
    const auto s = FidelitySchedule::decremental(2.0, 20, p, 16);
    ASSERT_EQ(s.steps(), 20);
    EXPECT_NEAR(s.horizon(), 2.0, 1e-12) << "p = " << p;
    EXPECT_NEAR(s.step(19).end_time(), 2.0, 1e-12);
    for (int t = 1; t < s.steps(); ++t) {
      EXPECT_GT(s.step(t).interval, s.step(t - 1).interval) << "p > 1 must lengthen the steps";
      EXPECT_NEAR(s.step(t).start_time, s.step(t - 1).end_time(), 1e-12);
    }
  }
}

TEST(FidelitySchedule, ExponentOneIsUniform) {
  const auto s = FidelitySchedule::decremental(2.0, 20, 1.0, 16);
  for (int t = 0; t < 20; ++t) {
    EXPECT_NEAR(s.step(t).interval, 0.1, 1e-12);
    EXPECT_NEAR(s.step(t).start_time, 0.1 * t, 1e-12);
  }
}

TEST(FidelitySchedule, PaperDdpScheduleIntervals) {
  // The paper's code hard-codes these (DDP.cpp): T = 2.0 s, K = 20, p = 1.7.
  const auto s = FidelitySchedule::decremental(2.0, 20, 1.7, 16);
  EXPECT_NEAR(s.step(0).interval, 0.0123, 1e-4);
  EXPECT_NEAR(s.step(1).interval, 0.0276, 1e-4);
  EXPECT_NEAR(s.step(9).interval, 0.1009, 1e-4);
  EXPECT_NEAR(s.step(19).interval, 0.1670, 1e-4);
}

TEST(FidelitySchedule, PaperDwaDdpScheduleIntervals) {
  // DDPDWAPlanner.cpp: T = 1.8 s, K = 20, p = 1.3.
  const auto s = FidelitySchedule::decremental(1.8, 20, 1.3, 16);
  EXPECT_NEAR(s.step(0).interval, 0.0366, 1e-4);
  EXPECT_NEAR(s.step(10).interval, 0.0964, 1e-4);
  EXPECT_NEAR(s.step(19).interval, 0.1161, 1e-4);
  EXPECT_NEAR(s.horizon(), 1.8, 1e-12);
}

TEST(FidelitySchedule, DecrementalPointCountsFollowTheFormula) {
  const int n = 16;
  const auto s = FidelitySchedule::decremental(2.0, 20, 1.7, n);
  for (int t = 0; t < 20; ++t) {
    const double raw = n * (1.0 - std::pow(t / 20.0, 1.7));
    const int expected = static_cast<int>(std::ceil(raw - 1e-9));
    const int got = s.step(t).collision_points;
    if (expected >= 4) {
      EXPECT_EQ(got, expected) << "t = " << t;
    } else {
      EXPECT_EQ(got, 0) << "below the corners the check is the whole-body circle, t = " << t;
    }
    EXPECT_TRUE(s.step(t).full_dynamics);
  }
  // Spot values: all points first; ceil(16 (1 - 0.5^1.7)) = ceil(11.08) = 12 at t = 10; the last
  // step would keep ceil(16 (1 - 0.95^1.7)) = 2 points, so it degrades to the circle.
  EXPECT_EQ(s.step(0).collision_points, 16);
  EXPECT_EQ(s.step(10).collision_points, 12);
  EXPECT_EQ(s.step(19).collision_points, 0);
  EXPECT_TRUE(s.step(19).circle_check());
}

TEST(FidelitySchedule, ExactIntegerCountsAreNotRoundedUpByFloatingPointNoise) {
  // p = 1, K = 10, n = 20: N_t = 20 (1 - t/10) = 20, 18, 16, ... exactly; 20 * 0.9 is 18.000000000000004.
  const auto s = FidelitySchedule::decremental(1.0, 10, 1.0, 20);
  for (int t = 0; t < 8; ++t) EXPECT_EQ(s.step(t).collision_points, 20 - 2 * t) << "t = " << t;
  EXPECT_EQ(s.step(8).collision_points, 4);
  EXPECT_EQ(s.step(9).collision_points, 0);  // 2 points < corners -> circle
}

TEST(FidelitySchedule, UniformIsTheFullDynamicsBaseline) {
  const auto s = FidelitySchedule::uniform(0.05, 20, 16);
  EXPECT_EQ(s.kind(), "uniform");
  EXPECT_NEAR(s.horizon(), 1.0, 1e-12);
  for (const auto& st : s.all_steps()) {
    EXPECT_DOUBLE_EQ(st.interval, 0.05);
    EXPECT_EQ(st.collision_points, 16);
    EXPECT_TRUE(st.full_dynamics);
  }
}

TEST(FidelitySchedule, TwoLevelSwitchesToPointMassAndCircle) {
  const auto s = FidelitySchedule::two_level(2.0, 20, 0.5, 16);
  EXPECT_EQ(s.kind(), "two_level");
  for (int t = 0; t < 20; ++t) {
    const bool full = t < 5;  // steps starting at 0.0 .. 0.4 s
    EXPECT_EQ(s.step(t).full_dynamics, full) << t;
    EXPECT_EQ(s.step(t).collision_points, full ? 16 : 0) << t;
    EXPECT_NEAR(s.step(t).interval, 0.1, 1e-12);
  }
  // A threshold inside a step keeps that whole step at full fidelity.
  const auto straddle = FidelitySchedule::two_level(2.0, 20, 0.45, 16);
  EXPECT_TRUE(straddle.step(4).full_dynamics);
  EXPECT_FALSE(straddle.step(5).full_dynamics);
}

TEST(FidelitySchedule, RejectsBadArguments) {
  EXPECT_THROW(FidelitySchedule::decremental(0.0, 20, 1.7, 16), std::invalid_argument);
  EXPECT_THROW(FidelitySchedule::decremental(2.0, 0, 1.7, 16), std::invalid_argument);
  EXPECT_THROW(FidelitySchedule::decremental(2.0, 20, -1.0, 16), std::invalid_argument);
  EXPECT_THROW(FidelitySchedule::decremental(2.0, 20, std::nan(""), 16), std::invalid_argument);
  EXPECT_THROW(FidelitySchedule::uniform(-0.05, 20, 16), std::invalid_argument);
  EXPECT_THROW(FidelitySchedule::two_level(2.0, 20, -1.0, 16), std::invalid_argument);
}

TEST(FidelitySchedule, FromConfigBuildsEachType) {
  const std::string base = "horizon: 2.0\nsteps: 20\nexponent: 1.7\nfull_fidelity_time: 0.5\ndt: 0.05\n";
  const auto dec = FidelitySchedule::from_config(ConfigNode::load_string("type: decremental\n" + base, "t.yaml"), 16);
  EXPECT_EQ(dec.kind(), "decremental");
  EXPECT_NEAR(dec.step(0).interval, 0.0123, 1e-4);
  const auto uni = FidelitySchedule::from_config(ConfigNode::load_string("type: uniform\n" + base, "t.yaml"), 16);
  EXPECT_NEAR(uni.horizon(), 1.0, 1e-12);  // dt wins: the paper's 20 x 0.05 s baseline
  const auto uni2 = FidelitySchedule::from_config(ConfigNode::load_string("type: uniform\nhorizon: 2.0\nsteps: 20\n", "t.yaml"), 16);
  EXPECT_NEAR(uni2.step(0).interval, 0.1, 1e-12);
  const auto two = FidelitySchedule::from_config(ConfigNode::load_string("type: two_level\n" + base, "t.yaml"), 16);
  EXPECT_FALSE(two.step(5).full_dynamics);
}

TEST(FidelitySchedule, FromConfigErrorsNameTheKey) {
  auto message = [](const std::string& yaml) {
    try {
      FidelitySchedule::from_config(ConfigNode::load_string(yaml, "ddp.yaml"), 16);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("type: fancy\nsteps: 20\n").find("type"), std::string::npos);
  EXPECT_NE(message("type: decremental\nsteps: 20\nhorizon: 2.0\n").find("exponent"), std::string::npos);
  EXPECT_NE(message("type: decremental\nsteps: 20\nhorizon: 2.0\nexponent: 50\n").find("exponent"), std::string::npos);
  EXPECT_NE(message("type: decremental\nsteps: 0\nhorizon: 2.0\nexponent: 1.7\n").find("steps"), std::string::npos);
  EXPECT_NE(message("type: two_level\nsteps: 20\nhorizon: 2.0\nfull_fidelity_time: 3\n").find("full_fidelity_time"),
            std::string::npos);
  EXPECT_NE(message("type: decremental\nsteps: 20\nhorizon: 2.0\nexponent: 1.7\n").find("no error"), std::string::npos);
}

}  // namespace
}  // namespace ddpnav
