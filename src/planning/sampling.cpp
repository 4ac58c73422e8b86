#include "planning/sampling.hpp"

#include <array>
#include <cmath>

namespace ddpnav {
namespace {

// Ziggurat for the standard normal (Marsaglia & Tsang 2000; the layout of Doornik 2005, "An improved
// ziggurat method to generate normal random samples"): 128 layers of equal area V; R is the start of
// the tail. Layer 0 is the base strip plus the tail.
constexpr int kLayers = 128;
constexpr double kR = 3.442619855899;
constexpr double kV = 9.91256303526217e-3;

struct ZigguratTables {
  std::array<double, kLayers + 1> x{};  // layer edges, x[0] = V / f(R) (base strip), x[kLayers] = 0
  std::array<double, kLayers> ratio{};  // x[i+1] / x[i]: the part of layer i inside the curve
  std::array<float, kLayers> xf{};
  std::array<float, kLayers> ratiof{};
};

ZigguratTables make_tables() {
  ZigguratTables t;
  double f = std::exp(-0.5 * kR * kR);
  t.x[0] = kV / f;
  t.x[1] = kR;
  t.x[kLayers] = 0.0;
  for (int i = 2; i < kLayers; ++i) {
    t.x[i] = std::sqrt(-2.0 * std::log(kV / t.x[i - 1] + f));
    f = std::exp(-0.5 * t.x[i] * t.x[i]);
  }
  for (int i = 0; i < kLayers; ++i) {
    t.ratio[i] = t.x[i + 1] / t.x[i];
    t.xf[i] = static_cast<float>(t.x[i]);
    // Rounded down so that a float accepted in the box is always inside the double box too.
    t.ratiof[i] = std::nextafter(static_cast<float>(t.ratio[i]), 0.0f);
  }
  return t;
}

const ZigguratTables kZig = make_tables();

constexpr double kTwoPow53Inv = 1.0 / 9007199254740992.0;  // 2^-53
constexpr float kTwoPow23Inv = 1.0f / 8388608.0f;          // 2^-23

}  // namespace

double NormalSampler::uniform() { return (static_cast<double>(engine_() >> 11) + 0.5) * kTwoPow53Inv; }

double NormalSampler::normal_tail(bool negative) {
  double x, y;
  do {
    x = std::log(uniform()) / kR;
    y = std::log(uniform());
  } while (-2.0 * y < x * x);
  return negative ? x - kR : kR - x;
}

double NormalSampler::outside_box(int i, double u) {
  if (std::abs(u) < kZig.ratio[i]) return u * kZig.x[i];
  if (i == 0) return normal_tail(u < 0.0);
  const double x = u * kZig.x[i];
  const double f0 = std::exp(-0.5 * (kZig.x[i] * kZig.x[i] - x * x));
  const double f1 = std::exp(-0.5 * (kZig.x[i + 1] * kZig.x[i + 1] - x * x));
  if (f1 + uniform() * (f0 - f1) < 1.0) return x;
  return normal();  // rejected: the algorithm restarts, which is a fresh independent draw
}

double NormalSampler::normal() {
  const std::uint64_t bits = engine_();
  const double u = (static_cast<double>(bits >> 11) + 0.5) * kTwoPow53Inv * 2.0 - 1.0;
  const int i = static_cast<int>(bits & 0x7F);  // low bits: independent of the 53 value bits
  return outside_box(i, u);
}

// The generator runs on a local copy, which the compiler keeps in registers: the member's 128-bit
// state stored and reloaded every draw put a store-to-load round trip into the LCG's dependency
// chain (fill_normal was 12 % of BM_MppiNav2Size). The rare wedge and tail cases draw from the
// member, so the copy is handed over around them: the same draws in the same order.
void NormalSampler::fill_normal(float* out, std::size_t n) {
  pcg64 engine = engine_;
  std::size_t k = 0;
  while (k < n) {
    const std::uint64_t bits = engine();
    for (int half = 0; half < 2 && k < n; ++half) {
      const auto h = static_cast<std::uint32_t>(half == 0 ? bits : bits >> 32);
      const float u = static_cast<float>(h >> 8) * kTwoPow23Inv + (0.5f * kTwoPow23Inv - 1.0f);
      const int i = static_cast<int>(h & 0x7F);
      if (std::abs(u) < kZig.ratiof[i]) {
        out[k++] = u * kZig.xf[i];
        continue;
      }
      engine_ = engine;
      out[k++] = static_cast<float>(outside_box(i, u));
      engine = engine_;
    }
  }
  engine_ = engine;
}

void NormalSampler::fill_normal_reference(float* out, std::size_t n) {
  std::size_t k = 0;
  while (k < n) {
    const std::uint64_t bits = engine_();
    for (int half = 0; half < 2 && k < n; ++half) {
      const auto h = static_cast<std::uint32_t>(half == 0 ? bits : bits >> 32);
      const float u = static_cast<float>(h >> 8) * kTwoPow23Inv + (0.5f * kTwoPow23Inv - 1.0f);
      const int i = static_cast<int>(h & 0x7F);
      // The rectangle accepts ~99% of draws; the rare wedge and tail cases finish the same draw on
      // the exact double path.
      out[k++] = std::abs(u) < kZig.ratiof[i] ? u * kZig.xf[i] : static_cast<float>(outside_box(i, u));
    }
  }
}

}  // namespace ddpnav
