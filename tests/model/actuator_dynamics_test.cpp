#include "model/actuator_dynamics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "model/actuation_latency.hpp"
#include "model/motion_model.hpp"

#include "../shipped_planner_config.hpp"

namespace ddpnav {
namespace {

ModelScheduleConfig online_config() {
  ModelScheduleConfig c;
  c.prior = ActuatorDynamics::kinematic();
  c.rich = true;
  c.rich_horizon = 0.5;
  c.identify = true;
  c.prior.delay = 0.05;
  c.prior.velocity_time_constant = 0.05;
  c.prior.yaw_time_constant = 0.05;
  c.min_samples = 40;
  return c;
}

// Every field finite and inside the bounds the header documents.
void expect_in_bounds(const ActuatorDynamics& d) {
  EXPECT_TRUE(std::isfinite(d.delay) && d.delay >= 0.0 && d.delay <= 1.0) << d.delay;
  EXPECT_TRUE(std::isfinite(d.velocity_time_constant) && d.velocity_time_constant >= 0.0 && d.velocity_time_constant <= 2.0);
  EXPECT_TRUE(std::isfinite(d.yaw_time_constant) && d.yaw_time_constant >= 0.0 && d.yaw_time_constant <= 2.0);
  EXPECT_TRUE(d.yaw_rate_gain >= 0.3 && d.yaw_rate_gain <= 3.0) << d.yaw_rate_gain;
  EXPECT_TRUE(d.yaw_rate_gain_per_speed >= -1.0 && d.yaw_rate_gain_per_speed <= 2.0) << d.yaw_rate_gain_per_speed;
  for (double v : {0.0, 1.0, 2.0}) EXPECT_TRUE(std::isfinite(d.yaw_gain_at(v)));
}

// A known discrete base: y_k = a y_(k-1) + (1 - a) g(v) u_(k-1-d), driven by random commands.
struct KnownBase {
  int delay_cycles = 2;
  double pole_v = 0.3, pole_w = 0.4, gain0 = 1.1, gain1 = 0.15;
  double v = 0.0, w = 0.0;
  std::vector<double> uv, uw;  // every command sent, oldest first

