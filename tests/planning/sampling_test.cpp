#include "planning/sampling.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "planning/mppi_planner.hpp"

namespace ddpnav {
namespace {

// Standard normal CDF.
double phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

void expect_standard_normal(const std::vector<double>& z) {
  const double n = static_cast<double>(z.size());
  double mean = 0.0, m2 = 0.0, m4 = 0.0;
  for (double v : z) mean += v;
  mean /= n;
  for (double v : z) {
    m2 += (v - mean) * (v - mean);
    m4 += std::pow(v - mean, 4);
  }
  m2 /= n;
  m4 /= n;
  EXPECT_NEAR(mean, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(m2, 1.0, 0.01);
  EXPECT_NEAR(m4 / (m2 * m2), 3.0, 0.05);  // kurtosis: the tails are right
  // Empirical CDF at a few points, including the ziggurat's tail start (3.44).
  for (double x : {-3.5, -2.0, -1.0, -0.3, 0.0, 0.5, 1.5, 2.5, 3.44}) {
    double below = 0.0;
    for (double v : z) below += v < x ? 1.0 : 0.0;
    below /= n;
    const double p = phi(x);
    EXPECT_NEAR(below, p, 5.0 * std::sqrt(p * (1 - p) / n) + 1e-5) << "x=" << x;
  }
}

TEST(NormalSampler, DoubleSamplesAreStandardNormal) {
  NormalSampler s(42);
  std::vector<double> z(400000);
  for (auto& v : z) v = s.normal();
  expect_standard_normal(z);
}

TEST(NormalSampler, FloatSamplesAreStandardNormal) {
  NormalSampler s(43);
  std::vector<float> f(400000);
  s.fill_normal(f.data(), f.size());
  expect_standard_normal(std::vector<double>(f.begin(), f.end()));
}

TEST(NormalSampler, UniformIsOpenInterval) {
  NormalSampler s(5);
  double lo = 1.0, hi = 0.0, mean = 0.0;
  for (int i = 0; i < 100000; ++i) {
    const double u = s.uniform();
    lo = std::min(lo, u);
    hi = std::max(hi, u);
    mean += u;
  }
  EXPECT_GT(lo, 0.0);
  EXPECT_LT(hi, 1.0);
  EXPECT_NEAR(mean / 100000, 0.5, 0.005);
}

TEST(NormalSampler, SameSeedSameSequence) {
  NormalSampler a(9), b(9), c(10);
  std::vector<float> fa(1000), fb(1000), fc(1000);
  a.fill_normal(fa.data(), fa.size());
  b.fill_normal(fb.data(), fb.size());
  c.fill_normal(fc.data(), fc.size());
  EXPECT_EQ(fa, fb);
  EXPECT_NE(fa, fc);
  a.seed(9);
  std::vector<float> again(1000);
  a.fill_normal(again.data(), again.size());
  EXPECT_EQ(fa, again);
}

// fill_normal (generator in registers) against fill_normal_reference (the loop as first written):
// the same floats and the same generator state afterwards, over random lengths mixed with
// normal() and uniform() draws, on enough numbers that the wedge and tail paths run many times.
TEST(NormalSampler, FillNormalEqualsTheReferenceLoop) {
  NormalSampler fast(77), ref(77);
  std::mt19937 lengths(5);
  std::int64_t compared = 0, outside = 0;
  for (int round = 0; round < 400; ++round) {
    const std::size_t n = lengths() % 3000;
    std::vector<float> a(n), b(n);
    fast.fill_normal(a.data(), n);
    ref.fill_normal_reference(b.data(), n);
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_EQ(std::bit_cast<std::uint32_t>(a[i]), std::bit_cast<std::uint32_t>(b[i])) << "round " << round << " i " << i;
      outside += std::abs(a[i]) > 3.3f;
    }
    compared += static_cast<std::int64_t>(n);
    if (round % 3 == 0) {
      ASSERT_EQ(fast.normal(), ref.normal());
    }
    if (round % 5 == 0) {
      ASSERT_EQ(fast.uniform(), ref.uniform());
    }
  }
  EXPECT_GT(compared, 500000);
  EXPECT_GT(outside, 100);  // the tail (beyond R = 3.44) and wedges ran
}

TEST(NormalSampler, FixedOutputForSeedOne) {
  // pcg64's output is fixed by its definition (its 10000th value from the default seed is
  // 11135645891219275043), and the ziggurat is ours: these draws hold on every platform, so a
  // change here changes every sampling planner's results.
  pcg64 e;
  e.discard(9999);
  EXPECT_EQ(e(), 11135645891219275043ULL);
  NormalSampler s(1);
  std::vector<float> f(6);
  s.fill_normal(f.data(), f.size());
  const std::vector<float> expected{0.36364916f, 1.36295998f, -2.4248631f, 0.937112927f, 1.28299379f, -1.6919421f};
  for (std::size_t i = 0; i < f.size(); ++i) EXPECT_FLOAT_EQ(f[i], expected[i]) << i;
  NormalSampler t(1);
  EXPECT_DOUBLE_EQ(t.normal(), 0.4253938891943736);
}

TEST(LogNormalFactor, MatchesLogMppiRos) {
  // log-MPPI_ros: std_n = [0.045, 0.047] gives mu_LN ~ 1.023, sigma_LN ~ 0.222 and an effective
  // NLN std ~ [0.132, 0.137] (its "equal injected noise" MPPI setting is [0.13, 0.137]).
  const LogNormalFactor f = LogNormalFactor::from_normal_std(0.045, 0.047);
  EXPECT_NEAR(f.mu, 1.023, 0.001);
  EXPECT_NEAR(f.sigma, 0.222, 0.001);
  EXPECT_NEAR(f.effective_std(0.045), 0.132, 0.002);
  EXPECT_NEAR(f.effective_std(0.047), 0.137, 0.002);
  // And the sampled product has that std.
  NormalSampler s(3);
  double m2 = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double v = 0.045 * s.normal() * std::exp(f.mu + f.sigma * s.normal());
    m2 += v * v;
  }
  EXPECT_NEAR(std::sqrt(m2 / n), f.effective_std(0.045), 0.002);
}

}  // namespace
}  // namespace ddpnav
