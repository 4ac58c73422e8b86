#include <gtest/gtest.h>

#include <cmath>

#include "sim/random.hpp"

namespace ddpnav {
namespace {

TEST(RandomStream, GaussianMomentsAndTails) {
  RandomStream rng(2024, 7);
  const int n = 2000000;
  double s1 = 0, s2 = 0, s3 = 0, s4 = 0;
  int beyond1 = 0, beyond3 = 0, beyond_r = 0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.gaussian();
    s1 += x, s2 += x * x, s3 += x * x * x, s4 += x * x * x * x;
    beyond1 += std::abs(x) > 1.0;
    beyond3 += std::abs(x) > 3.0;
    beyond_r += std::abs(x) > 3.442619855899;  // samples from the ziggurat's tail method
  }
  const double mean = s1 / n, var = s2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.0, 5.0 / std::sqrt(double(n)));
  EXPECT_NEAR(var, 1.0, 0.005);
  EXPECT_NEAR(s3 / n, 0.0, 0.02);
  EXPECT_NEAR(s4 / n, 3.0, 0.03);
  // P(|x| > 1) = 0.317311, P(|x| > 3) = 0.0026998, P(|x| > 3.4426) = 0.000576.
  EXPECT_NEAR(beyond1 / double(n), 0.317311, 0.002);
  EXPECT_NEAR(beyond3 / double(n), 0.0026998, 0.0002);
  EXPECT_NEAR(beyond_r / double(n), 0.000576, 0.00008);
}

TEST(RandomStream, DeterministicAndStreamsIndependent) {
  RandomStream a(1, 0), b(1, 0), c(1, 1), d(2, 0);
  for (int i = 0; i < 100; ++i) {
    const double x = a.gaussian();
    EXPECT_EQ(x, b.gaussian());
    EXPECT_NE(x, c.gaussian());
    EXPECT_NE(x, d.gaussian());
  }
  RandomStream u(3);
  double lo = 1, hi = 0;
  for (int i = 0; i < 100000; ++i) {
    const double x = u.uniform();
    lo = std::min(lo, x), hi = std::max(hi, x);
    EXPECT_LT(u.below(3), 3u);
  }
  EXPECT_GE(lo, 0.0);
  EXPECT_LT(hi, 1.0);
  EXPECT_LT(lo, 1e-3);
  EXPECT_GT(hi, 1 - 1e-3);
}

}  // namespace
}  // namespace ddpnav
