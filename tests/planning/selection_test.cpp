#include "planning/selection.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

namespace ddpnav {
namespace {

TEST(SelectBestN, OrdersTheBestFirstAndWeighsByExcessCost) {
  const std::vector<double> cost{3.0, 1.0, 2.0, 0.5, 1.0};
  std::vector<int> candidates{0, 1, 2, 3, 4};
  std::vector<double> w(5, -1.0);
  const int n = select_best_n(cost.data(), candidates.data(), 5, 3, 0.5, false, w.data());
  ASSERT_EQ(n, 3);
  // 0.5, then the tie at 1.0 in index order.
  EXPECT_EQ(candidates[0], 3);
  EXPECT_EQ(candidates[1], 1);
  EXPECT_EQ(candidates[2], 4);
  EXPECT_DOUBLE_EQ(w[0], 1.0);
  EXPECT_DOUBLE_EQ(w[1], std::exp(-0.5 / 0.5));
  EXPECT_DOUBLE_EQ(w[2], std::exp(-0.5 / 0.5));
  EXPECT_EQ(w[3], -1.0);  // only N weights are written
}

TEST(SelectBestN, RankFactorMultipliesBySquaredShareOfRank) {
  const std::vector<float> cost{0.0f, 0.0f, 0.0f, 0.0f};
  std::vector<int> candidates{0, 1, 2, 3};
  std::vector<float> w(4);
  ASSERT_EQ(select_best_n(cost.data(), candidates.data(), 4, 4, 1.0f, true, w.data()), 4);
  EXPECT_FLOAT_EQ(w[0], 1.0f);
  EXPECT_FLOAT_EQ(w[1], 0.5625f);  // (3/4)^2
  EXPECT_FLOAT_EQ(w[2], 0.25f);
  EXPECT_FLOAT_EQ(w[3], 0.0625f);
}

TEST(SelectBestN, OnlyTheListedCandidatesCompete) {
  // Sample 0 is cheapest but not a candidate (e.g. it collided).
  const std::vector<double> cost{-10.0, 4.0, 2.0};
  std::vector<int> candidates{1, 2};
  std::vector<double> w(2);
  ASSERT_EQ(select_best_n(cost.data(), candidates.data(), 2, 10, 1.0, false, w.data()), 2);
  EXPECT_EQ(candidates[0], 2);
  EXPECT_DOUBLE_EQ(w[1], std::exp(-2.0));
  EXPECT_EQ(select_best_n(cost.data(), candidates.data(), 0, 10, 1.0, false, w.data()), 0);
}

}  // namespace
}  // namespace ddpnav
