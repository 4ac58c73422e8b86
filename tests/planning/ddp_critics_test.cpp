#include "planning/ddp_critics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>
#include <random>
#include <limits>
#include <cstdio>
#include <cstdint>
#include <bit>
#include <numbers>
#include <string>

namespace ddpnav {
namespace {

// Two hand-made samples of four 0.1 s steps (states set directly, not integrated). Sample 0 is at
// x = 1, 2, 3, 4 on y = 0 facing +x at 1 m/s with |w| = 1 rad/s; sample 1 stands at the origin facing -x.
struct Fixture {
  RolloutBatch batch;
  std::vector<double> dt{0.1, 0.1, 0.1, 0.1};
  std::vector<double> nominal_v{1.0, 0.0}, nominal_w{0.5, 0.0};
  std::vector<DdpPathMeasure> path{2};
  DdpCriticContext c;

  Fixture() {
    batch.allocate(2, 4);
    batch.set_samples(2);
    for (int t = 0; t < 4; ++t) {
      batch.x(0, t) = static_cast<float>(t + 1);
      batch.y(0, t) = 0.0f;
      batch.yaw(0, t) = 0.0f;
      batch.v(0, t) = 1.0f;
      batch.w(0, t) = t % 2 == 0 ? 1.0f : -1.0f;
      batch.x(1, t) = 0.0f;
      batch.y(1, t) = 0.0f;
      batch.yaw(1, t) = static_cast<float>(std::numbers::pi);
      batch.v(1, t) = 0.0f;
      batch.w(1, t) = 0.0f;
    }
    batch.cos_yaw = batch.yaw.cos();
    batch.sin_yaw = batch.yaw.sin();
    batch.clearance.row(0) << 2.0f, 0.5f, 0.01f, 0.25f;
    batch.clearance.row(1).setConstant(2.0f);
    c.batch = &batch;
    c.intervals = dt.data();
    c.horizon = 0.4;
    c.goal = {2.0, 0.5};
    c.previous_command = {0.5, 0.0};
    c.linear_scale = 1.0;
    c.angular_scale = 0.5;
    c.nominal_v = nominal_v.data();
    c.nominal_w = nominal_w.data();
    c.heading_begin = 3;
    c.path_valid = true;
    c.path = path.data();
    c.costs.obstacle_influence = 1.0;
    c.costs.obstacle_floor = 0.02;
    c.costs.heading_min_distance = 1.0;
  }
};

TEST(DdpCritics, ClosestApproachIsTheNearestPoseNotTheEnd) {
  Fixture f;
  const ClosestApproachCritic critic;
  EXPECT_STREQ(critic.name(), "goal");
  // Passes (2, 0) at 0.5 m from the goal, ends at (4, 0), 2.06 m away.
  EXPECT_NEAR(critic.score(f.c, 0, 4), 0.5, 1e-12);
  // Scored over the first step only: (1, 0).
  EXPECT_NEAR(critic.score(f.c, 0, 1), std::sqrt(1.25), 1e-12);
  EXPECT_NEAR(critic.score(f.c, 1, 4), std::sqrt(4.25), 1e-6);
}

TEST(DdpCritics, ObstacleProximitySumsInverseClearanceAndChargesCutSteps) {
  Fixture f;
  const ObstacleProximityCritic critic;
  EXPECT_STREQ(critic.name(), "obstacle");
  // 2.0 is beyond the influence (0); 0.5 -> 1/0.5 - 1; 0.01 is floored at 0.02 -> 49; 0.25 -> 3.
  EXPECT_NEAR(critic.score(f.c, 0, 4), 1.0 + 49.0 + 3.0, 1e-5);
  // A late collision at step 2: the two cut-off steps cost as much as touching (49 each).
  EXPECT_NEAR(critic.score(f.c, 0, 2), 1.0 + 2 * 49.0, 1e-5);
  EXPECT_EQ(critic.score(f.c, 1, 4), 0.0);
}

TEST(DdpCritics, CutStepsCostTheConfiguredFractionOfTouching) {
  // costs.truncated_step_cost scales only the steps a late collision cut off; the scored steps
  // keep their cost, and 0 charges nothing for them (a fast sample that meets an obstacle late is
  // then judged on the way it did drive).
  Fixture f;
  const ObstacleProximityCritic critic;
  f.c.costs.truncated_step_cost = 0.25;
  EXPECT_NEAR(critic.score(f.c, 0, 2), 1.0 + 2 * 0.25 * 49.0, 1e-5);
  EXPECT_NEAR(critic.score(f.c, 0, 4), 1.0 + 49.0 + 3.0, 1e-5);
  f.c.costs.truncated_step_cost = 0.0;
  EXPECT_NEAR(critic.score(f.c, 0, 2), 1.0, 1e-5);
  EXPECT_EQ(critic.score(f.c, 1, 1), 0.0);
}

TEST(DdpCritics, PathDistanceIsTheMeanOverTheCheckpointsReached) {
  Fixture f;
  f.path[0].distance = {0.1, 0.3, 9.0, 9.0};
  f.path[0].count = 2;
  const PathDistanceCritic critic;
  EXPECT_STREQ(critic.name(), "path");
  EXPECT_NEAR(critic.score(f.c, 0, 4), 0.2, 1e-12);
  EXPECT_EQ(critic.score(f.c, 1, 4), 0.0);  // nothing measured
  f.c.path_valid = false;
  EXPECT_EQ(critic.score(f.c, 0, 4), 0.0);
}

TEST(DdpCritics, PathProgressRewardsTheArcReached) {
  Fixture f;
  f.path[0].count = 1;
  f.path[0].end_arc = 1.7;
  const PathProgressCritic critic;
  EXPECT_STREQ(critic.name(), "progress");
  EXPECT_DOUBLE_EQ(critic.score(f.c, 0, 4), -1.7);
  f.c.path_valid = false;
  EXPECT_EQ(critic.score(f.c, 0, 4), 0.0);
}

TEST(DdpCritics, CommandChangeIsTheScaledSquaredChange) {
  Fixture f;
  const CommandChangeCritic critic;
  EXPECT_STREQ(critic.name(), "smoothness");
  // (1.0 - 0.5) / 1.0 and (0.5 - 0) / 0.5: 0.25 + 1.
  EXPECT_DOUBLE_EQ(critic.score(f.c, 0, 4), 1.25);
  EXPECT_DOUBLE_EQ(critic.score(f.c, 1, 4), 0.25);
}

TEST(DdpCritics, GoalHeadingIsZeroFacingTheGoalAndOneFacingAway) {
  Fixture f;
  const GoalHeadingCritic critic;
  EXPECT_STREQ(critic.name(), "heading");
  f.c.goal = {10.0, 0.0};
  EXPECT_NEAR(critic.score(f.c, 0, 4), 0.0, 1e-7);  // facing +x toward (10, 0)
  EXPECT_NEAR(critic.score(f.c, 1, 4), 1.0, 1e-7);  // facing -x
  // A pose nearer the goal than heading_min_distance adds nothing (the bearing flips there).
  f.c.goal = {0.5, 0.0};
  f.c.costs.heading_min_distance = 1.0;
  EXPECT_NEAR(critic.score(f.c, 1, 4), 0.0, 1e-12);  // every pose within 1 m of the goal
  f.c.heading_begin = 0;
  f.c.goal = {-3.0, 0.0};
  EXPECT_NEAR(critic.score(f.c, 1, 4), 0.0, 1e-7);  // now facing it
}

TEST(DdpCritics, AngularEffortIsTheMeanAbsoluteTurnRate) {
  Fixture f;
  const AngularEffortCritic critic;
  EXPECT_STREQ(critic.name(), "angular");
  EXPECT_NEAR(critic.score(f.c, 0, 4), 1.0, 1e-7);
  EXPECT_NEAR(critic.score(f.c, 0, 2), 0.5, 1e-7);  // cut off half way: half the effort
  EXPECT_EQ(critic.score(f.c, 1, 4), 0.0);
}

TEST(DdpCritics, TravelledLengthIntegratesSpeed) {
  Fixture f;
  EXPECT_NEAR(travelled_length(f.batch, f.dt.data(), 0, 4), 0.4, 1e-7);
  EXPECT_NEAR(travelled_length(f.batch, f.dt.data(), 0, 1), 0.1, 1e-7);
  EXPECT_EQ(travelled_length(f.batch, f.dt.data(), 1, 4), 0.0);
}

TEST(DdpCostFunction, CriticsAreInTermOrderWithTheirNames) {
  const DdpCostFunction costs(4);
  ASSERT_EQ(costs.size(), kDdpCostTerms);
  for (int i = 0; i < costs.size(); ++i)
    EXPECT_EQ(std::string(costs.critic(i).name()), ddp_cost_term_name(static_cast<DdpCostTerm>(i)));
}

TEST(DdpCostFunction, NormalisesEachTermMinMaxWithAFloorAndSumsWeights) {
  Fixture f;
  f.path[0].count = 1;
  f.path[0].distance[0] = 0.2;
  f.path[0].end_arc = 0.4;
  f.path[1].count = 1;
  f.path[1].distance[0] = 0.0;
  DdpCostFunction costs(2);
  costs.score(f.c, 0, 4);
  costs.score(f.c, 1, 4);
  DdpCostVector weights{}, floor{};
  weights.fill(1.0);
  floor.fill(0.0);
  floor[static_cast<int>(DdpCostTerm::path)] = 1.0;  // range 0.2 is floored at 1
  costs.normalise({0, 1}, weights, floor);
  const int path = static_cast<int>(DdpCostTerm::path), goal = static_cast<int>(DdpCostTerm::goal);
  EXPECT_NEAR(costs.term(0, path), 0.2, 1e-12);
  EXPECT_EQ(costs.term(1, path), 0.0);
  // Without a floor the worse sample of a term scores the weight, the better 0.
  EXPECT_NEAR(costs.term(1, goal), 1.0, 1e-12);
  EXPECT_EQ(costs.term(0, goal), 0.0);
  double sum = 0.0;
  for (int i = 0; i < kDdpCostTerms; ++i) sum += costs.term(0, i);
  EXPECT_DOUBLE_EQ(costs.total(0), sum);
  // A term equal over every sample with no floor contributes nothing (zero range).
  EXPECT_GE(costs.total(1), 0.0);
}

}  // namespace
}  // namespace ddpnav

