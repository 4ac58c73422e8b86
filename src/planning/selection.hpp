// Best-N weighted selection, shared by MPPI's best_n averaging and the DDP system: the N lowest-cost
// candidates, each weighted by exp(-(J - J_min) / lambda), optionally times the paper's rank factor
// ((N - k) / N)^2 for the k-th best.
#pragma once

namespace ddpnav {

/// Reorders candidates[0..count) so that its first N = min(n_best, count) entries are the best in
/// increasing cost (ties: lower sample index first) and writes weights[k] for candidates[k], k < N
/// (unnormalised: the best has weight 1). cost is indexed by sample. Returns N; count 0 returns 0.
/// Allocation-free. Instantiated for float (MPPI) and double (the DDP system).
template <class Real>
int select_best_n(const Real* cost, int* candidates, int count, int n_best, Real temperature, bool rank_factor,
                  Real* weights);

}  // namespace ddpnav
