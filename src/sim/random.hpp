// Deterministic random streams for the simulator: std::mt19937_64 (whose output the standard fixes)
// with our own uniform and Gaussian draws, because std::*_distribution output is implementation-defined.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace ddpnav {

/// SplitMix64 finaliser: spreads a seed so that nearby seeds give unrelated streams.
constexpr std::uint64_t splitmix64_mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

/// One independent noise stream. Streams of one episode are told apart by `stream_id`, so that
/// turning one noise source on or off never changes the draws of another.
class RandomStream {
 public:
  explicit RandomStream(std::uint64_t seed = 0, std::uint64_t stream_id = 0) { reseed(seed, stream_id); }

  void reseed(std::uint64_t seed, std::uint64_t stream_id = 0) {
    engine_.seed(splitmix64_mix(seed ^ splitmix64_mix(stream_id + 0x5851f42d4c957f2dull)));
    has_spare_ = false;
  }

  /// Uniform in [0, 1): the top 53 bits of one engine output.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  /// Uniform integer in [0, n) by rejection (no modulo bias); n >= 1.
  std::uint64_t below(std::uint64_t n) {
    const std::uint64_t limit = UINT64_MAX - UINT64_MAX % n;
    std::uint64_t r;
    do r = engine_(); while (r >= limit);
    return r % n;
  }

  /// Standard normal by Marsaglia's polar method (no trigonometry; the spare is kept).
  double gaussian() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double m = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * m;
    has_spare_ = true;
    return u * m;
  }

  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace ddpnav
