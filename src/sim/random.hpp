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

  /// Standard normal by the ziggurat method (Marsaglia and Tsang 2000, 128 layers): one engine
  /// draw and a table lookup for 98.8 % of samples. The layer index and the sample value come
  /// from different bits of the draw (the original shares them, which correlates the two).
  double gaussian() {
    const Ziggurat& z = ziggurat();
    while (true) {
      const std::uint64_t u = engine_();
      const int iz = static_cast<int>(u & 127u);
      const std::int64_t hz = static_cast<std::int32_t>(static_cast<std::uint32_t>(u >> 32));
      const double x = static_cast<double>(hz) * z.w[iz];
      if (static_cast<std::uint64_t>(hz < 0 ? -hz : hz) < z.k[iz]) return x;
      if (iz == 0) {  // the tail beyond r, by Marsaglia's exponential method
        double t, e;
        do {
          t = -std::log(1.0 - uniform()) / Ziggurat::r;
          e = -std::log(1.0 - uniform());
        } while (e + e < t * t);
        return hz > 0 ? Ziggurat::r + t : -Ziggurat::r - t;
      }
      if (z.f[iz] + uniform() * (z.f[iz - 1] - z.f[iz]) < std::exp(-0.5 * x * x)) return x;
    }
  }

  std::mt19937_64& engine() { return engine_; }

 private:
  struct Ziggurat {
    static constexpr double r = 3.442619855899;        // start of the tail
    static constexpr double v = 9.91256303526217e-3;   // area of each layer
    std::uint64_t k[128];
    double w[128], f[128];
    Ziggurat() {
      const double m = 2147483648.0;  // 2^31: |hz| < 2^31
      double dn = r, tn = r;
      const double q = v / std::exp(-0.5 * dn * dn);
      k[0] = static_cast<std::uint64_t>((dn / q) * m);
      k[1] = 0;
      w[0] = q / m;
      w[127] = dn / m;
      f[0] = 1.0;
      f[127] = std::exp(-0.5 * dn * dn);
      for (int i = 126; i >= 1; --i) {
        dn = std::sqrt(-2.0 * std::log(v / dn + std::exp(-0.5 * dn * dn)));
        k[i + 1] = static_cast<std::uint64_t>((dn / tn) * m);
        tn = dn;
        f[i] = std::exp(-0.5 * dn * dn);
        w[i] = dn / m;
      }
    }
  };
  static const Ziggurat& ziggurat() {
    static const Ziggurat z;
    return z;
  }

  std::mt19937_64 engine_;
};

}  // namespace ddpnav
