#include "planning/sampling_distribution.hpp"

#include <gtest/gtest.h>

#include "planning_test_util.hpp"

#include <cmath>
#include <random>
#include <cstdio>
#include <cstdint>
#include <bit>
#include <memory>
#include <vector>

namespace ddpnav {
namespace {

constexpr int kN = 4000;

struct Moments {
  double mean = 0.0, std = 0.0;
};
Moments moments(const float* x, int n) {
  Moments m;
  for (int i = 0; i < n; ++i) m.mean += x[i];
  m.mean /= n;
  for (int i = 0; i < n; ++i) m.std += (x[i] - m.mean) * (x[i] - m.mean);
  m.std = std::sqrt(m.std / n);
  return m;
}

TEST(StepNoise, GaussianIsStandardNormal) {
  GaussianNoise noise;
  NormalSampler rng(3);
  const auto schedule = FidelitySchedule::uniform(0.1, 5, 8);
  std::vector<float> v(kN), w(kN);
  noise.draw(rng, schedule, 0, v.data(), w.data(), kN);
  for (const auto& x : {v, w}) {
    const Moments m = moments(x.data(), kN);
    EXPECT_NEAR(m.mean, 0.0, 0.06);
    EXPECT_NEAR(m.std, 1.0, 0.05);
  }
}

TEST(StepNoise, NormalLogNormalIsCentredAndWider) {
  const LogNormalFactor f = LogNormalFactor::from_normal_std(0.2, 0.5);
  NormalLogNormalNoise noise(f);
  noise.allocate(kN);
  NormalSampler rng(3);
  const auto schedule = FidelitySchedule::uniform(0.1, 5, 8);
  std::vector<float> v(kN), w(kN);
  noise.draw(rng, schedule, 0, v.data(), w.data(), kN);
  const Moments m = moments(v.data(), kN);
  EXPECT_NEAR(m.mean, 0.0, 0.1);
  // The factor's mean exp(v/2) > 1: wider than the normal factor alone.
  EXPECT_GT(m.std, 1.05);
  for (float x : v) EXPECT_TRUE(std::isfinite(x));
}

TEST(StepNoise, OuCorrelationFollowsTheStepIntervals) {
  // Steps of 0.1 s and tau 0.5 s: consecutive steps correlate by exp(-0.2); the spread stays 1.
  OuCorrelatedNoise noise(std::make_unique<GaussianNoise>(), 0.5);
  noise.allocate(kN);
  NormalSampler rng(5);
  const auto schedule = FidelitySchedule::uniform(0.1, 3, 8);
  std::vector<float> v0(kN), w0(kN), v1(kN), w1(kN);
  noise.draw(rng, schedule, 0, v0.data(), w0.data(), kN);
  noise.draw(rng, schedule, 1, v1.data(), w1.data(), kN);
  double c = 0.0;
  for (int i = 0; i < kN; ++i) c += v0[static_cast<std::size_t>(i)] * v1[static_cast<std::size_t>(i)];
  EXPECT_NEAR(c / kN, std::exp(-0.1 / 0.5), 0.05);
  EXPECT_NEAR(moments(v1.data(), kN).std, 1.0, 0.05);
  // Step 0 starts a new batch: no memory of the last one.
  std::vector<float> v2(kN), w2(kN);
  noise.draw(rng, schedule, 0, v2.data(), w2.data(), kN);
  double c2 = 0.0;
  for (int i = 0; i < kN; ++i) c2 += v1[static_cast<std::size_t>(i)] * v2[static_cast<std::size_t>(i)];
  EXPECT_NEAR(c2 / kN, 0.0, 0.06);
}

TEST(MeanPerturbation, KeepsTheMeanAndAStopInsideTheBox) {
  const auto schedule = FidelitySchedule::uniform(0.1, 6, 8);
  MeanPerturbation dist(std::make_unique<GaussianNoise>(), 0.5, 1.0, true);
  dist.allocate(64, 6);
  MotionBatch b;
  b.v_cmd.setZero(64, 6);
  b.w_cmd.setZero(64, 6);
  std::vector<float> mean_v(6, 0.8f), mean_w(6, -0.3f);
  SamplingRequest r;
  r.schedule = &schedule;
  r.v_min = 0.0;
  r.v_max = 1.0;
  r.w_max = 0.5;
  r.mean_v = mean_v.data();
  r.mean_w = mean_w.data();
  NormalSampler rng(1);
  dist.sample(r, rng, b, 64);
  for (int t = 0; t < 6; ++t) {
    EXPECT_EQ(b.v_cmd(0, t), 0.8f);
    EXPECT_EQ(b.w_cmd(0, t), -0.3f);
    EXPECT_EQ(b.v_cmd(63, t), 0.0f);
    EXPECT_EQ(b.w_cmd(63, t), 0.0f);
  }
  EXPECT_GE(b.v_cmd.minCoeff(), 0.0f);
  EXPECT_LE(b.v_cmd.maxCoeff(), 1.0f);
  EXPECT_LE(b.w_cmd.abs().maxCoeff(), 0.5f);
  EXPECT_GT(b.v_cmd.maxCoeff(), 0.95f);  // the noise reaches the box
}

// The window DWA samples: around the measured velocity clamped into the box, so a robot faster than
// the box keeps a full-width window; the DDP system's slides with the measured velocity and is cut.
TEST(VelocityWindow, ClampsTheCentreOrTheEdges) {
  SamplingRequest r;
  r.v_min = -0.2;
  r.v_max = 1.0;
  r.w_max = 1.5;
  r.v = 1.4;  // faster than the box (e.g. after the speed limit dropped)
  r.w = -1.0;
  const VelocityWindow dwa = VelocityWindow::around_clamped_velocity(r, 0.3, 0.8);
  EXPECT_DOUBLE_EQ(dwa.v_lo, 0.7);
  EXPECT_DOUBLE_EQ(dwa.v_hi, 1.0);
  EXPECT_DOUBLE_EQ(dwa.w_lo, -1.5);
  EXPECT_DOUBLE_EQ(dwa.w_hi, -0.2);
  const VelocityWindow ddp = VelocityWindow::clipped_to_box(r, 0.3, 0.8);
  EXPECT_DOUBLE_EQ(ddp.v_lo, 1.0);
  EXPECT_DOUBLE_EQ(ddp.v_hi, 1.0);
  EXPECT_DOUBLE_EQ(ddp.w_lo, -1.5);
  EXPECT_DOUBLE_EQ(ddp.w_hi, -0.2);
  // Inside the box the two agree.
  r.v = 0.5;
  r.w = 0.1;
  const VelocityWindow a = VelocityWindow::around_clamped_velocity(r, 0.3, 0.8);
  const VelocityWindow b = VelocityWindow::clipped_to_box(r, 0.3, 0.8);
  EXPECT_EQ(a.v_lo, b.v_lo);
  EXPECT_EQ(a.v_hi, b.v_hi);
  EXPECT_EQ(a.w_lo, b.w_lo);
  EXPECT_EQ(a.w_hi, b.w_hi);
}

struct GridFixture {
  FidelitySchedule schedule = FidelitySchedule::uniform(0.1, 8, 8);
  MotionBatch b;
  SamplingRequest r;
  GridFixture() {
    b.v_cmd.setConstant(64, 8, -9.0f);
    b.w_cmd.setConstant(64, 8, -9.0f);
    r.schedule = &schedule;
    r.v_min = 0.0;
    r.v_max = 2.0;
    r.w_max = 1.0;
    r.v = 1.0;
    r.w = 0.05;
  }
};

TEST(DynamicWindowGrid, CoversTheWindowEvenlyWithConstantCommands) {
  GridFixture f;
  DynamicWindowGrid grid(3, 4, 0.5, 0.6);  // v in {0.5, 1, 1.5}; w window [-0.55, 0.65]
  NormalSampler rng(1);
  const int n = grid.sample(f.r, rng, f.b, 64);
  // 4 turn rates miss w = 0 although the window straddles it: a fifth column drives straight.
  ASSERT_EQ(n, 3 * 5);
  EXPECT_LE(n, grid.capacity());
  double sum_v = 0.0, sum_w = 0.0;
  int straight = 0;
  for (int s = 0; s < n; ++s) {
    for (int t = 1; t < 8; ++t) {
      EXPECT_EQ(f.b.v_cmd(s, t), f.b.v_cmd(s, 0));
      EXPECT_EQ(f.b.w_cmd(s, t), f.b.w_cmd(s, 0));
    }
    EXPECT_GE(f.b.v_cmd(s, 0), 0.5f - 1e-6f);
    EXPECT_LE(f.b.v_cmd(s, 0), 1.5f + 1e-6f);
    EXPECT_GE(f.b.w_cmd(s, 0), -0.55f - 1e-6f);
    EXPECT_LE(f.b.w_cmd(s, 0), 0.65f + 1e-6f);
    sum_v += f.b.v_cmd(s, 0);
    if (f.b.w_cmd(s, 0) == 0.0f) ++straight;
    else sum_w += f.b.w_cmd(s, 0);
  }
  // An even grid: the mean of each axis is the window's centre (the straight column aside).
  EXPECT_NEAR(sum_v / n, 1.0, 1e-6);
  EXPECT_NEAR(sum_w / (n - straight), 0.05, 1e-6);
  EXPECT_EQ(straight, 3);
  EXPECT_FLOAT_EQ(f.b.v_cmd(0, 0), 0.5f);
  EXPECT_FLOAT_EQ(f.b.w_cmd(0, 0), -0.55f);
  EXPECT_FLOAT_EQ(f.b.v_cmd(n - 1, 0), 1.5f);
  EXPECT_EQ(f.b.v_cmd(n, 0), -9.0f);  // rows past the grid are untouched
}

TEST(DynamicWindowGrid, StaysInsideTheBox) {
  GridFixture f;
  f.r.v = 2.6;  // measured faster than the box
  f.r.w = -3.0;
  DynamicWindowGrid grid(5, 7, 1.0, 0.5);
  NormalSampler rng(1);
  const int n = grid.sample(f.r, rng, f.b, 64);
  ASSERT_EQ(n, 35);  // the window [-1, -0.5] does not straddle w = 0
  for (int s = 0; s < n; ++s)
    for (int t = 0; t < 8; ++t) {
      EXPECT_GE(f.b.v_cmd(s, t), 1.0f);
      EXPECT_LE(f.b.v_cmd(s, t), 2.0f);
      EXPECT_GE(f.b.w_cmd(s, t), -1.0f);
      EXPECT_LE(f.b.w_cmd(s, t), -0.5f);
    }
  // One point per axis: the window's middle.
  DynamicWindowGrid single(1, 1, 0.4, 0.4);
  f.r.v = 1.0;
  f.r.w = 0.0;
  ASSERT_EQ(single.sample(f.r, rng, f.b, 64), 1);
  EXPECT_FLOAT_EQ(f.b.v_cmd(0, 0), 1.0f);
  EXPECT_FLOAT_EQ(f.b.w_cmd(0, 0), 0.0f);
}

TEST(DynamicWindowGrid, SameRequestSameGridAndNoDraws) {
  GridFixture f;
  DynamicWindowGrid grid(4, 6, 0.3, 0.5);
  NormalSampler used(7), fresh(7);
  MotionBatch other = f.b;
  const int n = grid.sample(f.r, used, f.b, 64);
  EXPECT_EQ(grid.sample(f.r, fresh, other, 64), n);
  EXPECT_TRUE((f.b.v_cmd == other.v_cmd).all());
  EXPECT_TRUE((f.b.w_cmd == other.w_cmd).all());
  // A deterministic grid leaves the generator where it was.
  EXPECT_EQ(used.uniform(), NormalSampler(7).uniform());
}

struct WindowFixture {
  FidelitySchedule schedule = FidelitySchedule::decremental(2.0, 20, 1.7, 16);
  DdpSamplingParameters p;
  MotionBatch b;
  SamplingRequest r;
  WindowFixture() {
    // Every sampling parameter set here: the struct has no defaults (ddp.yaml is their one source).
    p.linear_stddev = 0.05;
    p.angular_stddev = 0.05;
    p.window_linear = 1.0;
    p.window_angular = 1.25;
    p.warm_start = true;
    p.switch_fraction = 0.0;
    p.switch_time_min = 0.2;
    p.switch_time_max = 1.2;
    p.straighten_fraction = 0.5;
    p.slow_fraction = 0.0;
    b.v_cmd.setZero(200, 20);
    b.w_cmd.setZero(200, 20);
    r.schedule = &schedule;
    r.v_min = 0.0;
    r.v_max = 1.5;
    r.w_max = 2.0;
    r.v = 1.0;
    r.w = 0.2;
    r.previous = {0.9, 0.1};
    r.max_lateral_acceleration = 3.0;
  }
};

// The DDP system's stack, as its planner builds it.
NominalJitterSampling ddp_sampling(const DdpSamplingParameters& p, double command_horizon) {
  return NominalJitterSampling(make_ddp_nominal_source(p), p.linear_stddev, p.angular_stddev, command_horizon);
}

TEST(DynamicWindowNominal, UniformOverTheWindowWithWarmStartAndLateralBound) {
  WindowFixture f;
  f.p.window_linear = 0.4;
  f.p.window_angular = 0.5;
  f.r.max_lateral_acceleration = 0.0;  // off: the window alone bounds w
  DynamicWindowNominal source(f.p);
  source.begin(f.r);
  EXPECT_DOUBLE_EQ(source.window().v_lo, 0.6);
  EXPECT_DOUBLE_EQ(source.window().v_hi, 1.4);
  NormalSampler rng(6);
  const NominalCommand previous = source.draw(f.r, rng, 0), straight = source.draw(f.r, rng, 1);
  EXPECT_TRUE(previous.fixed && straight.fixed);
  EXPECT_DOUBLE_EQ(previous.v, 0.9);
  EXPECT_DOUBLE_EQ(previous.w, 0.1);
  EXPECT_DOUBLE_EQ(straight.v, 1.4);
  EXPECT_DOUBLE_EQ(straight.w, 0.0);
  double sum_v = 0.0, sum_w = 0.0, sq_v = 0.0;
  for (int s = 2; s < kN + 2; ++s) {
    const NominalCommand m = source.draw(f.r, rng, s);
    EXPECT_FALSE(m.fixed);
    EXPECT_EQ(m.turn_rate_at(10.0), m.w);  // one segment: the rate never changes
    sum_v += m.v;
    sum_w += m.w;
    sq_v += (m.v - 1.0) * (m.v - 1.0);
  }
  // Uniform over [0.6, 1.4] x [-0.3, 0.7]: centred, with spread width / sqrt(12).
  EXPECT_NEAR(sum_v / kN, 1.0, 0.01);
  EXPECT_NEAR(sum_w / kN, 0.2, 0.015);
  EXPECT_NEAR(std::sqrt(sq_v / kN), 0.8 / std::sqrt(12.0), 0.01);
  // The lateral bound: |w| <= a / |v|.
  f.r.max_lateral_acceleration = 0.2;
  for (int s = 2; s < 200; ++s) {
    const NominalCommand m = source.draw(f.r, rng, s);
    EXPECT_DOUBLE_EQ(m.w_bound, std::min(2.0, 0.2 / m.v));
    EXPECT_LE(std::abs(m.w), m.w_bound);
  }
}

TEST(TwoSegmentNominal, SplitsTheHorizonForItsShareOfTheSamples) {
  WindowFixture f;
  f.p.switch_fraction = 0.4;
  f.p.straighten_fraction = 0.5;
  TwoSegmentNominal source(std::make_unique<DynamicWindowNominal>(f.p), f.p);
  source.begin(f.r);
  NormalSampler rng(8);
  EXPECT_FALSE(std::isfinite(source.draw(f.r, rng, 0).t_switch));  // warm-start samples stay as they are
  EXPECT_FALSE(std::isfinite(source.draw(f.r, rng, 1).t_switch));
  int switched = 0, straightened = 0;
  double sum_t = 0.0;
  for (int s = 2; s < kN + 2; ++s) {
    const NominalCommand m = source.draw(f.r, rng, s);
    if (!std::isfinite(m.t_switch)) {
      EXPECT_EQ(m.w_second, m.w);
      continue;
    }
    ++switched;
    sum_t += m.t_switch;
    EXPECT_GE(m.t_switch, 0.2);
    EXPECT_LE(m.t_switch, 1.2);
    EXPECT_LE(std::abs(m.w_second), m.w_bound);
    EXPECT_EQ(m.turn_rate_at(m.t_switch - 1e-6), m.w);
    EXPECT_EQ(m.turn_rate_at(m.t_switch), m.w_second);
    if (m.w_second == 0.0) ++straightened;
  }
  EXPECT_NEAR(static_cast<double>(switched) / kN, 0.4, 0.03);
  EXPECT_NEAR(static_cast<double>(straightened) / switched, 0.5, 0.04);
  EXPECT_NEAR(sum_t / switched, 0.7, 0.03);  // switch times uniform over [0.2, 1.2]
  // The first segment's draws are the window's own: the same seed gives the same first rates.
  DynamicWindowNominal plain(f.p);
  plain.begin(f.r);
  TwoSegmentNominal again(std::make_unique<DynamicWindowNominal>(f.p), f.p);
  again.begin(f.r);
  NormalSampler ra(3), rb(3), rc(3);
  const NominalCommand a = again.draw(f.r, ra, 5), b = source.draw(f.r, rb, 5), c = plain.draw(f.r, rc, 5);
  EXPECT_EQ(a.v, b.v);
  EXPECT_EQ(a.w, b.w);
  EXPECT_EQ(a.t_switch, b.t_switch);
  EXPECT_EQ(a.v, c.v);
  EXPECT_EQ(a.w, c.w);
}

TEST(NominalJitterSampling, JitterHasTheConfiguredSpreadAndRespectsTheBounds) {
  WindowFixture f;
  f.p.linear_stddev = 0.1;
  f.p.angular_stddev = 0.2;
  f.r.v_min = -10.0;  // far from the box: the jitter is not clipped
  f.r.v_max = 10.0;
  f.r.w_max = 10.0;
  f.r.max_lateral_acceleration = 0.0;
  NominalJitterSampling dist(make_ddp_nominal_source(f.p), 0.1, 0.2, 2.0);
  dist.allocate(200, 20);
  NormalSampler rng(12);
  ASSERT_EQ(dist.sample(f.r, rng, f.b, 200), 200);
  std::vector<float> dv, dw;
  for (int s = 2; s < 200; ++s)
    for (int t = 0; t < 20; ++t) {
      dv.push_back(f.b.v_cmd(s, t) - static_cast<float>(dist.nominal_v()[static_cast<std::size_t>(s)]));
      dw.push_back(f.b.w_cmd(s, t) - static_cast<float>(dist.nominal_w()[static_cast<std::size_t>(s)]));
    }
  const Moments mv = moments(dv.data(), static_cast<int>(dv.size())), mw = moments(dw.data(), static_cast<int>(dw.size()));
  EXPECT_NEAR(mv.mean, 0.0, 0.01);
  EXPECT_NEAR(mv.std, 0.1, 0.005);
  EXPECT_NEAR(mw.mean, 0.0, 0.02);
  EXPECT_NEAR(mw.std, 0.2, 0.01);
  // Fixed (warm-start) samples carry no jitter.
  for (int t = 0; t < 20; ++t) {
    EXPECT_EQ(f.b.v_cmd(0, t), 0.9f);
    EXPECT_EQ(f.b.w_cmd(0, t), 0.1f);
  }
}

TEST(DdpSampling, StaysInTheWindowAndTheLateralBound) {
  WindowFixture f;
  f.p.window_linear = 0.4;
  f.p.window_angular = 0.5;
  NominalJitterSampling dist = ddp_sampling(f.p, 2.0);
  dist.allocate(200, 20);
  NormalSampler rng(2);
  dist.sample(f.r, rng, f.b, 200);
  // Warm start: the previous command, then straight at the window's top speed.
  EXPECT_DOUBLE_EQ(dist.nominal_v()[0], 0.9);
  EXPECT_DOUBLE_EQ(dist.nominal_w()[0], 0.1);
  EXPECT_DOUBLE_EQ(dist.nominal_v()[1], 1.4);
  EXPECT_DOUBLE_EQ(dist.nominal_w()[1], 0.0);
  for (int s = 0; s < 200; ++s) {
    const double v = dist.nominal_v()[static_cast<std::size_t>(s)], w = dist.nominal_w()[static_cast<std::size_t>(s)];
    EXPECT_GE(v, 0.6 - 1e-12);
    EXPECT_LE(v, 1.4 + 1e-12);
    EXPECT_GE(w, -0.3 - 1e-12);
    EXPECT_LE(w, 0.7 + 1e-12);
    for (int t = 0; t < 20; ++t) {
      EXPECT_GE(f.b.v_cmd(s, t), 0.0f);
      EXPECT_LE(f.b.v_cmd(s, t), 1.5f);
      EXPECT_LE(std::abs(f.b.w_cmd(s, t)), 3.0 / std::max(v, 1e-3) + 1e-6);
    }
  }
}

TEST(DdpSampling, CommandIsTheTimeWeightedMeanOverTheCommandWindow) {
  WindowFixture f;
  NominalJitterSampling dist = ddp_sampling(f.p, 0.0);  // 0: the first step alone
  dist.allocate(200, 20);
  NormalSampler rng(2);
  dist.sample(f.r, rng, f.b, 50);
  for (int s = 0; s < 50; ++s) EXPECT_NEAR(dist.command_v()[static_cast<std::size_t>(s)], f.b.v_cmd(s, 0), 1e-6);
  NominalJitterSampling whole = ddp_sampling(f.p, 10.0);
  whole.allocate(200, 20);
  NormalSampler rng2(2);
  whole.sample(f.r, rng2, f.b, 50);
  double sum = 0.0;
  for (int t = 0; t < 20; ++t) sum += f.b.v_cmd(7, t) * f.schedule.step(t).interval;
  EXPECT_NEAR(whole.command_v()[7], sum / f.schedule.horizon(), 1e-5);
}

TEST(DdpSampling, TwoSegmentSamplesStraightenAfterTheSwitch) {
  WindowFixture f;
  f.p.switch_fraction = 1.0;
  f.p.straighten_fraction = 1.0;
  f.p.switch_time_min = 0.5;
  f.p.switch_time_max = 0.5;
  f.p.angular_stddev = 0.0;
  f.p.warm_start = false;
  NominalJitterSampling dist = ddp_sampling(f.p, 2.0);
  dist.allocate(200, 20);
  NormalSampler rng(4);
  dist.sample(f.r, rng, f.b, 100);
  for (int s = 0; s < 100; ++s)
    for (int t = 0; t < 20; ++t) {
      const double expected = f.schedule.step(t).start_time >= 0.5 ? 0.0 : dist.nominal_w()[static_cast<std::size_t>(s)];
      EXPECT_NEAR(f.b.w_cmd(s, t), expected, 1e-6);
    }
}

TEST(DdpSampling, SlowingSamplesDriveTheirSecondSpeedAfterTheSwitch) {
  WindowFixture f;
  f.p.switch_fraction = 1.0;
  f.p.slow_fraction = 0.5;
  f.p.switch_time_min = 0.5;
  f.p.switch_time_max = 0.5;
  f.p.linear_stddev = 0.0;
  f.p.warm_start = false;
  NominalJitterSampling dist = ddp_sampling(f.p, 2.0);
  dist.allocate(200, 20);
  NormalSampler rng(5);
  dist.sample(f.r, rng, f.b, 200);
  int slowed = 0;
  for (int s = 0; s < 200; ++s) {
    const double v = dist.nominal_v()[static_cast<std::size_t>(s)];
    const double late = f.b.v_cmd(s, 19);
    for (int t = 0; t < 20; ++t) {
      const double expected = f.schedule.step(t).start_time >= 0.5 ? late : v;
      EXPECT_NEAR(f.b.v_cmd(s, t), expected, 1e-6);
    }
    // The second speed lies in [v_min, v]: a slowing sample never speeds up.
    EXPECT_GE(late, std::max(f.r.v_min, 0.0) - 1e-6);
    EXPECT_LE(late, v + 1e-6);
    if (late < v - 1e-6) ++slowed;
  }
  EXPECT_NEAR(slowed / 200.0, 0.5, 0.1);
}

TEST(DdpSampling, SlowFractionZeroKeepsTheSpeedOverTheHorizon) {
  WindowFixture f;
  f.p.switch_fraction = 1.0;
  f.p.slow_fraction = 0.0;
  f.p.linear_stddev = 0.0;
  f.p.warm_start = false;
  NominalJitterSampling a = ddp_sampling(f.p, 2.0);
  a.allocate(200, 20);
  NormalSampler ra(9);
  a.sample(f.r, ra, f.b, 200);
  for (int s = 0; s < 200; ++s)
    for (int t = 1; t < 20; ++t) EXPECT_EQ(f.b.v_cmd(s, t), f.b.v_cmd(s, 0));
  // Enabled, it adds a draw after each switching sample's own: the first sample is unchanged.
  f.p.slow_fraction = 1.0;
  NominalJitterSampling b = ddp_sampling(f.p, 2.0);
  b.allocate(200, 20);
  NormalSampler rb(9);
  MotionBatch other = f.b;
  b.sample(f.r, rb, other, 200);
  EXPECT_EQ(a.nominal_v()[0], b.nominal_v()[0]);
  EXPECT_FALSE((f.b.v_cmd == other.v_cmd).all());
}

TEST(DdpSampling, SameSeedSameSamples) {
  WindowFixture f;
  f.p.switch_fraction = 0.5;
  NominalJitterSampling a = ddp_sampling(f.p, 2.0), b = ddp_sampling(f.p, 2.0);
  a.allocate(200, 20);
  b.allocate(200, 20);
  NormalSampler ra(9), rb(9);
  MotionBatch other = f.b;
  a.sample(f.r, ra, f.b, 200);
  b.sample(f.r, rb, other, 200);
  EXPECT_TRUE((f.b.v_cmd == other.v_cmd).all());
  EXPECT_TRUE((f.b.w_cmd == other.w_cmd).all());
}


// The MPPI family's stacks: the same seed gives the same samples, whichever noise is stacked.
std::unique_ptr<SamplingDistribution> perturbation(int kind) {
  std::unique_ptr<StepNoise> noise;
  if (kind == 0) noise = std::make_unique<GaussianNoise>();
  else noise = std::make_unique<NormalLogNormalNoise>(LogNormalFactor::from_normal_std(0.2, 0.5));
  if (kind == 2) noise = std::make_unique<OuCorrelatedNoise>(std::move(noise), 0.3);
  return std::make_unique<MeanPerturbation>(std::move(noise), 0.3, 0.6, true);
}

TEST(MeanPerturbation, SameSeedSameSamplesForEveryNoise) {
  const auto schedule = FidelitySchedule::decremental(2.0, 20, 1.7, 16);
  std::vector<float> mean_v(20, 0.7f), mean_w(20, 0.2f);
  SamplingRequest r;
  r.schedule = &schedule;
  r.v_min = -0.2;
  r.v_max = 1.5;
  r.w_max = 2.0;
  r.mean_v = mean_v.data();
  r.mean_w = mean_w.data();
  for (int kind = 0; kind < 3; ++kind) {
    auto a = perturbation(kind), b = perturbation(kind);
    a->allocate(128, 20);
    b->allocate(128, 20);
    MotionBatch ba, bb;
    ba.v_cmd.setZero(128, 20);
    ba.w_cmd.setZero(128, 20);
    bb = ba;
    NormalSampler ra(21), rb(21);
    ASSERT_EQ(a->sample(r, ra, ba, 128), 128);
    ASSERT_EQ(b->sample(r, rb, bb, 128), 128);
    EXPECT_TRUE((ba.v_cmd == bb.v_cmd).all()) << kind;
    EXPECT_TRUE((ba.w_cmd == bb.w_cmd).all()) << kind;
    EXPECT_GE(ba.v_cmd.minCoeff(), -0.2f) << kind;
    EXPECT_LE(ba.v_cmd.maxCoeff(), 1.5f) << kind;
    EXPECT_LE(ba.w_cmd.abs().maxCoeff(), 2.0f) << kind;
  }
}

// z exp(mu + sigma z') has standard deviation exp(mu + sigma^2) (LogNormalFactor::effective_std).
TEST(StepNoise, NormalLogNormalSpreadIsTheEffectiveStd) {
  const LogNormalFactor f = LogNormalFactor::from_normal_std(0.2, 0.5);
  NormalLogNormalNoise noise(f);
  constexpr int n = 40000;
  noise.allocate(n);
  NormalSampler rng(17);
  const auto schedule = FidelitySchedule::uniform(0.1, 5, 8);
  std::vector<float> v(n), w(n);
  noise.draw(rng, schedule, 0, v.data(), w.data(), n);
  for (const auto& x : {v, w}) EXPECT_NEAR(moments(x.data(), n).std / f.effective_std(1.0), 1.0, 0.08);
}

// Every component draws into the storage allocate() sized: nothing allocates in the control cycle.
TEST(SamplingDistributions, NoAllocationOnceAllocated) {
  WindowFixture f;
  f.p.switch_fraction = 0.5;
  std::vector<std::unique_ptr<SamplingDistribution>> all;
  for (int kind = 0; kind < 3; ++kind) all.push_back(perturbation(kind));
  all.push_back(std::make_unique<DynamicWindowGrid>(5, 9, 0.4, 0.8));
  all.push_back(std::make_unique<NominalJitterSampling>(make_ddp_nominal_source(f.p), 0.05, 0.05, 0.3));
  std::vector<float> mean_v(20, 0.7f), mean_w(20, 0.2f);
  f.r.mean_v = mean_v.data();
  f.r.mean_w = mean_w.data();
  NormalSampler rng(2);
  for (auto& d : all) d->allocate(200, 20);
  for (auto& d : all) d->sample(f.r, rng, f.b, 200);  // warm
  test::AllocationCounter counter;
  for (int i = 0; i < 3; ++i)
    for (auto& d : all) d->sample(f.r, rng, f.b, 200);
  EXPECT_EQ(counter.count(), 0);
}

}  // namespace
}  // namespace ddpnav

