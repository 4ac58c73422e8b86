#include "planning/critics.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>

#include "planning_test_util.hpp"

namespace ddpnav {
namespace {

// A batch of three straight constant-speed samples under a uniform 10 x 0.1 s schedule.
struct Fixture {
  VelocityLimits lim = test::jackal_limits();
  DiffDriveModel model{lim};
  FidelitySchedule schedule = FidelitySchedule::uniform(0.1, 10, 16);
  RolloutEngine engine{model, schedule};
  RolloutBatch batch;
  LocalPath path{256, 0.1};
  CostContext ctx;

  Fixture() {
    batch.allocate(3, 10);
    batch.set_samples(3);
    // Sample 0: 1 m/s ahead; sample 1: 1 m/s turning left at 1 rad/s; sample 2: standing still.
    batch.v_cmd.row(0).setConstant(1.0f);
    batch.w_cmd.row(0).setConstant(0.0f);
    batch.v_cmd.row(1).setConstant(1.0f);
    batch.w_cmd.row(1).setConstant(1.0f);
    batch.v_cmd.row(2).setConstant(0.0f);
    batch.w_cmd.row(2).setConstant(0.0f);
    engine.propagate({0.0, 0.0, 0.0, 1.0, 0.0}, batch);
    batch.first_invalid.setConstant(-1);
    batch.min_clearance << 1.0f, 0.25f, 0.0f;
    ctx.batch = &batch;
    ctx.schedule = &schedule;
    ctx.local_goal = {3.0, 0.0};
    ctx.path = &path;
    ctx.max_linear_velocity = 1.0;
    ctx.max_angular_velocity = 2.0;
  }
  Eigen::ArrayXf score(const std::string& yaml) {
    auto critics = make_critics(ConfigNode::load_string(yaml, "test.yaml"));
    EXPECT_EQ(critics.size(), 1u);
    Eigen::ArrayXf raw = Eigen::ArrayXf::Zero(3);
    critics[0]->allocate(3);
    critics[0]->prepare(ctx);
    // What CostFunction::evaluate provides to critics that need it.
    Eigen::ArrayXf arc = Eigen::ArrayXf::Zero(3), best = Eigen::ArrayXf::Zero(3);
    CostContext c = ctx;
    if (critics[0]->needs_end_projection() && path.size() >= 2) {
      path.project(&batch.x(0, 9), &batch.y(0, 9), 3, arc.data(), best.data());
      c.end_arc = &arc;
    }
    critics[0]->score(c, raw);
    return raw;
  }
};

TEST(Critics, GoalIsDistanceFromTheEnd) {
  Fixture f;
  const auto raw = f.score("goal: {weight: 1}");
  EXPECT_NEAR(raw[0], 2.0, 1e-4);  // ends at x = 1
  EXPECT_NEAR(raw[2], 3.0, 1e-4);
  EXPECT_GT(raw[1], raw[0]);
}

TEST(Critics, ObstacleRampsInsideTheInfluenceDistance) {
  Fixture f;
  const auto raw = f.score("obstacle: {weight: 1, influence_distance: 0.5}");
  EXPECT_FLOAT_EQ(raw[0], 0.0f);
  EXPECT_FLOAT_EQ(raw[1], 0.5f);
  EXPECT_FLOAT_EQ(raw[2], 1.0f);
}

TEST(Critics, PathIsMeanDistanceToThePolyline) {
  Fixture f;
  // A path parallel to the x axis, 0.5 m to the left: sample 0 stays 0.5 m from it.
  const std::vector<Vec2> path{{-1.0, 0.5}, {5.0, 0.5}};
  f.path.update(&path, {0.0, 0.0}, 10.0);
  ASSERT_GT(f.path.size(), 10);
  const auto raw = f.score("path: {weight: 1, evaluation_points: 4}");
  EXPECT_NEAR(raw[0], 0.5, 1e-4);
  EXPECT_NEAR(raw[2], 0.5, 1e-4);
  EXPECT_LT(raw[1], 0.5);  // turning left approaches it
  // No path: no cost.
  f.path.update(nullptr, {0.0, 0.0}, 10.0);
  EXPECT_FLOAT_EQ(f.score("path: {weight: 1, evaluation_points: 4}")[0], 0.0f);
}

TEST(Critics, LocalPathStartsAtTheNearestPointAndStopsAtTheLength) {
  LocalPath lp(256, 0.1);
  std::vector<Vec2> path;
  for (int i = 0; i <= 100; ++i) path.push_back({0.1 * i, 0.0});
  lp.update(&path, {2.02, 0.3}, 1.0);
  ASSERT_GT(lp.size(), 5);
  EXPECT_NEAR(lp.xs()[0], 2.0, 1e-6);
  EXPECT_NEAR(lp.xs()[lp.size() - 1], 3.0, 1e-5);
  for (int i = 1; i < lp.size(); ++i) EXPECT_NEAR(lp.xs()[i] - lp.xs()[i - 1], 0.1, 1e-5);
}

// project()'s vector path against project_scalar, to the bit, on random polylines (repeated
// vertices, so zero-length segments too) and random points (far away, on vertices, NaN, infinite).
TEST(Critics, LocalPathProjectionVectorPathEqualsScalarPathBitForBit) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> coord(-6.0, 6.0), step(0.0, 0.4), unit(0.0, 1.0);
  const float specials[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                            -std::numeric_limits<float>::infinity(), 1e30f, -0.0f};
  std::int64_t compared = 0;
  for (int trial = 0; trial < 200; ++trial) {
    LocalPath lp(trial % 3 == 0 ? 16 : 256, trial % 2 == 0 ? 0.1 : 0.37);
    std::vector<Vec2> path{{coord(rng), coord(rng)}};
    const int vertices = 1 + static_cast<int>(unit(rng) * 40);
    for (int v = 0; v < vertices; ++v) {
      const Vec2 last = path.back();
      path.push_back(unit(rng) < 0.15 ? last : Vec2{last.x + step(rng) - 0.2, last.y + step(rng) - 0.2});
    }
    lp.update(&path, path[0], 1.0 + 20.0 * unit(rng));
    const int n = static_cast<int>(unit(rng) * 300);
    std::vector<float> px(n), py(n), arc_v(n), best_v(n), arc_s(n), best_s(n);
    for (int i = 0; i < n; ++i) {
      const double r = unit(rng);
      if (r < 0.1 && lp.size() > 0) {  // exactly on a path point: ties between its two segments
        const int j = static_cast<int>(unit(rng) * lp.size()) % lp.size();
        px[i] = lp.xs()[j];
        py[i] = lp.ys()[j];
      } else if (r < 0.13) {
        px[i] = specials[i % 5];
        py[i] = static_cast<float>(coord(rng));
      } else {
        px[i] = static_cast<float>(coord(rng) * (r < 0.2 ? 100.0 : 1.0));
        py[i] = static_cast<float>(coord(rng));
      }
    }
    lp.project(px.data(), py.data(), n, arc_v.data(), best_v.data());
    lp.project_scalar(px.data(), py.data(), n, arc_s.data(), best_s.data());
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(std::bit_cast<std::uint32_t>(arc_v[i]), std::bit_cast<std::uint32_t>(arc_s[i])) << "trial " << trial << " point " << i;
      ASSERT_EQ(std::bit_cast<std::uint32_t>(best_v[i]), std::bit_cast<std::uint32_t>(best_s[i])) << "trial " << trial << " point " << i;
      ++compared;
    }
  }
  EXPECT_GT(compared, 20000);
}