namespace ddpnav {
namespace {

// The critics' AVX2 lanes (DdpCostFunction::score4: four samples at once) against score() one
// sample at a time: random rollouts (poses near and far from the goal, inside the heading skip
// radius, clearances below the floor, above the influence, 0, NaN), random ends per lane, every
// term's double bits.
TEST(DdpCritics, FourLanesEqualOneSampleAtATimeBitForBit) {
  constexpr int S = 40, K = 20;
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  RolloutBatch batch;
  batch.allocate(S, K);
  batch.set_samples(S);
  std::vector<double> dt(K), nominal_v(S), nominal_w(S);
  std::vector<DdpPathMeasure> path(S);
  int compared = 0;
  for (int trial = 0; trial < 400; ++trial) {
    for (int t = 0; t < K; ++t) dt[static_cast<std::size_t>(t)] = 0.05 + 0.2 * u(rng);
    for (int s = 0; s < S; ++s) {
      nominal_v[static_cast<std::size_t>(s)] = 2.0 * u(rng);
      nominal_w[static_cast<std::size_t>(s)] = 2.0 * u(rng) - 1.0;
      for (int t = 0; t < K; ++t) {
        batch.x(s, t) = static_cast<float>(4.0 * u(rng));
        batch.y(s, t) = static_cast<float>(4.0 * u(rng));
        batch.yaw(s, t) = static_cast<float>(7.0 * u(rng) - 3.5);
        batch.v(s, t) = static_cast<float>(2.0 * u(rng) - 0.5);
        batch.w(s, t) = static_cast<float>(2.0 * u(rng) - 1.0);
        const int kind = static_cast<int>(rng() % 12);
        batch.clearance(s, t) = kind == 0   ? 0.0f
                                : kind == 1 ? std::numeric_limits<float>::quiet_NaN()
                                : kind == 2 ? 0.01f
                                            : static_cast<float>(1.5 * u(rng));
      }
    }
    batch.cos_yaw = batch.yaw.cos();
    batch.sin_yaw = batch.yaw.sin();
    DdpCriticContext c;
    c.batch = &batch;
    c.intervals = dt.data();
    c.horizon = 2.0;
    c.goal = {4.0 * u(rng), 4.0 * u(rng)};
    c.previous_command = {0.5, 0.1};
    c.linear_scale = 1.0;
    c.angular_scale = 0.5;
    c.nominal_v = nominal_v.data();
    c.nominal_w = nominal_w.data();
    c.heading_begin = static_cast<int>(rng() % K);
    c.path_valid = false;
    c.path = path.data();
    c.costs.obstacle_influence = 0.2 + u(rng);
    c.costs.obstacle_floor = 0.02;
    c.costs.heading_min_distance = 2.0 * u(rng);
    c.costs.truncated_step_cost = trial % 2 == 0 ? 1.0 : u(rng);
    DdpCostFunction lanes(S), one(S);
    for (int g = 0; g + 4 <= S; g += 4) {
      int s[4], end[4];
      for (int k = 0; k < 4; ++k) {
        s[k] = g + k;
        end[k] = 1 + static_cast<int>(rng() % K);
      }
      lanes.score4(c, s, end);
      for (int k = 0; k < 4; ++k) one.score(c, s[k], end[k]);
      for (int k = 0; k < 4; ++k)
        for (int i = 0; i < one.size(); ++i) {
          ASSERT_EQ(std::bit_cast<std::uint64_t>(lanes.raw(s[k], i)), std::bit_cast<std::uint64_t>(one.raw(s[k], i)))
              << "trial " << trial << " sample " << s[k] << " end " << end[k] << " term " << one.critic(i).name();
          ++compared;
        }
    }
  }
  EXPECT_EQ(compared, 400 * S * 7);
  std::printf("critic lanes: %s\n", DdpCostFunction::has_vector_lanes() ? "AVX2" : "scalar (portable)");
}

}  // namespace
}  // namespace ddpnav