namespace ddpnav {
namespace {

// The AVX2 lanes of NominalJitterSampling (four samples at a time) against its one-sample loop:
// random windows, speeds, bounds, switch and slow-down shares, command windows and sample counts
// (not multiples of four), fixed warm-start samples included: every control's float bits, the
// command means' double bits and the generator state afterwards must agree.
TEST(DdpSampling, FourLanesEqualOneSampleAtATimeBitForBit) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int compared = 0;
  for (int trial = 0; trial < 300; ++trial) {
    WindowFixture f;
    f.p.linear_stddev = 0.3 * u(rng);
    f.p.angular_stddev = 0.6 * u(rng);
    f.p.window_linear = 2.0 * u(rng);
    f.p.window_angular = 2.5 * u(rng);
    f.p.warm_start = trial % 2 == 0;
    f.p.switch_fraction = trial % 3 == 0 ? 0.0 : u(rng);
    f.p.switch_time_min = 0.1 + u(rng);
    f.p.switch_time_max = f.p.switch_time_min + u(rng);
    f.p.straighten_fraction = u(rng);
    f.p.slow_fraction = u(rng);
    f.r.v_min = trial % 4 == 0 ? -0.5 * u(rng) : 0.0;
    f.r.v_max = 0.2 + 2.0 * u(rng);
    f.r.w_max = 0.5 + 2.0 * u(rng);
    f.r.v = 2.5 * u(rng) - 0.5;
    f.r.w = 4.0 * u(rng) - 2.0;
    f.r.previous = {2.0 * u(rng), 2.0 * u(rng) - 1.0};
    f.r.max_lateral_acceleration = trial % 5 == 0 ? 0.0 : 4.0 * u(rng);
    const double command_horizon = trial % 6 == 0 ? 0.0 : 3.0 * u(rng);
    const int n = 1 + static_cast<int>(rng() % 200);
    NominalJitterSampling lanes = ddp_sampling(f.p, command_horizon), one = ddp_sampling(f.p, command_horizon);
    one.set_vector_lanes(false);
    lanes.allocate(200, 20);
    one.allocate(200, 20);
    MotionBatch b_one = f.b;
    NormalSampler rng_lanes(100 + trial), rng_one(100 + trial);
    ASSERT_EQ(lanes.sample(f.r, rng_lanes, f.b, n), one.sample(f.r, rng_one, b_one, n));
    for (int s = 0; s < n; ++s) {
      const auto i = static_cast<std::size_t>(s);
      for (int t = 0; t < 20; ++t) {
        ASSERT_EQ(std::bit_cast<std::uint32_t>(f.b.v_cmd(s, t)), std::bit_cast<std::uint32_t>(b_one.v_cmd(s, t)))
            << "trial " << trial << " sample " << s << " step " << t;
        ASSERT_EQ(std::bit_cast<std::uint32_t>(f.b.w_cmd(s, t)), std::bit_cast<std::uint32_t>(b_one.w_cmd(s, t)))
            << "trial " << trial << " sample " << s << " step " << t;
      }
      ASSERT_EQ(std::bit_cast<std::uint64_t>(lanes.command_v()[i]), std::bit_cast<std::uint64_t>(one.command_v()[i]));
      ASSERT_EQ(std::bit_cast<std::uint64_t>(lanes.command_w()[i]), std::bit_cast<std::uint64_t>(one.command_w()[i]));
      ASSERT_EQ(lanes.nominal_v()[i], one.nominal_v()[i]);
      ASSERT_EQ(lanes.nominal_w()[i], one.nominal_w()[i]);
      ++compared;
    }
    ASSERT_EQ(rng_lanes.uniform(), rng_one.uniform()) << "trial " << trial;
  }
  EXPECT_GT(compared, 20000);
  std::printf("nominal jitter sampling: %s\n", NominalJitterSampling::has_vector_lanes() ? "AVX2 lanes" : "scalar (portable)");
}

}  // namespace
}  // namespace ddpnav