TEST(Critics, ProgressIsPathLeftBeyondTheEnd) {
  Fixture f;
  // A straight path along +x from the origin, 4 m: sample 0 ends at x = 1 (3 m left), sample 2
  // stays at the origin (4 m left).
  const std::vector<Vec2> path{{0.0, 0.0}, {4.0, 0.0}};
  f.path.update(&path, {0.0, 0.0}, 10.0);
  const auto raw = f.score("progress: {weight: 1}");
  EXPECT_NEAR(raw[0], 3.0, 1e-4);
  EXPECT_NEAR(raw[2], 4.0, 1e-4);
  EXPECT_GT(raw[1], raw[0]);  // the turning sample got less far along
}

TEST(Critics, PathAngleTurnsTowardAPathBehind) {
  Fixture f;
  // The path leaves the origin backwards (-x): standing still facing +x is pi off; the samples
  // driving ahead are too.
  const std::vector<Vec2> path{{0.0, 0.0}, {-4.0, 0.0}};
  f.path.update(&path, {0.0, 0.0}, 10.0);
  const auto raw = f.score("path_angle: {weight: 1, lookahead: 0.5}");
  EXPECT_NEAR(raw[2], 1.0, 1e-4);
  EXPECT_GT(raw[0], 0.9);
  // Facing along the path instead: no cost.
  const std::vector<Vec2> ahead{{0.0, 0.0}, {6.0, 0.0}};
  f.path.update(&ahead, {0.0, 0.0}, 10.0);
  const auto aligned = f.score("path_angle: {weight: 1, lookahead: 0.5}");
  EXPECT_NEAR(aligned[0], 0.0, 1e-4);
  EXPECT_NEAR(aligned[2], 0.0, 1e-4);
}

