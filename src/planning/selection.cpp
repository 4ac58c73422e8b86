#include "planning/selection.hpp"

#include <algorithm>
#include <cmath>

namespace ddpnav {

template <class Real>
int select_best_n(const Real* cost, int* candidates, int count, int n_best, Real temperature, bool rank_factor,
                  Real* weights) {
  const int N = std::min(n_best, count);
  if (N <= 0) return 0;
  std::partial_sort(candidates, candidates + N, candidates + count,
                    [&](int a, int b) { return cost[a] < cost[b] || (cost[a] == cost[b] && a < b); });
  const Real j_min = cost[candidates[0]];
  for (int k = 0; k < N; ++k) {
    Real wk = std::exp(-(cost[candidates[k]] - j_min) / temperature);
    if (rank_factor) {
      const Real r = static_cast<Real>(N - k) / static_cast<Real>(N);
      wk *= r * r;
    }
    weights[k] = wk;
  }
  return N;
}

template int select_best_n<float>(const float*, int*, int, int, float, bool, float*);
template int select_best_n<double>(const double*, int*, int, int, double, bool, double*);

}  // namespace ddpnav
