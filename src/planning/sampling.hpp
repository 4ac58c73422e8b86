// Random numbers for sampling planners: std::mt19937_64 (its output is fixed by the C++ standard) and
// our own ziggurat normal sampler, so the same seed gives the same samples with any standard library.
#pragma once

#include <cstddef>
#include <cstdint>
#include <random>

namespace ddpnav {

class NormalSampler {
 public:
  explicit NormalSampler(std::uint64_t seed = 1) : engine_(seed) {}
  void seed(std::uint64_t seed) { engine_.seed(seed); }

  /// Uniform in (0, 1), 53 random bits; never exactly 0 or 1.
  double uniform();
  /// Standard normal (Marsaglia-Tsang ziggurat with 128 layers, Doornik's independent layer bits).
  double normal();
  /// Fills out[0..n) with standard normals as floats: two per 64-bit draw (24-bit value + 7 layer
  /// bits each), which halves the generator cost and is plenty for float perturbations.
  void fill_normal(float* out, std::size_t n);

 private:
  double normal_tail(bool negative);
  /// Finishes a ziggurat draw of layer i and value u in (-1, 1) (box test first).
  double outside_box(int i, double u);
  std::mt19937_64 engine_;
};

}  // namespace ddpnav