TEST(Critics, HeadingIsBearingErrorOverPi) {
  Fixture f;
  const auto raw = f.score("heading: {weight: 1, min_distance: 0.3}");
  EXPECT_NEAR(raw[0], 0.0, 1e-5);
  EXPECT_NEAR(raw[2], 0.0, 1e-5);
  // Sample 1 ends heading 1 rad left of +x, the goal lies to its right.
  EXPECT_GT(raw[1], 0.3);
  EXPECT_LT(raw[1], 1.0);
}

TEST(Critics, AngularVelocityIsTimeMeanOfNormalisedSquare) {
  Fixture f;
  const auto raw = f.score("angular_velocity: {weight: 1}");
  EXPECT_FLOAT_EQ(raw[0], 0.0f);
  // w reaches 1 rad/s within the first step (25 rad/s^2 x 0.1 s): (1 / 2)^2 = 0.25.
  EXPECT_NEAR(raw[1], 0.25, 1e-5);
}

TEST(Critics, SmoothnessMeasuresChangeFromThePreviousCommand) {
  Fixture f;
  f.ctx.previous_command = {1.0, 0.0};
  const auto raw = f.score("smoothness: {weight: 1, sequence_scale: 0}");
  EXPECT_FLOAT_EQ(raw[0], 0.0f);
  EXPECT_NEAR(raw[1], 0.25, 1e-6);  // (1 / 2)^2
  EXPECT_NEAR(raw[2], 1.0, 1e-6);   // (1 / 1)^2
}

TEST(Critics, SpeedIsShortfallFromTheLimit) {
  Fixture f;
  const auto raw = f.score("speed: {weight: 1}");
  EXPECT_NEAR(raw[0], 0.0, 1e-5);
  EXPECT_NEAR(raw[2], 1.0, 1e-5);
}

TEST(CostFunction, SumsWeightedPoweredTermsAndMarksInvalidSamples) {
  Fixture f;
  f.batch.first_invalid[2] = 4;
  CostFunction cost(make_critics(ConfigNode::load_string(
      "goal: {weight: 2, power: 1}\nobstacle: {weight: 3, power: 2, influence_distance: 0.5}\nspeed: {weight: 0}\n", "t.yaml")));
  cost.allocate(3);
  cost.evaluate(f.ctx);
  EXPECT_NEAR(cost.term(0, 0), 4.0, 1e-4);            // 2 x 2 m
  EXPECT_NEAR(cost.term(1, 1), 3.0 * 0.25, 1e-5);     // 3 x 0.5^2
  EXPECT_FLOAT_EQ(cost.term(2, 2), 0.0f);             // weight 0: skipped
  EXPECT_NEAR(cost.total()[0], 4.0, 1e-4);
  EXPECT_NEAR(cost.total()[1], cost.term(0, 1) + cost.term(1, 1), 1e-5);
  EXPECT_TRUE(std::isinf(cost.total()[2]));
  std::vector<std::pair<std::string, double>> terms;
  cost.terms_of(1, terms);
  ASSERT_EQ(terms.size(), 3u);
  EXPECT_EQ(terms[0].first, "goal");
  EXPECT_EQ(terms[1].first, "obstacle");
  EXPECT_NEAR(terms[1].second, 0.75, 1e-5);
}

TEST(CostFunction, UnknownOrDisallowedCriticIsAConfigError) {
  const auto bad = ConfigNode::load_string("goal: {weight: 1}\ngaol: {weight: 1}\n", "mppi.yaml");
  try {
    make_critics(bad);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("gaol"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("mppi.yaml"), std::string::npos) << e.what();
  }
  const auto obstacle = ConfigNode::load_string("obstacle: {weight: 1, influence_distance: 0.5}\n", "log_mppi.yaml");
  EXPECT_THROW(make_critics(obstacle, {"goal", "path"}), ConfigError);
  const auto range = ConfigNode::load_string("goal: {weight: -1}\n", "dwa.yaml");
  EXPECT_THROW(make_critics(range), ConfigError);
}

}  // namespace
}  // namespace ddpnav
