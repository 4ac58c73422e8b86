// Random numbers for sampling planners: PCG's pcg64 (O'Neill 2014; its output is fixed by its
// definition, and it is about four times faster than std::mt19937_64, which took 5 % of a sweep)
// and our own ziggurat normal sampler, so the same seed gives the same samples on any platform.
#pragma once

#include <cstddef>
#include <cstdint>

#include <pcg_random.hpp>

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
  /// fill_normal as first written (the generator used in place); the same numbers, kept for the
  /// tests that show it.
  void fill_normal_reference(float* out, std::size_t n);

 private:
  double normal_tail(bool negative);
  /// Finishes a ziggurat draw of layer i and value u in (-1, 1) (box test first).
  double outside_box(int i, double u);
  pcg64 engine_;
};

}  // namespace ddpnav
