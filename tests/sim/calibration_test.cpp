// The calibration round trip: data from a known fast plant, a fit from elsewhere, the known
// parameters back.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>

#include "sim/calibration.hpp"
#include "../shipped_config.hpp"

namespace ddpnav {
namespace {

PlantConfig known_plant() {
  PlantConfig c = test::ideal_plant();
  c.velocity_time_constant = 0.08;
  c.yaw_rate_efficiency = 0.9;
  c.yaw_rate_gain_at_speed = 1.3;
  c.yaw_rate_speed_scale = 0.8;
  c.lateral_slip_coefficient = 0.0;
  c.max_lateral_acceleration = 4.0;
  c.lateral_slip_velocity = 0.1;
  return c;
}

TEST(Calibration, SequencesCoverEveryKindWithinTheLimits) {
  const auto sequences = calibration_sequences(20.0, 1);
  std::set<std::string> kinds;
  double v_max = 0.0, w_max = 0.0;
  bool turn_in_place = false, turn_at_speed = false;
  for (const auto& s : sequences) {
    kinds.insert(s.kind);
    for (const auto& c : s.commands) {
      v_max = std::max(v_max, std::abs(c.linear));
      w_max = std::max(w_max, std::abs(c.angular));
      turn_in_place |= c.linear == 0.0 && std::abs(c.angular) > 0.5;
      turn_at_speed |= c.linear >= 1.5 && std::abs(c.angular) > 0.5;
    }
  }
  EXPECT_EQ(kinds, (std::set<std::string>{"step", "ramp", "chirp", "random"}));
  EXPECT_LE(v_max, 2.0);
  EXPECT_GE(v_max, 1.99);
  EXPECT_LE(w_max, 4.0);
  EXPECT_GE(w_max, 3.9);
  EXPECT_TRUE(turn_in_place);
  EXPECT_TRUE(turn_at_speed);
  const auto again = calibration_sequences(20.0, 1);
  EXPECT_EQ(again.back().commands.back().angular, sequences.back().commands.back().angular);
}

TEST(Calibration, FitRecoversTheParametersOfAKnownFastPlant) {
  const PlantConfig truth = known_plant();
  std::vector<CommandSequence> sequences = calibration_sequences(20.0, 3);
  std::vector<RecordedRun> runs;
  for (const auto& s : sequences) {
    Plant p(truth, 1);
    runs.push_back(record_run(p, s, 20.0, 200.0));
  }
  CalibrationOptions options;
  // The truth itself fits exactly.
  for (double r : calibration_residuals(truth, sequences, runs, options)) ASSERT_NEAR(r, 0.0, 1e-9);

  PlantConfig start = test::ideal_plant();
  start.velocity_time_constant = 0.02;
  start.yaw_rate_efficiency = 1.0;
  start.yaw_rate_gain_at_speed = 1.0;
  start.yaw_rate_speed_scale = 1.5;
  start.lateral_slip_coefficient = 0.01;
  start.max_lateral_acceleration = 8.0;
  start.lateral_slip_velocity = 0.3;
  const FitResult fit = fit_fast_plant(start, sequences, runs, options);
  std::printf("fit: residual RMS %.5f -> %.7f in %d iterations\n", fit.cost_before, fit.cost_after, fit.iterations);
  EXPECT_GT(fit.cost_before, 0.05);
  EXPECT_LT(fit.cost_after, 1e-3);
  const PlantConfig& f = fit.fitted;
  EXPECT_NEAR(f.velocity_time_constant, truth.velocity_time_constant, 0.005);
  EXPECT_NEAR(f.yaw_rate_efficiency, truth.yaw_rate_efficiency, 0.01);
  EXPECT_NEAR(f.yaw_rate_gain_at_speed, truth.yaw_rate_gain_at_speed, 0.02);
  EXPECT_NEAR(f.yaw_rate_speed_scale, truth.yaw_rate_speed_scale, 0.05);
  EXPECT_NEAR(f.max_lateral_acceleration, truth.max_lateral_acceleration, 0.1);
  EXPECT_NEAR(f.lateral_slip_velocity, truth.lateral_slip_velocity, 0.01);
  EXPECT_NEAR(f.lateral_slip_coefficient, 0.0, 0.003);
  // The errors per kind fall with the fit.
  const auto before = calibration_errors(start, sequences, runs, options);
  const auto after = calibration_errors(f, sequences, runs, options);
  ASSERT_EQ(before.size(), 5u);
  EXPECT_EQ(after.back().kind, "all");
  for (std::size_t i = 0; i < after.size(); ++i) EXPECT_LT(after[i].position_rms, 0.1 * before[i].position_rms);
}

TEST(Calibration, HeldOutSequencesDriveAsAPlannerWithinItsLimits) {
  const auto sequences = validation_sequences(20.0, 1);
  ASSERT_EQ(sequences.size(), 4u);
  bool stop_while_turning = false, turn_at_top_speed = false;
  for (const auto& s : sequences) {
    EXPECT_EQ(s.kind, "drive");
    for (const auto& c : s.commands) {
      ASSERT_TRUE(std::isfinite(c.linear) && std::isfinite(c.angular));
      EXPECT_GE(c.linear, 0.0);
      EXPECT_LE(c.linear, 2.0);
      EXPECT_LE(std::abs(c.angular), 2.5);
      EXPECT_LE(std::abs(c.angular) * std::max(c.linear, 1.2), 3.0 + 1e-9);  // lateral acceleration
      stop_while_turning |= c.linear == 0.0 && std::abs(c.angular) > 0.5;
      turn_at_top_speed |= c.linear >= 1.99 && std::abs(c.angular) > 0.5;
    }
  }
  EXPECT_TRUE(stop_while_turning);
  EXPECT_TRUE(turn_at_top_speed);
  EXPECT_EQ(validation_sequences(20.0, 1).back().commands.back().angular, sequences.back().commands.back().angular);
  EXPECT_NE(validation_sequences(20.0, 2).back().commands.back().angular, sequences.back().commands.back().angular);
}

TEST(Calibration, SignedErrorsShowWhichWayTheFastPlantIsOff) {
  // The reference drives exactly; a plant that lags falls behind it, one that slides ends outside
  // its turns.
  const auto sequences = validation_sequences(20.0, 1);
  const PlantConfig exact = test::ideal_plant();
  std::vector<RecordedRun> runs;
  for (const auto& s : sequences) {
    Plant p(exact, 1);
    runs.push_back(record_run(p, s, 20.0, 200.0));
  }
  const CalibrationOptions options;
  PlantConfig lagging = exact;
  lagging.velocity_time_constant = 0.3;
  PlantConfig sliding = exact;
  sliding.max_lateral_acceleration = 2.0;
  sliding.lateral_slip_velocity = 0.1;
  const ErrorSummary same = calibration_errors(exact, sequences, runs, options).back();
  const ErrorSummary behind = calibration_errors(lagging, sequences, runs, options).back();
  const ErrorSummary outside = calibration_errors(sliding, sequences, runs, options).back();
  EXPECT_NEAR(same.along_bias, 0.0, 1e-12);
  EXPECT_NEAR(same.outward_bias, 0.0, 1e-12);
  EXPECT_LT(behind.along_bias, -0.02);
  EXPECT_GT(outside.outward_bias, 0.02);
  EXPECT_LT(std::abs(outside.along_bias), outside.outward_bias);
}

}  // namespace
}  // namespace ddpnav