  void step(ActuatorIdentifier& id, double cv, double cw) {
    uv.push_back(cv);
    uw.push_back(cw);
    const auto n = static_cast<int>(uv.size());
    const int k = n - 1 - delay_cycles;
    const double dv = k >= 0 ? uv[static_cast<std::size_t>(k)] : 0.0, dw = k >= 0 ? uw[static_cast<std::size_t>(k)] : 0.0;
    const double g = gain0 + gain1 * std::abs(v);
    v = pole_v * v + (1.0 - pole_v) * dv;
    w = pole_w * w + (1.0 - pole_w) * g * dw;
    id.observe(v, w, cv, cw, 0.05);
  }
};

TEST(ModelScheduleConfig, OneDeclarationReadsTheFileAndChecksAHandBuiltConfig) {
  const std::string latency = "latency: {delay: 0.05, velocity_time_constant: 0.04}\n";
  const ModelScheduleConfig read = ModelScheduleConfig::from_config(ConfigNode::load_string(
      latency + "dynamics: {model: rich, rich_horizon: 0.5, identification: online, yaw_rate_gain: 1.2,"
                " yaw_rate_gain_per_speed: 0.1, yaw_time_constant: 0.06, max_lateral_acceleration: 4.9,"
                " min_samples: 30}\n",
      "dwa.yaml"));
  EXPECT_TRUE(read.rich && read.identify);
  EXPECT_EQ(read.rich_horizon, 0.5);
  EXPECT_EQ(read.prior.delay, 0.05);
  EXPECT_EQ(read.prior.velocity_time_constant, 0.04);
  EXPECT_EQ(read.prior.yaw_rate_gain, 1.2);
  EXPECT_EQ(read.prior.yaw_rate_gain_per_speed, 0.1);
  EXPECT_EQ(read.prior.yaw_time_constant, 0.06);
  EXPECT_EQ(read.prior.max_lateral_acceleration, 4.9);
  EXPECT_EQ(read.min_samples, 30);
  EXPECT_NO_THROW(ActuatorIdentifier{read});
  // Without a dynamics section: the kinematic model with the file's latency, no identification.
  const ModelScheduleConfig plain = ModelScheduleConfig::from_config(ConfigNode::load_string(latency, "dwa.yaml"));
  EXPECT_FALSE(plain.rich || plain.identify);
  EXPECT_EQ(plain.prior.yaw_rate_gain, 1.0);
  EXPECT_EQ(plain.prior.delay, 0.05);
  EXPECT_NO_THROW(ActuatorIdentifier{plain});
  // A hand-built config is held to the same ranges (no defaults: a zero prior has gain 0).
  try {
    ActuatorIdentifier id{ModelScheduleConfig{}};
    FAIL() << "a zero config was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "ModelScheduleConfig: yaw_rate_gain = 0 outside [0.3, 3]");
  }
  ModelScheduleConfig late = online_config();
  late.prior.delay = 2.0;
  EXPECT_THROW(ActuatorIdentifier{late}, std::invalid_argument);
}

TEST(ActuatorIdentifier, RecoversTheDelayLagsAndYawGainOfAKnownBase) {
  ActuatorIdentifier id(online_config());
  KnownBase base;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> v(0.0, 2.0), w(-2.0, 2.0);
  double cv = 0.0, cw = 0.0;
  for (int i = 0; i < 400; ++i) {
    if (i % 4 == 0) {
      cv = v(rng);
      cw = w(rng);
    }
    base.step(id, cv, cw);
  }
  ASSERT_TRUE(id.identified());
  const ActuatorDynamics d = id.estimate();
  EXPECT_NEAR(d.delay, 0.10, 1e-9);
  EXPECT_NEAR(d.velocity_time_constant, -0.05 / std::log(0.3), 2e-3);
  EXPECT_NEAR(d.yaw_time_constant, -0.05 / std::log(0.4), 2e-3);
  EXPECT_NEAR(d.yaw_rate_gain, 1.1, 0.02);
  EXPECT_NEAR(d.yaw_rate_gain_per_speed, 0.15, 0.02);
  expect_in_bounds(d);
}

TEST(ActuatorIdentifier, TooLittleDataOrConstantOdometryKeepsThePrior) {
  const ModelScheduleConfig cfg = online_config();
  ActuatorIdentifier id(cfg);
  // Before min_samples: the prior.
  for (int i = 0; i < 20; ++i) id.observe(0.1 * i, 0.0, 0.1 * i, 0.3, 0.05);
  EXPECT_FALSE(id.identified());
  EXPECT_EQ(id.estimate().delay, cfg.prior.delay);
  // Constant odometry under a constant command for a long time: nothing to tell delays apart.
  ActuatorIdentifier flat(cfg);
  for (int i = 0; i < 500; ++i) flat.observe(1.0, 0.5, 1.0, 0.5, 0.05);
  EXPECT_FALSE(flat.identified());
  const ActuatorDynamics d = flat.estimate();
  EXPECT_EQ(d.delay, cfg.prior.delay);
  EXPECT_EQ(d.yaw_rate_gain, cfg.prior.yaw_rate_gain);
  expect_in_bounds(d);
  // Constant (frozen) odometry while the commands change: the estimate stays bounded.
  ActuatorIdentifier frozen(cfg);
  for (int i = 0; i < 500; ++i) frozen.observe(0.7, -0.2, (i % 7) * 0.3, (i % 5) * 0.4 - 0.8, 0.05);
  expect_in_bounds(frozen.estimate());
}

TEST(ActuatorIdentifier, OdometryJumpsAndNonFiniteVelocitiesStayInBounds) {
  ActuatorIdentifier id(online_config());
  KnownBase base;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> v(0.0, 2.0), w(-2.0, 2.0);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 600; ++i) {
    const double cv = v(rng), cw = w(rng);
    if (i % 50 == 10) id.observe(nan, cw, cv, cw, 0.05);       // NaN speed
    else if (i % 50 == 20) id.observe(cv, inf, cv, cw, 0.05);  // inf yaw rate
    else if (i % 50 == 30) id.observe(9.9, -19.9, cv, cw, 0.05);  // a jump to the sanity limits
    else if (i % 50 == 40) id.observe(cv, cw, nan, cw, nan);   // a NaN command and period
    else base.step(id, cv, cw);
    expect_in_bounds(id.estimate());
  }
  // A diverging history (the odometry grows without end): bounded, finite, never a throw.
  ActuatorIdentifier wild(online_config());
  double x = 1e-3;
  for (int i = 0; i < 300; ++i, x *= 1.05) {
    wild.observe(std::fmod(x, 9.0), std::fmod(-x, 19.0), (i % 3) * 0.5, (i % 2) * 1.0, 0.05);
    expect_in_bounds(wild.estimate());
  }
}

TEST(ActuatorIdentifier, SameHistorySameEstimate) {
  ActuatorIdentifier a(online_config()), b(online_config());
  KnownBase ba, bb;
  for (int i = 0; i < 200; ++i) {
    ba.step(a, (i % 9) * 0.2, (i % 4) * 0.5 - 0.7);
    bb.step(b, (i % 9) * 0.2, (i % 4) * 0.5 - 0.7);
  }
  const ActuatorDynamics x = a.estimate(), y = b.estimate();
  EXPECT_EQ(x.delay, y.delay);
  EXPECT_EQ(x.yaw_rate_gain, y.yaw_rate_gain);
  EXPECT_EQ(x.velocity_time_constant, y.velocity_time_constant);
  a.reset();
  EXPECT_EQ(a.samples(), 0);
  EXPECT_FALSE(a.identified());
}

MotionBatch one_sample_batch(int steps, float v, float w) {
  MotionBatch b;
  for (auto* a : {&b.v_cmd, &b.w_cmd, &b.x, &b.y, &b.yaw, &b.v, &b.w, &b.cos_yaw, &b.sin_yaw}) a->setZero(1, steps);
  b.v_cmd.setConstant(v);
  b.w_cmd.setConstant(w);
  return b;
}

TEST(ModelSchedule, RichStepsTurnAtTheGainAndUnderTheFrictionCapThenTheUnicycle) {
  VelocityLimits lim = test::shipped_velocity_limits();
  lim.max_angular_velocity = 3.0;
  DiffDriveModel model(lim);
  const FidelitySchedule sched = FidelitySchedule::uniform(0.05, 20, 16);
  MotionState start;
  start.v = 1.0;
  start.w = 1.0;
  MotionBatch kin = one_sample_batch(20, 1.0f, 1.0f);
  model.propagate(start, sched, kin, 1);
  ActuatorDynamics d = ActuatorDynamics::kinematic();
  d.yaw_rate_gain = 1.5;
  model.set_rich_dynamics(d, 0.5);
  MotionBatch rich = one_sample_batch(20, 1.0f, 1.0f);
  model.propagate(start, sched, rich, 1);
  // First 10 steps (0.5 s) at 1.5 rad/s, then the unicycle's 1 rad/s.
  EXPECT_NEAR(rich.yaw(0, 9), 1.5 * 0.5, 1e-4);
  EXPECT_NEAR(rich.yaw(0, 19) - rich.yaw(0, 9), 1.0 * 0.5, 1e-3);
  EXPECT_NEAR(kin.yaw(0, 19), 1.0, 1e-4);
  // The friction cap: at 2 m/s and 2.5 m/s^2, the path turns at most 1.25 rad/s.
  d = ActuatorDynamics::kinematic();
  d.max_lateral_acceleration = 2.5;
  model.set_rich_dynamics(d, 10.0);
  start.v = 2.0;
  MotionBatch capped = one_sample_batch(20, 2.0f, 3.0f);
  model.propagate(start, sched, capped, 1);
  EXPECT_NEAR(capped.yaw(0, 19), 1.25 * 1.0, 1e-3);
  EXPECT_NEAR(capped.w(0, 19), 3.0, 1e-4);  // the yaw rate itself still follows the command
  for (int t = 0; t < 20; ++t) EXPECT_TRUE(std::isfinite(capped.x(0, t)) && std::isfinite(capped.y(0, t)));
  // The latency prediction uses the same rich model.
  ActuationLatency lat;
  lat.delay = 0.1;
  lim.max_angular_acceleration = 1000.0;  // so the gain, not the limit, sets the yaw rate
  MotionState s;
  s.v = 1.0;
  ActuatorDynamics g = ActuatorDynamics::kinematic();
  g.yaw_rate_gain = 2.0;
  lat.predict(s, {1.0, 1.0}, lim, &g);
  EXPECT_NEAR(s.w, 2.0, 1e-9);
  EXPECT_NEAR(s.yaw, 0.2, 1e-9);
}

}  // namespace
}  // namespace ddpnav
