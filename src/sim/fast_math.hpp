// Cheap, deterministic stand-ins for libm calls in the simulator's hot paths, used only where a
// bounded error is harmless (choosing which rays to test exactly, never the ranges themselves).
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ddpnav {

/// atan2 within 2e-6 rad (a degree-11 odd minimax polynomial for atan on [0, 1]; the bound is
/// checked in tests/sim), about five times cheaper than std::atan2.
inline double fast_atan2(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const double mx = std::max(ax, ay), mn = std::min(ax, ay);
  if (!(mx > 0.0)) return 0.0;
  const double a = mn / mx, s = a * a;
  double r = a * (0.99997726 + s * (-0.33262347 + s * (0.19354346 + s * (-0.11643287 + s * (0.05265332 + s * -0.01172120)))));
  if (ay > ax) r = 0.5 * std::numbers::pi - r;
  if (x < 0.0) r = std::numbers::pi - r;
  return y < 0.0 ? -r : r;
}

}  // namespace ddpnav
